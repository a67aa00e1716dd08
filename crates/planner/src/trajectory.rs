//! A planned motion in memory: the samples with the robot they were planned for, shared.
//!
//! [`crate::solve`] returns one; a plan file read back becomes one with
//! [`Trajectory::from_plan`] (the only place its robot files are read). Everything a caller
//! asks of a trajectory — the state at an instant, a resampled copy, the plan file — reuses
//! the loaded robot, so a service answering many rate requests for one plan reads no file.
//! (The base of a replan, `Trajectory::replan_base`, is made in the replan module, which
//! stands above this one.)
//! The state at any instant is interpolated and evaluated exactly as `verify` does it.

use std::sync::Arc;

use model::{Ctx, Model, ModelError};

use crate::resample::{resample_on, state_at};
use plan_format::plan::{Plan, Sample};

/// Samples and the (shared) robot model they move.
#[derive(Clone)]
pub struct Trajectory {
    model: Arc<Model>,
    plan: Plan,
}

/// The per-caller scratch space of [`Trajectory::at_time`] (the model/data split: the model
/// is shared, each thread evaluating states owns one of these).
pub struct Workspace(Ctx);

impl Trajectory {
    /// `plan` with the robot it was made for; fails if the plan does not fit the robot (joint
    /// names, vector lengths, leg indices).
    pub fn new(model: Arc<Model>, plan: Plan) -> Result<Trajectory, ModelError> {
        Ctx::new(&model, &plan)?;
        Ok(Trajectory { model, plan })
    }

    /// A plan read from a file, with the robot its `robot` block names loaded from disk.
    pub fn from_plan(plan: Plan) -> Result<Trajectory, ModelError> {
        let model = Arc::new(Model::load(&plan)?);
        Trajectory::new(model, plan)
    }

    /// The evaluation model the samples move (shared).
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The plan file's content.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The plan file's content, the trajectory consumed.
    pub fn into_plan(self) -> Plan {
        self.plan
    }

    /// First and last instant (the plan's clock; a replanned remainder starts after 0).
    pub fn span(&self) -> Option<(f64, f64)> {
        let src = if self.plan.resampled_rate_hz.is_some() {
            &self.plan.knots
        } else {
            &self.plan.samples
        };
        Some((src.first()?.t, src.last()?.t))
    }

    /// Scratch space for [`Trajectory::at_time`].
    pub fn workspace(&self) -> Workspace {
        // `new` checked that the plan fits the model, so this cannot fail.
        Workspace(Ctx::new(&self.model, &self.plan).expect("checked in Trajectory::new"))
    }

    /// The state at instant `t`: position, velocity and acceleration along the path and in
    /// the joints, the tool, the ZMP and its margins, the torques, and the margins of a stop
    /// from there. `None` outside [`Trajectory::span`].
    pub fn at_time(&self, ws: &mut Workspace, t: f64) -> Result<Option<Sample>, ModelError> {
        state_at(&mut ws.0, &self.plan, t)
    }

    /// The trajectory sampled at `rate_hz` (see [`crate::resample::resample`]), same robot.
    pub fn resample(&self, rate_hz: f64) -> Result<Trajectory, ModelError> {
        let plan = resample_on(&self.model, &self.plan, rate_hz)?;
        Ok(Trajectory {
            model: self.model.clone(),
            plan,
        })
    }
}
