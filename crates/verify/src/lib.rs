//! Independent re-evaluation of a plan from its samples alone: the ZMP and margins by direct
//! Newton–Euler evaluation (never the planner's rows), at the samples and at interpolated
//! times between them, the emergency stop from every sample, tool and joint speeds, joint
//! limits, collisions (when the robot's sidecar loads), the time law, and the stored tool
//! positions, velocities, normal forces, margins and stop margins against recomputed ones.
//!
//! A resampled plan (`--rate`) carries the planner's samples as `knots`: they are checked
//! exactly as above, and every resampled sample is checked on their trajectory (its instant
//! on the time grid, its s, ṡ, s̈ by the time law, its joints by the interpolant, its wrench)
//! besides its own state and its own emergency stop.
//!
//! The removal map is recomputed from the contact motion alone with verify's own raster
//! ([`removal`]) and compared with the plan's `summary.removal`; a disc at rest in contact
//! is allowed only where a run of contact samples begins or ends (and, while the corner
//! tolerance is 0, where two contact legs meet).
//!
//! What a plan is checked against and how a state is evaluated ([`Model`], [`Ctx`], the
//! stop simulation [`stop_worst`] and [`stop_query`]) are the `model` crate's, shared with
//! the planner and re-exported here; the checks are verify's own.

mod checker;
mod clearance;
mod pass;
pub mod removal;
mod rest;
mod splice;

pub use model::{
    load, stop_query, stop_worst, wrench_at, Ctx, Model, ModelError, Stop, StopFrom, StopHook,
    StopWorst, STOP_POINTS,
};
pub use splice::{verify_splice, SpliceReport};

use std::collections::BTreeMap;

use model::vec3;
use zmp::Margins;

use checker::{Checker, CornerWrench};
use pass::{Passes, Source, Worst};
use plan_format::plan::{Plan, Sample};

/// Interpolated checks per segment: 4× finer means 3 extra points inside each segment.
pub(crate) const REFINE: usize = 4;
/// Numerical slack of the checks (margins in percentage points, others relative).
pub(crate) const MARGIN_TOL: f64 = 1e-6;
pub use plan_format::REL_TOL;

/// One check that failed.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Violation {
    /// The check, e.g. `zmp`, `joint-speed`, `time-law` (docs/plan-format.md §6).
    pub kind: &'static str,
    /// Index into `samples`, or into `knots` when `knot` is true.
    pub sample: usize,
    /// Whether `sample` indexes the knots.
    pub knot: bool,
    /// The instant of the failure (s): the sample's, or one between samples or on a stop.
    pub t: f64,
    /// The value found.
    pub value: f64,
    /// The limit it breaks (or the value expected).
    pub limit: f64,
    /// How far `value` may be from `limit`, where the check is a comparison within a
    /// tolerance (the removal areas, m²).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
}

