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

use std::borrow::Cow;

use rayon::prelude::*;
use std::ops::Range;
use std::time::Instant;

use kinematics::{forward_kinematics, static_torques, JointVector, KinState};
use nalgebra::Vector3;
use zmp::rows::rows_from_terms;
use zmp::{wrench_terms, Margins, Wrench, ZmpTerms};

use crate::constraints::{
    actuator_slack, estop_actuator_use, estop_cap, estop_margins, speed_cap, stop_distance,
    ActuatorLimits, LegConstraints, PointRows, RowContext, GUARD_BAND_PERCENT, MIN_NORMAL_FORCE_N,
};
use crate::joint_path::PathPoint;
use crate::path::LegKind;

mod skip;
use crate::plan::{finite_margin, LegInfo, Plan, Sample, Summary};
use crate::toppra::{self, Infeasible, Pick, Profile, Start};
pub use plan_format::plan::{Changes, ReplanInfo, Skip};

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
    State { t: f64, leg: usize, s: f64, sd: f64 },
}

/// A replanned remainder and how it begins.
#[derive(Debug, Clone)]
pub struct Replanned {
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
    /// Worst margin (%) at the transition's samples, and of the stops from them.
    pub worst_margin_percent: f64,
    pub worst_stop_margin_percent: f64,
    /// The largest share (%) of any joint's effort or acceleration limit used at the
    /// transition's samples and by the stops from them (over 100 only when the relaxation
    /// had to raise the actuator limits too).
    pub worst_actuator_use_percent: f64,
    /// Path length (m) and time (s) from the new plan's first sample to the first one that
    /// is admissible again (within every row and limit).
    pub transition_s: f64,
    pub transition_time_s: f64,
    /// Samples of the new plan in the transition (its first ones).
    pub samples: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TransitionKind {
    /// Above the new tool or joint speed limit, braking as hard as the rows allow.
    SlowingDown,
    /// Below λ_DC or over an actuator limit (or the stop from it would be): the least
    /// violation there is, every row relaxed alike.
    BelowCritical,
}

#[derive(Debug, Clone)]
pub enum ReplanOutcome {
    /// The state is admissible: the new plan keeps every limit from its first sample on.
    Safe(Replanned),
    /// The state is not: the new plan's first samples are the transition described.
    UnsafeFromHere {
        replanned: Replanned,
        transition: Transition,
    },
}

impl ReplanOutcome {
    pub fn replanned(&self) -> &Replanned {
        match self {
            ReplanOutcome::Safe(r) | ReplanOutcome::UnsafeFromHere { replanned: r, .. } => r,
        }
    }

