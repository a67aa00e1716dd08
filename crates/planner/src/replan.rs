//! Replanning the rest of a plan from a state on it (issue 13). The remaining joint path is
//! the plan's own (q, q′, q″ at its samples, no new IK); the rows of the remaining points are
//! remade for the changed wrench and limits from their affine terms (the wrench enters only
//! the constant terms, the critical line only how the rows combine them), then the current
//! leg is time scaled again from the moving state and the legs after it from rest.
//!
//! [`Base`] holds what a plan's replans share (its robot, its points and their rows, each
//! contact point's torques per unit of force and disc torque): made once per plan, it makes
//! a replan a pass over the remaining points with no kinematics except at an interpolated
//! first point.
//!
//! The steps, one file each: the request and its errors (`request`), the base taken from a
//! plan or a [`crate::Trajectory`] (`base`), where on the plan the state is (`locate`), the
//! continuation's legs time scaled (`continuation`), the way back inside the limits from an
//! inadmissible state (`transition`), the new plan assembled (`assemble`) and the outcome
//! (`outcome`); a skip's air moves (`skip`).

use std::time::Instant;

use rayon::prelude::*;

mod assemble;
mod base;
mod braking;
mod continuation;
mod locate;
mod outcome;
mod parts;
mod request;
mod skip;
mod stop_query;
mod transition;

pub use base::Base;
pub use braking::{BrakeViolation, LimitRow};
pub use outcome::{ReplanOutcome, Replanned, Transition};
pub use parts::TransitionKind;
pub use plan_format::plan::{Changes, ReplanInfo, Skip};
pub use request::{check_changes, From, ReplanError, Scope};

use request::Conditions;

impl Base {
    /// Replans the rest of the plan from `from` under `changes`.
    pub fn replan(&self, from: From, changes: &Changes) -> Result<ReplanOutcome, ReplanError> {
        self.replan_scoped(from, changes, Scope::All)
    }

    /// [`Base::replan`], returning the rest of the current leg alone with [`Scope::CurrentLeg`].
    pub fn replan_scoped(
        &self,
        from: From,
        changes: &Changes,
        scope: Scope,
    ) -> Result<ReplanOutcome, ReplanError> {
        let started = Instant::now();
        if changes.skip.is_some() {
            return Err(ReplanError::SkipNeedsScenario);
        }
        let c = Conditions::of(&self.plan, changes)?;
        let at = self.start_at(from)?;
        let (loc, first_leg) = (at.loc, at.loc.leg);
        let (current, transition) = self.current_leg(&c, &loc, self.legs[loc.leg].end)?;
        let mut work = vec![current];
        let last = if scope == Scope::All {
            self.legs.len()
        } else {
            first_leg + 1
        };
        let rest: Result<Vec<_>, _> = (first_leg + 1..last)
            .into_par_iter()
            .map(|leg| self.whole_leg(&c, leg))
            .collect();
        work.extend(rest?);
        let plan = self.assemble(
            &c,
            &work,
            &loc,
            ReplanInfo {
                first_leg,
                at_t: at.at_t,
                resume: matches!(from, From::Resume(_)),
                changes: *changes,
                legs_of_original: Vec::new(),
                slow_down: None,
            },
            started,
        );
        Ok(self.outcome(&c, plan, &work, transition, at.stop))
    }
}
