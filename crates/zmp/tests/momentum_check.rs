//! The ZMP from (q, q̇, q̈) against an independent computation: finite differences of the
//! unit's total linear and angular momentum about S, built from forward-kinematics poses
//! only (no velocity or acceleration code of the library).
use kinematics::{forward_kinematics, JointVector, KinState, Robot, RobotDescription};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use zmp::{evaluate, SupportPolygon, Wrench, GRAVITY};

fn load(name: &str) -> RobotDescription {
    let p =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../robots/{name}.yaml"));
    RobotDescription::load(&p).unwrap()
}

/// Polynomial joint trajectory q(t) = q0 + v t + ½ a t² + j t³ / 6 around t = 0.
struct Traj {
    q0: JointVector,
    v: JointVector,
    a: JointVector,
    j: JointVector,
}

impl Traj {
    fn at(&self, t: f64) -> JointVector {
        self.q0 + self.v * t + self.a * (0.5 * t * t) + self.j * (t * t * t / 6.0)
    }
}

/// Poses of every body at time t.
fn poses(
    r: &Robot,
    ws: &mut KinState,
    tr: &Traj,
    t: f64,
) -> (Vec<Vector3<f64>>, Vec<UnitQuaternion<f64>>) {
    forward_kinematics(r, ws, &tr.at(t));
    (ws.com.clone(), ws.pose.iter().map(|p| p.rotation).collect())
}

/// Total linear momentum and angular momentum about S at time t, with body velocities
/// from 4th-order central differences of poses.
fn momentum(
    r: &Robot,
    ws: &mut KinState,
    tr: &Traj,
    t: f64,
    h: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let s: Vec<_> = [-2.0, -1.0, 1.0, 2.0]
        .iter()
        .map(|k| poses(r, ws, tr, t + k * h))
        .collect();
    let (c0, r0) = poses(r, ws, tr, t);
    let mut p = Vector3::zeros();
    let mut l = Vector3::zeros();
    for (k, body) in r.bodies.iter().enumerate() {
        let d = |a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>, e: Vector3<f64>| {
            (a - 8.0 * b + 8.0 * c - e) / (12.0 * h)
        };
        let v = d(s[0].0[k], s[1].0[k], s[2].0[k], s[3].0[k]);
        // ω from the rotation increments relative to the pose at t.
        let rel = |q: &UnitQuaternion<f64>| (q * r0[k].inverse()).scaled_axis();
        let w = d(
            rel(&s[0].1[k]),
            rel(&s[1].1[k]),
            rel(&s[2].1[k]),
            rel(&s[3].1[k]),
        );
        let rm: Matrix3<f64> = r0[k].to_rotation_matrix().into_inner();
        let inertia = rm * body.inertia_local * rm.transpose();
        p += v * body.mass;
        l += c0[k].cross(&(v * body.mass)) + inertia * w;
    }
    (p, l)
}

fn check_robot(r: &Robot, base_q: &JointVector, seed: u64) {
    let mut ws = KinState::new(r);
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let poly = SupportPolygon::rectangle(0.7, 0.55).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let mut tr = Traj {
            q0: *base_q,
            v: JointVector::zeros(),
            a: JointVector::zeros(),
            j: JointVector::zeros(),
        };
        for i in 0..r.dof() {
            tr.q0[i] += rng.gen_range(-0.4..0.4);
            tr.v[i] = rng.gen_range(-1.0..1.0);
            tr.a[i] = rng.gen_range(-3.0..3.0);
            tr.j[i] = rng.gen_range(-3.0..3.0);
        }
        let wrench = Wrench {
            force: Vector3::new(
                rng.gen_range(-90.0..0.0),
                rng.gen_range(-30.0..30.0),
                rng.gen_range(-30.0..30.0),
            ),
            torque: Vector3::new(
                rng.gen_range(-3.0..3.0),
                rng.gen_range(-3.0..3.0),
                rng.gen_range(-3.0..3.0),
            ),
            point: Vector3::new(0.8, rng.gen_range(-0.5..0.5), rng.gen_range(0.5..2.5)),
        };
        let res = evaluate(r, &mut ws, &tr.q0, &tr.v, &tr.a, &wrench, &poly);
        let zmp = res.zmp.expect("no lift-off in these states");

        // Independent: Ṗ and L̇_S by 4th-order differences of momentum.
        let h = 1e-3;
        let m: Vec<_> = [-2.0, -1.0, 1.0, 2.0]
            .iter()
            .map(|k| momentum(r, &mut ws, &tr, k * h, h))
            .collect();
        let pdot = (m[0].0 - 8.0 * m[1].0 + 8.0 * m[2].0 - m[3].0) / (12.0 * h);
        let ldot = (m[0].1 - 8.0 * m[1].1 + 8.0 * m[2].1 - m[3].1) / (12.0 * h);
        let (coms, _) = poses(r, &mut ws, &tr, 0.0);
        let mass = r.total_mass();
        // Ground reaction R = Ṗ + M g ẑ − f; moment about S: L̇ = Σ cᵢ × mᵢg + p × f + τ + z × R (+ M_z ẑ).
        let reaction = pdot + Vector3::new(0.0, 0.0, mass * GRAVITY) - wrench.force;
        let mut gravity_moment = Vector3::zeros();
        for (k, b) in r.bodies.iter().enumerate() {
            gravity_moment += coms[k].cross(&Vector3::new(0.0, 0.0, -b.mass * GRAVITY));
        }
        let k = ldot - gravity_moment - wrench.point.cross(&wrench.force) - wrench.torque;
        // z × R with z = (x, y, 0): x component = y·R_z, y component = −x·R_z.
        let (x, y) = (-k.y / reaction.z, k.x / reaction.z);
        let rel = ((zmp.x - x).abs().max((zmp.y - y).abs())) / zmp.norm().max(0.1);
        let rel_n = (res.terms.n - reaction.z).abs() / reaction.z;
        worst = worst.max(rel).max(rel_n);
    }
    assert!(
        worst < 1e-6,
        "{}: ZMP vs momentum finite differences: relative error {worst:e}",
        r.name
    );
}

#[test]
fn zmp_matches_momentum_finite_differences_v1() {
    let d = load("v1");
    check_robot(&d.robot, &d.home_q, 1);
}

#[test]
fn zmp_matches_momentum_finite_differences_v2() {
    let d = load("v2");
    check_robot(&d.robot, &d.home_q, 2);
}
