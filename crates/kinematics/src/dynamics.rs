//! Joint inverse dynamics: the actuator torques/forces a motion and a tool contact need,
//! to compare against [`Robot::effort_limit`].
//!
//! Newton–Euler in one tip-to-root pass: every body's required wrench (m(a − g), L̇) is
//! accumulated as a total force F and a moment M about the world origin O; joint i then
//! needs the component along its axis of F (prismatic) or of M − oᵢ × F, the moment about a
//! point oᵢ on its axis (revolute). Sign convention: τᵢ is what actuator i applies to its
//! child body, positive along the joint axis.

use nalgebra::Vector3;

use crate::fk::KinState;
use crate::model::{JointKind, Robot};
use crate::JointVector;

/// Standard gravity (m/s²), acting along −z of S. The one definition zmpath uses (the `zmp`
/// crate re-exports it), so torques and ZMP agree.
pub const GRAVITY: f64 = 9.81;

/// What the environment exerts ON the tool body, in S: `force` applied at `point`, plus a
/// pure `moment` (e.g. the surface pushing back and the disc's drag torque while grinding).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalWrench {
    /// Force on the tool (N).
    pub force: Vector3<f64>,
    /// Where the force acts (m, in S).
    pub point: Vector3<f64>,
    /// Pure moment on the tool (N·m).
    pub moment: Vector3<f64>,
}

impl ExternalWrench {
    /// No contact.
    pub fn zero() -> Self {
        ExternalWrench {
            force: Vector3::zeros(),
            point: Vector3::zeros(),
            moment: Vector3::zeros(),
        }
    }
}

/// M(q) q̈ + C(q, q̇) q̇: the torques of the motion in `ws` alone, without gravity or
/// contact. Needs `ws` after [`crate::motion`] (or [`crate::update_world_inertias`] +
/// [`crate::motion_at_current_pose`]): reads poses, CoMs, axes, CoM accelerations, ω, α and
/// the cached world inertias.
pub fn inertial_torques(robot: &Robot, ws: &KinState) -> JointVector {
    backward_pass(robot, ws, None, |k, m| {
        let f = ws.com_acc[k] * m;
        (f, ws.com[k].cross(&f) + ws.angular_momentum_rate(k))
    })
}

/// g(q) − Jᵀw: the torques that hold the pose in `ws` still against gravity and the tool
/// wrench `ext`. Needs only [`crate::forward_kinematics`] (poses, CoMs, axes).
pub fn static_torques(robot: &Robot, ws: &KinState, ext: &ExternalWrench) -> JointVector {
    backward_pass(robot, ws, Some(ext), |k, m| {
        let f = Vector3::new(0.0, 0.0, m * GRAVITY);
        (f, ws.com[k].cross(&f))
    })
}

/// −Jᵀw: the torques the tool wrench `ext` alone takes at the pose in `ws` (the share of
/// `ext` in [`static_torques`], without gravity).
pub fn wrench_torques(robot: &Robot, ws: &KinState, ext: &ExternalWrench) -> JointVector {
    backward_pass(robot, ws, Some(ext), |_, _| {
        (Vector3::zeros(), Vector3::zeros())
    })
}

/// Full inverse dynamics, [`inertial_torques`] + [`static_torques`], in one pass. Locked
/// joints get their torque too: their brake or actuator still carries it.
pub fn joint_torques(robot: &Robot, ws: &KinState, ext: &ExternalWrench) -> JointVector {
    backward_pass(robot, ws, Some(ext), |k, m| {
        let mut f = ws.com_acc[k] * m;
        f.z += m * GRAVITY;
        (f, ws.com[k].cross(&f) + ws.angular_momentum_rate(k))
    })
}

/// Tip-to-root accumulation. `body_wrench(k, mass)` is the force body k needs and its
/// moment about O; `ext` acts on the tool body and so on every joint between it and the root.
#[inline]
fn backward_pass(
    robot: &Robot,
    ws: &KinState,
    ext: Option<&ExternalWrench>,
    body_wrench: impl Fn(usize, f64) -> (Vector3<f64>, Vector3<f64>),
) -> JointVector {
    let mut tau = JointVector::zeros();
    let mut force = Vector3::zeros();
    let mut moment = Vector3::zeros();
    // bodies[0] is the base: nothing below it is a joint of the chain.
    for k in (1..robot.bodies.len()).rev() {
        let (f, m) = body_wrench(k, robot.bodies[k].mass);
        force += f;
        moment += m;
        if k == robot.tool_body {
            if let Some(w) = ext {
                force -= w.force;
                moment -= w.point.cross(&w.force) + w.moment;
            }
        }
        let joint = &robot.joints[k - 1];
        if let Some(i) = joint.dof_index {
            let axis = ws.axis[i];
            tau[i] = match joint.kind {
                JointKind::Prismatic => axis.dot(&force),
                _ => {
                    let o = ws.pose[k].translation.vector;
                    axis.dot(&(moment - o.cross(&force)))
                }
            };
        }
    }
    tau
}
