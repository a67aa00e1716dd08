//! A replanned remainder checked as the continuation of the plan it replaces, as one motion:
//! the old plan up to the switch, the new one after. The old part is the old plan's (verify
//! it on its own); here: continuity of t, s, ṡ and q at the switch (for a resume: the old
//! state when the stop was pressed, the planned stop from it, and rest where it ends), the
//! same joint path as the old plan's under every new sample, and every check of [`verify`]
//! on the new part, whose first sample may be moving.

use kinematics::joint_vector;
use plan_format::interp::{advance, between_samples};
use plan_format::plan::{Plan, ReplanInfo};

use crate::checker::Checker;
use crate::{load, stop_query, verify_loaded, VerifyError, VerifyReport, REL_TOL};

/// Continuity at the switch and path identity, besides the new part's own report.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SpliceReport {
    /// The new plan's first instant (s).
    pub switch_t: f64,
    /// The old leg it continues.
    pub first_leg: usize,
    /// |Δt| at the switch between the new plan's first sample and the old motion's state
    /// there (s; for a resume: against the planned stop's end).
    pub gap_t: f64,
    /// |Δs| there (m).
    pub gap_s: f64,
    /// |Δṡ| there (m/s).
    pub gap_sd: f64,
    /// Largest |Δq| (rad or m).
    pub gap_q: f64,
    /// For a resume: the worst margin (%) of the planned stop that preceded the new plan.
    pub resume_stop_margin: Option<f64>,
    /// Largest joint distance of a new sample from the old joint path at the same s.
    pub max_path_deviation: f64,
    /// What is wrong with the splice itself (empty: nothing).
    pub problems: Vec<String>,
    /// Every check of [`crate::verify`] on the new plan.
    pub report: VerifyReport,
}

impl SpliceReport {
    /// No problem with the splice and no violation in the new plan.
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
    let mut c = Checker::new(load(new)?);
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
    let legs_of_original = old_leg_of_each(new, info);
    problems.extend(leg_map_problems(
        old,
        new,
        info.first_leg,
        &legs_of_original,
    ));
    problems.extend(slow_down_problem(old, new, info));
    let (want, resume_stop_margin) = state_at_switch(old, info, &mut problems)?;
    let gap_t = (first.t - want.t).abs();
    let gap_s = (first.s - want.s).abs();
    let gap_sd = (first.sd - want.sd).abs();
    let scale = 1.0 + want.t.abs();
    if gap_t > 1e-9 * scale
        || gap_s > 1e-9 * (1.0 + want.s.abs())
        || gap_sd > 1e-9 + REL_TOL * want.sd
    {
        problems.push(format!(
            "discontinuity at the switch: Δt {gap_t:.3e} s, Δs {gap_s:.3e} m, Δṡ {gap_sd:.3e} m/s"
        ));
    }
    let path = path_identity(old, new, info.first_leg, &legs_of_original, &mut problems);
    c.moving_start = first.sd > 0.0;
    let report = verify_loaded(c, new)?;
    Ok(SpliceReport {
        switch_t: first.t,
        first_leg: info.first_leg,
        gap_t,
        gap_s,
        gap_sd,
        gap_q: path.gap_q,
        resume_stop_margin,
        max_path_deviation: path.max_dev,
        problems,
        report,
    })
}

/// A slow-down may keep only the old plan's tool speed limit at the switch, and only on the
/// new plan's first leg (where the state brakes towards the new feed).
fn slow_down_problem(old: &Plan, new: &Plan, info: &ReplanInfo) -> Option<String> {
    let sd = info.slow_down?;
    let v_old = old.tool_speed_limit_at(info.at_t);
    if sd.tool_speed_m_s > v_old * (1.0 + REL_TOL) {
        return Some(format!(
            "replan.slow_down.tool_speed_m_s {} is above the old plan's limit {v_old} at the switch",
            sd.tool_speed_m_s
        ));
    }
    let first_leg_end = new
        .legs
        .first()
        .and_then(|l| new.samples.get(l.end_sample - 1));
    match first_leg_end {
        Some(end) if sd.until_t <= end.t => None,
        _ => Some(format!(
            "replan.slow_down.until_t {} is past the new plan's first leg",
            sd.until_t
        )),
    }
}