    pub fn into_plan(self) -> Plan {
        match self {
            ReplanOutcome::Safe(r) | ReplanOutcome::UnsafeFromHere { replanned: r, .. } => r.plan,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ReplanError {
    #[error(transparent)]
    Load(#[from] model::ModelError),
    #[error("only optimal-mode plans can be replanned")]
    Mode,
    #[error("the plan was resampled (--rate); replan the planner's own plan")]
    Resampled,
    #[error("the plan's legs and samples disagree: {0}")]
    Inconsistent(String),
    #[error("{field}: {why}")]
    BadChange { field: &'static str, why: String },
    #[error("the state: {0}")]
    BadState(String),
    #[error("t = {t} s is not on the plan (it runs from {start} s to {end} s)")]
    TimeOutside { t: f64, start: f64, end: f64 },
    #[error("nothing is left to plan after t = {t} s")]
    NothingLeft { t: f64 },
    #[error(
        "leg {leg} of the original plan cannot be time scaled under the new conditions: {source}"
    )]
    Infeasible { leg: usize, source: Infeasible },
    #[error("no continuation keeps the ZMP inside the support polygon and the actuators within {actuator_cap_percent:.0} % of their limits from here (the margin at the state is {margin_percent:.2} %, the stop from it reaches {stop_margin_percent:.2} % and needs {stop_actuator_use_percent:.1} % of an actuator's limit)")]
    Unrecoverable {
        margin_percent: f64,
        stop_margin_percent: f64,
        /// The largest share (%) of a joint's effort or acceleration limit the stop from
        /// the state needs.
        stop_actuator_use_percent: f64,
        /// The most a transition may use (100 + the largest relaxation tried).
        actuator_cap_percent: f64,
    },
    #[error(transparent)]
    Rows(#[from] zmp::RowCapacity),
    #[error("a skip needs the plan's scenario (for the air moves it adds): use replan_skipping")]
    SkipNeedsScenario,
    #[error("cannot skip from here: {0}")]
    Skip(String),
}

/// Everything a plan's replans share.
pub struct Base {
    pub plan: Plan,
    ctx: model::Ctx,
    /// The evaluator of the stop queries (they move its workspace).
    stop_ctx: std::sync::Mutex<model::Ctx>,
    actuators: ActuatorLimits,
    /// One per sample: its path point and rows at the plan's own conditions.
    points: Vec<PathPoint>,
    rows: Vec<PointRows>,
    /// Torques per unit of normal force, of friction force (μ·F_N) and of disc torque (s·T)
    /// at each contact sample (zero in the air): the wrench's share of the constant torques.
    unit_tau: Vec<[JointVector; 3]>,
    /// Each leg's sample range, segment length and (contact legs) friction direction.
    legs: Vec<Range<usize>>,
    leg_ds: Vec<f64>,
    friction_dir: Vec<Vector3<f64>>,
    normal: Vector3<f64>,
}

/// The conditions a replan applies, from the plan's and the changes.
#[derive(Debug, Clone, Copy)]
struct Conditions {
    normal_force: f64,
    friction: f64,
    /// Signed disc torque (spindle sign · T).
    disc_torque: f64,
    tool_speed: f64,
    tool_accel: Option<f64>,
    critical: f64,
    stop_distance: f64,
    wrench_changed: bool,
    lambda_changed: bool,
    speed_changed: bool,
}

impl Conditions {
    /// Critical line the rows keep (the planner's guard band included).
    fn lambda_rows(&self) -> f64 {
        (self.critical + GUARD_BAND_PERCENT).min(99.9)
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
    in_range("feed", ch.feed_percent, 0.0, 100.0, true)?;
    in_range("normal-force", ch.normal_force_n, 0.0, 500.0, false)?;
    in_range("friction", ch.friction_coefficient, 0.0, 2.0, false)?;
    in_range("disc-torque", ch.disc_torque_nm, 0.0, 100.0, false)?;
    in_range("critical-percent", ch.critical_percent, 0.0, 99.0, false)?;
    in_range("stop-distance", ch.stop_distance_m, 0.0, 1.0, true)?;
    Ok(())
}

impl Base {
    /// Prepares `plan` for replanning: loads its robot from the files it names (as verify
    /// does) and makes the rows of every sample.
    pub fn new(plan: &Plan) -> Result<Base, ReplanError> {
        Base::with_model(&model::Model::load(plan)?, plan)
    }

    /// [`Base::new`] on a robot already loaded (a [`crate::Trajectory`]'s): no file is read.
    pub fn with_model(model: &model::Model, plan: &Plan) -> Result<Base, ReplanError> {
        if plan.mode != crate::Mode::Optimal {
            return Err(ReplanError::Mode);
        }
        if plan.resampled_rate_hz.is_some() {
            return Err(ReplanError::Resampled);
        }
        let ctx = model::Ctx::new(model, plan)?;
        let robot = &ctx.robot;
        let actuators = ActuatorLimits::of(robot);
        let mut legs = Vec::with_capacity(plan.legs.len());
        let mut leg_ds = Vec::with_capacity(plan.legs.len());
        let mut next = 0;
        for (k, l) in plan.legs.iter().enumerate() {
            let r = l.first_sample..l.end_sample;
            if r.start != next || r.len() < 2 || r.end > plan.samples.len() {
                return Err(ReplanError::Inconsistent(format!(
                    "leg {k}'s samples {r:?}"
                )));
            }
            next = r.end;
            let (a, b) = (&plan.samples[r.start], &plan.samples[r.end - 1]);
            leg_ds.push((b.s - a.s) / (r.len() - 1) as f64);
            legs.push(r);
        }
        if next != plan.samples.len() {
            return Err(ReplanError::Inconsistent(
                "samples after the last leg".into(),
            ));
        }
        let normal = Vector3::from(plan.surface.normal).normalize();
        let p = &plan.process;
        let friction_dir: Vec<Vector3<f64>> = legs
            .iter()
            .map(|r| {
                // The friction force the plan applied, or (none) opposite the leg's motion.
                let s = &plan.samples[r.start];
                let f = Vector3::from(s.force);
                let tangential = f - normal * normal.dot(&f);
                if p.friction_coefficient * p.normal_force_n > 0.0 && tangential.norm() > 1e-12 {
                    tangential.normalize()
                } else {
                    let d = Vector3::from(plan.samples[r.end - 1].tool_position)
                        - Vector3::from(s.tool_position);
                    let t = d - normal * normal.dot(&d);
                    if t.norm() > 1e-12 {
                        -t.normalize()
                    } else {
                        Vector3::zeros()
                    }
                }
            })
            .collect();
        let rc = RowContext {
            robot,
            polygon: &ctx.polygon,
            actuators: &actuators,
            tool_speed_m_s: plan.limits.tool_speed_m_s,
            lambda: (plan.limits.critical_percent + GUARD_BAND_PERCENT).min(99.9),
        };
        let mut ws = KinState::new(robot);
        let n = plan.samples.len();
        let (mut points, mut rows, mut unit_tau) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for (leg, r) in legs.iter().enumerate() {
            for s in &plan.samples[r.clone()] {
                let p = point_of(s, leg);
                let w = model::wrench_at(s, Vector3::from(s.contact_point));
                let row = rc.point_rows(&mut ws, &p, w);
                // point_rows leaves ws at p's poses: the unit wrenches' torques there.
                let unit = if s.contact {
                    let at = |force: Vector3<f64>, torque: Vector3<f64>| {
                        let w = Wrench {
                            force,
                            torque,
                            point: p.tool,
                        };
                        static_torques(robot, &ws, &w.external())
                    };
                    let zero = at(Vector3::zeros(), Vector3::zeros());
                    let d = friction_dir[leg];
                    [
                        at(normal, Vector3::zeros()) - zero,
                        at(d, Vector3::zeros()) - zero,
                        at(Vector3::zeros(), normal) - zero,
                    ]
                } else {
                    [JointVector::zeros(); 3]
                };
                points.push(p);
                rows.push(row);
                unit_tau.push(unit);
            }
        }
        Ok(Base {
            plan: plan.clone(),
            ctx,
            stop_ctx: std::sync::Mutex::new(model::Ctx::new(model, plan)?),
            actuators,
            points,
            rows,
            unit_tau,
            legs,
            leg_ds,
            friction_dir,
            normal,
        })
    }

    /// The margins of a category-1 stop from path position `s` at speed `sd` on leg `leg`
    /// (the stop model and evaluation verify checks with, [`model::stop_query`]).
    pub fn stop_query(&self, leg: usize, s: f64, sd: f64) -> Result<model::StopFrom, String> {
        // A poisoned lock only means another query panicked: the workspace is rewritten
        // from q by every query.
        let mut c = self.stop_ctx.lock().unwrap_or_else(|e| e.into_inner());
        model::stop_query(&mut c, &self.plan, leg, s, sd)
    }

    fn conditions(&self, ch: &Changes) -> Result<Conditions, ReplanError> {
        let p = &self.plan.process;
        let l = &self.plan.limits;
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

    /// The grinding wrench under `c` at `point` on contact leg `leg`.
    fn wrench(&self, c: &Conditions, leg: usize, point: Vector3<f64>) -> Wrench {
        let d = self.friction_dir[leg];
        Wrench {
            force: self.normal * c.normal_force + d * (c.friction * c.normal_force),
            torque: self.normal * c.disc_torque,
            point,
        }
    }

    /// The rows of sample `i` under `c`, from its rows at the plan's conditions: the
    /// wrench's share of the constant terms swapped, the rows recombined for the line.
    fn rows_under(&self, c: &Conditions, i: usize, leg: usize) -> PointRows {
        let mut r = self.rows[i];
        let contact = self.plan.samples[i].contact;
        if c.wrench_changed && contact {
            let old = r.wrench;
            let new = self.wrench(c, leg, old.point);
            let p = &self.plan.process;
            let t0 = add(
                &r.zmp.terms_const.sub(&wrench_terms(&old)),
                &wrench_terms(&new),
            );
            let u = &self.unit_tau[i];
            let mut torque = r.zmp.torque;
            torque.constant += u[0] * (c.normal_force - p.normal_force_n)
                + u[1] * (c.friction * c.normal_force - p.friction_coefficient * p.normal_force_n)
                + u[2] * (c.disc_torque - p.spindle_sign * p.torque_nm);
            r.zmp.terms_const = t0;
            r.zmp.torque = torque;
            r.wrench = new;
        }
        if (c.wrench_changed && contact) || c.lambda_changed {
            r.zmp = relined(&r, &self.ctx.polygon, c.lambda_rows());
            r.actuator_slack = actuator_slack(&self.actuators, &r.zmp.torque, &r.dq, &r.ddq);
        }
        if c.speed_changed {
            r.speed_cap = speed_cap(&self.ctx.robot, c.tool_speed, &r.tool_dir, &r.dq);
        }
        r
    }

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
        let c = self.conditions(changes)?;
        let (loc, stop, at_t) = self.start_at(from)?;
        let first_leg = loc.leg;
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
                at_t,
                resume: matches!(from, From::Resume(_)),
                changes: *changes,
                legs_of_original: Vec::new(),
            },
            started,
        );
        Ok(self.outcome(&c, plan, &work, transition, stop))
    }

    /// The replan's result: safe, or unsafe from here with the transition's numbers (over
    /// the first leg's first `m + 1` samples).
    fn outcome(
        &self,
        c: &Conditions,
        plan: Plan,
        work: &[LegWork],
        transition: Option<(TransitionKind, f64, usize)>,
        stop: Option<model::StopFrom>,
    ) -> ReplanOutcome {
        let transition = transition.map(|(kind, eps, m)| {
            let (polygon, lim) = (&self.ctx.polygon, &self.actuators);
            transition_of(&plan, &work[0], polygon, lim, c.stop_distance, kind, eps, m)
        });
        let replanned = Replanned { plan, stop };
        match transition {
            None => ReplanOutcome::Safe(replanned),
            Some(transition) => ReplanOutcome::UnsafeFromHere {
                replanned,
                transition,
            },
        }
    }

    /// Where a replan from `from` starts: the state on the plan (after the planned stop for
    /// a resume; at a leg's last sample, the next leg's start at rest), the stop, and the
    /// instant asked for.
    fn start_at(&self, from: From) -> Result<(Loc, Option<model::StopFrom>, f64), ReplanError> {
        let samples = &self.plan.samples;
        let (t0, t1) = (samples[0].t, samples[samples.len() - 1].t);
        let at_t = match from {
            From::At(t) | From::Resume(t) | From::State { t, .. } => t,
        };
        if !(at_t >= t0 && at_t <= t1) {
            return Err(ReplanError::TimeOutside {
                t: at_t,
                start: t0,
                end: t1,
            });
        }
        let mut loc = match from {
            From::State { leg, s, sd, .. } => self.locate_state(leg, s, sd, at_t)?,
            From::At(_) | From::Resume(_) => self.locate_time(at_t),
        };
        let mut stop = None;
        if let From::Resume(_) = from {
            let sd = loc.sd;
            if sd > 0.0 {
                let s = self.plan.samples[loc.k].s + loc.off;
                // The stop as planned: the original plan's stop distance and model.
                let st = self
                    .stop_query(loc.leg, s, sd)
                    .map_err(ReplanError::Inconsistent)?;
                loc = self.locate_s(loc.leg, st.end_s, at_t + st.duration_s);
                stop = Some(st);
            }
        }
        // At a leg's last sample the leg is done: the next one starts there, at rest.
        if loc.k + 1 == self.legs[loc.leg].end {
            let first_leg = loc.leg + 1;
            if first_leg == self.legs.len() {
                return Err(ReplanError::NothingLeft { t: at_t });
            }
            loc = Loc {
                leg: first_leg,
                k: self.legs[first_leg].start,
                off: 0.0,
                sd: 0.0,
                t: loc.t,
            };
        }
        Ok((loc, stop, at_t))
    }

    /// The plan's state at instant `t` (the last sample at or before it, and the offset).
    fn locate_time(&self, t: f64) -> Loc {
        let samples = &self.plan.samples;
        let k = samples.partition_point(|p| p.t <= t).saturating_sub(1);
        let a = &samples[k];
        let leg = a.leg;
        if k + 1 == self.legs[leg].end {
            return Loc {
                leg,
                k,
                off: 0.0,
                sd: 0.0,
                t: a.t,
            };
        }
        let seg = samples[k + 1].s - a.s;
        let (off, sd) = plan_format::interp::advance(a.sd, a.sdd, t - a.t);
        self.snap(Loc {
            leg,
            k,
            off: off.clamp(0.0, seg),
            sd,
            t,
        })
    }

    /// A measured state: at `s` on `leg` at speed `sd`, at instant `t`.
    fn locate_state(&self, leg: usize, s: f64, sd: f64, t: f64) -> Result<Loc, ReplanError> {
        let bad = |why: String| Err(ReplanError::BadState(why));
        let Some(r) = self.legs.get(leg) else {
            return bad(format!(
                "leg {leg} is not in the plan ({} legs)",
                self.legs.len()
            ));
        };
        let samples = &self.plan.samples;
        let (s0, s1) = (samples[r.start].s, samples[r.end - 1].s);
        if !(s.is_finite() && s >= s0 && s <= s1) {
            return bad(format!(
                "s = {s} is not on leg {leg} (it runs from {s0} to {s1})"
            ));
        }
        if !(sd.is_finite() && sd >= 0.0) {
            return bad(format!("ṡ = {sd} is not a speed ≥ 0"));
        }
        let mut loc = self.locate_s(leg, s, t);
        if loc.k + 1 == r.end && sd > 0.0 {
            return bad(format!("ṡ = {sd} at the end of leg {leg}, where it stops"));
        }
        loc.sd = sd;
        Ok(loc)
    }

    /// At rest at path position `s` of leg `leg`, at instant `t`.
    fn locate_s(&self, leg: usize, s: f64, t: f64) -> Loc {
        let r = self.legs[leg].clone();
        let run = &self.plan.samples[r.clone()];
        let k = r.start + run.partition_point(|p| p.s <= s).saturating_sub(1);
        let off = (s - self.plan.samples[k].s).max(0.0);
        self.snap(Loc {
            leg,
            k,
            off,
            sd: 0.0,
            t,
        })
    }

    /// A state within a rounding of the next sample is that sample.
    fn snap(&self, mut loc: Loc) -> Loc {
        let samples = &self.plan.samples;
        if loc.k + 1 < self.legs[loc.leg].end {
            let seg = samples[loc.k + 1].s - samples[loc.k].s;
            if seg - loc.off <= SNAP_M {
                loc.k += 1;
                loc.off = 0.0;
            }
        }
        if loc.off <= SNAP_M {
            loc.off = 0.0;
        }
        loc
    }

    /// Rows and points of a whole leg after the current one, and its profile from rest.
    fn whole_leg(&self, c: &Conditions, leg: usize) -> Result<LegWork<'_>, ReplanError> {
        let r = self.legs[leg].clone();
        let points = Cow::Borrowed(&self.points[r.clone()]);
        let rows: Cow<[PointRows]> = if c.wrench_changed || c.lambda_changed || c.speed_changed {
            Cow::Owned(r.clone().map(|i| self.rows_under(c, i, leg)).collect())
        } else {
            Cow::Borrowed(&self.rows[r.clone()])
        };
        let l = &self.plan.legs[leg];
        let work = LegWork {
            leg: Some(leg),
            kind: l.kind,
            sub_path: l.sub_path,
            contact: self.plan.samples[r.start].contact,
            points,
            rows,
            ds: self.leg_ds[leg],
            start: Start::rest(self.leg_ds[leg]),
            profile: Profile {
                x: Vec::new(),
                u: Vec::new(),
            },
        };
        self.timed_from_rest(c, work, leg)
    }

    /// `work`'s profile from rest to rest (`leg`: the original leg an error names).
    fn timed_from_rest<'a>(
        &self,
        c: &Conditions,
        mut work: LegWork<'a>,
        leg: usize,
    ) -> Result<LegWork<'a>, ReplanError> {
        let caps = self.caps(c, &self.actuators, &work.rows, &work.points, None);
        let limits = LegConstraints::new(&work.rows, &caps, c.tool_accel, &self.actuators);
        work.profile = toppra::solve(&limits.set()?, work.ds, work.start)
            .and_then(toppra::check_crossable)
            .map_err(|source| ReplanError::Infeasible { leg, source })?;
        Ok(work)
    }