/// What verify found in a plan: the counts of what it evaluated, the worst values, and the
/// violations by kind.
#[derive(Debug, Clone, serde::Serialize, Default)]
pub struct VerifyReport {
    /// Samples checked.
    pub samples: usize,
    /// Knots checked, each like a sample (the planner's samples a resampled plan keeps; 0
    /// for a plan that was not resampled).
    pub knots: usize,
    /// Interpolated instants checked between consecutive planner samples (a resampled
    /// plan's knots).
    pub interpolated_points: usize,
    /// Points evaluated along emergency stops (from every moving sample and knot).
    pub stop_points: usize,
    /// Smallest longitudinal margin at the samples (%).
    pub worst_s_long: f64,
    /// Smallest lateral margin at the samples (%).
    pub worst_s_lat: f64,
    /// Smallest longitudinal margin between samples (%); None when no segment was
    /// evaluated.
    pub worst_between_s_long: Option<f64>,
    /// Smallest lateral margin between samples (%); None likewise.
    pub worst_between_s_lat: Option<f64>,
    /// Smallest longitudinal margin along the emergency stops (%); None when no sample
    /// moves.
    pub worst_stop_s_long: Option<f64>,
    /// Smallest lateral margin along the emergency stops (%); None likewise.
    pub worst_stop_s_lat: Option<f64>,
    /// Largest tool speed at the samples (m/s).
    pub max_tool_speed_m_s: f64,
    /// Largest |q̇ₖ| / q̇ₖ,max.
    pub max_joint_speed_ratio: f64,
    /// Largest distance of the stored tool position from forward kinematics (m).
    pub max_tool_position_error_m: f64,
    /// Largest |τ_i| / effort_i at the samples.
    pub max_torque_ratio: f64,
    /// Smallest distance to a plane where the air clearance applies (m), over samples and
    /// the swept motion between them; None if the plan has no air move.
    pub min_air_clearance_m: Option<f64>,
    /// Largest difference of the stored margins from the recomputed ones (percentage points).
    pub max_reported_margin_error: f64,
    /// Violations by kind (empty: the plan passes).
    pub violation_counts: BTreeMap<String, usize>,
    /// False when the robot's sidecar (collision geometry) could not be loaded.
    pub collision_checked: bool,
    /// The first violations of each kind (at most 20 per kind).
    pub violations: Vec<Violation>,
    /// Verify's removal map against the plan's `summary.removal`; None for a plan that
    /// reports none (a replanned remainder): then nothing of the removal is checked.
    pub removal: Option<removal::RemovalCheck>,
    /// Set while the knots are checked: violations then index them.
    #[serde(skip)]
    on_knots: bool,
    /// Set on a band corner's pass.
    #[serde(skip)]
    corner_pass: bool,
    /// For a band plan (docs/robust-band.md): the same checks under each corner's wrench
    /// (the stored values, the centre's, are not compared there), in
    /// `ForceBand::corners` order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub band_corners: Vec<CornerReport>,
}

/// Verify's checks of a band plan under one corner's wrench.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CornerReport {
    /// The corner.
    pub corner: plan_format::band::Corner,
    /// The checks under its wrench.
    pub report: VerifyReport,
}

impl VerifyReport {
    /// No violation, at the plan's own values and at every corner of its band.
    pub fn ok(&self) -> bool {
        self.violation_counts.is_empty() && self.band_corners.iter().all(|c| c.report.ok())
    }
    pub(crate) fn flag(
        &mut self,
        kind: &'static str,
        sample: usize,
        t: f64,
        value: f64,
        limit: f64,
    ) {
        self.push(kind, sample, t, value, limit, None);
    }

    /// Flags a figure of the whole plan (not of a sample: sample 0, t 0) that is off the
    /// expected value by more than `tolerance`.
    pub(crate) fn flag_within(
        &mut self,
        kind: &'static str,
        value: f64,
        limit: f64,
        tolerance: f64,
    ) {
        self.push(kind, 0, 0.0, value, limit, Some(tolerance));
    }

    fn push(
        &mut self,
        kind: &'static str,
        sample: usize,
        t: f64,
        value: f64,
        limit: f64,
        tolerance: Option<f64>,
    ) {
        // The stored values are the band centre's: a corner's pass does not compare them.
        if self.corner_pass && kind.starts_with("reported-") {
            return;
        }
        let n = self.violation_counts.entry(kind.to_string()).or_insert(0);
        *n += 1;
        if *n <= 20 {
            self.violations.push(Violation {
                kind,
                sample,
                knot: self.on_knots,
                t,
                value,
                limit,
                tolerance,
            });
        }
    }
}

/// Why a plan could not be checked at all (its violations are in the report instead).
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    /// The robot files the plan names do not load.
    #[error("cannot load the plan's robot: {0}")]
    Robot(String),
    /// The plan does not fit its robot (joints, sizes, locks), or a splice's plans cannot be
    /// checked as one motion.
    #[error("the plan is inconsistent with its robot: {0}")]
    Mismatch(String),
}

/// The model's errors are verify's: the same two cases, the same messages.
impl From<ModelError> for VerifyError {
    fn from(e: ModelError) -> Self {
        match e {
            ModelError::Robot(why) => VerifyError::Robot(why),
            ModelError::Mismatch(why) => VerifyError::Mismatch(why),
        }
    }
}

