//! The retries of a plan, as their own stage: the coverage path is laid out, tracked into
//! joint space with its rows and clearances, and time scaled; where a leg fails, the path is
//! changed and the attempt repeated. An air move that comes too close to a surface (or
//! collides, or cannot be tracked) is tried at the next of `path::AIR_STAGES`
//! (retracted further, through a via posture); past the last, the sub-path it leads to is
//! left out with what was in the way. A stroke the joint path cannot follow (or whose postures
//! cannot hold the critical lines even at rest) is tried in other branches, then cut before
//! the failure; a step it cannot follow is replaced by an air move (or, failing that, cut
//! back). The region is probed once; each attempt rebuilds and retracks the path.

use std::sync::atomic::AtomicBool;

use kinematics::KinState;
use nalgebra::Vector3;

use crate::band::BandRows;
use crate::branches::{BranchSearch, Failure};
use crate::error::PlanError;
use crate::footprint::account_footprint;
use crate::joint_path::{JointPathError, LegsToTrack};
use crate::model::Model;
use crate::path::{AirMoves, CoveragePath, Leg, LegKind, PathError, ProbedRegion};
use crate::path_layout::build_path;
use crate::pipeline::{track_and_build_cached, TrackCache, Tracked};
use crate::problem::Problem;
use crate::settings::Mode;
use crate::timing::{time_scale, TimeProfile};
use plan_format::Exclusion;