    /// ṡ² caps at every point of a leg's remainder: speeds (`lifted` above where braking
    /// from a faster state has not reached them yet), and the stop from each point.
    fn caps(
        &self,
        c: &Conditions,
        lim: &ActuatorLimits,
        rows: &[PointRows],
        points: &[PathPoint],
        lifted: Option<&[f64]>,
    ) -> Vec<f64> {
        let s_end = points[points.len() - 1].s;
        (0..rows.len())
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|i| {
                let d = stop_distance(c.stop_distance, rows[i].tool_dir.norm(), points[i].s, s_end);
                let speed = lifted.map_or(rows[i].speed_cap, |l| rows[i].speed_cap.max(l[i]));
                estop_cap(&self.ctx.polygon, lim, rows, points, i, d, speed)
            })
            .collect()
    }

    /// The current leg from `loc` on: its profile from the state, or the transition back
    /// into the limits followed by the profile from there.
    #[allow(clippy::type_complexity)]
    fn current_leg(
        &self,
        c: &Conditions,
        loc: &Loc,
        end: usize,
    ) -> Result<(LegWork<'_>, Option<(TransitionKind, f64, usize)>), ReplanError> {
        let leg = loc.leg;
        let ds = self.leg_ds[leg];
        let (points, rows, start) = self.remaining(c, loc, end);
        let infeasible = |source| ReplanError::Infeasible { leg, source };
        let a_max = c.tool_accel;
        let lim = &self.actuators;
        let caps = self.caps_from_state(c, &rows, &points, start);
        let limits = LegConstraints::new(&rows, &caps, a_max, lim);
        let set = limits.set()?;
        let sets = toppra::controllable_sets(&set, ds, start).map_err(infeasible)?;
        let admissible = |sets: &[(f64, f64)]| admissible(start, sets);
        let l = &self.plan.legs[leg];
        let work = |rows, profile| LegWork {
            leg: Some(leg),
            kind: l.kind,
            sub_path: l.sub_path,
            contact: self.plan.samples[self.legs[leg].start].contact,
            points: points.clone(),
            rows,
            ds,
            start,
            profile,
        };
        if admissible(&sets) {
            let p = toppra::forward(&set, &sets, ds, start, Pick::Greatest);
            let p = toppra::check_crossable(p).map_err(infeasible)?;
            return Ok((work(rows, p), None));
        }
        self.transition(c, loc, &points, rows, start, &caps, &sets, work)
    }

