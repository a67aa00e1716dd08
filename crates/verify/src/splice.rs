//! A replanned remainder checked as the continuation of the plan it replaces, as one motion:
//! the old plan up to the switch, the new one after. The old part is the old plan's (verify
//! it on its own); here: continuity of t, s, ṡ and q at the switch (for a resume: the old
//! state when the stop was pressed, the planned stop from it, and rest where it ends), the
//! same joint path as the old plan's under every new sample, and every check of [`verify`]
//! on the new part, whose first sample may be moving.

use kinematics::joint_vector;
use plan_format::interp::{advance, between_samples};
use plan_format::plan::Plan;

use crate::{load, stop_query, verify_loaded, VerifyError, VerifyReport, REL_TOL};

/// Continuity at the switch and path identity, besides the new part's own report.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SpliceReport {
    /// The new plan's first instant, and the old leg it continues.
    pub switch_t: f64,
    pub first_leg: usize,
    /// Differences at the switch between the new plan's first sample and the old motion's
    /// state there (t for a resume: against the planned stop's end).
    pub gap_t: f64,
    pub gap_s: f64,
    pub gap_sd: f64,
    /// Largest |Δq| (rad or m).
    pub gap_q: f64,
    /// For a resume: the worst margin (%) of the planned stop that preceded the new plan.
    pub resume_stop_margin: Option<f64>,
    /// Largest joint distance of a new sample from the old joint path at the same s.
    pub max_path_deviation: f64,
    /// What is wrong with the splice itself (empty: nothing).
    pub problems: Vec<String>,
    pub report: VerifyReport,
}

impl SpliceReport {
    pub fn ok(&self) -> bool {
        self.problems.is_empty() && self.report.ok()
    }
}

/// Joint-space tolerance of the path identity and continuity (interpolation of stored values).
const PATH_TOL: f64 = 1e-9;

/// The old plan's joints on leg `leg` at path position `s`.
fn old_at(old: &Plan, leg: usize, s: f64) -> Option<kinematics::JointVector> {
    let l = old.legs.get(leg)?;
    let run = old.samples.get(l.first_sample..l.end_sample)?;
    let k = run
        .partition_point(|p| p.s <= s)
        .saturating_sub(1)
        .min(run.len() - 1);
    let (a, b) = (&run[k], &run[(k + 1).min(run.len() - 1)]);
    Some(between_samples(a, b, s - a.s).0)
}

/// Checks `new`, a replanned remainder (its `replan` field says where it joins), as the
/// continuation of `old`.
pub fn verify_splice(old: &Plan, new: &Plan) -> Result<SpliceReport, VerifyError> {
    let mut c = load(new)?;
    let info = new.replan.as_ref().ok_or_else(|| {
        VerifyError::Mismatch("the new plan is not a replan (no `replan` field)".into())
    })?;
    let first = new
        .samples
        .first()
        .ok_or_else(|| VerifyError::Mismatch("the new plan has no samples".into()))?;
    let mut problems = Vec::new();
    if old.resampled_rate_hz.is_some() {
        return Err(VerifyError::Mismatch(
            "the old plan is resampled; splice its planner samples".into(),
        ));
    }
    // The legs must be the old plan's from `first_leg` on.
    let remaining = old.legs.len().saturating_sub(info.first_leg);
    // All of them, or the first ones (a replan of the current leg alone).
    if new.legs.len() > remaining
        || new
            .legs
            .iter()
            .zip(&old.legs[info.first_leg.min(old.legs.len())..])
            .any(|(a, b)| a.kind != b.kind || a.sub_path != b.sub_path)
    {
        problems.push(format!(
            "the new plan's {} legs are not the old plan's legs from {} on ({remaining} of them)",
            new.legs.len(),
            info.first_leg
        ));
    }
    // The old motion's state at the press (resume) or the switch.
    let t_old = info.at_t;
    let i = old
        .samples
        .partition_point(|p| p.t <= t_old)
        .saturating_sub(1);
    let a = &old.samples[i];
    let (off, sd_old) = match old.samples.get(i + 1) {
        Some(b) if b.leg == a.leg => {
            let (off, sd) = advance(a.sd, a.sdd, t_old - a.t);
            (off.min(b.s - a.s), sd)
        }
        _ => (0.0, a.sd),
    };
    let s_old = a.s + off;
    let (mut want_t, mut want_s, mut want_sd) = (t_old, s_old, sd_old);
    let mut resume_stop_margin = None;
    if info.resume {
        let mut vc = load(old)?;
        let stop = stop_query(&mut vc, old, a.leg, s_old, sd_old).map_err(VerifyError::Mismatch)?;
        resume_stop_margin = stop.margins.min().is_finite().then(|| stop.margins.min());
        if stop.margins.min() < old.limits.critical_percent - crate::MARGIN_TOL {
            problems.push(format!(
                "the planned stop before the resume reaches margin {:.3} % (λ_DC {} %)",
                stop.margins.min(),
                old.limits.critical_percent
            ));
        }
        (want_t, want_s, want_sd) = (t_old + stop.duration_s, stop.end_s, 0.0);
    }
    let gap_t = (first.t - want_t).abs();
    let gap_s = (first.s - want_s).abs();
    let gap_sd = (first.sd - want_sd).abs();
    let scale = 1.0 + want_t.abs();
    if gap_t > 1e-9 * scale
        || gap_s > 1e-9 * (1.0 + want_s.abs())
        || gap_sd > 1e-9 + REL_TOL * want_sd
    {
        problems.push(format!(
            "discontinuity at the switch: Δt {gap_t:.3e} s, Δs {gap_s:.3e} m, Δṡ {gap_sd:.3e} m/s"
        ));
    }
    // The same joint path under every new sample (its first one included: continuity of q).
    let mut max_dev: f64 = 0.0;
    let mut gap_q = f64::NAN;
    for (j, p) in new.samples.iter().enumerate() {
        let Some(q) = old_at(old, info.first_leg + p.leg, p.s) else {
            problems.push(format!(
                "new sample {j} is on leg {} with no old leg under it",
                p.leg
            ));
            break;
        };
        let dev = (joint_vector(&p.q) - q).amax();
        if j == 0 {
            gap_q = dev;
        }
        max_dev = max_dev.max(dev);
    }
    if max_dev.is_nan() || max_dev > PATH_TOL {
        problems.push(format!(
            "the new plan leaves the old joint path by {max_dev:.3e}"
        ));
    }
    c.moving_start = first.sd > 0.0;
    let report = verify_loaded(c, new)?;
    Ok(SpliceReport {
        switch_t: first.t,
        first_leg: info.first_leg,
        gap_t,
        gap_s,
        gap_sd,
        gap_q,
        resume_stop_margin,
        max_path_deviation: max_dev,
        problems,
        report,
    })
}
