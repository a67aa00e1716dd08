//! Position-level redundancy resolution for the 5-DoF grinding task (thesis §4.7.3),
//! made robust: damped least squares (Sugihara's error-dependent damping, so it is plain
//! Gauss–Newton near the solution and well-behaved near singularities), joint limits by
//! clamping the joints that would leave their range, and a caller-supplied secondary
//! objective projected into the task's null space. Warm-starting from the previous solution
//! gives continuous joint paths along a sequence of targets.

use nalgebra::{Unit, Vector3};

use crate::collision::{CollisionHit, CollisionModel, Plane};
use crate::fk::{forward_kinematics, KinState};
use crate::indices::{task_jacobian_5dof, TaskJacobian};
use crate::model::Robot;
use crate::task_inverse::{locked_joints, TaskInverse, TaskVector};
use crate::{JointVector, MAX_DOF};

/// Desired tool position and disc axis (the tool frame's +z, pointing at the surface).
#[derive(Debug, Clone, Copy)]
pub struct IkTarget {
    /// Tool position in frame S (m).
    pub position: Vector3<f64>,
    /// Disc axis in frame S (unit).
    pub axis: Unit<Vector3<f64>>,
}

/// Tuning of [`solve_ik`]; the defaults meet 0.1 mm / 0.1° with a wide margin.
#[derive(Debug, Clone, Copy)]
pub struct IkOptions {
    /// Iterations before the solve gives up.
    pub max_iterations: usize,
    /// Converged when the position error is below this (m)…
    pub position_tolerance: f64,
    /// …and the disc-axis error below this (rad).
    pub angle_tolerance: f64,
    /// Largest joint step per iteration (rad or m), so a far target is approached gradually.
    pub max_step: f64,
    /// Constant part of the damping λ² (the error-dependent part is ½‖e‖²).
    pub damping: f64,
    /// The secondary objective has settled when its projected step is below this.
    pub nullspace_tolerance: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            max_iterations: 200,
            position_tolerance: 1e-7,
            angle_tolerance: 1e-6,
            max_step: 0.25,
            damping: 1e-9,
            nullspace_tolerance: 1e-5,
        }
    }
}

/// A secondary objective for the redundant degrees of freedom.
pub trait NullSpaceObjective {
    /// Writes the preferred joint step (e.g. a scaled gradient of a cost to *decrease*)
    /// into `out`; it is projected into the task's null space before use.
    fn preferred_step(&self, robot: &Robot, q: &JointVector, out: &mut JointVector);
}

/// Pulls the joints towards a reference posture: step = gain · (q_ref − q).
#[derive(Debug, Clone, Copy)]
pub struct PostureObjective {
    /// The posture pulled towards.
    pub reference: JointVector,
    /// Fraction of the difference taken per iteration.
    pub gain: f64,
}

impl NullSpaceObjective for PostureObjective {
    fn preferred_step(&self, robot: &Robot, q: &JointVector, out: &mut JointVector) {
        out.fill(0.0);
        for i in 0..robot.dof() {
            out[i] = self.gain * (self.reference[i] - q[i]);
        }
    }
}

/// What the environment is for the collision check at the solution.
pub struct CollisionScene<'a> {
    /// The robot's collision shapes.
    pub model: &'a CollisionModel,
    /// The room's planes the robot must stay in front of.
    pub planes: &'a [Plane],
    /// Index into `planes` of the surface the tool touches, if any.
    pub contact_plane: Option<usize>,
}

/// A converged, collision-free IK solution.
#[derive(Debug, Clone, Copy)]
pub struct IkSolution {
    /// The joints.
    pub q: JointVector,
    /// Restart that found it (0: the caller's seed), see [`IkTask::solve_with_restarts`].
    pub restarts: usize,
    /// Iterations taken.
    pub iterations: usize,
    /// Tool position error at the solution (m).
    pub position_error: f64,
    /// Disc-axis error at the solution (rad).
    pub angle_error: f64,
}

