//! Numerical edge cases handled on purpose: strokes far shorter than Δs, a region cut by the
//! static-stability boundary (the path runs along it), and the reasons reported for what
//! is left out. (Reach and singularities: examples_verify.rs; NaN/inf: non_finite_inputs.rs;
//! lift-off: the zmp crate's tests and verify's `lift-off` check.)
mod common;
use common::scenario;
use kinematics::{joint_vector, KinState};
use planner::probe::Exclusion;

#[test]
fn strokes_a_tenth_of_a_millimetre_long_plan_and_verify() {
    // Vertical strokes 0.1 mm long (Δs = 1 mm): each is cut into the minimum 4 segments.
    let sc = scenario("wall.yaml", &[("v_m: [1.0, 2.13]", "v_m: [1.5, 1.5001]")]);
    let plan = sc.solve().map(planner::Trajectory::into_plan).unwrap();
    let rep = verify::verify(&plan).unwrap();
    assert!(rep.ok(), "{:?}", rep.violation_counts);
    assert!(plan.summary.duration_s.is_finite() && plan.summary.duration_s > 0.0);
    // A region one stroke wide: a single pass.
    let sc = scenario("wall.yaml", &[("u_m: [-0.69, 0.69]", "u_m: [0.1, 0.1001]")]);
    let plan = sc.solve().map(planner::Trajectory::into_plan).unwrap();
    assert_eq!(plan.summary.legs, 1, "{:?}", plan.summary);
    assert!(verify::verify(&plan).unwrap().ok());
}

#[test]
fn a_region_cut_by_the_static_limit_is_ground_up_to_it_and_no_further() {
    // With a 72 % static limit the top of the demo wall is outside the stable zone.
    let sc = scenario("wall.yaml", &[("static_percent: 25", "static_percent: 72")]);
    let plan = sc.solve().map(planner::Trajectory::into_plan).unwrap();
    let left_out: f64 = plan
        .uncovered
        .iter()
        .filter(|u| u.reason == Exclusion::StaticallyUnstable)
        .map(|u| u.area_m2)
        .sum();
    assert!(left_out > 0.1, "{:?}", plan.uncovered);
    assert!(verify::verify(&plan).unwrap().ok());
    // Independently of the planner: the pose at every sample, at rest and without the
    // wrench (where any stop ends), keeps the static limit.
    let mut ws = KinState::new(&sc.model.robot);
    let zero = joint_vector(&[]);
    let worst = plan
        .samples
        .iter()
        .map(|s| {
            let r = zmp::evaluate(
                &sc.model.robot,
                &mut ws,
                &joint_vector(&s.q),
                &zero,
                &zero,
                &zmp::Wrench::zero(nalgebra::Vector3::from(s.tool_position)),
                &sc.model.polygon,
            );
            r.margins.min()
        })
        .fold(f64::INFINITY, f64::min);
    assert!(
        (72.0..80.0).contains(&worst),
        "worst static margin {worst} %"
    );
    // Stricter still: nothing is left to grind, and the refusal says why.
    let sc = scenario("wall.yaml", &[("static_percent: 25", "static_percent: 80")]);
    let e = sc
        .solve()
        .map(planner::Trajectory::into_plan)
        .unwrap_err()
        .to_string();
    assert!(e.contains("m² below the static limit"), "{e}");
}