    /// Whether the state can come to rest at the remaining current leg's point `end - 1`
    /// (an index into the plan's points) within every row: a skip's braking.
    fn rests_before(&self, c: &Conditions, loc: &Loc, end: usize) -> bool {
        let (points, rows, start) = self.remaining(c, loc, end);
        if points.len() < 2 {
            return false;
        }
        let caps = self.caps_from_state(c, &rows, &points, start);
        let limits = LegConstraints::new(&rows, &caps, c.tool_accel, &self.actuators);
        (limits.set().ok())
            .and_then(|set| toppra::controllable_sets(&set, self.leg_ds[loc.leg], start).ok())
            .is_some_and(|sets| admissible(start, &sets))
    }

    /// The speed and stop caps of a remainder that starts at the state `start`: the state's
    /// own speed within verify's tolerance of its cap (a state between two samples can be:
    /// the tool gain is not linear between them) is at it.
    fn caps_from_state(
        &self,
        c: &Conditions,
        rows: &[PointRows],
        points: &[PathPoint],
        start: Start,
    ) -> Vec<f64> {
        let mut at_state = vec![0.0; rows.len()];
        at_state[0] = start
            .x0
            .min(rows[0].speed_cap * (1.0 + 2.0 * plan_format::REL_TOL));
        self.caps(c, &self.actuators, rows, points, Some(&at_state))
    }

