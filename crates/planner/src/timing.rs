//! The time scaling stage: ṡ² at every point and s̈ on every segment of the tracked path,
//! leg by leg, in the problem's mode — in the optimal mode TOPP-RA over the exact ZMP rows
//! under the speed and emergency-stop caps, in the appendix-a mode the thesis's Algorithm 2.

use std::sync::atomic::{AtomicBool, Ordering};

use kinematics::KinState;
use zmp::Margins;

use crate::error::PlanError;
use crate::estop::leg_stop_caps;
use crate::joint_path::JointPath;
use crate::leg_constraints::LegConstraints;
use crate::model::Model;
use crate::path::CoveragePath;
use crate::pipeline::Tracked;
use crate::point_rows::{PathRows, PointRows};
use crate::problem::Problem;
use crate::row_source::min_keeping_nan;
use crate::settings::Mode;
use crate::toppra;
use rayon::prelude::*;

/// The time law along the tracked path: ṡ² at every point and s̈ from it (the last point of
/// a leg repeats its last segment's).
#[derive(Debug, Clone)]
pub struct TimeProfile {
    pub(crate) x: Vec<f64>,
    pub(crate) u: Vec<f64>,
}

/// ṡ² at every point and s̈ on every segment of the tracked path, leg by leg, in the
/// problem's mode (speed and emergency-stop caps, then the passes). A stage of [`crate::solve`],
/// public for the per-stage bench.
pub fn time_scale(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    cov: &CoveragePath,
    tracked: &Tracked,
    cancel: &AtomicBool,
) -> Result<TimeProfile, PlanError> {
    let (jp, rows) = (&tracked.path, &tracked.rows);
    check_static_limit(model, problem, jp, rows)?;
    // The rows the time scaling keeps: the scenario's wrench, or every corner of its band.
    let wrenches: Vec<&PathRows> = match &tracked.band {
        Some(_) if problem.mode == Mode::AppendixA => return Err(PlanError::BandNeedsOptimal),
        Some(band) => band.rows.iter().collect(),
        None => vec![rows],
    };
    let caps = match problem.mode {
        Mode::Optimal => wrenches
            .iter()
            .map(|rows| speed_caps(model, problem, jp, rows))
            .reduce(|a, b| {
                a.iter()
                    .zip(&b)
                    .map(|(a, b)| min_keeping_nan(*a, *b))
                    .collect()
            })
            .unwrap_or_default(),
        Mode::AppendixA => Vec::new(),
    };
    let mut profile_x = vec![0.0; jp.points.len()];
    let mut profile_u = vec![0.0; jp.points.len()];
    for (leg, range) in jp.leg_ranges.iter().enumerate() {
        if cancel.load(Ordering::Relaxed) {
            return Err(PlanError::Cancelled);
        }
        let ds = jp.leg_ds[leg];
        match problem.mode {
            Mode::Optimal => {
                let caps = &caps[range.clone()];
                let corners: Vec<&[PointRows]> = wrenches.iter().map(|r| r.leg(leg)).collect();
                let a_max = problem.limits.tool_accel_m_s2;
                let limits = LegConstraints::band(&corners, caps, a_max, &model.actuators);
                let p = toppra::solve(&limits.set()?, ds, toppra::Start::rest(ds))
                    .and_then(toppra::check_crossable)
                    .map_err(|source| PlanError::Infeasible {
                        leg,
                        kind: cov.legs[leg].kind,
                        start: cov.legs[leg].start.into(),
                        source,
                    })?;
                for (k, i) in range.clone().enumerate() {
                    profile_x[i] = p.x[k];
                    profile_u[i] = if k + 1 < range.len() {
                        p.u[k]
                    } else {
                        p.u[k - 1]
                    };
                }
            }
            Mode::AppendixA => {
                let v = crate::appendix_a::solve(model, problem, ws, jp, rows, range, ds);
                for (k, i) in range.clone().enumerate() {
                    profile_x[i] = v[k] * v[k];
                    let seg = if k + 1 < range.len() { k } else { k - 1 };
                    profile_u[i] = (v[seg + 1] * v[seg + 1] - v[seg] * v[seg]) / (2.0 * ds);
                }
            }
        }
    }
    Ok(TimeProfile {
        x: profile_x,
        u: profile_u,
    })
}

/// Cap on ṡ² at every point: tool and joint speeds, and the emergency stop from it (the
/// legs on the pool, each leg's points too).
fn speed_caps(model: &Model, problem: &Problem, jp: &JointPath, rows: &PathRows) -> Vec<f64> {
    let per_leg: Vec<Vec<f64>> = (0..jp.leg_ranges.len())
        .into_par_iter()
        .map(|leg| {
            let rows = rows.leg(leg);
            let points = &jp.points[jp.leg_ranges[leg].clone()];
            let start: Vec<f64> = rows.iter().map(|r| r.speed_cap).collect();
            let d_stop = problem.limits.stop_distance_m;
            leg_stop_caps(
                &model.polygon,
                &model.actuators,
                rows,
                points,
                d_stop,
                &start,
            )
        })
        .collect();
    per_leg.concat()
}

/// Static margin without the wrench (the pose the unit rests in after any stop) against the
/// static limit, from the rows' constant terms minus the wrench's share.
fn check_static_limit(
    model: &Model,
    problem: &Problem,
    jp: &JointPath,
    rows: &PathRows,
) -> Result<(), PlanError> {
    for (p, r) in jp.points.iter().zip(rows.iter()) {
        let t = r.zmp.terms_const.sub(&zmp::wrench_terms(&r.wrench));
        let m = t
            .zmp()
            .map_or(Margins::LIFT_OFF, |z| model.polygon.margins(&z));
        if m.min() < problem.limits.static_percent {
            return Err(PlanError::StaticLimit {
                at_m: p.s,
                margin: m.min(),
                limit: problem.limits.static_percent,
            });
        }
    }
    Ok(())
}