/// Which old leg each new leg is: the old plan's from `first_leg` on, in order, or with a
/// skip the map the plan gives (`None`: an air leg the skip added).
fn old_leg_of_each(new: &Plan, info: &ReplanInfo) -> Vec<Option<usize>> {
    if info.legs_of_original.is_empty() {
        (0..new.legs.len())
            .map(|j| Some(info.first_leg + j))
            .collect()
    } else {
        info.legs_of_original.clone()
    }
}

/// Where the new plan must start: time, path position and path speed.
struct Want {
    t: f64,
    s: f64,
    sd: f64,
}

/// The old motion's state at the switch; for a resume, the end of the planned stop from the
/// old state when the stop was pressed, with the stop's worst margin (a stop below the
/// critical line is one of the `problems`).
fn state_at_switch(
    old: &Plan,
    info: &ReplanInfo,
    problems: &mut Vec<String>,
) -> Result<(Want, Option<f64>), VerifyError> {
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
    if !info.resume {
        let want = Want {
            t: t_old,
            s: s_old,
            sd: sd_old,
        };
        return Ok((want, None));
    }
    let mut vc = load(old)?;
    let stop = stop_query(&mut vc, old, a.leg, s_old, sd_old).map_err(VerifyError::Mismatch)?;
    let margin = stop.margins.min().is_finite().then(|| stop.margins.min());
    if stop.margins.min() < old.limits.critical_percent - crate::MARGIN_TOL {
        problems.push(format!(
            "the planned stop before the resume reaches margin {:.3} % (λ_DC {} %)",
            stop.margins.min(),
            old.limits.critical_percent
        ));
    }
    let want = Want {
        t: t_old + stop.duration_s,
        s: stop.end_s,
        sd: 0.0,
    };
    Ok((want, margin))
}

/// How far the new samples are from the old joint path.
struct PathIdentity {
    /// At the new plan's first sample (NaN if it has no old path under it).
    gap_q: f64,
    /// Over every new sample with an old path under it.
    max_dev: f64,
}

