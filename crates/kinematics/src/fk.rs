//! Forward kinematics and the recursive forward pass of velocities and accelerations
//! (thesis §4.7.5), all in the root frame S.

use nalgebra::{Isometry3, Matrix3, Vector3};

use crate::model::{JointKind, Robot};
use crate::JointVector;

/// Scratch buffers of one evaluation (Pinocchio's `Data`). Create once per thread with
/// [`KinState::new`], reuse for every call: no algorithm allocates.
#[derive(Debug, Clone)]
pub struct KinState {
    /// Joint positions of the last [`forward_kinematics`].
    pub q: JointVector,
    /// Joint speeds of the last motion pass.
    pub qd: JointVector,
    /// Joint accelerations of the last motion pass.
    pub qdd: JointVector,
    /// World pose of every body frame.
    pub pose: Vec<Isometry3<f64>>,
    /// World CoM of every body.
    pub com: Vec<Vector3<f64>>,
    /// World axis of every movable joint (unit).
    pub axis: [Vector3<f64>; crate::MAX_DOF],
    /// Angular velocity / acceleration of every body.
    pub omega: Vec<Vector3<f64>>,
    /// Angular acceleration of every body.
    pub alpha: Vec<Vector3<f64>>,
    /// Linear velocity / acceleration of every body's frame origin.
    pub origin_vel: Vec<Vector3<f64>>,
    /// Linear acceleration of every body's frame origin.
    pub origin_acc: Vec<Vector3<f64>>,
    /// Linear velocity / acceleration of every body's CoM.
    pub com_vel: Vec<Vector3<f64>>,
    /// Linear acceleration of every body's CoM.
    pub com_acc: Vec<Vector3<f64>>,
    /// Inertia of every body about its CoM in world axes (set by [`motion`] and
    /// [`update_world_inertias`], not by plain forward kinematics).
    pub inertia: Vec<Matrix3<f64>>,
}

impl KinState {
    /// Buffers sized for `robot`.
    pub fn new(robot: &Robot) -> Self {
        let n = robot.bodies.len();
        let zeros = vec![Vector3::zeros(); n];
        KinState {
            q: JointVector::zeros(),
            qd: JointVector::zeros(),
            qdd: JointVector::zeros(),
            pose: vec![Isometry3::identity(); n],
            com: zeros.clone(),
            axis: [Vector3::zeros(); crate::MAX_DOF],
            omega: zeros.clone(),
            alpha: zeros.clone(),
            origin_vel: zeros.clone(),
            origin_acc: zeros.clone(),
            com_vel: zeros.clone(),
            com_acc: zeros,
            inertia: vec![Matrix3::zeros(); n],
        }
    }

    /// World pose of the tool frame (after [`forward_kinematics`]).
    pub fn tool_pose(&self, robot: &Robot) -> &Isometry3<f64> {
        &self.pose[robot.tool_body]
    }

    /// Inertia of body `k` about its CoM in world axes.
    pub(crate) fn inertia_world(&self, robot: &Robot, k: usize) -> Matrix3<f64> {
        let r = self.pose[k].rotation.to_rotation_matrix();
        r.matrix() * robot.bodies[k].inertia_local * r.matrix().transpose()
    }

    /// Rate of angular momentum of body `k` about its CoM: I α + ω × (I ω), with the world
    /// inertia cached by [`motion`] / [`update_world_inertias`].
    pub fn angular_momentum_rate(&self, k: usize) -> Vector3<f64> {
        let i = &self.inertia[k];
        i * self.alpha[k] + self.omega[k].cross(&(i * self.omega[k]))
    }
}