/// Why an attempt failed, and what the next one changes.
enum Retry {
    /// The air move to the sub-path starting at this pass goes to its next stage (why not).
    Escalate(usize, String),
    /// The pass is entered by an air move instead of its step.
    Split(usize),
    /// The pass is entered straight across instead of by its diagonal step.
    Retrace(usize),
    /// A pass leg failed: another branch, or a cut (boxed: the other variants are small).
    GiveUp(Box<Failure>),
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
    let (mut air, mut branches) = (AirMoves::default(), BranchSearch::default());
    // What one attempt tracked, for the next (whose path is the same up to its change).
    let mut cache = TrackCache::default();
    loop {
        let outcome = attempt(model, problem, ws, probed, &air, cancel, &mut cache).and_then(
            |(cov, tracked)| match time_scale(model, problem, ws, &cov, &tracked, cancel) {
                Ok(profile) => Ok((cov, tracked, profile)),
                Err(e) => Err(timing_failure(&cov, &tracked, &air, e)),
            },
        );
        match outcome {
            Ok(done) => return Ok(done),
            Err(Retry::Escalate(first_pass, why)) => air.escalate(first_pass, why),
            Err(Retry::Split(pass)) => air.splits.push(pass),
            Err(Retry::Retrace(pass)) => air.retraces.push(pass),
            Err(Retry::GiveUp(failure)) => {
                branches.give_up(model, problem, probed, &mut air, &failure)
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
    cache: &mut TrackCache,
) -> Result<(CoveragePath, Tracked), Retry> {
    let cov = match build_path(model, problem, ws, probed, air) {
        Err(PathError::NoTransfer { first_pass, at }) => {
            let why = format!("no collision-free posture in the air at {at:.3?}");
            return Err(Retry::Escalate(first_pass, why));
        }
        other => other.map_err(|e| Retry::Fatal(e.into()))?,
    };
    // With blended corners, a pass reached only through a stop in contact is entered by an
    // air move instead, unless none reaches it.
    let reversal = cov
        .contact_stops
        .iter()
        .find(|p| !air.splits.contains(p) && !air.unsplittable.contains(p));
    if let (true, Some(&pass)) = (problem.blended(), reversal) {
        return Err(Retry::Split(pass));
    }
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
        ds_max: problem.limits.segment_m,
    };
    let settings = (line, crate::parallel::thread_count());
    match track_and_build_cached(model, problem, ws, to_track, settings, cancel, cache) {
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
    // On a grind leg, what failed is the piece there (a blend's is its turn's step).
    let (kind, pass) = match l.kind {
        LegKind::Grind => {
            let (piece, _) = failed_piece(cov, leg, error.tool());
            (piece.kind, piece.pass)
        }
        kind => (kind, l.pass),
    };
    match (kind, pass) {
        (LegKind::Air | LegKind::Transfer, _) => Retry::Escalate(first_pass, error.to_string()),
        // A diagonal step crosses ground no probe looked at: step straight across instead.
        (LegKind::Step, Some(pass)) if cov.diagonal_steps.contains(&pass) => Retry::Retrace(pass),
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
            Retry::GiveUp(Box::new(failure_of(cov, leg, &error)))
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
    let piece_at = |leg: usize, index: usize| {
        let point = &tracked.path.points[tracked.path.leg_ranges[leg].start + index];
        match cov.legs[leg].kind {
            LegKind::Grind => failed_piece(cov, leg, Some(point.tool.into())).0,
            _ => cov.legs[leg].clone(),
        }
    };
    let diagonal = |leg: usize, index: usize| {
        let piece = piece_at(leg, index);
        (piece.kind == LegKind::Step)
            .then_some(piece.pass)
            .flatten()
            .filter(|p| cov.diagonal_steps.contains(p))
    };
    match error {
        PlanError::Infeasible { leg, source, .. } if diagonal(leg, source.index).is_some() => {
            Retry::Retrace(diagonal(leg, source.index).unwrap_or(0))
        }
        PlanError::Infeasible { leg, source, .. }
            if cov.legs[leg].contact()
                && matches!(piece_at(leg, source.index).kind, LegKind::Step)
                && piece_at(leg, source.index).pass.is_some_and(|p| {
                    !air.splits.contains(&p) && !air.unsplittable.contains(&p)
                }) =>
        {
            // A grind leg's turn that cannot be timed: reach the next pass by air instead.
            Retry::Split(piece_at(leg, source.index).pass.unwrap_or(0))
        }
        PlanError::Infeasible { leg, source, .. }
            if piece_at(leg, source.index).kind == LegKind::Stroke
                && piece_at(leg, source.index).pass.is_some()
                && air.cuts.len() < MAX_PASS_CUTS =>
        {
            let point = &tracked.path.points[tracked.path.leg_ranges[leg].start + source.index];
            let detail = format!("leg {leg} ({:?}): {source}", cov.legs[leg].kind);
            let reason = Exclusion::UnstableWhileGrinding;
            Retry::GiveUp(Box::new(failure_on(
                cov,
                leg,
                Some(point.tool.into()),
                reason,
                detail,
            )))
        }
        e => Retry::Fatal(e),
    }
}

/// Most passes cut (or cut again) in one plan before its tracking failure is returned.
const MAX_PASS_CUTS: usize = 64;

/// The failure of leg `leg` of `cov` at `tool` (if known).
fn failure_on(
    cov: &CoveragePath,
    leg: usize,
    tool: Option<[f64; 3]>,
    reason: Exclusion,
    detail: String,
) -> Failure {
    let (l, pass) = match cov.legs[leg].kind {
        LegKind::Grind => failed_piece(cov, leg, tool),
        _ => (cov.legs[leg].clone(), failed_pass(cov, leg, tool)),
    };
    Failure {
        entered_from_air: cov.first_pass[l.sub_path] == pass,
        reference: l
            .reference
            .or(cov.legs[leg].reference)
            .unwrap_or(cov.reference_q),
        leg: l,
        pass,
        tool,
        reason,
        detail,
    }
}

/// The failure of leg `leg` of `cov` with the tracking error `error`.
fn failure_of(cov: &CoveragePath, leg: usize, error: &JointPathError) -> Failure {
    failure_on(cov, leg, error.tool(), error.exclusion(), error.to_string())
}

/// The piece of grind leg `leg` a failure at `tool` is on, as a straight leg of its own, and
/// its pass: a stroke's own; for a step or a blend (which belongs to the turn), the step's
/// as [`failed_pass`] picks it (the pass it enters, or the one it leaves nearer that end).
fn failed_piece(cov: &CoveragePath, leg: usize, tool: Option<[f64; 3]>) -> (Leg, usize) {
    let grind = &cov.legs[leg];
    let at = tool.map(Vector3::from);
    let distance = |p: &crate::path::Piece| match at {
        Some(at) => (0..=8)
            .map(|k| (p.at(p.length() * k as f64 / 8.0).0 - at).norm())
            .fold(f64::INFINITY, f64::min),
        None => 0.0,
    };
    let nearest = (0..grind.pieces.len())
        .min_by(|&a, &b| distance(&grind.pieces[a]).total_cmp(&distance(&grind.pieces[b])))
        .unwrap_or(0);
    // A blend's failure is its turn's: the step beside it.
    let k = match grind.pieces[nearest].kind {
        LegKind::Blend => [nearest + 1, nearest.wrapping_sub(1)]
            .into_iter()
            .find(|&j| grind.pieces.get(j).is_some_and(|p| p.kind == LegKind::Step))
            .unwrap_or(nearest),
        _ => nearest,
    };
    let piece = &grind.pieces[k];
    let mut l = grind
        .piece_leg(piece.s0 + 0.5 * piece.length())
        .unwrap_or_else(|| grind.clone());
    l.reference = grind.reference;
    let entered = piece.pass.unwrap_or(0);
    if piece.kind != LegKind::Step {
        return (l, entered);
    }
    let left = grind.pieces[..k]
        .iter()
        .rev()
        .find(|p| p.kind == LegKind::Stroke)
        .and_then(|p| p.pass);
    let pass = match (left, at) {
        (Some(left), Some(at)) if (at - l.start).norm() < (at - l.end).norm() => left,
        _ => entered,
    };
    (l, pass)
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