    /// The current leg's points from the state to `end` (exclusive, an index into the
    /// plan's points), their rows under `c`, and the start.
    #[allow(clippy::type_complexity)]
    fn remaining(
        &self,
        c: &Conditions,
        loc: &Loc,
        end: usize,
    ) -> (Cow<'_, [PathPoint]>, Cow<'_, [PointRows]>, Start) {
        let leg = loc.leg;
        let r = loc.k..end;
        let ds = self.leg_ds[leg];
        let unchanged = !(c.wrench_changed || c.lambda_changed || c.speed_changed);
        // The remaining points: the state's own (interpolated between two samples) first.
        if loc.off == 0.0 {
            let rows = if unchanged {
                Cow::Borrowed(&self.rows[loc.k..r.end])
            } else {
                Cow::Owned((loc.k..r.end).map(|i| self.rows_under(c, i, leg)).collect())
            };
            (
                Cow::Borrowed(&self.points[loc.k..r.end]),
                rows,
                Start {
                    x0: loc.sd * loc.sd,
                    first_ds: ds,
                },
            )
        } else {
            let (p, row) = self.point_between(c, loc);
            // A first segment much shorter than the grid's would turn any rounding of the
            // state into a large s̈ on it: the state then joins the sample after the next.
            let mut next = loc.k + 1;
            if self.points[next].s - p.s < 0.5 * ds && next + 1 < r.end {
                next += 1;
            }
            let mut points = Vec::with_capacity(r.end - next + 1);
            points.push(p);
            points.extend_from_slice(&self.points[next..r.end]);
            let mut rows = Vec::with_capacity(r.end - next + 1);
            rows.push(row);
            rows.extend((next..r.end).map(|i| self.rows_under(c, i, leg)));
            let first_ds = self.points[next].s - p.s;
            (
                Cow::Owned(points),
                Cow::Owned(rows),
                Start {
                    x0: loc.sd * loc.sd,
                    first_ds,
                },
            )
        }
    }