/// First and last index of each leg's run of samples (by `leg`; the first run if a leg
/// appears twice).
pub(crate) fn leg_runs(samples: &[Sample]) -> BTreeMap<usize, (usize, usize)> {
    let mut runs = BTreeMap::new();
    let mut i0 = 0;
    for i in 1..=samples.len() {
        if i == samples.len() || samples[i].leg != samples[i0].leg {
            runs.entry(samples[i0].leg).or_insert((i0, i - 1));
            i0 = i;
        }
    }
    runs
}

/// Verifies `plan`; violations are listed in the report, not returned as errors.
///
/// A resampled plan is checked in two passes: its knots (the planner's samples) exactly as a
/// plan that was not resampled (time law, rest at leg ends, states between knots, stops),
/// then every sample: its own state and stop, and that it lies on the knots' trajectory.
///
/// A band plan is then checked again under every corner's wrench ([`CornerReport`]).
pub fn verify(plan: &Plan) -> Result<VerifyReport, VerifyError> {
    verify_with(&Model::load(plan)?, plan)
}

/// [`verify`] against a model already loaded (no file is read).
pub fn verify_with(model: &Model, plan: &Plan) -> Result<VerifyReport, VerifyError> {
    let mut rep = verify_loaded(Checker::new(Ctx::new(model, plan)?), plan)?;
    if let Some(band) = &plan.process.band {
        let normal = vec3(&plan.surface.normal).normalize();
        for corner in band.corners() {
            let mut c = Checker::new(Ctx::new(model, plan)?);
            c.corner = Some(CornerWrench { corner, normal });
            let report = verify_loaded(c, plan)?;
            rep.band_corners.push(CornerReport { corner, report });
        }
    }
    Ok(rep)
}

/// [`verify`] with a pass's evaluator already loaded.
fn verify_loaded(c: Checker, plan: &Plan) -> Result<VerifyReport, VerifyError> {
    let rep = VerifyReport {
        worst_s_long: f64::INFINITY,
        worst_s_lat: f64::INFINITY,
        samples: plan.samples.len(),
        collision_checked: c.ctx.collision.is_some(),
        corner_pass: c.corner.is_some(),
        ..Default::default()
    };
    let unbounded = Margins {
        s_long: f64::INFINITY,
        s_lat: f64::INFINITY,
    };
    let worst = Worst {
        between: unbounded,
        stop: unbounded,
    };
    let planes: Vec<kinematics::Plane> = plan
        .room
        .planes
        .iter()
        .map(|p| {
            kinematics::Plane::new(
                &p.name,
                vec3(&p.point),
                nalgebra::Unit::new_normalize(vec3(&p.normal)),
            )
        })
        .collect();
    let mut passes = Passes {
        c,
        plan,
        planes,
        rep,
        worst,
    };
    let (trajectory, min_air) = match plan.resampled_rate_hz {
        None => (&plan.samples, passes.check(&plan.samples, Source::Planner)),
        Some(rate) => {
            passes.rep.knots = plan.knots.len();
            passes.rep.on_knots = true;
            let a = passes.check(&plan.knots, Source::Planner);
            passes.rep.on_knots = false;
            check_sample_times(plan, rate, &mut passes.rep);
            let b = passes.check(&plan.samples, Source::Knots(&plan.knots));
            (&plan.knots, a.into_iter().chain(b).reduce(f64::min))
        }
    };
    let Passes { mut rep, worst, .. } = passes;
    check_legs(plan, trajectory, &mut rep);
    check_joins(trajectory, &mut rep);
    if plan.resampled_rate_hz.is_some() {
        check_joins(&plan.samples, &mut rep);
    }
    // Rests and removal depend on the motion alone, not on a band corner's wrench.
    if !rep.corner_pass {
        rep.on_knots = plan.resampled_rate_hz.is_some();
        rest::check_rests(plan, trajectory, &mut rep);
        rep.on_knots = false;
        rep.removal = removal::check_plan(plan, &mut rep);
    }
    rep.min_air_clearance_m = min_air;
    for v in [&mut rep.worst_s_long, &mut rep.worst_s_lat] {
        *v = plan_format::plan::finite_margin(*v);
    }
    let evaluated = |v: f64| (v < f64::INFINITY).then(|| plan_format::plan::finite_margin(v));
    rep.worst_between_s_long = evaluated(worst.between.s_long);
    rep.worst_between_s_lat = evaluated(worst.between.s_lat);
    rep.worst_stop_s_long = evaluated(worst.stop.s_long);
    rep.worst_stop_s_lat = evaluated(worst.stop.s_lat);
    Ok(rep)
}

