//! The linear rows reproduce the direct ZMP evaluation for any (ṡ, s̈).
use kinematics::{JointVector, KinState, RobotDescription};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use zmp::{evaluate, ProcessParams, SupportCondition, SupportPolygon, Surface, Wrench};

#[test]
fn rows_agree_with_direct_evaluation() {
    for name in ["v1", "v2"] {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("../../robots/{name}.yaml"));
        let d = RobotDescription::load(&p).unwrap();
        let r = &d.robot;
        let poly = SupportPolygon::new(&d.support_polygon).unwrap();
        let mut ws = KinState::new(r);
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let wall = Surface::wall(0.75, 0.0);
        let params = ProcessParams {
            normal_force_n: 80.0,
            friction_coefficient: 0.4,
            torque_nm: 3.0,
            spindle_sign: 1.0,
        };
        let mut worst: f64 = 0.0;
        let mut worst_tau: f64 = 0.0;
        for _ in 0..200 {
            let mut q = d.home_q;
            let mut dq = JointVector::zeros();
            let mut ddq = JointVector::zeros();
            for i in 0..r.dof() {
                q[i] += rng.gen_range(-0.3..0.3);
                dq[i] = rng.gen_range(-2.0..2.0);
                ddq[i] = rng.gen_range(-5.0..5.0);
            }
            let wrench = Wrench::grinding(
                &wall,
                &params,
                &Vector3::new(0.0, 1.0, 0.3),
                Vector3::new(0.75, 0.1, 1.5),
            );
            let lambda = rng.gen_range(0.0..40.0);
            let condition = SupportCondition {
                polygon: &poly,
                line_percent: lambda,
                min_normal_n: 1.0,
            };
            let rows = condition.rows(r, &mut ws, &q, &dq, &ddq, &wrench);
            for _ in 0..10 {
                let sd: f64 = rng.gen_range(0.0..0.5);
                let sdd: f64 = rng.gen_range(-3.0..3.0);
                let direct = evaluate(
                    r,
                    &mut ws,
                    &q,
                    &(dq * sd),
                    &(dq * sdd + ddq * sd * sd),
                    &wrench,
                    &poly,
                );
                // The torque terms against inverse dynamics of the same state (motion pass
                // of `evaluate` left in ws).
                let tau = kinematics::joint_torques(r, &ws, &wrench.external());
                let tau_rows = rows.torque.at(sdd, sd * sd);
                worst_tau = worst_tau.max((tau - tau_rows).amax() / (1.0 + tau.amax()));
                let t = rows.terms_at(sdd, sd * sd);
                let scale = direct.terms.n.abs();
                worst = worst.max((t.n - direct.terms.n).abs() / scale);
                worst = worst.max((t.num_x - direct.terms.num_x).abs() / scale);
                worst = worst.max((t.num_y - direct.terms.num_y).abs() / scale);
                // Each edge row's sign matches the direct margin test against λ.
                let z = direct.zmp.unwrap();
                for (e, (n, h, _)) in poly.edges().iter().enumerate() {
                    let direct_row = (n.dot(&z) - (1.0 - lambda / 100.0) * h) * direct.terms.n;
                    worst =
                        worst.max((rows.rows[e].value(sdd, sd * sd) - direct_row).abs() / scale);
                }
            }
        }
        assert!(worst < 1e-9, "{name}: rows vs direct: {worst:e}");
        assert!(
            worst_tau < 1e-9,
            "{name}: torque terms vs direct: {worst_tau:e}"
        );
    }
}