/// Why an IK solve found no solution.
#[derive(Debug, Clone, thiserror::Error)]
pub enum IkError {
    /// No convergence within the iterations.
    #[error("IK did not converge: position error {position_error:.3e} m, axis error {angle_error:.3e} rad (target out of reach or blocked by joint limits)")]
    NotConverged {
        /// Tool position error where the solve stopped (m).
        position_error: f64,
        /// Disc-axis error where the solve stopped (rad).
        angle_error: f64,
        /// The joints where the solve stopped.
        q: JointVector,
    },
    /// Converged to a pose that collides.
    #[error("IK solution collides: {0}")]
    Collision(CollisionHit),
    /// The target has a non-finite coordinate.
    #[error("IK target is not finite")]
    NonFiniteTarget,
}

/// Task error: position (3) and disc-axis rotation vector (3), plus the angle.
fn task_error(
    robot: &Robot,
    ws: &KinState,
    target: &IkTarget,
) -> (Vector3<f64>, Vector3<f64>, f64) {
    let pose = &ws.pose[robot.tool_body];
    let ep = target.position - pose.translation.vector;
    let z = pose.rotation * Vector3::z();
    let d = target.axis.into_inner();
    let c = z.cross(&d);
    let s = c.norm();
    let angle = s.atan2(z.dot(&d));
    let eo = if s > 1e-12 {
        c * (angle / s)
    } else if angle > 1.0 {
        // Anti-parallel: turn about any axis perpendicular to z.
        (pose.rotation * Vector3::x()) * angle
    } else {
        Vector3::zeros()
    };
    (ep, eo, angle)
}

