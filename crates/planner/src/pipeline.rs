//! Joint path and rows in one overlapped pass. Tracking is serial (each sample is
//! warm-started from the one before), so it runs on the calling thread leg by leg while the
//! shared thread pool (rayon) builds the rows of, and collision-checks, the legs already
//! tracked. The result
//! is the same as [`crate::joint_path::track`] followed by [`crate::point_rows::build`]
//! and `clearance::check_leg` on every leg.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use kinematics::KinState;

use crate::clearance::{check_leg, LegCheck, LegClearance};
use crate::joint_path::{track_legs, JointPath, JointPathError, LegsToTrack, PathPoint};
use crate::leg_work::{LegRows, LegWork};
use crate::model::Model;
use crate::path::Leg;
use crate::point_rows::PathRows;
use crate::problem::Problem;

/// A tracked joint path with its rows and each leg's clearance.
pub struct Tracked {
    /// The joint path.
    pub path: JointPath,
    /// Every point's constraint rows.
    pub rows: PathRows,
    pub(crate) clearance: Vec<LegClearance>,
    /// For a force band, the rows of its corners (the planner adds them once the path is
    /// final).
    pub(crate) band: Option<crate::band::BandRows>,
}

/// Why tracking failed, and on which leg.
type LegFailure = (usize, JointPathError);

/// The clearance shortfall of a checked leg as an error.
fn clearance_error(c: &LegClearance, points: &[PathPoint]) -> Option<JointPathError> {
    c.shortfall.as_ref().map(|s| {
        let p = &points[s.point];
        JointPathError::Clearance {
            at_m: p.s,
            tool: p.tool.into(),
            what: s.to_string(),
        }
    })
}

/// Clearance of one leg's points.
pub(crate) fn leg_clearance(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    leg: &Leg,
    points: &[PathPoint],
) -> LegClearance {
    kind_clearance(model, problem, ws, leg.kind, points)
}

/// Clearance of the points of a leg of `kind`.
pub(crate) fn kind_clearance(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    kind: crate::path::LegKind,
    points: &[PathPoint],
) -> LegClearance {
    let rules = problem.clearance_rules();
    let (planes, work) = (&problem.site.planes, problem.site.contact_plane);
    let check = LegCheck::new(&model.robot, model.collision(), planes, work, &rules, kind);
    check_leg(check, ws, points)
}

/// Tracks the legs (as [`crate::joint_path::track`] does) and builds their rows for critical
/// line `lambda` (%). Errors as
/// `track`: a tracking failure first, else the first collision along the path, else the
/// first clearance shortfall, each with the index of its leg; [`JointPathError::Cancelled`]
/// once `cancel` is set (checked between legs).
pub fn track_and_build(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    to_track: LegsToTrack,
    lambda: f64,
    cancel: &AtomicBool,
) -> Result<Tracked, LegFailure> {
    let threads = crate::parallel::thread_count();
    track_and_build_on(model, problem, ws, to_track, lambda, threads, cancel)
}

/// [`track_and_build`]: with `threads` ≤ 1 each leg's rows and checks on this thread as soon
/// as it is tracked, otherwise overlapped on the shared pool.
pub fn track_and_build_on(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    to_track: LegsToTrack,
    lambda: f64,
    threads: usize,
    cancel: &AtomicBool,
) -> Result<Tracked, LegFailure> {
    let legs = to_track.legs;
    let work = LegWork::of(model, problem, legs, lambda);
    // Each tracked leg becomes a task of the shared pool (or is done here, with one thread)
    // while tracking goes on here; the scope returns once every task has finished.
    let finished = Mutex::new(Vec::with_capacity(legs.len()));
    let stop = AtomicBool::new(false);
    let tracked = rayon::in_place_scope(|scope| {
        let (finished, stop, work) = (&finished, &stop, &work);
        let keep = move |rows: LegRows| {
            // Poisoned only by a panicking task, which the scope re-raises.
            if let Ok(mut done) = finished.lock() {
                done.push(rows);
            }
        };
        let tracked = track_legs(model, problem, ws, to_track, cancel, |first, points| {
            let points = points.to_vec();
            let task = move || {
                if !stop.load(Ordering::Relaxed) {
                    keep(work.leg(first, &points));
                }
            };
            if threads <= 1 {
                task()
            } else {
                scope.spawn(move |_| task())
            }
        });
        if tracked.is_err() {
            stop.store(true, Ordering::Relaxed);
        }
        tracked
    });
    let mut done = finished
        .into_inner()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let path = tracked?;
    done.sort_by_key(|leg| leg.first);
    for (leg, d) in done.iter_mut().enumerate() {
        if let Some(hit) = d.collision.take() {
            return Err((leg, hit));
        }
    }
    let clearance: Vec<LegClearance> = done.iter().map(|d| d.clearance.clone()).collect();
    first_clearance_failure(&path, &clearance)?;
    let rows = PathRows::from_legs(done.into_iter().map(|leg| leg.rows).collect());
    debug_assert_eq!(rows.len(), path.points.len());
    Ok(Tracked {
        path,
        rows,
        clearance,
        band: None,
    })
}

/// The first leg whose clearance check failed, as an error.
fn first_clearance_failure(path: &JointPath, clearance: &[LegClearance]) -> Result<(), LegFailure> {
    for (leg, (c, range)) in clearance.iter().zip(&path.leg_ranges).enumerate() {
        if let Some(e) = clearance_error(c, &path.points[range.clone()]) {
            return Err((leg, e));
        }
    }
    Ok(())
}
