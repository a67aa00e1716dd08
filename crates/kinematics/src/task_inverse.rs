//! The one pseudo-inverse of the 5-DoF grinding task with frozen joints, shared by the IK,
//! the joint-path tracker and the maps.
//!
//! With J the task Jacobian whose frozen columns (locked joints, entries past
//! [`Robot::dof`], joints IK has clamped at a limit) are zeroed, the damped pseudo-inverse
//! is J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹: a minimum-norm step that never moves a frozen joint. JJᵀ is
//! only 5×5 whatever the number of joints, so one Cholesky factor of it serves both the task
//! step and the null-space projection.

use nalgebra::{Cholesky, Const, SMatrix, SVector, Vector3};

use crate::fk::KinState;
use crate::indices::{task_jacobian_5dof, TaskJacobian};
use crate::model::Robot;
use crate::{JointVector, MAX_DOF};

/// Which joints a task step leaves where they are (`true`: frozen).
pub(crate) type JointMask = [bool; MAX_DOF];

/// Task error or task velocity: tool position (3), then the disc axis's tilt about the tool
/// frame's x and y axes (2).
pub type TaskVector = SVector<f64, 5>;

/// The joints that can never move: the locked ones and the entries past [`Robot::dof`].
pub(crate) fn locked_joints(robot: &Robot) -> JointMask {
    let mut frozen = [true; MAX_DOF];
    for (i, f) in frozen.iter_mut().enumerate().take(robot.dof()) {
        *f = robot.is_locked(i);
    }
    frozen
}

/// J⁺ of the 5-DoF task at one pose, frozen joints excluded (see the module docs).
///
/// ```
/// use kinematics::{JointVector, TaskInverse, TaskJacobian, TaskVector, MAX_DOF};
/// // Joints 0 and 5 both move the tool along x; joints 1–4 one task row each.
/// let mut j = TaskJacobian::zeros();
/// for r in 0..5 {
///     j[(r, r)] = 1.0;
/// }
/// j[(0, 5)] = 1.0;
/// let mut frozen = [false; MAX_DOF];
/// frozen[6] = true;
/// frozen[7] = true;
/// let inv = TaskInverse::new(&j, &frozen, TaskInverse::REGULARISATION).expect("full rank");
/// // The minimum-norm step shares x between the two joints…
/// let dq = inv.solve(&TaskVector::new(1.0, 0.0, 0.0, 0.0, 0.0));
/// assert!((dq[0] - 0.5).abs() < 1e-9 && (dq[5] - 0.5).abs() < 1e-9);
/// // …and the null space trades one for the other, never touching a frozen joint.
/// let null = inv.project_null(&JointVector::from_fn(|i, _| {
///     if i == 0 || i == 6 {
///         1.0
///     } else {
///         0.0
///     }
/// }));
/// assert!((null[0] - 0.5).abs() < 1e-9 && (null[5] + 0.5).abs() < 1e-9 && null[6] == 0.0);
/// ```
#[derive(Debug, Clone)]
pub struct TaskInverse {
    /// The task Jacobian with the frozen columns zeroed.
    j: TaskJacobian,
    frozen: JointMask,
    /// Factor of JJᵀ + λ²I.
    chol: Cholesky<f64, Const<5>>,
}

impl TaskInverse {
    /// λ² of the undamped pseudo-inverse: only keeps JJᵀ factorable at an exact singularity.
    pub const REGULARISATION: f64 = 1e-12;

    /// From the task Jacobian `j` with damping `damping_sq` (λ²). `None` when JJᵀ + λ²I
    /// cannot be factored (a non-finite Jacobian, or λ² too small for a singular pose).
    pub fn new(j: &TaskJacobian, frozen: &JointMask, damping_sq: f64) -> Option<Self> {
        let mut j = *j;
        for (i, _) in frozen.iter().enumerate().filter(|(_, f)| **f) {
            j.column_mut(i).fill(0.0);
        }
        let a: SMatrix<f64, 5, 5> = j * j.transpose() + SMatrix::identity() * damping_sq;
        let chol = a.cholesky()?;
        Some(TaskInverse {
            j,
            frozen: *frozen,
            chol,
        })
    }

    /// At the state in `ws` (after forward kinematics), the locked joints frozen.
    pub fn at_pose(robot: &Robot, ws: &KinState, damping_sq: f64) -> Option<Self> {
        let mut j = TaskJacobian::zeros();
        task_jacobian_5dof(robot, ws, &mut j);
        Self::new(&j, &locked_joints(robot), damping_sq)
    }

    /// The minimum-norm joint step J⁺·e for task error (or task velocity) `e`.
    pub fn solve(&self, e: &TaskVector) -> JointVector {
        self.j.transpose() * self.chol.solve(e)
    }

    /// `z` projected into the task's null space, (I − J⁺J)·z, with its frozen entries
    /// dropped first: a secondary step that neither disturbs the task nor moves a frozen
    /// joint.
    pub fn project_null(&self, z: &JointVector) -> JointVector {
        let mut z = *z;
        for (zi, _) in z.iter_mut().zip(&self.frozen).filter(|(_, f)| **f) {
            *zi = 0.0;
        }
        z - self.solve(&(self.j * z))
    }
}

