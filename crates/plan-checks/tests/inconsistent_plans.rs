//! A plan file whose samples name a leg it does not have, or whose joint vectors do not
//! match its robot, is refused by `verify` with an error, never a panic.
mod common;
use common::scenario;

#[test]
fn samples_off_the_plans_legs_or_joints_are_refused() {
    let plan = scenario("ground.yaml", &[])
        .solve()
        .map(planner::Trajectory::into_plan)
        .unwrap();
    let mut off_leg = plan.clone();
    off_leg.samples[3].leg = plan.legs.len();
    let e = verify::verify(&off_leg).unwrap_err().to_string();
    assert!(
        e.contains("samples") && e.contains(&format!("leg {}", plan.legs.len())),
        "{e}"
    );
    let mut no_legs = plan.clone();
    no_legs.legs.clear();
    assert!(verify::verify(&no_legs).is_err());
    let mut short = plan.clone();
    short.samples[2].tau = planner::JointValues::from_slice(&short.samples[2].tau[..2]).unwrap();
    let e = verify::verify(&short).unwrap_err().to_string();
    assert!(e.contains("joint vectors"), "{e}");
    assert!(verify::verify(&plan).unwrap().ok());
}
