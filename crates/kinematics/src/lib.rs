//! Serial-chain robot kinematics for zmpath.
//!
//! The design follows Pinocchio: an immutable [`Robot`] (what the robot *is*, loaded once
//! from URDF) and a reusable [`KinState`] workspace (scratch buffers of one evaluation).
//! Algorithms are free functions that write into the workspace and never allocate, so they
//! are safe to call from the planner's hot loops and many threads can share one `Robot`.
//!
//! All quantities are SI and expressed in the URDF root frame, which zmpath requires to be
//! S: the support-polygon centre on the ground, x forward, y left, z up.

mod collision;
pub mod contain;
mod description;
mod dynamics;
mod error;
mod files;
mod fk;
mod ik;
mod indices;
mod jacobian;
pub mod model;
mod task_inverse;
mod urdf;

pub use collision::{CollisionHit, CollisionModel, Disc, Part, Plane};
pub use description::RobotDescription;
pub use dynamics::{
    inertial_torques, joint_torques, static_torques, wrench_torques, ExternalWrench, GRAVITY,
};
pub use error::ModelError;
pub use files::{read_file, read_text_file, MAX_MODEL_FILE_BYTES};
pub use fk::{
    forward_kinematics, motion, motion_at_current_pose, total_com, update_world_inertias, KinState,
};
pub use ik::{
    restart_seed, solve_ik, CollisionScene, IkError, IkOptions, IkSolution, IkTarget, IkTask,
    NullSpaceObjective, PostureObjective,
};
pub use indices::{manipulability_5dof, TaskIndices, TaskJacobian};
pub use jacobian::{com_jacobian, point_jacobian, tool_jacobian, tool_velocity};
pub use model::{Body, ChainJoint, JointKind, Robot};
pub use task_inverse::{joint_accel_for_tool_accel, TaskInverse, TaskVector};

/// Largest number of movable joints a model may have. Fixed so that joint vectors and
/// Jacobians are stack-allocated nalgebra types.
pub const MAX_DOF: usize = 8;

/// Joint-space vector; entries past [`Robot::dof`] are zero.
pub type JointVector = nalgebra::SVector<f64, MAX_DOF>;
/// 6×MAX_DOF geometric Jacobian: rows 0–2 linear velocity, rows 3–5 angular velocity.
pub type Jacobian6 = nalgebra::SMatrix<f64, 6, MAX_DOF>;
/// 3×MAX_DOF positional Jacobian of a point (e.g. a link CoM).
pub type Jacobian3 = nalgebra::SMatrix<f64, 3, MAX_DOF>;

/// Copies a joint slice into a [`JointVector`] (zero-padded).
///
/// ```
/// let q = kinematics::joint_vector(&[0.1, 0.2]);
/// assert_eq!(q[1], 0.2);
/// assert_eq!(q[7], 0.0);
/// ```
pub fn joint_vector(values: &[f64]) -> JointVector {
    let mut q = JointVector::zeros();
    for (dst, src) in q.iter_mut().zip(values) {
        *dst = *src;
    }
    q
}