/// Two samples at one instant (a leg junction) hold the same joint positions and speeds bit
/// for bit: a controller switching legs there must see no step, however small.
fn check_joins(samples: &[Sample], rep: &mut VerifyReport) {
    for (k, w) in samples.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        if a.t != b.t {
            continue;
        }
        let step =
            a.q.iter()
                .zip(b.q.iter())
                .chain(a.qd.iter().zip(b.qd.iter()))
                .map(|(x, y)| {
                    if x == y {
                        0.0
                    } else {
                        (x - y).abs().max(f64::MIN_POSITIVE)
                    }
                })
                .fold(0.0, f64::max);
        if step > 0.0 {
            rep.flag("join-step", k + 1, b.t, step, 0.0);
        }
    }
}

/// A resampled plan's samples are at t = k / rate, the last one at the trajectory's end
/// (the last knot), with no instant of the grid left out before it.
fn check_sample_times(plan: &Plan, rate: f64, rep: &mut VerifyReport) {
    let n = plan.samples.len();
    let Some(end) = plan.knots.last().map(|k| k.t) else {
        return;
    };
    if !(rate.is_finite() && rate > 0.0) {
        rep.flag("sample-time", 0, 0.0, rate, 0.0);
        return;
    }
    for (k, s) in plan.samples.iter().enumerate() {
        let want = if k + 1 == n { end } else { k as f64 / rate };
        if (s.t - want).abs() > 1e-9 {
            rep.flag("sample-time", k, s.t, s.t, want);
        }
    }
    // The last grid instant may lie a hair before the end, and then the end follows it.
    let complete =
        n > 0 && (n - 1) as f64 / rate >= end - 1e-9 && (n < 2 || ((n - 2) as f64 / rate) < end);
    if !complete {
        let t = plan.samples.last().map_or(0.0, |s| s.t);
        rep.flag("sample-time", n.saturating_sub(1), t, n as f64, end * rate);
    }
}

/// The legs' sample ranges partition the samples in order, and each leg's rest instants
/// are the `t` of its first and last sample of `trajectory` (the planner's samples: the
/// plan's own, or a resampled plan's knots). Plans written before the instants were added
/// have none; a resampled plan must have them.
fn check_legs(plan: &Plan, trajectory: &[Sample], rep: &mut VerifyReport) {
    let samples = &plan.samples;
    let t_at = |i: usize| samples.get(i).map_or(0.0, |s| s.t);
    let runs = leg_runs(trajectory);
    let mut next = 0;
    for (k, leg) in plan.legs.iter().enumerate() {
        let (first, end) = (leg.first_sample, leg.end_sample);
        let range_ok = first == next
            && first <= end
            && end <= samples.len()
            && samples[first..end].iter().all(|s| s.leg == k);
        if !range_ok {
            rep.flag("leg-range", first, t_at(first), k as f64, next as f64);
        }
        next = end;
        let want = runs
            .get(&k)
            .map(|&(a, e)| (trajectory[a].t, trajectory[e].t));
        let stored = match (leg.start_t, leg.end_t) {
            (Some(a), Some(b)) => Some((a, b)),
            (None, None) if plan.resampled_rate_hz.is_none() => continue,
            _ => None,
        };
        if stored.is_none() || stored != want {
            let (value, limit) = (
                stored.map_or(f64::NAN, |p| p.0),
                want.map_or(f64::NAN, |p| p.0),
            );
            rep.flag("leg-rest-instant", first, t_at(first), value, limit);
        }
    }
    if next != samples.len() {
        rep.flag(
            "leg-range",
            next,
            t_at(next),
            plan.legs.len() as f64,
            samples.len() as f64,
        );
    }
}
