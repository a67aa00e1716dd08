//! What a replan returns: the new plan, safe from its first sample or unsafe from here with
//! the transition back inside the limits described by what the new plan's samples reach.

use zmp::Margins;

use super::base::Base;
use super::braking::{brake_violations, BrakeViolation, Limits};
use super::parts::{LegWork, TransitionAt, TransitionKind};
use super::request::Conditions;
use crate::estop::{estop_actuator_use, stop_distance};
use plan_format::plan::{finite_margin, Plan, SlowDown};

/// A replanned remainder and how it begins.
#[derive(Debug, Clone)]
pub struct Replanned {
    /// The new plan: the rest of the old one from the replan's instant.
    pub plan: Plan,
    /// For a resume: the planned stop that brought the unit to rest.
    pub stop: Option<model::StopFrom>,
    /// A state outside the new rows from which the plan still keeps every limit: the
    /// transition it begins with — a slow-down to a lower feed (the speed limit in force at
    /// the state until back under the new one, as `plan.replan.slow_down` says), a
    /// relaxation that stays within the limits, or braking at the e-stop's deceleration.
    pub transition: Option<Transition>,
}

/// How the continuation gets back inside the limits when the state is not admissible under
/// the new conditions. Never hidden: every number is what the new plan's samples reach.
#[derive(Debug, Clone, PartialEq)]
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
    /// What braking at the e-stop's deceleration from the state would violate instead
    /// (under the new conditions, the speed limits in force at the state): every row it
    /// leaves, the first to be left first. Empty for a slow-down that keeps every limit.
    pub brake: Vec<BrakeViolation>,
}

/// What a replan made: the new plan, and whether it keeps every limit from its start.
#[derive(Debug, Clone)]
pub enum ReplanOutcome {
    /// The new plan keeps every limit from its first sample on: the state is admissible,
    /// or the transition back inside the new rows keeps every limit
    /// ([`Replanned::transition`]).
    Safe(Replanned),
    /// The state is not admissible and no continuation keeps every limit: the new plan's
    /// first samples are the transition described.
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
        let mut plan = plan;
        let Some(at) = transition else {
            return ReplanOutcome::Safe(Replanned {
                plan,
                stop,
                transition: None,
            });
        };
        let w = &work[0];
        let mut transition = self.transition_of(&plan, w, c.stop_distance, at);
        if at.keeps_every_limit {
            // Under a lower feed, the samples before the first one back under the new speed
            // limits keep the old one: the plan records it, for verify.
            if at.tool_speed_before > c.tool_speed {
                if let Some(info) = plan.replan.as_mut() {
                    info.slow_down = Some(SlowDown {
                        until_t: plan.samples[at.back_at.min(w.rows.len() - 1)].t,
                        tool_speed_m_s: at.tool_speed_before,
                    });
                }
            }
            return ReplanOutcome::Safe(Replanned {
                plan,
                stop,
                transition: Some(transition),
            });
        }
        let s_end = w.points[w.points.len() - 1].s;
        let d = stop_distance(
            c.stop_distance,
            w.rows[0].tool_dir.norm(),
            w.points[0].s,
            s_end,
        );
        let joint_speed = self.ctx.robot.velocity_limit;
        let limits = Limits {
            critical: c.critical,
            tool_speed: at.tool_speed_before,
            joint_speed: joint_speed.as_slice(),
        };
        let (polygon, lim) = (&self.ctx.polygon, &self.actuators);
        transition.brake =
            brake_violations(polygon, lim, limits, &w.rows, &w.points, d, w.start.x0);
        ReplanOutcome::UnsafeFromHere {
            replanned: Replanned {
                plan,
                stop,
                transition: None,
            },
            transition,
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
            brake: Vec::new(),
        }
    }
}
