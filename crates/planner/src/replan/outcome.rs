//! What a replan returns: the new plan, safe from its first sample or unsafe from here with
//! the transition back inside the limits described by what the new plan's samples reach.

use zmp::Margins;

use super::base::Base;
use super::parts::{LegWork, TransitionAt, TransitionKind};
use super::request::Conditions;
use crate::estop::{estop_actuator_use, stop_distance};
use plan_format::plan::{finite_margin, Plan};

/// A replanned remainder and how it begins.
#[derive(Debug, Clone)]
pub struct Replanned {
    /// The new plan: the rest of the old one from the replan's instant.
    pub plan: Plan,
    /// For a resume: the planned stop that brought the unit to rest.
    pub stop: Option<model::StopFrom>,
}

/// How the continuation gets back inside the limits when the state is not admissible under
/// the new conditions. Never hidden: every number is what the new plan's samples reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    /// Why: the state is faster than the new speed limits allow (a lower feed, with every
    /// stability row kept), or the margins must go below λ_DC for a while.
    pub kind: TransitionKind,
    /// How far every row had to be relaxed for the state to be continued at all, the least
    /// that does (0 for [`TransitionKind::SlowingDown`]): the critical line moved out by
    /// this many percentage points and the actuator limits raised by this many percent.
    pub relaxed_by_percent: f64,
    /// Worst margin (%) at the transition's samples.
    pub worst_margin_percent: f64,
    /// Worst margin (%) of the stops from the transition's samples.
    pub worst_stop_margin_percent: f64,
    /// The largest share (%) of any joint's effort or acceleration limit used at the
    /// transition's samples and by the stops from them (over 100 only when the relaxation
    /// had to raise the actuator limits too).
    pub worst_actuator_use_percent: f64,
    /// Path length (m) from the new plan's first sample to the first one that is admissible
    /// again (within every row and limit).
    pub transition_s: f64,
    /// Time (s) from the new plan's first sample to the first one that is admissible again.
    pub transition_time_s: f64,
    /// Samples of the new plan in the transition (its first ones).
    pub samples: usize,
}

/// What a replan made: the new plan, and whether it keeps every limit from its start.
#[derive(Debug, Clone)]
pub enum ReplanOutcome {
    /// The state is admissible: the new plan keeps every limit from its first sample on.
    Safe(Replanned),
    /// The state is not: the new plan's first samples are the transition described.
    UnsafeFromHere {
        /// The new plan.
        replanned: Replanned,
        /// How its first samples get back inside the limits.
        transition: Transition,
    },
}

impl ReplanOutcome {
    /// The new plan, safe or not.
    pub fn replanned(&self) -> &Replanned {
        match self {
            ReplanOutcome::Safe(r) | ReplanOutcome::UnsafeFromHere { replanned: r, .. } => r,
        }
    }

    /// The new plan's file content.
    pub fn into_plan(self) -> Plan {
        match self {
            ReplanOutcome::Safe(r) | ReplanOutcome::UnsafeFromHere { replanned: r, .. } => r.plan,
        }
    }
}

impl Base {
    /// The replan's result: safe, or unsafe from here with the transition's numbers (over
    /// the first leg's first samples up to the one back inside).
    pub(super) fn outcome(
        &self,
        c: &Conditions,
        plan: Plan,
        work: &[LegWork],
        transition: Option<TransitionAt>,
        stop: Option<model::StopFrom>,
    ) -> ReplanOutcome {
        let transition =
            transition.map(|at| self.transition_of(&plan, &work[0], c.stop_distance, at));
        let replanned = Replanned { plan, stop };
        match transition {
            None => ReplanOutcome::Safe(replanned),
            Some(transition) => ReplanOutcome::UnsafeFromHere {
                replanned,
                transition,
            },
        }
    }

    /// The transition's numbers: over the new plan's first `at.back_at + 1` samples (the
    /// current leg's first points, `w`), the margins at both ends of every segment (each
    /// segment's s̈ with the speed at its start and at its end: the samples show the first
    /// only), and of the stops from the samples.
    fn transition_of(
        &self,
        plan: &Plan,
        w: &LegWork,
        stop_distance_m: f64,
        at: TransitionAt,
    ) -> Transition {
        let (polygon, lim) = (&self.ctx.polygon, &self.actuators);
        let m = at.back_at.min(w.rows.len() - 1);
        let run = &plan.samples[..=m];
        let margin = |i: usize, u: f64, x: f64| {
            let t = w.rows[i].zmp.terms_at(u, x);
            finite_margin(
                t.zmp()
                    .map_or(Margins::LIFT_OFF, |z| polygon.margins(&z))
                    .min(),
            )
        };
        let (x, u) = (&w.profile.x, &w.profile.u);
        let ends = (0..m).map(|i| margin(i, u[i], x[i]).min(margin(i + 1, u[i], x[i + 1])));
        let worst = run
            .iter()
            .map(|p| p.s_long.min(p.s_lat))
            .chain(ends)
            .fold(f64::INFINITY, f64::min);
        let stop = run
            .iter()
            .map(|p| p.stop_s_long.min(p.stop_s_lat))
            .fold(f64::INFINITY, f64::min);
        // The actuators at the profile's points and in the stops from them (the same points
        // and stop law as the stop margins above).
        let s_end = w.points[w.points.len() - 1].s;
        let actuator_use = (0..=m)
            .map(|i| {
                let r = &w.rows[i];
                let moving = {
                    let t = &r.zmp.torque;
                    let (sdd, x) = (u[i.min(u.len() - 1)], x[i]);
                    lim.use_of(
                        &(t.constant + t.sdd * sdd + t.sd2 * x),
                        &(r.dq * sdd + r.ddq * x),
                    )
                };
                let d = stop_distance(stop_distance_m, r.tool_dir.norm(), w.points[i].s, s_end);
                let stop = estop_actuator_use(lim, &w.rows, &w.points, i, d, x[i]);
                moving.max(stop)
            })
            .fold(0.0, f64::max);
        let (a, b) = (&run[0], &run[run.len() - 1]);
        Transition {
            kind: at.kind,
            relaxed_by_percent: at.relaxed_by,
            worst_margin_percent: worst,
            worst_stop_margin_percent: stop,
            worst_actuator_use_percent: 100.0 * actuator_use,
            transition_s: b.s - a.s,
            transition_time_s: b.t - a.t,
            samples: run.len(),
        }
    }
}