/// Solves the 5-DoF IK from `seed`. With `objective`, the redundancy follows it; with
/// `scene`, a colliding solution is an error.
pub fn solve_ik(
    robot: &Robot,
    ws: &mut KinState,
    target: &IkTarget,
    seed: &JointVector,
    opts: &IkOptions,
    objective: Option<&dyn NullSpaceObjective>,
    scene: Option<&CollisionScene>,
) -> Result<IkSolution, IkError> {
    if !target.position.iter().all(|v| v.is_finite()) || !target.axis.iter().all(|v| v.is_finite())
    {
        return Err(IkError::NonFiniteTarget);
    }
    let n = robot.dof();
    let mut q = robot.clamp_to_limits(seed);
    let mut jt = TaskJacobian::zeros();
    let mut preferred = JointVector::zeros();
    let (mut pos_err, mut ang_err) = (f64::INFINITY, f64::INFINITY);
    for it in 0..opts.max_iterations {
        forward_kinematics(robot, ws, &q);
        let (ep, eo, angle) = task_error(robot, ws, target);
        pos_err = ep.norm();
        ang_err = angle;
        let rot = ws.pose[robot.tool_body].rotation;
        let e = TaskVector::new(
            ep.x,
            ep.y,
            ep.z,
            (rot * Vector3::x()).dot(&eo),
            (rot * Vector3::y()).dot(&eo),
        );
        let primary_done = pos_err < opts.position_tolerance && ang_err < opts.angle_tolerance;
        task_jacobian_5dof(robot, ws, &mut jt);
        if let Some(obj) = objective {
            obj.preferred_step(robot, &q, &mut preferred);
        }
        let lambda2 = opts.damping + 0.5 * e.norm_squared();
        let mut frozen = locked_joints(robot);
        let mut dq = JointVector::zeros();
        let mut null_norm = 0.0;
        // Joints that would leave their range are frozen and the step recomputed without them.
        for _pass in 0..=n {
            let Some(inv) = TaskInverse::new(&jt, &frozen, lambda2) else {
                break;
            };
            dq = inv.solve(&e);
            if objective.is_some() {
                let null = inv.project_null(&preferred);
                null_norm = null.norm();
                dq += null;
            }
            let norm = dq.amax();
            if norm > opts.max_step {
                dq *= opts.max_step / norm;
            }
            let mut changed = false;
            for i in 0..n {
                let next = q[i] + dq[i];
                if !frozen[i] && (next < robot.lower[i] || next > robot.upper[i]) {
                    frozen[i] = true;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        if primary_done && (objective.is_none() || null_norm < opts.nullspace_tolerance) {
            return finish(robot, ws, q, it, pos_err, ang_err, scene);
        }
        q = robot.clamp_to_limits(&(q + dq));
    }
    forward_kinematics(robot, ws, &q);
    let (ep, _, angle) = task_error(robot, ws, target);
    let (p, a) = (ep.norm(), angle);
    if p < opts.position_tolerance * 10.0 && a < opts.angle_tolerance * 10.0 {
        // Primary task met; only the secondary objective was still creeping.
        return finish(robot, ws, q, opts.max_iterations, p, a, scene);
    }
    pos_err = pos_err.min(p);
    ang_err = ang_err.min(a);
    Err(IkError::NotConverged {
        position_error: pos_err,
        angle_error: ang_err,
        q,
    })
}

fn finish(
    robot: &Robot,
    ws: &KinState,
    q: JointVector,
    iterations: usize,
    position_error: f64,
    angle_error: f64,
    scene: Option<&CollisionScene>,
) -> Result<IkSolution, IkError> {
    if let Some(s) = scene {
        if let Some(hit) = s.model.check(robot, ws, s.planes, s.contact_plane) {
            return Err(IkError::Collision(hit));
        }
    }
    Ok(IkSolution {
        q,
        restarts: 0,
        iterations,
        position_error,
        angle_error,
    })
}

/// What an IK solve looks for: the tool target, the objective the redundancy follows (if
/// any) and the scene a solution must not collide with (if any).
#[derive(Clone, Copy)]
pub struct IkTask<'a> {
    /// The tool target.
    pub target: &'a IkTarget,
    /// The objective the redundancy follows, if any.
    pub objective: Option<&'a dyn NullSpaceObjective>,
    /// The scene a solution must not collide with, if any.
    pub scene: Option<&'a CollisionScene<'a>>,
}

impl IkTask<'_> {
    /// [`solve_ik`] of this task from `seed`.
    pub fn solve(
        &self,
        robot: &Robot,
        ws: &mut KinState,
        seed: &JointVector,
        opts: &IkOptions,
    ) -> Result<IkSolution, IkError> {
        solve_ik(
            robot,
            ws,
            self.target,
            seed,
            opts,
            self.objective,
            self.scene,
        )
    }

    /// [`IkTask::solve`] from `seed`, then, if that fails, from up to `restarts` further
    /// seeds spread over the joint ranges (a fixed low-discrepancy sequence, so results are
    /// repeatable). Returns the first solution that converges and does not collide.
    pub fn solve_with_restarts(
        &self,
        robot: &Robot,
        ws: &mut KinState,
        seed: &JointVector,
        opts: &IkOptions,
        restarts: usize,
    ) -> Result<IkSolution, IkError> {
        let mut last = match self.solve(robot, ws, seed, opts) {
            Ok(s) => return Ok(s),
            Err(e) => e,
        };
        for k in 1..=restarts {
            let s = restart_seed(robot, k);
            match self.solve(robot, ws, &s, opts) {
                Ok(sol) => return Ok(IkSolution { restarts: k, ..sol }),
                Err(e) => last = e,
            }
        }
        Err(last)
    }
}

/// The `k`-th restart seed (k ≥ 1): Van der Corput sequences in distinct prime bases, one
/// per joint, spread over the joint ranges (continuous joints over ±π).
pub fn restart_seed(robot: &Robot, k: usize) -> JointVector {
    const PRIMES: [u64; MAX_DOF] = [2, 3, 5, 7, 11, 13, 17, 19];
    let mut s = JointVector::zeros();
    for i in 0..robot.dof() {
        let (mut f, mut x, mut n) = (1.0, 0.0, k as u64);
        while n > 0 {
            f /= PRIMES[i] as f64;
            x += f * (n % PRIMES[i]) as f64;
            n /= PRIMES[i];
        }
        let lo = robot.lower[i].max(-std::f64::consts::PI);
        let hi = robot.upper[i].min(std::f64::consts::PI);
        s[i] = lo + (hi - lo) * x;
    }
    s
}
