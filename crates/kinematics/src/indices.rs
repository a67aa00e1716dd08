//! Kinematic performance indices of the 5-DoF grinding task (thesis §5.6).
//!
//! The task is the tool position plus the disc axis direction; rotation about the disc
//! axis is free. Its Jacobian is the tool's linear rows plus the angular rows projected on
//! the tool frame's x and y axes (the two rotations that tilt the disc).

use nalgebra::SMatrix;

use crate::fk::KinState;
use crate::jacobian::tool_jacobian;
use crate::model::Robot;
use crate::{Jacobian6, MAX_DOF};

/// 5×MAX_DOF Jacobian of the grinding task.
pub type TaskJacobian = SMatrix<f64, 5, MAX_DOF>;

/// Fills the 5-DoF task Jacobian (after forward kinematics).
pub(crate) fn task_jacobian_5dof(robot: &Robot, ws: &KinState, out: &mut TaskJacobian) {
    let mut j6 = Jacobian6::zeros();
    tool_jacobian(robot, ws, &mut j6);
    task_rows_from(&j6, ws, robot, out);
}

fn task_rows_from(j6: &Jacobian6, ws: &KinState, robot: &Robot, out: &mut TaskJacobian) {
    let rot = ws.pose[robot.tool_body].rotation;
    let u1 = rot * nalgebra::Vector3::x();
    let u2 = rot * nalgebra::Vector3::y();
    out.fixed_rows_mut::<3>(0).copy_from(&j6.fixed_rows::<3>(0));
    let ang = j6.fixed_rows::<3>(3);
    out.row_mut(3).copy_from(&(u1.transpose() * ang));
    out.row_mut(4).copy_from(&(u2.transpose() * ang));
}

/// Manipulability w = √det(J Jᵀ) and inverse condition number κ⁻¹ = σ_min / σ_max.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskIndices {
    /// w = √det(J Jᵀ).
    pub manipulability: f64,
    /// κ⁻¹ = σ_min / σ_max, in [0, 1]: 0 at a singularity.
    pub inverse_condition: f64,
}

/// Indices of the 5-DoF task Jacobian at the current state (after forward kinematics).
/// The rows mix metres and radians, as in the thesis; compare values of one robot only.
pub fn manipulability_5dof(robot: &Robot, ws: &KinState) -> TaskIndices {
    let mut j = TaskJacobian::zeros();
    task_jacobian_5dof(robot, ws, &mut j);
    let jjt = j * j.transpose();
    let det = jjt.determinant().max(0.0);
    let eig = nalgebra::SymmetricEigen::new(jjt).eigenvalues;
    let max = eig.max();
    let min = eig.min().max(0.0);
    TaskIndices {
        manipulability: det.sqrt(),
        inverse_condition: if max > 0.0 { (min / max).sqrt() } else { 0.0 },
    }
}