    /// The state is not admissible in the new sets `sets`: the least violation that
    /// continues, and the time-optimal rest of the leg from where the state is back inside.
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn transition<'a>(
        &self,
        c: &Conditions,
        loc: &Loc,
        points: &[PathPoint],
        rows: Cow<'a, [PointRows]>,
        start: Start,
        caps: &[f64],
        sets: &[(f64, f64)],
        work: impl Fn(Cow<'a, [PointRows]>, Profile) -> LegWork<'a>,
    ) -> Result<(LegWork<'a>, Option<(TransitionKind, f64, usize)>), ReplanError> {
        let leg = loc.leg;
        let ds = self.leg_ds[leg];
        let infeasible = |source| ReplanError::Infeasible { leg, source };
        let a_max = c.tool_accel;
        let lim = &self.actuators;
        let admissible = |sets: &[(f64, f64)]| admissible(start, sets);
        // Faster than the new speed caps allow: lift them above the category-1 stop's
        // deceleration from the state (the plan's stop from here, so its states are the
        // ones the stop caps have kept inside the lines) until it gets below them.
        let s0 = points[0].s;
        let d = stop_distance(
            c.stop_distance,
            rows[0].tool_dir.norm(),
            s0,
            points[points.len() - 1].s,
        );
        let brake: Vec<f64> = points
            .iter()
            .map(|p| start.x0 * (1.0 - (p.s - s0) / d).max(0.0))
            .collect();
        let caps_l = self.caps(c, lim, &rows, points, Some(&brake));
        let limits_l = LegConstraints::new(&rows, &caps_l, a_max, lim);
        let set_l = limits_l.set()?;
        let sets_l = toppra::controllable_sets(&set_l, ds, start).map_err(infeasible)?;
        let (kind, eps, relaxed) = if admissible(&sets_l) {
            (TransitionKind::SlowingDown, 0.0, None)
        } else {
            // Below the line or over an actuator limit: the least relaxation ε from which
            // the state can be continued, by bisection (the sets grow with ε). Every row is
            // relaxed by the same ε, in its own percent: the critical line is moved out by
            // ε points, the actuator limits raised by ε % (a stop from a fast state can need
            // more torque than the drives have while the ZMP is far inside).
            let lambda = c.lambda_rows();
            let relaxed = |eps: f64| {
                let rows: Vec<PointRows> = rows
                    .iter()
                    .map(|r| {
                        let mut r = *r;
                        r.zmp = relined(&r, &self.ctx.polygon, lambda - eps);
                        r
                    })
                    .collect();
                let lim = lim.scaled(1.0 + eps / 100.0);
                let caps = self.caps(c, &lim, &rows, points, Some(&brake));
                let limits = LegConstraints::new(&rows, &caps, a_max, &lim);
                let sets = (limits.set().ok())
                    .and_then(|set| toppra::controllable_sets(&set, ds, start).ok());
                (rows, caps, sets, lim)
            };
            let ok = |e: f64| relaxed(e).2.is_some_and(|s| admissible(&s));
            if !ok(lambda) {
                return Err(self.unrecoverable(&rows, points, start, c, lambda));
            }
            let (mut lo, mut hi) = (0.0, lambda);
            while hi - lo > 1e-6 {
                let mid = 0.5 * (lo + hi);
                if ok(mid) {
                    hi = mid
                } else {
                    lo = mid
                }
            }
            (TransitionKind::BelowCritical, hi, Some(relaxed(hi)))
        };
        // The transition: brake towards the sets of the new rows (as hard as the relaxed
        // rows allow, no harder than needed) until the state is inside them, then the
        // time-optimal profile from there.
        let target: Vec<f64> = sets.iter().map(|s| s.1).collect();
        let toward = Pick::Toward(&target);
        let least = match &relaxed {
            Some((rr, rc, Some(rs), rl)) => {
                let limits = LegConstraints::new(rr, rc, a_max, rl);
                toppra::forward(&limits.set()?, rs, ds, start, toward)
            }
            _ => toppra::forward(&set_l, &sets_l, ds, start, Pick::Greatest),
        };
        // Back inside the new limits where the state enters the sets of the new rows and
        // speed caps.
        let n = rows.len();
        let back = (1..n).find(|&m| least.x[m] <= sets[m].1 && least.x[m] >= sets[m].0);
        let profile = match back {
            Some(m) if m + 1 < n => {
                let rest = Start {
                    x0: least.x[m],
                    first_ds: ds,
                };
                let limits = LegConstraints::new(&rows[m..], &caps[m..], a_max, lim);
                let tail = toppra::forward(&limits.set()?, &sets[m..], ds, rest, Pick::Greatest);
                let mut x = least.x[..m].to_vec();
                x.extend_from_slice(&tail.x);
                let mut u = least.u[..m].to_vec();
                u.extend_from_slice(&tail.u);
                Profile { x, u }
            }
            _ => least,
        };
        let m = back.unwrap_or(n - 1);
        let profile = toppra::check_crossable(profile).map_err(infeasible)?;
        Ok((work(rows, profile), Some((kind, eps, m))))
    }