/// Poses of every body frame, joint axes and CoMs for joint positions `q`.
pub fn forward_kinematics(robot: &Robot, ws: &mut KinState, q: &JointVector) {
    ws.q = *q;
    ws.pose[0] = Isometry3::identity();
    ws.com[0] = robot.bodies[0].com_local;
    for (j, joint) in robot.joints.iter().enumerate() {
        let mut child = ws.pose[j] * joint.origin;
        if let Some(i) = joint.dof_index {
            match joint.kind {
                JointKind::Revolute | JointKind::Continuous => {
                    child.rotation *= nalgebra::UnitQuaternion::from_axis_angle(&joint.axis, q[i]);
                }
                JointKind::Prismatic => {
                    child.translation.vector += child.rotation * (joint.axis.into_inner() * q[i]);
                }
                JointKind::Fixed => {}
            }
            ws.axis[i] = child.rotation * joint.axis.into_inner();
        }
        ws.pose[j + 1] = child;
        ws.com[j + 1] = (child * nalgebra::Point3::from(robot.bodies[j + 1].com_local)).coords;
    }
}

/// Forward kinematics plus body angular velocities/accelerations and CoM linear
/// velocities/accelerations from (q, q̇, q̈), by the recursive forward pass. The base is at
/// rest (the unit does not drive while grinding).
pub fn motion(
    robot: &Robot,
    ws: &mut KinState,
    q: &JointVector,
    qd: &JointVector,
    qdd: &JointVector,
) {
    forward_kinematics(robot, ws, q);
    update_world_inertias(robot, ws);
    motion_at_current_pose(robot, ws, qd, qdd);
}

/// Caches every body's world inertia for the pose in `ws` (after forward kinematics).
pub fn update_world_inertias(robot: &Robot, ws: &mut KinState) {
    for k in 0..robot.bodies.len() {
        ws.inertia[k] = ws.inertia_world(robot, k);
    }
}

/// The velocity/acceleration pass of [`motion`] for the pose already in `ws` (after
/// [`forward_kinematics`] and [`update_world_inertias`]): several (q̇, q̈) at one q cost one
/// forward kinematics.
pub fn motion_at_current_pose(
    robot: &Robot,
    ws: &mut KinState,
    qd: &JointVector,
    qdd: &JointVector,
) {
    ws.qd = *qd;
    ws.qdd = *qdd;
    let zero = Vector3::zeros();
    ws.omega[0] = zero;
    ws.alpha[0] = zero;
    ws.origin_vel[0] = zero;
    ws.origin_acc[0] = zero;
    for (j, joint) in robot.joints.iter().enumerate() {
        let (w, dw, v, a) = (ws.omega[j], ws.alpha[j], ws.origin_vel[j], ws.origin_acc[j]);
        let r = ws.pose[j + 1].translation.vector - ws.pose[j].translation.vector;
        let mut w_c = w;
        let mut dw_c = dw;
        let mut v_c = v + w.cross(&r);
        let mut a_c = a + dw.cross(&r) + w.cross(&w.cross(&r));
        if let Some(i) = joint.dof_index {
            let z = ws.axis[i];
            match joint.kind {
                JointKind::Revolute | JointKind::Continuous => {
                    w_c += z * qd[i];
                    dw_c += z * qdd[i] + w.cross(&z) * qd[i];
                }
                JointKind::Prismatic => {
                    v_c += z * qd[i];
                    a_c += z * qdd[i] + 2.0 * w.cross(&z) * qd[i];
                }
                JointKind::Fixed => {}
            }
        }
        ws.omega[j + 1] = w_c;
        ws.alpha[j + 1] = dw_c;
        ws.origin_vel[j + 1] = v_c;
        ws.origin_acc[j + 1] = a_c;
    }
    for k in 0..robot.bodies.len() {
        let d = ws.com[k] - ws.pose[k].translation.vector;
        let (w, dw) = (ws.omega[k], ws.alpha[k]);
        ws.com_vel[k] = ws.origin_vel[k] + w.cross(&d);
        ws.com_acc[k] = ws.origin_acc[k] + dw.cross(&d) + w.cross(&w.cross(&d));
    }
}

/// Total CoM of all bodies (after [`forward_kinematics`]).
pub fn total_com(robot: &Robot, ws: &KinState) -> Vector3<f64> {
    let mut sum = Vector3::zeros();
    let mut mass = 0.0;
    for (k, body) in robot.bodies.iter().enumerate() {
        sum += ws.com[k] * body.mass;
        mass += body.mass;
    }
    if mass > 0.0 {
        sum / mass
    } else {
        sum
    }
}
