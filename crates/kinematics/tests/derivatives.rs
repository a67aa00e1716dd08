//! Jacobians and accelerations against finite differences of forward kinematics.
mod common;
use common::{load, random_q, rng};
use kinematics::{
    com_jacobian, forward_kinematics, motion, tool_jacobian, Jacobian3, Jacobian6, JointVector,
    KinState,
};
use nalgebra::{UnitQuaternion, Vector3};

/// Rotation vector of R_b · R_aᵀ (small).
fn rotation_delta(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> Vector3<f64> {
    (b * a.inverse()).scaled_axis()
}

#[test]
fn tool_and_com_jacobians_match_central_differences() {
    for name in ["v1", "v2"] {
        let d = load(name);
        let r = &d.robot;
        let mut ws = KinState::new(r);
        let mut rng = rng(7);
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for _ in 0..50 {
            let q = random_q(r, &mut rng);
            forward_kinematics(r, &mut ws, &q);
            let mut j = Jacobian6::zeros();
            tool_jacobian(r, &ws, &mut j);
            let mut jc = Jacobian3::zeros();
            let k = r.bodies.len() - 2;
            com_jacobian(r, &ws, k, &mut jc);
            for i in 0..r.dof() {
                let mut qp = q;
                let mut qm = q;
                qp[i] += h;
                qm[i] -= h;
                forward_kinematics(r, &mut ws, &qp);
                let (pp, rp, cp) = (
                    ws.tool_pose(r).translation.vector,
                    ws.tool_pose(r).rotation,
                    ws.com[k],
                );
                forward_kinematics(r, &mut ws, &qm);
                let (pm, rm, cm) = (
                    ws.tool_pose(r).translation.vector,
                    ws.tool_pose(r).rotation,
                    ws.com[k],
                );
                let dv = (pp - pm) / (2.0 * h);
                let dw = rotation_delta(&rm, &rp) / (2.0 * h);
                let dc = (cp - cm) / (2.0 * h);
                for row in 0..3 {
                    worst = worst.max((j[(row, i)] - dv[row]).abs());
                    worst = worst.max((j[(row + 3, i)] - dw[row]).abs());
                    worst = worst.max((jc[(row, i)] - dc[row]).abs());
                }
            }
        }
        assert!(worst < 1e-6, "{name}: max |J − FD| = {worst:e}");
    }
}

/// A smooth joint trajectory q(t) = q0 + A sin(ω t + φ) and its exact derivatives.
fn trajectory(
    q0: &JointVector,
    amp: &JointVector,
    t: f64,
) -> (JointVector, JointVector, JointVector) {
    let mut q = *q0;
    let mut qd = JointVector::zeros();
    let mut qdd = JointVector::zeros();
    for i in 0..q.len() {
        let w = 1.0 + 0.3 * i as f64;
        let phi = 0.4 * i as f64;
        q[i] += amp[i] * (w * t + phi).sin();
        qd[i] = amp[i] * w * (w * t + phi).cos();
        qdd[i] = -amp[i] * w * w * (w * t + phi).sin();
    }
    (q, qd, qdd)
}

#[test]
fn com_accelerations_and_angular_rates_match_finite_differences() {
    for name in ["v1", "v2"] {
        let d = load(name);
        let r = &d.robot;
        let mut ws = KinState::new(r);
        let mut amp = JointVector::zeros();
        for i in 0..r.dof() {
            amp[i] = 0.3;
        }
        let q0 = d.home_q;
        let h = 1e-4;
        let (mut worst_a, mut worst_v, mut worst_w, mut worst_al): (f64, f64, f64, f64) =
            (0.0, 0.0, 0.0, 0.0);
        for step in 0..20 {
            let t = 0.17 * step as f64;
            let mut pos = [Vec::new(), Vec::new(), Vec::new()];
            let mut rot = [Vec::new(), Vec::new(), Vec::new()];
            let mut omega = [Vec::new(), Vec::new(), Vec::new()];
            for (s, dt) in [-h, 0.0, h].iter().enumerate() {
                let (q, qd, qdd) = trajectory(&q0, &amp, t + dt);
                motion(r, &mut ws, &q, &qd, &qdd);
                pos[s] = ws.com.clone();
                rot[s] = ws.pose.iter().map(|p| p.rotation).collect();
                omega[s] = ws.omega.clone();
            }
            let (q, qd, qdd) = trajectory(&q0, &amp, t);
            motion(r, &mut ws, &q, &qd, &qdd);
            for k in 0..r.bodies.len() {
                let acc_fd = (pos[2][k] - 2.0 * pos[1][k] + pos[0][k]) / (h * h);
                let vel_fd = (pos[2][k] - pos[0][k]) / (2.0 * h);
                let w_fd = rotation_delta(&rot[0][k], &rot[2][k]) / (2.0 * h);
                let al_fd = (omega[2][k] - omega[0][k]) / (2.0 * h);
                worst_a = worst_a.max((ws.com_acc[k] - acc_fd).amax());
                worst_v = worst_v.max((ws.com_vel[k] - vel_fd).amax());
                worst_w = worst_w.max((ws.omega[k] - w_fd).amax());
                worst_al = worst_al.max((ws.alpha[k] - al_fd).amax());
            }
        }
        // Double differences with h = 1e-4 carry ~1e-8/h² ≈ 1e-5 rounding.
        assert!(
            worst_a < 1e-4,
            "{name}: CoM acceleration vs FD: {worst_a:e}"
        );
        assert!(worst_v < 1e-6, "{name}: CoM velocity vs FD: {worst_v:e}");
        assert!(
            worst_w < 1e-6,
            "{name}: angular velocity vs FD: {worst_w:e}"
        );
        assert!(
            worst_al < 1e-6,
            "{name}: angular acceleration vs FD: {worst_al:e}"
        );
    }
}

#[test]
fn tool_velocity_matches_a_central_difference_along_the_joint_velocity() {
    for name in ["v1", "v2"] {
        let d = load(name);
        let r = &d.robot;
        let mut ws = KinState::new(r);
        let mut rng = rng(11);
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for _ in 0..50 {
            let q = random_q(r, &mut rng);
            // A joint velocity from a second random posture, scaled into a sensible range.
            let qd = (random_q(r, &mut rng) - q) * 0.5;
            forward_kinematics(r, &mut ws, &q);
            let v = kinematics::tool_velocity(r, &ws, &qd);
            forward_kinematics(r, &mut ws, &(q + qd * h));
            let pp = ws.tool_pose(r).translation.vector;
            forward_kinematics(r, &mut ws, &(q - qd * h));
            let pm = ws.tool_pose(r).translation.vector;
            worst = worst.max(((pp - pm) / (2.0 * h) - v).amax());
        }
        assert!(worst < 1e-6, "{name}: max |v − FD| = {worst:e}");
    }
}
