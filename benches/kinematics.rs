//! Kinematics hot-loop costs: FK + CoMs, tool Jacobian, warm IK, collision check, inverse
//! dynamics.
use criterion::{black_box, criterion_main, Criterion};
use kinematics::{
    forward_kinematics, joint_torques, motion, solve_ik, tool_jacobian, ExternalWrench, IkOptions,
    IkTarget, Jacobian6, JointVector, KinState, RobotDescription,
};
use nalgebra::{Unit, Vector3};

fn bench(c: &mut Criterion) {
    for name in ["v1", "v2"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("../../robots/{name}.yaml"));
        let d = RobotDescription::load(&path).expect("robot loads");
        let r = &d.robot;
        let mut ws = KinState::new(r);
        let q = d.home_q;
        c.bench_function(&format!("{name}/fk_all_coms"), |b| {
            b.iter(|| forward_kinematics(r, &mut ws, black_box(&q)))
        });
        forward_kinematics(r, &mut ws, &q);
        let mut j = Jacobian6::zeros();
        c.bench_function(&format!("{name}/tool_jacobian"), |b| {
            b.iter(|| tool_jacobian(r, black_box(&ws), &mut j))
        });
        c.bench_function(&format!("{name}/collision_check"), |b| {
            b.iter(|| black_box(d.collision.check(r, &ws, &[], None)))
        });
        // One time-scaling sample: motion pass at (q, q̇, q̈), then the torques with contact.
        let (mut qd, mut qdd) = (JointVector::zeros(), JointVector::zeros());
        for i in 0..r.dof() {
            qd[i] = 0.3;
            qdd[i] = 1.0;
        }
        let ext = ExternalWrench {
            force: Vector3::new(0.0, 0.0, 50.0),
            point: ws.tool_pose(r).translation.vector,
            moment: Vector3::new(0.0, 0.0, 2.0),
        };
        c.bench_function(&format!("{name}/joint_torques"), |b| {
            b.iter(|| {
                motion(r, &mut ws, black_box(&q), black_box(&qd), black_box(&qdd));
                black_box(joint_torques(r, &ws, black_box(&ext)))
            })
        });
        let pose = *ws.tool_pose(r);
        let target = IkTarget {
            position: pose.translation.vector + Vector3::new(0.0, 0.001, 0.0),
            axis: Unit::new_normalize(pose.rotation * Vector3::z()),
        };
        let opts = IkOptions::default();
        c.bench_function(&format!("{name}/ik_warm_1mm"), |b| {
            b.iter(|| {
                solve_ik(r, &mut ws, black_box(&target), &q, &opts, None, None).expect("solvable")
            })
        });
    }
}

/// The group `criterion_main!` runs (a module of its own: `criterion_group!` defines a public
/// function it gives no doc comment).
mod group {
    criterion::criterion_group!(benches, super::bench);
}
criterion_main!(group::benches);
