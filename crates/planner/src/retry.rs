//! The retries of a plan, as their own stage: the coverage path is laid out, tracked into
//! joint space with its rows and clearances, and time scaled; where a leg fails, the path is
//! changed and the attempt repeated. An air move that comes too close to a surface (or
//! collides, or cannot be tracked) is tried at the next of [`crate::path::AIR_STAGES`]
//! (retracted further, through a via posture); past the last, the sub-path it leads to is
//! left out with what was in the way. A stroke the joint path cannot follow (or whose postures
//! cannot hold the critical lines even at rest) is tried in other branches, then cut before
//! the failure; a step it cannot follow is replaced by an air move (or, failing that, cut
//! back). The region is probed once; each attempt rebuilds and retracks the path.

use std::sync::atomic::AtomicBool;

use kinematics::KinState;
use nalgebra::Vector3;

use crate::band::BandRows;
use crate::branches::{BranchSearch, FailedPass};
use crate::error::PlanError;
use crate::footprint::account_footprint;
use crate::joint_path::JointPathError;
use crate::model::Model;
use crate::path::build::build_path;
use crate::path::{
    AirMoves, CoveragePath, Leg, LegKind, PassCut, PathError, ProbedRegion, Uncovered,
};
use crate::pipeline::{track_and_build, LegsToTrack, Tracked};
use crate::problem::Problem;
use crate::scenario::Mode;
use crate::timing::{time_scale, TimeProfile};
use plan_format::Exclusion;

/// What the retries have changed so far: the air moves, cuts and splits of the path, and the
/// branches tried per pass.
#[derive(Default)]
struct Retries {
    air: AirMoves,
    branches: BranchSearch,
}

/// Why an attempt failed, and what the next one changes.
enum Retry {
    /// The air move to the sub-path starting at this pass goes to its next stage (why not).
    Escalate(usize, String),
    /// The pass is entered by an air move instead of its step.
    Split(usize),
    /// A pass leg failed: another branch, or a cut.
    GiveUp(Failure),
    /// No retry helps.
    Fatal(PlanError),
}

/// The coverage path over `probed`, tracked with its rows and clearances and time scaled:
/// attempts until one succeeds (each retry changes the path, see the module's doc).
pub fn track_and_time(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    probed: &ProbedRegion,
    cancel: &AtomicBool,
) -> Result<(CoveragePath, Tracked, TimeProfile), PlanError> {
    retry_until(model, problem, probed, |air| {
        let (cov, tracked) = attempt(model, problem, ws, probed, air, cancel)?;
        match time_scale(model, problem, ws, &cov, &tracked, cancel) {
            Ok(profile) => Ok((cov, tracked, profile)),
            Err(e) => Err(timing_failure(&cov, &tracked, air, e)),
        }
    })
}

/// [`track_and_time`] without the time scaling: the path tracked with its rows and
/// clearances, after the retries tracking needs.
pub fn track_with_safe_air_moves(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    probed: &ProbedRegion,
    cancel: &AtomicBool,
) -> Result<(CoveragePath, Tracked), PlanError> {
    retry_until(model, problem, probed, |air| {
        attempt(model, problem, ws, probed, air, cancel)
    })
}

/// Runs `attempt` with the path's retries so far until it succeeds or fails for good.
fn retry_until<T>(
    model: &Model,
    problem: &Problem,
    probed: &ProbedRegion,
    mut attempt: impl FnMut(&AirMoves) -> Result<T, Retry>,
) -> Result<T, PlanError> {
    let mut retries = Retries::default();
    loop {
        match attempt(&retries.air) {
            Ok(done) => return Ok(done),
            Err(Retry::Escalate(first_pass, why)) => escalate(&mut retries.air, first_pass, why),
            Err(Retry::Split(pass)) => retries.air.splits.push(pass),
            Err(Retry::GiveUp(failure)) => {
                give_up_part(model, problem, probed, &mut retries, &failure)
            }
            Err(Retry::Fatal(e)) => return Err(e),
        }
    }
}

/// One attempt: the path with the air moves and cuts of `air`, tracked with its rows and
/// clearances (and a band's corner rows); the left-out entries what the disc's footprint
/// misses.
fn attempt(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    probed: &ProbedRegion,
    air: &AirMoves,
    cancel: &AtomicBool,
) -> Result<(CoveragePath, Tracked), Retry> {
    let cov = match build_path(model, problem, ws, probed, air) {
        Err(PathError::NoTransfer { first_pass, at }) => {
            let why = format!("no collision-free posture in the air at {at:.3?}");
            return Err(Retry::Escalate(first_pass, why));
        }
        other => other.map_err(|e| Retry::Fatal(e.into()))?,
    };
    let lambda = problem.limits.critical_percent;
    let guard = if problem.mode == Mode::Optimal {
        crate::point_rows::GUARD_BAND_PERCENT
    } else {
        0.0
    };
    let line = zmp::guarded_line(lambda, guard);
    let to_track = LegsToTrack {
        legs: &cov.legs,
        start_q: &cov.start_q,
        reference: &cov.reference_q,
        lambda: line,
    };
    match track_and_build(model, problem, ws, to_track, cancel) {
        Ok(mut tracked) => {
            let mut cov = cov;
            account_footprint(problem, probed, &mut cov);
            if let Some(band) = &problem.band {
                let (path, rows) = (&tracked.path, &tracked.rows);
                tracked.band = Some(BandRows::build(
                    model, problem, band, path, &cov.legs, rows, line,
                ));
            }
            Ok((cov, tracked))
        }
        Err((_, JointPathError::Cancelled)) => Err(Retry::Fatal(PlanError::Cancelled)),
        Err((leg, error)) => Err(tracking_failure(&cov, air, leg, error)),
    }
}

