//! Executable plans (issue 10): every bundled example keeps its joint torques inside the
//! URDF effort limits and the disc rim and every link in front of the worked surface, checked
//! here independently of both the planner and `verify` (FK of rim points against the plane,
//! inverse dynamics from the stored state); tampered plans are caught by `verify` with the
//! right violation kind.
mod common;
use common::scenario;
use kinematics::{forward_kinematics, joint_torques, joint_vector, ExternalWrench, KinState};
use nalgebra::{Point3, Vector3};
use planner::path::LegKind;

fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

#[test]
fn bundled_plans_are_executable() {
    for name in common::EXAMPLES {
        let sc = scenario(name, &[]);
        let plan = sc
            .solve()
            .map(planner::Trajectory::into_plan)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let rep = verify::verify(&plan).unwrap();
        assert!(rep.ok(), "{name}: {:?}", rep.violation_counts);
        let s = &plan.summary;
        assert!(
            s.max_torque_ratio <= 1.0 + 1e-9,
            "{name}: torque ratio {}",
            s.max_torque_ratio
        );
        assert_eq!(s.samples_over_torque, 0);
        if let Some(air) = s.min_air_clearance_m {
            assert!(
                air >= sc.problem.limits.clearance_m,
                "{name}: air clearance {air}"
            );
        }
        // Independent: rim points of the disc face from FK, against the worked surface.
        let robot = &sc.model.robot;
        let mut ws = KinState::new(robot);
        let work = &sc.problem.site.planes[sc.problem.site.contact_plane];
        let r = sc.problem.tool.disc_diameter_m / 2.0;
        let mut deepest_contact = f64::INFINITY;
        let mut closest_air = f64::INFINITY;
        let mut worst_tau: f64 = 0.0;
        for smp in &plan.samples {
            let q = joint_vector(&smp.q);
            forward_kinematics(robot, &mut ws, &q);
            let pose = *ws.tool_pose(robot);
            let rim = (0..64).map(|k| {
                let a = k as f64 / 64.0 * std::f64::consts::TAU;
                work.signed_distance(&(pose * Point3::new(r * a.cos(), r * a.sin(), 0.0)).coords)
            });
            let d = rim.fold(f64::INFINITY, f64::min);
            match plan.legs[smp.leg].kind {
                LegKind::Stroke | LegKind::Step | LegKind::Grind | LegKind::Blend => {
                    deepest_contact = deepest_contact.min(d)
                }
                LegKind::Transfer => closest_air = closest_air.min(d),
                LegKind::Air => {
                    assert!(
                        d >= -sc.problem.limits.contact_tolerance_m,
                        "{name}: rim behind the wall on an air leg"
                    )
                }
            }
            // Inverse dynamics of the stored state with the stored wrench.
            kinematics::motion(
                robot,
                &mut ws,
                &q,
                &joint_vector(&smp.qd),
                &joint_vector(&smp.qdd),
            );
            let w = ExternalWrench {
                force: v3(&smp.force),
                point: v3(&smp.contact_point),
                moment: v3(&smp.torque),
            };
            let tau = joint_torques(robot, &ws, &w);
            for k in 0..robot.dof() {
                worst_tau = worst_tau.max(tau[k].abs() / robot.effort_limit[k]);
                assert!((tau[k] - smp.tau[k]).abs() < 1e-6 * (1.0 + tau[k].abs()));
            }
        }
        assert!(
            deepest_contact >= -sc.problem.limits.contact_tolerance_m,
            "{name}: rim {deepest_contact} m behind the surface in contact"
        );
        assert!(
            closest_air >= sc.problem.limits.clearance_m,
            "{name}: disc rim {closest_air} m from the surface on a transfer"
        );
        assert!(
            worst_tau <= 1.0 + 1e-9,
            "{name}: torque {worst_tau} of the limit"
        );
    }
}

#[test]
fn tampered_plans_are_caught() {
    let sc = scenario("stress.yaml", &[]);
    let plan = sc.solve().map(planner::Trajectory::into_plan).unwrap();
    // A transfer pushed into the wall: its middle samples take the pose of a stroke's end,
    // with the disc on the wall.
    let transfer = plan
        .legs
        .iter()
        .position(|l| l.kind == LegKind::Transfer)
        .expect("stress plans a transfer");
    let leg = &plan.legs[transfer];
    let on_wall = plan.samples[plan.legs[transfer - 1].first_sample].q;
    let mut pushed = plan.clone();
    let mid = (leg.first_sample + leg.end_sample) / 2;
    for smp in &mut pushed.samples[mid - 2..mid + 2] {
        smp.q = on_wall;
    }
    let rep = verify::verify(&pushed).unwrap();
    assert!(
        rep.violations
            .iter()
            .any(|v| v.kind == "surface-clearance" && (mid - 2..mid + 2).contains(&v.sample)),
        "{:?}",
        rep.violation_counts
    );
    // A stroke's accelerations scaled ×3 (state kept consistent with the time law's q̈).
    let stroke = plan
        .legs
        .iter()
        .find(|l| l.kind == LegKind::Stroke)
        .unwrap();
    let mut fast = plan.clone();
    for smp in &mut fast.samples[stroke.first_sample..stroke.end_sample] {
        smp.sdd *= 3.0;
        for k in 0..smp.qdd.len() {
            smp.qdd[k] = smp.dq_ds[k] * smp.sdd + smp.d2q_ds2[k] * smp.sd * smp.sd;
        }
    }
    let rep = verify::verify(&fast).unwrap();
    assert!(
        rep.violation_counts.contains_key("torque"),
        "{:?}",
        rep.violation_counts
    );
    assert!(!plan_ok(&fast));
}

fn plan_ok(p: &planner::Plan) -> bool {
    verify::verify(p).unwrap().ok()
}
