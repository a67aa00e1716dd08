//! Joint path and rows in one overlapped pass. Tracking is serial (each sample is
//! warm-started from the one before), so it runs on the calling thread leg by leg while the
//! shared thread pool (rayon) builds the rows of, and collision-checks, the legs already
//! tracked. The result
//! is the same as [`crate::joint_path::track`] followed by [`crate::point_rows::build`]
//! and `clearance::check_leg` on every leg.

use std::sync::atomic::AtomicBool;
use std::sync::Mutex;

use kinematics::{JointVector, KinState};

use crate::clearance::{check_leg, LegCheck, LegClearance};
use crate::joint_path::{
    track_legs_after, JointPath, JointPathError, KnownLegs, LegsToTrack, PathPoint,
};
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
    let mut fresh = TrackCache::default();
    let settings = (lambda, threads);
    track_and_build_cached(model, problem, ws, to_track, settings, cancel, &mut fresh)
}

/// What an attempt tracked, for the next: a retry changes the path from some pass on, so a
/// later attempt whose first legs are the same (from the same start, pulled towards the same
/// reference, with the same segments and critical line) takes their points, rows and checks
/// from here instead of tracking them again. The result is the same bit for bit.
#[derive(Default)]
pub(crate) struct TrackCache {
    key: Option<CacheKey>,
    legs: Vec<Leg>,
    done: Vec<DoneLeg>,
}

/// What the legs tracked depend on besides the legs themselves.
#[derive(PartialEq)]
struct CacheKey {
    start_q: JointVector,
    reference: JointVector,
    ds_max: f64,
    lambda: f64,
}

/// One tracked leg with its rows and checks, and the arc length at its end.
struct DoneLeg {
    points: Vec<PathPoint>,
    ds: f64,
    s_end: f64,
    work: LegRows,
}

impl TrackCache {
    /// How many of `legs`' first legs were tracked by the last attempt, under `key`. A
    /// transfer's goal is settled onto the next leg's start, so one counts only with its
    /// successor.
    fn reusable(&self, key: &CacheKey, legs: &[Leg]) -> usize {
        if self.key.as_ref() != Some(key) {
            return 0;
        }
        let same = (self.legs.iter().zip(legs))
            .take(self.done.len())
            .take_while(|(a, b)| a == b)
            .count();
        match same.checked_sub(1) {
            Some(last) if same < legs.len() && legs[last].joint_target.is_some() => last,
            _ => same,
        }
    }
}

/// [`track_and_build_on`] with `settings` (the critical line λ in %, the threads), reusing
/// what `cache` holds of an earlier attempt and leaving this one's there.
pub(crate) fn track_and_build_cached(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    to_track: LegsToTrack,
    (lambda, threads): (f64, usize),
    cancel: &AtomicBool,
    cache: &mut TrackCache,
) -> Result<Tracked, LegFailure> {
    let legs = to_track.legs;
    let key = CacheKey {
        start_q: *to_track.start_q,
        reference: *to_track.reference,
        ds_max: to_track.ds_max,
        lambda,
    };
    let reused = cache.reusable(&key, legs);
    let mut done = std::mem::take(&mut cache.done);
    done.truncate(reused);
    let known = known_legs(&done);
    let work = LegWork::of(model, problem, legs, lambda);
    // Each tracked leg becomes a task of the shared pool (or is done here, with one thread)
    // while tracking goes on here; the scope returns once every task has finished (after a
    // tracking failure too: the legs before it are kept for the next attempt).
    let finished = Mutex::new(Vec::with_capacity(legs.len()));
    let tracked = rayon::in_place_scope(|scope| {
        let (finished, work) = (&finished, &work);
        let keep = move |leg: DoneLeg| {
            // Poisoned only by a panicking task, which the scope re-raises.
            if let Ok(mut done) = finished.lock() {
                done.push(leg);
            }
        };
        let on_leg = |first: usize, points: &[PathPoint], ds: f64, s_end: f64| {
            let points = points.to_vec();
            let task = move || {
                let work = work.leg(first, &points);
                keep(DoneLeg {
                    points,
                    ds,
                    s_end,
                    work,
                })
            };
            if threads <= 1 {
                task()
            } else {
                scope.spawn(move |_| task())
            }
        };
        track_legs_after(model, problem, ws, to_track, known, cancel, on_leg)
    });
    let mut fresh = finished
        .into_inner()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    fresh.sort_by_key(|leg| leg.work.first);
    done.extend(fresh);
    // A tracking failure first, else the first collision along the path, else the first
    // clearance shortfall.
    let tracking_failed_at = tracked.as_ref().err().map_or(legs.len(), |(leg, _)| *leg);
    let collision = || {
        (done.iter().enumerate()).find_map(|(leg, d)| d.work.collision.clone().map(|e| (leg, e)))
    };
    let shortfall = || {
        (done.iter().enumerate())
            .find_map(|(leg, d)| clearance_error(&d.work.clearance, &d.points).map(|e| (leg, e)))
    };
    let failure = match &tracked {
        Err(_) => None,
        Ok(_) => collision().or_else(shortfall),
    };
    let result = match (failure, tracked) {
        (Some(failure), _) => Err(failure),
        (None, Err(failure)) => Err(failure),
        (None, Ok(path)) => Ok(Tracked {
            rows: PathRows::from_shared(done.iter().map(|d| d.work.rows.clone()).collect()),
            clearance: done.iter().map(|d| d.work.clearance.clone()).collect(),
            path,
            band: None,
        }),
    };
    if let Ok(t) = &result {
        debug_assert_eq!(t.rows.len(), t.path.points.len());
    }
    done.truncate(tracking_failed_at);
    *cache = TrackCache {
        key: Some(key),
        legs: legs[..done.len()].to_vec(),
        done,
    };
    result
}

/// The legs of `done` as tracking's starting point.
fn known_legs(done: &[DoneLeg]) -> KnownLegs {
    let mut path = JointPath::default();
    for d in done {
        let first = path.points.len();
        path.points.extend_from_slice(&d.points);
        path.leg_ranges.push(first..path.points.len());
        path.leg_ds.push(d.ds);
    }
    let s_end = done.last().map_or(0.0, |d| d.s_end);
    KnownLegs { path, s_end }
}