/// The retry after tracking failed on `leg` with `error`.
fn tracking_failure(
    cov: &CoveragePath,
    air: &AirMoves,
    leg: usize,
    error: JointPathError,
) -> Retry {
    let l = &cov.legs[leg];
    let first_pass = cov.first_pass[l.sub_path];
    match (l.kind, l.pass) {
        (LegKind::Air | LegKind::Transfer, _) => Retry::Escalate(first_pass, error.to_string()),
        // A step that fails crosses ground between two passes the joint path cannot
        // follow: reach the next pass by an air move instead.
        (LegKind::Step, Some(pass))
            if !air.splits.contains(&pass) && !air.unsplittable.contains(&pass) =>
        {
            Retry::Split(pass)
        }
        // A stroke the arm cannot follow is tried in other branches, then cut where it
        // failed; a step no air move can replace cuts back the pass it enters, from that
        // end.
        (LegKind::Stroke | LegKind::Step, Some(_)) if air.cuts.len() < MAX_PASS_CUTS => {
            Retry::GiveUp(Failure::of(cov, leg, &error))
        }
        _ => Retry::Fatal(error.into()),
    }
}

/// The retry after the time scaling failed with `error`: a stroke whose tracked postures
/// cannot hold the critical lines (or the stop) even at rest is cut there, like one the arm
/// cannot follow.
fn timing_failure(
    cov: &CoveragePath,
    tracked: &Tracked,
    air: &AirMoves,
    error: PlanError,
) -> Retry {
    match error {
        PlanError::Infeasible { leg, source, .. }
            if cov.legs[leg].kind == LegKind::Stroke
                && cov.legs[leg].pass.is_some()
                && air.cuts.len() < MAX_PASS_CUTS =>
        {
            let point = &tracked.path.points[tracked.path.leg_ranges[leg].start + source.index];
            let detail = format!("leg {leg} ({:?}): {source}", cov.legs[leg].kind);
            let reason = Exclusion::UnstableWhileGrinding;
            Retry::GiveUp(Failure::on(
                cov,
                leg,
                Some(point.tool.into()),
                reason,
                detail,
            ))
        }
        e => Retry::Fatal(e),
    }
}

/// Most passes cut (or cut again) in one plan before its tracking failure is returned.
const MAX_PASS_CUTS: usize = 64;
/// How much of a pass a cut gives up beyond where the joint path failed (m): the cause
/// (a singularity, a joint limit) builds up before the point where tracking gives up.
const CUT_MARGIN_M: f64 = 2.0 * crate::path::PROBE_SPACING_M;

/// Why and where a pass leg failed, with what of the path a cut and the branch search need.
struct Failure {
    /// The leg that failed.
    leg: Leg,
    /// The pass it belongs to ([`failed_pass`]).
    pass: usize,
    /// True when that pass starts its own sub-path (entered by an air move).
    entered_from_air: bool,
    /// The posture the tracker was pulled towards on the leg.
    reference: kinematics::JointVector,
    tool: Option<[f64; 3]>,
    reason: Exclusion,
    detail: String,
}

impl Failure {
    /// The failure of leg `leg` of `cov` at `tool` (if known).
    fn on(
        cov: &CoveragePath,
        leg: usize,
        tool: Option<[f64; 3]>,
        reason: Exclusion,
        detail: String,
    ) -> Self {
        let l = cov.legs[leg];
        let pass = failed_pass(cov, leg, tool);
        Failure {
            leg: l,
            pass,
            entered_from_air: cov.first_pass[l.sub_path] == pass,
            reference: l.reference.unwrap_or(cov.reference_q),
            tool,
            reason,
            detail,
        }
    }

    fn of(cov: &CoveragePath, leg: usize, error: &JointPathError) -> Self {
        Failure::on(cov, leg, error.tool(), error.exclusion(), error.to_string())
    }
}

