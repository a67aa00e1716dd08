//! Joint path and rows in one overlapped pass. Tracking is serial (each sample is
//! warm-started from the one before), so it runs on the calling thread leg by leg while the
//! shared thread pool (rayon) builds the rows of, and collision-checks, the legs already
//! tracked. The result
//! is the same as [`crate::joint_path::track`] followed by [`crate::constraints::build`]
//! and [`crate::clearance::check_leg`] on every leg.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use kinematics::{JointVector, KinState};

use crate::clearance::{check_leg, LegClearance};
use crate::constraints::{self, point_rows, PathRows, PointRows};
use crate::joint_path::{collision_at, track_legs, JointPath, JointPathError, PathPoint};
use crate::model::Model;
use crate::path::Leg;
use crate::problem::Problem;

/// What a worker found on one leg.
struct LegRows {
    first: usize,
    rows: Vec<PointRows>,
    /// The first collision along the leg.
    collision: Option<JointPathError>,
    clearance: LegClearance,
}

/// A tracked joint path with its rows and each leg's clearance.
pub struct Tracked {
    pub path: JointPath,
    pub rows: PathRows,
    pub clearance: Vec<LegClearance>,
    /// For a force band, the rows of its corners (the planner adds them once the path is
    /// final).
    pub band: Option<crate::band::BandRows>,
}

/// Why tracking failed, and on which leg.
pub type LegFailure = (usize, JointPathError);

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
    check_leg(
        &model.robot,
        model.collision(),
        ws,
        &problem.site.planes,
        problem.site.contact_plane,
        &problem.clearance_rules(),
        kind,
        points,
    )
}

/// Tracks `legs` (as [`crate::joint_path::track`] does) and builds their rows for critical
/// line `lambda` (%). Errors as `track`: a tracking failure first, else the first collision
/// along the path, else the first clearance shortfall, each with the index of its leg;
/// [`JointPathError::Cancelled`] once `cancel` is set (checked between legs).
pub fn track_and_build(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    legs: &[Leg],
    start_q: &JointVector,
    reference: &JointVector,
    lambda: f64,
    cancel: &AtomicBool,
) -> Result<Tracked, LegFailure> {
    let threads = crate::parallel::thread_count();
    track_and_build_on(
        model, problem, ws, legs, start_q, reference, lambda, threads, cancel,
    )
}

/// [`track_and_build`]: with `threads` ≤ 1 the serial `track` then `build` on this thread,
/// otherwise overlapped on the shared pool.
#[allow(clippy::too_many_arguments)]
pub fn track_and_build_on(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    legs: &[Leg],
    start_q: &JointVector,
    reference: &JointVector,
    lambda: f64,
    threads: usize,
    cancel: &AtomicBool,
) -> Result<Tracked, LegFailure> {
    let ds_max = problem.limits.segment_m;
    if threads <= 1 {
        let path = track_legs(
            model,
            problem,
            ws,
            legs,
            start_q,
            reference,
            ds_max,
            cancel,
            |_, _| {},
        )?;
        let rows = constraints::build(model, problem, &path, legs, lambda);
        let mut clearance = Vec::with_capacity(legs.len());
        for (leg, range) in path.leg_ranges.iter().enumerate() {
            let points = &path.points[range.clone()];
            for p in points {
                kinematics::forward_kinematics(&model.robot, ws, &p.q);
                if let Some(hit) = collision_at(model, problem, ws, p) {
                    return Err((leg, hit));
                }
            }
            clearance.push(leg_clearance(model, problem, ws, &legs[leg], points));
        }
        first_clearance_failure(&path, &clearance)?;
        return Ok(Tracked {
            path,
            rows,
            clearance,
            band: None,
        });
    }
    // Each tracked leg becomes a task of the shared pool while tracking goes on here; the
    // scope returns once every task has finished.
    let finished = Mutex::new(Vec::with_capacity(legs.len()));
    let stop = AtomicBool::new(false);
    let tracked = rayon::in_place_scope(|scope| {
        let (finished, stop) = (&finished, &stop);
        let tracked = track_legs(
            model,
            problem,
            ws,
            legs,
            start_q,
            reference,
            ds_max,
            cancel,
            |first, points| {
                let points = points.to_vec();
                scope.spawn(move |_| {
                    if stop.load(Ordering::Relaxed) {
                        return;
                    }
                    let rows = leg_rows(model, problem, legs, lambda, first, &points);
                    // Poisoned only by a panicking task, which the scope re-raises.
                    if let Ok(mut done) = finished.lock() {
                        done.push(rows);
                    }
                });
            },
        );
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

/// Rows, the first collision and the clearance of one tracked leg (`first`: its first index
/// in the path).
fn leg_rows(
    model: &Model,
    problem: &Problem,
    legs: &[Leg],
    lambda: f64,
    first: usize,
    points: &[PathPoint],
) -> LegRows {
    let mut ws = KinState::new(&model.robot);
    let mut collision = None;
    let leg = &legs[points[0].leg];
    let rules = problem.clearance_rules();
    let mut clearance = crate::clearance::LegCheck::new(
        &model.robot,
        model.collision(),
        &problem.site.planes,
        problem.site.contact_plane,
        &rules,
        leg.kind,
    );
    let rows = points
        .iter()
        .map(|p| {
            let r = point_rows(model, problem, &mut ws, p, legs, lambda);
            // point_rows leaves ws at p's poses: the collision and clearance checks
            // reuse them.
            if collision.is_none() {
                collision = collision_at(model, problem, &ws, p);
            }
            clearance.visit(&ws, p);
            r
        })
        .collect();
    LegRows {
        first,
        rows,
        collision,
        clearance: clearance.finish(),
    }
}