/// Joint accelerations that give the tool linear acceleration `acc` from rest with no disc
/// tilt: the minimum-norm q̈ = J⁺·[acc; 0; 0] of the 5-DoF task (locked joints excluded),
/// at the state in `ws` (after forward kinematics). Zero where J⁺ does not exist (a
/// non-finite pose), so a caller's margins show no acceleration rather than NaN.
pub fn joint_accel_for_tool_accel(robot: &Robot, ws: &KinState, acc: &Vector3<f64>) -> JointVector {
    match TaskInverse::at_pose(robot, ws, TaskInverse::REGULARISATION) {
        Some(inv) => inv.solve(&TaskVector::new(acc.x, acc.y, acc.z, 0.0, 0.0)),
        None => JointVector::zeros(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// A full-rank 5×7 task Jacobian in an 8-slot matrix (slot 7 past the dof, zero).
    fn jacobian() -> TaskJacobian {
        let mut j = TaskJacobian::zeros();
        for r in 0..5 {
            for c in 0..7 {
                // Deterministic, well-conditioned entries of mixed sign.
                j[(r, c)] = ((r * 7 + c) as f64 * 1.37).sin() + if r == c { 1.5 } else { 0.0 };
            }
        }
        j
    }

    /// Frozen: joint 2 locked, slot 7 past the dof.
    fn frozen() -> JointMask {
        let mut f = [false; MAX_DOF];
        f[2] = true;
        f[7] = true;
        f
    }

    /// J⁺ by SVD of the free columns only, damped: Σ σ/(σ²+λ²)·v uᵀ, scattered back into
    /// the joint slots (frozen rows zero). The reference the Cholesky form must agree with.
    fn svd_reference(j: &TaskJacobian, frozen: &JointMask, damping_sq: f64) -> DMatrix<f64> {
        let free: Vec<usize> = (0..MAX_DOF).filter(|&i| !frozen[i]).collect();
        let sub = DMatrix::from_fn(5, free.len(), |r, c| j[(r, free[c])]);
        let svd = sub.svd(true, true);
        let (u, vt) = (svd.u.expect("u"), svd.v_t.expect("v_t"));
        let mut pinv_sub = DMatrix::zeros(free.len(), 5);
        for (k, s) in svd.singular_values.iter().enumerate() {
            pinv_sub +=
                vt.row(k).transpose() * u.column(k).transpose() * (s / (s * s + damping_sq));
        }
        let mut pinv = DMatrix::zeros(MAX_DOF, 5);
        for (c, &i) in free.iter().enumerate() {
            pinv.row_mut(i).copy_from(&pinv_sub.row(c));
        }
        pinv
    }

    fn as_d(v: &JointVector) -> DMatrix<f64> {
        DMatrix::from_column_slice(MAX_DOF, 1, v.as_slice())
    }

    #[test]
    fn solve_and_null_projection_match_an_svd_pseudo_inverse_with_a_locked_joint() {
        let (j, f) = (jacobian(), frozen());
        let e = TaskVector::new(0.3, -0.2, 0.1, 0.05, -0.4);
        let z = JointVector::from_fn(|i, _| 0.1 * i as f64 - 0.25);
        let mut jd = DMatrix::from_fn(5, MAX_DOF, |r, c| j[(r, c)]);
        for (i, _) in f.iter().enumerate().filter(|(_, fr)| **fr) {
            jd.column_mut(i).fill(0.0);
        }
        for damping_sq in [TaskInverse::REGULARISATION, 0.05] {
            let inv = TaskInverse::new(&j, &f, damping_sq).expect("factorable");
            let pinv = svd_reference(&j, &f, damping_sq);
            let step = inv.solve(&e);
            let want = &pinv * DMatrix::from_column_slice(5, 1, e.as_slice());
            assert!((as_d(&step) - want).amax() < 1e-10, "damping {damping_sq}");
            // The reference projector I − J⁺J acts on z with its frozen entries dropped.
            let mut zf = z;
            zf[2] = 0.0;
            zf[7] = 0.0;
            let want_null = as_d(&zf) - &pinv * &jd * as_d(&zf);
            assert!((as_d(&inv.project_null(&z)) - want_null).amax() < 1e-10);
            assert_eq!((step[2], step[7]), (0.0, 0.0), "frozen joints never move");
        }
        // Undamped, the step meets the task exactly and the projection leaves it alone.
        let inv = TaskInverse::new(&j, &f, TaskInverse::REGULARISATION).expect("factorable");
        assert!((j * inv.solve(&e) - e).amax() < 1e-10);
        assert!((j * inv.project_null(&z)).amax() < 1e-10);
    }

    #[test]
    fn solve_matches_central_differences_of_the_task_least_squares() {
        // J⁺e minimises ‖Jx − e‖² + λ²‖x‖² over the free joints: its gradient there is zero.
        let (j, f) = (jacobian(), frozen());
        let damping_sq = 0.05;
        let e = TaskVector::new(0.3, -0.2, 0.1, 0.05, -0.4);
        let x = TaskInverse::new(&j, &f, damping_sq)
            .expect("factorable")
            .solve(&e);
        let cost = |x: &JointVector| {
            let mut xf = *x;
            xf[2] = 0.0;
            xf[7] = 0.0;
            (j * xf - e).norm_squared() + damping_sq * xf.norm_squared()
        };
        let h = 1e-6;
        for i in (0..MAX_DOF).filter(|&i| !f[i]) {
            let mut dx = JointVector::zeros();
            dx[i] = h;
            let grad = (cost(&(x + dx)) - cost(&(x - dx))) / (2.0 * h);
            assert!(grad.abs() < 1e-8, "joint {i}: gradient {grad:e}");
        }
    }

    #[test]
    fn a_non_finite_jacobian_has_no_inverse() {
        let mut j = jacobian();
        j[(0, 0)] = f64::NAN;
        assert!(TaskInverse::new(&j, &frozen(), TaskInverse::REGULARISATION).is_none());
    }
}
