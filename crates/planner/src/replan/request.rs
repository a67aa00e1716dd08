//! What a replan is asked: where the new plan starts, how much of the rest it returns and
//! the changes, checked against their ranges and turned into the conditions the rows are
//! remade for; and how a replan fails.

use plan_format::plan::Changes;

use crate::point_rows::GUARD_BAND_PERCENT;
use crate::toppra::Infeasible;
use plan_format::plan::Plan;

/// How much of the rest a replan returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    /// Every remaining leg.
    All,
    /// The current leg's rest only (what a controller needs first; the legs after it start
    /// from rest, so they can follow in a second call from the leg's end).
    CurrentLeg,
}

/// Where the new plan starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum From {
    /// The plan's state at this instant (s, ṡ by the plan's time law, q by its interpolant).
    At(f64),
    /// An emergency stop was pressed at this instant: the new plan starts at rest where that
    /// stop (as planned: constant deceleration over d_stop of tool travel, or what is left
    /// of the leg) ends, when it ends.
    Resume(f64),
    /// A measured state: path position `s` on leg `leg` at speed `sd` (≥ 0), at instant `t`
    /// of the plan's clock (the new plan's first sample; the plan's own state there need
    /// not be this one).
    State {
        /// The instant (s, the plan's clock).
        t: f64,
        /// The leg's index.
        leg: usize,
        /// Path position from the leg's start (m).
        s: f64,
        /// Path speed ṡ (m/s).
        sd: f64,
    },
}

/// Why a plan cannot be replanned as asked.
#[derive(Debug, thiserror::Error)]
pub enum ReplanError {
    /// The plan's robot could not be loaded.
    #[error(transparent)]
    Load(#[from] model::ModelError),
    /// The plan was made in the appendix-a mode.
    #[error("an appendix-a plan cannot be replanned: its legs are timed rest to rest by the thesis's per-segment Δt, not by the rows a replan rebuilds; plan the scenario again with mode: optimal")]
    Mode,
    /// The plan is a resampled copy without the planner's samples (its knots) to replan from.
    #[error("the plan was resampled (--rate) and has no knots to replan from; replan the planner's own plan")]
    Resampled,
    /// The plan's legs and samples do not match: how.
    #[error("the plan's legs and samples disagree: {0}")]
    Inconsistent(String),
    /// A change is out of range.
    #[error("{field}: {why}")]
    BadChange {
        /// The change's field.
        field: &'static str,
        /// What is wrong with it.
        why: String,
    },
    /// A measured state is not on the plan's path: why.
    #[error("the state: {0}")]
    BadState(String),
    /// The instant is outside the plan.
    #[error("t = {t} s is not on the plan (it runs from {start} s to {end} s)")]
    TimeOutside {
        /// The instant asked for (s).
        t: f64,
        /// The plan's first instant (s).
        start: f64,
        /// The plan's last instant (s).
        end: f64,
    },
    /// The instant is at or after the plan's end.
    #[error("nothing is left to plan after t = {t} s")]
    NothingLeft {
        /// The instant asked for (s).
        t: f64,
    },
    /// A leg has no speed profile under the new conditions.
    #[error(
        "leg {leg} of the original plan cannot be time scaled under the new conditions: {source}"
    )]
    Infeasible {
        /// The leg's index in the original plan.
        leg: usize,
        /// Where and why the solver gave up.
        source: Infeasible,
    },
    /// No transition brings the state back inside the limits.
    #[error("no continuation keeps the ZMP inside the support polygon and the actuators within {actuator_cap_percent:.0} % of their limits from here (the margin at the state is {margin_percent:.2} %, the stop from it reaches {stop_margin_percent:.2} % and needs {stop_actuator_use_percent:.1} % of an actuator's limit)")]
    Unrecoverable {
        /// The ZMP margin at the state (%).
        margin_percent: f64,
        /// The worst ZMP margin of the stop from the state (%).
        stop_margin_percent: f64,
        /// The largest share (%) of a joint's effort or acceleration limit the stop from
        /// the state needs.
        stop_actuator_use_percent: f64,
        /// The most a transition may use (100 + the largest relaxation tried).
        actuator_cap_percent: f64,
    },
    /// A point had more constraint rows than the row buffer holds.
    #[error(transparent)]
    Rows(#[from] zmp::RowCapacity),
    /// A skip was asked for without the plan's scenario.
    #[error("a skip needs the plan's scenario (for the air moves it adds): use replan_skipping")]
    SkipNeedsScenario,
    /// The skip cannot be made from this state: why.
    #[error("cannot skip from here: {0}")]
    Skip(String),
}

