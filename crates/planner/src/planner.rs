//! The planner's one entry, [`solve`]: the stages in turn — the region probed
//! ([`crate::probing`]), the coverage path laid out, tracked with its rows and time
//! scaled under the retries ([`crate::retry`], [`crate::pipeline`], [`crate::timing`]), and
//! the plan assembled ([`crate::assemble`]).

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use kinematics::KinState;

use crate::assemble::{assemble, check_finite};
use crate::model::Model;
use crate::probing::probe_region;
use crate::problem::Problem;
use crate::retry::track_and_time;
use crate::trajectory::Trajectory;

pub use crate::error::PlanError;

/// Plans `problem` for the robot `model` in the problem's mode: the trajectory, sharing the
/// model. The one entry of the planner; [`solve_cancellable`] beside it.
pub fn solve(model: &Model, problem: &Problem) -> Result<Trajectory, PlanError> {
    solve_cancellable(model, problem, &AtomicBool::new(false))
}

/// [`solve`], giving up with [`PlanError::Cancelled`] once `cancel` is set (checked between
/// legs while tracking and while time scaling). Reads no clock for it: the caller decides.
pub fn solve_cancellable(
    model: &Model,
    problem: &Problem,
    cancel: &AtomicBool,
) -> Result<Trajectory, PlanError> {
    let started = Instant::now();
    let mut ws = KinState::new(&model.robot);
    let probed = probe_region(model, problem);
    let (cov, tracked, profile) = track_and_time(model, problem, &mut ws, &probed, cancel)?;
    let plan = assemble(model, problem, &cov, &tracked, &profile, started);
    check_finite(&plan)?;
    Trajectory::new(Arc::new(model.checker_model()), plan)
        .map_err(|e| PlanError::Inconsistent(e.to_string()))
}
