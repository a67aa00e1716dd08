//! IK on random reachable targets and along a finely spaced line.
mod common;
use common::{load, random_q, rng};
use kinematics::{
    forward_kinematics, solve_ik, CollisionScene, IkOptions, IkTarget, IkTask, KinState,
    PostureObjective,
};
use nalgebra::{Unit, Vector3};

fn target_of(d: &kinematics::RobotDescription, ws: &KinState) -> IkTarget {
    let pose = ws.tool_pose(&d.robot);
    IkTarget {
        position: pose.translation.vector,
        axis: Unit::new_normalize(pose.rotation * Vector3::z()),
    }
}

#[test]
fn thousand_random_reachable_targets() {
    for name in ["v1", "v2"] {
        let d = load(name);
        let r = &d.robot;
        let mut ws = KinState::new(r);
        let mut rng = rng(11);
        let scene = CollisionScene {
            model: &d.collision,
            planes: &[],
            contact_plane: None,
        };
        let opts = IkOptions::default();
        let (mut solved, mut tried) = (0, 0);
        let (mut most_restarts, mut from_home) = (0, 0);
        let (mut worst_p, mut worst_a): (f64, f64) = (0.0, 0.0);
        while tried < 1000 {
            let q_true = random_q(r, &mut rng);
            forward_kinematics(r, &mut ws, &q_true);
            if d.collision.check(r, &ws, &[], None).is_some() {
                continue; // not a reachable (collision-free) target
            }
            tried += 1;
            let target = target_of(&d, &ws);
            // From the home posture, restarting from spread seeds if that lands in a collision
            // or a local minimum; the generating configuration is never used as a seed.
            let task = IkTask {
                target: &target,
                objective: None,
                scene: Some(&scene),
            };
            let sol = task
                .solve_with_restarts(r, &mut ws, &d.home_q, &opts, 4096)
                .unwrap_or_else(|e| {
                    panic!(
                        "{name}: no IK solution for q = {:?}: {e}",
                        q_true.as_slice()
                    )
                });
            forward_kinematics(r, &mut ws, &sol.q);
            let got = target_of(&d, &ws);
            let pe = (got.position - target.position).norm();
            let ae = got.axis.dot(&target.axis).clamp(-1.0, 1.0).acos();
            worst_p = worst_p.max(pe);
            worst_a = worst_a.max(ae);
            assert!(
                r.limit_violation(&sol.q, 0.0).is_none(),
                "{name}: limit violated"
            );
            assert!(
                d.collision.check(r, &ws, &[], None).is_none(),
                "{name}: colliding solution returned"
            );
            solved += 1;
            most_restarts = most_restarts.max(sol.restarts);
            from_home += usize::from(sol.restarts == 0);
        }
        assert_eq!(solved, 1000);
        println!("{name}: 1000 targets solved, {from_home} from the home seed, at most {most_restarts} restarts; worst errors {worst_p:e} m, {worst_a:e} rad");
        assert!(worst_p < 1e-4, "{name}: worst position error {worst_p:e} m");
        assert!(
            worst_a < 0.1f64.to_radians(),
            "{name}: worst axis error {worst_a:e} rad"
        );
    }
}

#[test]
fn millimetre_line_gives_a_continuous_joint_path() {
    for name in ["v1", "v2"] {
        let d = load(name);
        let r = &d.robot;
        let mut ws = KinState::new(r);
        forward_kinematics(r, &mut ws, &d.home_q);
        let start = target_of(&d, &ws);
        let opts = IkOptions::default();
        let posture = PostureObjective {
            reference: d.home_q,
            gain: 0.05,
        };
        let mut q = d.home_q;
        let mut worst_jump: f64 = 0.0;
        // 400 mm sideways and 200 mm up, in 1 mm steps, keeping the disc axis.
        let dir: Vector3<f64> = Vector3::new(0.0, 0.4, 0.2);
        let steps = (dir.norm() * 1000.0).round() as usize;
        for k in 0..=steps {
            let target = IkTarget {
                position: start.position + dir * (k as f64 / steps as f64),
                axis: start.axis,
            };
            let sol = solve_ik(r, &mut ws, &target, &q, &opts, Some(&posture), None)
                .expect("line stays reachable");
            worst_jump = worst_jump.max((sol.q - q).amax());
            q = sol.q;
        }
        assert!(
            worst_jump < 5e-3,
            "{name}: largest joint jump between 1 mm steps: {worst_jump} rad"
        );
    }
}