/// The conditions a replan applies, from the plan's and the changes.
#[derive(Debug, Clone, Copy)]
pub(super) struct Conditions {
    pub(super) normal_force: f64,
    pub(super) friction: f64,
    /// Signed disc torque (spindle sign · T).
    pub(super) disc_torque: f64,
    pub(super) tool_speed: f64,
    pub(super) tool_accel: Option<f64>,
    pub(super) critical: f64,
    pub(super) stop_distance: f64,
    pub(super) wrench_changed: bool,
    pub(super) lambda_changed: bool,
    pub(super) speed_changed: bool,
}

impl Conditions {
    /// `plan`'s conditions with `ch` applied, each change checked first.
    pub(super) fn of(plan: &Plan, ch: &Changes) -> Result<Conditions, ReplanError> {
        let p = &plan.process;
        let l = &plan.limits;
        check_changes(ch)?;
        let feed = ch.feed_percent;
        let force = ch.normal_force_n;
        let mu = ch.friction_coefficient;
        let torque = ch.disc_torque_nm;
        let critical = ch.critical_percent;
        let stop = ch.stop_distance_m;
        let f = feed.map_or(1.0, |v| v / 100.0);
        let c = Conditions {
            normal_force: force.unwrap_or(p.normal_force_n),
            friction: mu.unwrap_or(p.friction_coefficient),
            disc_torque: p.spindle_sign * torque.unwrap_or(p.torque_nm),
            tool_speed: l.tool_speed_m_s * f,
            tool_accel: l.tool_accel_m_s2.map(|a| a * f),
            critical: critical.unwrap_or(l.critical_percent),
            stop_distance: stop.unwrap_or(l.stop_distance_m),
            wrench_changed: force.is_some() || mu.is_some() || torque.is_some(),
            lambda_changed: critical.is_some(),
            speed_changed: feed.is_some(),
        };
        Ok(c)
    }

    /// Critical line the rows keep (the planner's guard band included).
    pub(super) fn lambda_rows(&self) -> f64 {
        (self.critical + GUARD_BAND_PERCENT).min(99.9)
    }

    /// Whether any row differs from the plan's own.
    pub(super) fn rows_changed(&self) -> bool {
        self.wrench_changed || self.lambda_changed || self.speed_changed
    }
}

fn in_range(
    field: &'static str,
    v: Option<f64>,
    lo: f64,
    hi: f64,
    lo_open: bool,
) -> Result<Option<f64>, ReplanError> {
    match v {
        Some(x) if !(x.is_finite() && (x > lo || (!lo_open && x == lo)) && x <= hi) => {
            Err(ReplanError::BadChange {
                field,
                why: format!(
                    "{x} is outside {}{lo}, {hi}]",
                    if lo_open { "(" } else { "[" }
                ),
            })
        }
        _ => Ok(v),
    }
}

/// Checks every given change against its range (the ranges `replan` accepts): feed
/// (0, 100] %, normal force [0, 500] N, friction [0, 2], disc torque [0, 100] N·m, λ_DC
/// [0, 99] %, stop distance (0, 1] m; NaN and infinities are refused.
pub fn check_changes(ch: &Changes) -> Result<(), ReplanError> {
    if let Some(f) = ch.feed_percent.filter(|f| *f > 100.0) {
        return Err(ReplanError::BadChange {
            field: "feed",
            why: format!(
                "{f} % is above 100 %: the plan's tool speed limit V_tmax is the process's limit (a feed override can only lower it)"
            ),
        });
    }
    in_range("feed", ch.feed_percent, 0.0, 100.0, true)?;
    in_range("normal-force", ch.normal_force_n, 0.0, 500.0, false)?;
    in_range("friction", ch.friction_coefficient, 0.0, 2.0, false)?;
    in_range("disc-torque", ch.disc_torque_nm, 0.0, 100.0, false)?;
    in_range("critical-percent", ch.critical_percent, 0.0, 99.0, false)?;
    in_range("stop-distance", ch.stop_distance_m, 0.0, 1.0, true)?;
    Ok(())
}