    /// The error when not even the support polygon's edge can be kept: the margins at the
    /// state (with the least harmful s̈ the rows see) and of the stop from it.
    fn unrecoverable(
        &self,
        rows: &[PointRows],
        points: &[PathPoint],
        start: Start,
        c: &Conditions,
        relaxed_by: f64,
    ) -> ReplanError {
        let r = &rows[0];
        let polygon = &self.ctx.polygon;
        let margin = |t: ZmpTerms| {
            t.zmp()
                .map_or(Margins::LIFT_OFF, |z| polygon.margins(&z))
                .min()
        };
        // Best over a range of s̈ the rows could take (braking hard to accelerating hard).
        let a = c.tool_accel.unwrap_or(10.0);
        let best = (-20..=20)
            .map(|k| margin(r.zmp.terms_at(a * k as f64 / 20.0, start.x0)))
            .fold(f64::NEG_INFINITY, f64::max);
        let s_end = points[points.len() - 1].s;
        let d = stop_distance(c.stop_distance, r.tool_dir.norm(), points[0].s, s_end);
        let stop = estop_margins(polygon, rows, points, 0, d, start.x0).min();
        let stop_use = estop_actuator_use(&self.actuators, rows, points, 0, d, start.x0);
        ReplanError::Unrecoverable {
            margin_percent: finite_margin(best),
            stop_margin_percent: finite_margin(stop),
            stop_actuator_use_percent: 100.0 * stop_use,
            actuator_cap_percent: 100.0 + relaxed_by,
        }
    }

    /// The path point at the state between two samples and its rows under `c`.
    fn point_between(&self, c: &Conditions, loc: &Loc) -> (PathPoint, PointRows) {
        let samples = &self.plan.samples;
        let (a, b) = (&samples[loc.k], &samples[loc.k + 1]);
        let (q, dq, ddq) = plan_format::interp::between_samples(a, b, loc.off);
        let robot = &self.ctx.robot;
        let mut ws = KinState::new(robot);
        forward_kinematics(robot, &mut ws, &q);
        let tool = ws.tool_pose(robot).translation.vector;
        let p = PathPoint {
            s: a.s + loc.off,
            leg: loc.leg,
            q,
            dq,
            ddq,
            tool,
        };
        let w = if a.contact {
            self.wrench(c, loc.leg, tool)
        } else {
            Wrench::zero(tool)
        };
        let rc = RowContext {
            robot,
            polygon: &self.ctx.polygon,
            actuators: &self.actuators,
            tool_speed_m_s: c.tool_speed,
            lambda: c.lambda_rows(),
        };
        let row = rc.point_rows(&mut ws, &p, w);
        (p, row)
    }

    /// The new plan from the legs' profiles.
    #[allow(clippy::too_many_arguments)]
    fn assemble(
        &self,
        c: &Conditions,
        work: &[LegWork],
        loc: &Loc,
        info: ReplanInfo,
        started: Instant,
    ) -> Plan {
        let old = &self.plan;
        let polygon = &self.ctx.polygon;
        let n_dof = self.ctx.robot.dof();
        // The clock first, in order (a running sum, as the planner's), then each leg's
        // samples on the pool.
        let mut t = loc.t;
        let times: Vec<Vec<f64>> = work
            .iter()
            .map(|w| {
                let x = &w.profile.x;
                (0..x.len())
                    .map(|i| {
                        if i > 0 {
                            let ds = if i == 1 { w.start.first_ds } else { w.ds };
                            t +=
                                plan_format::interp::segment_time(ds, x[i - 1].sqrt(), x[i].sqrt());
                        }
                        t
                    })
                    .collect()
            })
            .collect();
        let per_leg: Vec<Vec<Sample>> = work
            .par_iter()
            .zip(&times)
            .enumerate()
            .map(|(j, (w, times))| {
                let contact = w.contact;
                let (x, u) = (&w.profile.x, &w.profile.u);
                let s_end = w.points[w.points.len() - 1].s;
                (0..w.rows.len())
                    .map(|i| {
                        let d = stop_distance(
                            c.stop_distance,
                            w.rows[i].tool_dir.norm(),
                            w.points[i].s,
                            s_end,
                        );
                        let stop = estop_margins(polygon, &w.rows, &w.points, i, d, x[i]);
                        let ui = if i + 1 < w.rows.len() { u[i] } else { u[i - 1] };
                        let p = (&w.points[i], &w.rows[i]);
                        let at = crate::assemble::SampleAt {
                            leg: j,
                            contact,
                            t: times[i],
                            x: x[i],
                            u: ui,
                            stop,
                        };
                        crate::assemble::sample_with(polygon, n_dof, p.0, p.1, &at).0
                    })
                    .collect()
            })
            .collect();
        let mut legs = Vec::with_capacity(work.len());
        let mut first = 0;
        for (w, run) in work.iter().zip(&per_leg) {
            legs.push(LegInfo {
                kind: w.kind,
                sub_path: w.sub_path,
                first_sample: first,
                end_sample: first + run.len(),
                start_t: run.first().map(|s| s.t),
                end_t: run.last().map(|s| s.t),
            });
            first += run.len();
        }
        let samples = per_leg.concat();
        let mut limits = old.limits;
        limits.tool_speed_m_s = c.tool_speed;
        limits.tool_accel_m_s2 = c.tool_accel;
        limits.critical_percent = c.critical;
        limits.stop_distance_m = c.stop_distance;
        let mut process = old.process.clone();
        process.normal_force_n = c.normal_force;
        process.friction_coefficient = c.friction;
        process.torque_nm = c.disc_torque.abs();
        let summary = summarise(
            old,
            &self.ctx.robot.effort_limit,
            &samples,
            &legs,
            c.critical,
            started,
        );
        Plan {
            limits,
            process,
            legs,
            summary,
            samples,
            knots: Vec::new(),
            resampled_rate_hz: None,
            replan: Some(info),
            ..old_header(old)
        }
    }
}