/// After `failure`: the pass's next branch to try, or, with none left (or none to try: a
/// pass no air move reaches), the cut of its best branch.
fn give_up_part(
    model: &Model,
    problem: &Problem,
    probed: &ProbedRegion,
    retries: &mut Retries,
    failure: &Failure,
) {
    let air = &mut retries.air;
    let pass = failure.pass;
    let cut = cut_pass(problem, probed, air, failure);
    if air.unsplittable.contains(&pass) {
        air.cuts.push(cut);
        return;
    }
    let failed = FailedPass {
        pass,
        at_uv: failure
            .tool
            .map(|p| problem.site.surface.coordinates(&Vector3::from(p))),
        reference: failure.reference,
        entered_from_air: failure.entered_from_air,
    };
    if let Some(cut) = retries
        .branches
        .next(model, problem, probed, air, &failed, cut)
    {
        air.cuts.push(cut);
    }
}

/// The pass a failure on leg `leg` at `tool` belongs to: a stroke's own; for a step, the
/// pass it enters, or the one it leaves where it failed nearer that end (cutting the entered
/// pass would not move the step away from the trouble).
fn failed_pass(cov: &CoveragePath, leg: usize, tool: Option<[f64; 3]>) -> usize {
    let l = &cov.legs[leg];
    let entered = l.pass.unwrap_or(0);
    let (Some(tool), LegKind::Step) = (tool, l.kind) else {
        return entered;
    };
    let at = Vector3::from(tool);
    let left = cov.legs[..leg]
        .iter()
        .rev()
        .take_while(|p| p.sub_path == l.sub_path)
        .find(|p| p.kind == LegKind::Stroke)
        .and_then(|p| p.pass);
    match left {
        Some(k) if (at - l.start).norm() < (at - l.end).norm() => k,
        _ => entered,
    }
}

/// The cut of `pass` after tracking failed on `leg` (a stroke along it, or a step onto or off it)
/// with `error`: the part of the pass already tracked, up to [`CUT_MARGIN_M`] before the
/// failure; where it failed right where it entered the pass, the part beyond the failure.
/// Each further cut of the same pass gives up twice as much, so a pass whose start cannot be
/// entered is settled in a few tries.
fn cut_pass(problem: &Problem, probed: &ProbedRegion, air: &AirMoves, error: &Failure) -> PassCut {
    let (leg, pass) = (&error.leg, error.pass);
    let (c, probed_interval) = probed.pass(pass);
    let earlier = air.cuts.iter().filter(|cut| cut.pass == pass);
    let interval = earlier
        .clone()
        .next_back()
        .map_or(probed_interval, |cut| cut.keep);
    let margin = CUT_MARGIN_M * 2f64.powi(earlier.count().min(20) as i32);
    let (a0, a1) = interval.unwrap_or((0.0, 0.0));
    let coord = |p: &Vector3<f64>| probed.stroke_coordinate(&problem.site.surface.coordinates(p));
    let (from, to) = (coord(&leg.start), coord(&leg.end));
    let at = error.tool.map_or(from, |tool| coord(&Vector3::from(tool)));
    let forward = leg.kind == LegKind::Step || to >= from;
    let entered = leg.kind == LegKind::Stroke && (at - from).abs() > crate::path::PROBE_SPACING_M;
    // Keep below the failure when the stroke came up to it, or when a step entered the pass
    // at its upper end (the step's stroke coordinate is `at` then).
    let keep_below = if leg.kind == LegKind::Step {
        (at - a0).abs() > (at - a1).abs()
    } else {
        forward == entered
    };
    let (keep, lost) = if keep_below {
        let top = (at - margin).min(a1);
        ((a0, top), (top.max(a0), a1))
    } else {
        let bottom = (at + margin).max(a0);
        ((bottom, a1), (a0, bottom.min(a1)))
    };
    let keep = (keep.1 - keep.0 >= crate::path::PROBE_SPACING_M).then_some(keep);
    let lost = if keep.is_some() { lost } else { (a0, a1) };
    PassCut {
        pass,
        keep,
        lost: Uncovered {
            pass,
            from_uv: probed.uv(c, lost.0).into(),
            to_uv: probed.uv(c, lost.1).into(),
            area_m2: (lost.1 - lost.0).abs() * probed.band(pass),
            reason: error.reason,
            detail: Some(error.detail.clone()),
            polygon_uv: Vec::new(),
        },
    }
}

/// The next stage of the air move to the sub-path starting at pass `g`, or, past the last,
/// that sub-path left out with `why`.
/// A sub-path that only a split made is not dropped: the split is undone, and the step it
/// replaced is cut back instead (the next failure of that step does it).
fn escalate(air: &mut AirMoves, g: usize, why: String) {
    let next = air.stage_of(g) + 1;
    if next < crate::path::AIR_STAGES.len() {
        air.stage.push((g, next));
    } else if air.branch_of(g).is_some() {
        // No air move reaches the branch tried for it: back to the path's (the next failure
        // there tries the next branch).
        air.branches.retain(|(k, _)| *k != g);
        air.stage.retain(|(k, _)| *k != g);
    } else if let Some(i) = air.splits.iter().position(|&p| p == g) {
        air.splits.remove(i);
        air.unsplittable.push(g);
        air.stage.retain(|(k, _)| *k != g);
    } else {
        air.dropped.push((g, why));
    }
}