/// The same joint path under every new sample (its first one included: continuity of q);
/// what does not hold goes to `problems`.
fn path_identity(
    old: &Plan,
    new: &Plan,
    first_leg: usize,
    legs_of_original: &[Option<usize>],
    problems: &mut Vec<String>,
) -> PathIdentity {
    let mut max_dev: f64 = 0.0;
    let mut gap_q = f64::NAN;
    for (j, p) in new.samples.iter().enumerate() {
        let Some(&under) = legs_of_original.get(p.leg) else {
            problems.push(format!(
                "new sample {j} is on leg {}, which the plan has not",
                p.leg
            ));
            break;
        };
        // An added air leg has no old path under it (its ends are checked with the leg
        // map), except its first sample when the plan starts with it: the state, at rest.
        let Some(under) = under.or((j == 0).then_some(first_leg)) else {
            continue;
        };
        let Some(q) = old_at(old, under, p.s) else {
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
    PathIdentity { gap_q, max_dev }
}

/// What is wrong with the map from new legs to old ones: the first new leg must continue
/// `first_leg`, the old legs must follow in order with the same kind and sub-path, legs the
/// map calls added must be air moves that join their neighbours at the same joints, and each
/// old stroke the map leaves out must be reported in the new plan as skipped.
fn leg_map_problems(
    old: &Plan,
    new: &Plan,
    first_leg: usize,
    map: &[Option<usize>],
) -> Vec<String> {
    use plan_format::LegKind;
    let mut problems = Vec::new();
    if map.len() != new.legs.len() {
        problems.push(format!(
            "the leg map has {} entries for the new plan's {} legs",
            map.len(),
            new.legs.len()
        ));
        return problems;
    }
    // The first leg continues the old one, or (from rest) is an air leg added there.
    if !matches!(map.first(), Some(&Some(l)) if l == first_leg) && map.first() != Some(&None) {
        problems.push(format!(
            "the new plan's first leg is not old leg {first_leg}"
        ));
    }
    let mut prev: Option<usize> = None;
    for (j, (m, l)) in map.iter().zip(&new.legs).enumerate() {
        match *m {
            Some(o) => {
                let matches = old
                    .legs
                    .get(o)
                    .is_some_and(|ol| ol.kind == l.kind && ol.sub_path == l.sub_path);
                // A skip may leave a grind leg for an added air move and land on it again.
                let lands_again = o == prev.unwrap_or(usize::MAX)
                    && j > 0
                    && map[j - 1].is_none()
                    && old.legs[o].kind == LegKind::Grind;
                if !matches || (prev.is_some_and(|p| o <= p) && !lands_again) {
                    problems.push(format!(
                        "new leg {j} is not old leg {o} in order (kind {:?})",
                        l.kind
                    ));
                }
                prev = Some(o);
            }
            None if !matches!(l.kind, LegKind::Air | LegKind::Transfer) => {
                problems.push(format!("new leg {j} is added but is a {:?} leg", l.kind));
            }
            None => {}
        }
    }
    // Consecutive legs meet at rest at the same joints wherever an added leg is involved.
    for j in 1..new.legs.len() {
        if map[j].is_some() && map[j - 1].is_some() {
            continue;
        }
        let (a, b) = (&new.legs[j - 1], &new.legs[j]);
        let ends = new
            .samples
            .get(a.end_sample.wrapping_sub(1))
            .zip(new.samples.get(b.first_sample));
        let joined = ends.is_some_and(|(x, y)| {
            (joint_vector(&x.q) - joint_vector(&y.q)).amax() <= PATH_TOL
                && x.sd == 0.0
                && y.sd == 0.0
        });
        if !joined {
            problems.push(format!(
                "new legs {} and {j} do not meet at rest at the same joints",
                j - 1
            ));
        }
    }
    // Old strokes the map leaves out (after the first leg) are reported as skipped, and so is
    // the rest of a stroke an added leg leaves. Where the new plan leaves an old stroke for an added leg: at the end of new leg j
    // on old leg o, or at its first sample when it starts with an added leg.
    let mut cuts: Vec<(usize, usize)> = (0..map.len().saturating_sub(1))
        .filter_map(|j| match (map[j], map[j + 1]) {
            (Some(o), None) => Some((new.legs[j].end_sample.wrapping_sub(1), o)),
            _ => None,
        })
        .collect();
    if map.first() == Some(&None) {
        cuts.push((0, first_leg));
    }
    let kept: Vec<usize> = map.iter().flatten().copied().collect();
    // Strokes of old leg `o` between path positions `a` and `b`: a stroke leg counts once, a
    // grind leg each stroke piece longer than a segment there (a landing on a grind leg is
    // at its first sample on the stroke).
    let strokes_between = |o: usize, a: f64, b: f64| -> usize {
        let ol = &old.legs[o];
        let seg = old.limits.segment_m;
        match ol.kind {
            LegKind::Stroke => 1,
            LegKind::Grind => (ol.pieces.iter())
                .filter(|p| p.kind == LegKind::Stroke && p.s_end.min(b) - p.s_start.max(a) > seg)
                .count(),
            _ => 0,
        }
    };
    let left_out: usize = (first_leg..old.legs.len())
        .filter(|o| !kept.contains(o) && !cuts.iter().any(|c| c.1 == *o))
        .map(|o| strokes_between(o, f64::NEG_INFINITY, f64::INFINITY))
        .sum();
    let tool = |p: &plan_format::plan::Sample| nalgebra::Vector3::from(p.tool_position);
    let cut_short: usize = cuts
        .iter()
        .map(|&(i, o)| {
            let (Some(at), Some(ol)) = (new.samples.get(i), old.legs.get(o)) else {
                return 0;
            };
            match ol.kind {
                LegKind::Stroke => {
                    let end = old.samples.get(ol.end_sample.wrapping_sub(1));
                    usize::from(end.is_some_and(|e| (tool(e) - tool(at)).norm() > 1e-9))
                }
                // From the cut to where a later new leg lands on it again, or to its end.
                _ => {
                    let again = (new.legs.iter().zip(map))
                        .filter(|(l, m)| **m == Some(o) && l.first_sample > i)
                        .find_map(|(l, _)| new.samples.get(l.first_sample))
                        .map_or(f64::INFINITY, |p| p.s);
                    strokes_between(o, at.s, again)
                }
            }
        })
        .sum();
    let reported = new
        .uncovered
        .iter()
        .filter(|u| u.reason == plan_format::Exclusion::Skipped)
        .count();
    let old_reported = old
        .uncovered
        .iter()
        .filter(|u| u.reason == plan_format::Exclusion::Skipped)
        .count();
    if reported < old_reported + left_out + cut_short {
        problems.push(format!(
            "{left_out} old strokes are left out and {cut_short} cut short, but {} skipped stretches are reported",
            reported.saturating_sub(old_reported)
        ));
    }
    problems
}