/// The original's header fields (robot, scenario, surface, room, sub-paths, path layout,
/// uncovered areas), with nothing else.
fn old_header(old: &Plan) -> Plan {
    Plan {
        format: old.format.clone(),
        version: old.version,
        robot: old.robot.clone(),
        scenario: old.scenario.clone(),
        mode: old.mode,
        limits: old.limits,
        process: old.process.clone(),
        surface: old.surface.clone(),
        room: old.room.clone(),
        sub_paths: old.sub_paths.clone(),
        path: old.path.clone(),
        legs: Vec::new(),
        uncovered: old.uncovered.clone(),
        summary: Summary::default(),
        resampled_rate_hz: None,
        samples: Vec::new(),
        knots: Vec::new(),
        replan: None,
    }
}

/// The remainder's summary from its samples: its duration and lengths, its worst margins
/// and torques; the region's areas are the original's, and so are the clearances (the
/// remainder is part of the original's path: at least the original's).
fn summarise(
    old: &Plan,
    effort: &JointVector,
    samples: &[Sample],
    legs: &[LegInfo],
    lambda: f64,
    started: Instant,
) -> Summary {
    let o = &old.summary;
    let mut s = Summary {
        region_area_m2: o.region_area_m2,
        uncovered_area_m2: o.uncovered_area_m2,
        min_air_clearance_m: o.min_air_clearance_m,
        min_contact_clearance_m: o.min_contact_clearance_m,
        legs: legs.len(),
        split: o.split.clone(),
        ..Default::default()
    };
    for l in legs {
        let run = &samples[l.first_sample..l.end_sample];
        for w in run.windows(2) {
            let len =
                (Vector3::from(w[1].tool_position) - Vector3::from(w[0].tool_position)).norm();
            s.path_length_m += len;
            if w[0].contact {
                s.grinding_length_m += len;
                s.grinding_time_s += w[1].t - w[0].t;
            }
        }
    }
    crate::resample::summarise(&mut s, samples, effort, lambda);
    s.duration_s = samples.last().map_or(0.0, |l| l.t) - samples.first().map_or(0.0, |f| f.t);
    let covered = s.region_area_m2 - s.uncovered_area_m2;
    s.grinding_time_per_m2_s = if covered > 0.0 {
        s.grinding_time_s / covered
    } else {
        0.0
    };
    s.compute_time_s = started.elapsed().as_secs_f64();
    s
}

/// The transition's numbers: over the new plan's first `m + 1` samples (the current leg's
/// first points, `w`), the margins at both ends of every segment (each segment's s̈ with the
/// speed at its start and at its end: the samples show the first only), and of the stops
/// from the samples.
#[allow(clippy::too_many_arguments)]
fn transition_of(
    plan: &Plan,
    w: &LegWork,
    polygon: &zmp::SupportPolygon,
    lim: &ActuatorLimits,
    stop_distance_m: f64,
    kind: TransitionKind,
    eps: f64,
    m: usize,
) -> Transition {
    let m = m.min(w.rows.len() - 1);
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
        kind,
        relaxed_by_percent: eps,
        worst_margin_percent: worst,
        worst_stop_margin_percent: stop,
        worst_actuator_use_percent: 100.0 * actuator_use,
        transition_s: b.s - a.s,
        transition_time_s: b.t - a.t,
        samples: run.len(),
    }
}

/// Whether the state `start` lies in the first of the controllable sets `sets`.
fn admissible(start: Start, sets: &[(f64, f64)]) -> bool {
    start.x0 >= sets[0].0 && start.x0 <= sets[0].1 * (1.0 + toppra::START_TOL)
}

/// Points per task of the pool (a stop cap is a few microseconds).
const CHUNK: usize = 64;

/// Path positions closer than this (m) to a sample are that sample.
const SNAP_M: f64 = 1e-12;

/// A state on the plan: on leg `leg`, `off` past sample `k` (0: at it), speed `sd`, at `t`.
#[derive(Debug, Clone, Copy)]
struct Loc {
    leg: usize,
    k: usize,
    off: f64,
    sd: f64,
    t: f64,
}

/// One leg of the new plan: the original leg it is, its points and rows, its profile.
struct LegWork<'a> {
    /// The original plan's leg this is (a part of), or `None` for a leg a skip added.
    leg: Option<usize>,
    kind: LegKind,
    sub_path: usize,
    contact: bool,
    points: Cow<'a, [PathPoint]>,
    rows: Cow<'a, [PointRows]>,
    ds: f64,
    start: Start,
    profile: Profile,
}

fn point_of(s: &Sample, leg: usize) -> PathPoint {
    let v = |x: &plan_format::JointValues| kinematics::joint_vector(x);
    PathPoint {
        s: s.s,
        leg,
        q: v(&s.q),
        dq: v(&s.dq_ds),
        ddq: v(&s.d2q_ds2),
        tool: Vector3::from(s.tool_position),
    }
}

fn add(a: &ZmpTerms, b: &ZmpTerms) -> ZmpTerms {
    ZmpTerms {
        n: a.n + b.n,
        num_x: a.num_x + b.num_x,
        num_y: a.num_y + b.num_y,
    }
}

/// The ZMP rows of `r` recombined for critical line `lambda`.
fn relined(r: &PointRows, polygon: &zmp::SupportPolygon, lambda: f64) -> zmp::ZmpRows {
    let z = &r.zmp;
    rows_from_terms(
        [z.terms_sdd, z.terms_sd2, z.terms_const],
        z.torque,
        polygon,
        lambda,
        MIN_NORMAL_FORCE_N,
    )
}
