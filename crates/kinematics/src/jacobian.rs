//! Geometric Jacobians of points rigidly attached to a body (after forward kinematics).

use nalgebra::Vector3;

use crate::fk::KinState;
use crate::model::{JointKind, Robot};
use crate::{Jacobian3, Jacobian6};

/// 6×n geometric Jacobian of a point `p` (world) moving with body `body`: rows 0–2 give
/// the point's linear velocity, rows 3–5 the body's angular velocity, for q̇.
pub fn point_jacobian(
    robot: &Robot,
    ws: &KinState,
    body: usize,
    p: &Vector3<f64>,
    out: &mut Jacobian6,
) {
    out.fill(0.0);
    for (i, &j) in robot.dof_joint.iter().enumerate() {
        // Joint j moves bodies j+1 onwards.
        if j + 1 > body {
            break;
        }
        let z = ws.axis[i];
        match robot.joints[j].kind {
            JointKind::Prismatic => {
                out.fixed_view_mut::<3, 1>(0, i).copy_from(&z);
            }
            _ => {
                let o = ws.pose[j + 1].translation.vector;
                out.fixed_view_mut::<3, 1>(0, i)
                    .copy_from(&z.cross(&(p - o)));
                out.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
            }
        }
    }
}

/// Linear velocity of the tool frame origin for joint velocities `qd`: the first three rows
/// of [`tool_jacobian`] times `qd`, without building the matrix (this runs at every path
/// point).
pub fn tool_velocity(robot: &Robot, ws: &KinState, qd: &crate::JointVector) -> Vector3<f64> {
    let p = ws.pose[robot.tool_body].translation.vector;
    let mut v = Vector3::zeros();
    for (i, &j) in robot.dof_joint.iter().enumerate() {
        if j + 1 > robot.tool_body {
            break;
        }
        let z = ws.axis[i];
        v += match robot.joints[j].kind {
            JointKind::Prismatic => z,
            _ => z.cross(&(p - ws.pose[j + 1].translation.vector)),
        } * qd[i];
    }
    v
}

/// Geometric Jacobian of the tool frame origin.
pub fn tool_jacobian(robot: &Robot, ws: &KinState, out: &mut Jacobian6) {
    let p = ws.pose[robot.tool_body].translation.vector;
    point_jacobian(robot, ws, robot.tool_body, &p, out);
}

/// 3×n Jacobian of body `k`'s CoM.
pub fn com_jacobian(robot: &Robot, ws: &KinState, k: usize, out: &mut Jacobian3) {
    let mut full = Jacobian6::zeros();
    point_jacobian(robot, ws, k, &ws.com[k], &mut full);
    out.copy_from(&full.fixed_rows::<3>(0));
}
