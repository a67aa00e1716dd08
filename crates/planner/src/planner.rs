//! scenario → coverage path → joint path → rows → time scaling → plan.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use kinematics::{JointVector, KinState};
use nalgebra::Vector3;
use zmp::Margins;

use crate::band::BandRows;
use crate::branches::{BranchSearch, FailedPass};
use crate::constraints::{
    estop_cap, estop_margins, stop_distance, LegConstraints, PathRows, PointRows,
    GUARD_BAND_PERCENT,
};
use crate::joint_path::{JointPath, JointPathError};
use crate::joint_values::JointValues;
use crate::model::Model;
use crate::path::{
    build_path, probe_region, AirMoves, CoveragePath, LegKind, PassCut, PathError, ProbedRegion,
    Uncovered,
};
use crate::pipeline::{track_and_build, Tracked};
use crate::plan::{
    finite_margin, LegInfo, PathInfo, Plan, PlaneInfo, ProcessInfo, RobotInfo, RoomInfo, Sample,
    Summary, SurfaceInfo, PLAN_FORMAT, PLAN_VERSION,
};
use crate::probe::Exclusion;
use crate::problem::Problem;
use crate::row_source::min_keeping_nan;
use crate::scenario::Mode;
use crate::toppra::{self, Infeasible};
use crate::trajectory::Trajectory;

/// Why no plan was produced. Ruckig-style: an explicit reason, never a plan that violates.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error(transparent)]
    Path(#[from] PathError),
    #[error(transparent)]
    JointPath(#[from] JointPathError),
    #[error("leg {leg} ({kind:?}, starting at {start:?}): {source}")]
    Infeasible {
        leg: usize,
        kind: crate::path::LegKind,
        start: [f64; 3],
        source: Infeasible,
    },
    #[error("the arm's pose at {at_m:.3} m along the path has static margin {margin:.1} % below the static limit {limit} %")]
    StaticLimit { at_m: f64, margin: f64, limit: f64 },
    #[error("internal error: the time scaling produced a non-finite {what} at sample {sample}; no plan is returned")]
    NonFinite { what: &'static str, sample: usize },
    #[error("planning was cancelled")]
    Cancelled,
    #[error("internal error: the plan does not fit the robot it was planned for: {0}")]
    Inconsistent(String),
    #[error(transparent)]
    Rows(#[from] zmp::RowCapacity),
    #[error("process: a force band is planned in the optimal mode only (appendix-a plans for one force)")]
    BandNeedsOptimal,
}

/// Plans `problem` for the robot `model` in the problem's mode: the trajectory, sharing the
/// model. The one entry of the planner; [`solve_cancellable`] beside it.
pub fn solve(model: &Model, problem: &Problem) -> Result<Trajectory, PlanError> {
    solve_cancellable(model, problem, &AtomicBool::new(false))
}

/// [`solve`], giving up with [`PlanError::Cancelled`] once `cancel` is set (checked between
/// legs while tracking and while time scaling). Reads no clock for it: the caller decides.
pub fn solve_cancellable(
    model: &Model,
    problem: &Problem,
    cancel: &AtomicBool,
) -> Result<Trajectory, PlanError> {
    let plan = plan_cancellable(model, problem, cancel)?;
    Trajectory::new(Arc::new(model.checker_model()), plan)
        .map_err(|e| PlanError::Inconsistent(e.to_string()))
}

/// The samples [`solve_cancellable`] wraps into its trajectory.
fn plan_cancellable(
    model: &Model,
    problem: &Problem,
    cancel: &AtomicBool,
) -> Result<Plan, PlanError> {
    let started = Instant::now();
    let mut ws = KinState::new(&model.robot);
    let probed = probe_region(model, problem, &mut ws);
    let mut air = AirMoves::default();
    let mut branches = BranchSearch::default();
    loop {
        let (cov, tracked) = track_region(
            model,
            problem,
            &mut ws,
            &probed,
            &mut air,
            &mut branches,
            cancel,
        )?;
        match time_scale(model, problem, &mut ws, &cov, &tracked, cancel) {
            Ok((profile_x, profile_u)) => {
                let plan = assemble(
                    model,
                    problem,
                    &cov,
                    &tracked.path,
                    &tracked.rows,
                    &tracked.clearance,
                    tracked.band.as_ref(),
                    &profile_x,
                    &profile_u,
                    started,
                );
                check_finite(&plan)?;
                return Ok(plan);
            }
            // A stroke whose tracked postures cannot hold the critical lines (or the stop)
            // even at rest is cut there, like one the arm cannot follow.
            Err(PlanError::Infeasible { leg, source, .. })
                if cov.legs[leg].kind == LegKind::Stroke
                    && cov.legs[leg].pass.is_some()
                    && air.cuts.len() < MAX_PASS_CUTS =>
            {
                let l = &cov.legs[leg];
                let point = &tracked.path.points[tracked.path.leg_ranges[leg].start + source.index];
                let failure = Failure {
                    tool: Some(point.tool.into()),
                    reason: Exclusion::UnstableWhileGrinding,
                    detail: format!("leg {leg} ({:?}): {source}", l.kind),
                };
                give_up_part(
                    model,
                    problem,
                    &probed,
                    &mut air,
                    &mut branches,
                    &cov,
                    leg,
                    &failure,
                );
            }
            Err(e) => return Err(e),
        }
    }
}

/// ṡ² at every point and s̈ on every segment of the tracked path, leg by leg, in the
/// scenario's mode (speed and emergency-stop caps, then the passes). A stage of [`solve`],
/// public for the per-stage bench.
pub fn time_scale(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    cov: &CoveragePath,
    tracked: &Tracked,
    cancel: &AtomicBool,
) -> Result<(Vec<f64>, Vec<f64>), PlanError> {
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
    Ok((profile_x, profile_u))
}

/// The coverage path tracked into joint space with rows and clearances. Where an air move
/// between sub-paths comes too close to a surface (or collides, or cannot be tracked), the
/// next of [`crate::path::AIR_STAGES`] is tried (retracted further, through a via posture);
/// past the last the sub-path it leads to is left out and reported with what was in the way.
/// Where the joint path cannot follow a stroke, the stroke is cut before the failure; where
/// it cannot follow a step, the next pass is reached by an air move (or, failing that, cut
/// back). The region is probed once; each retry rebuilds and retracks the path. The left-out
/// entries of the result are what the disc's footprint misses.
pub fn track_with_safe_air_moves(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    cancel: &AtomicBool,
) -> Result<(CoveragePath, Tracked), PlanError> {
    let probed = probe_region(model, problem, ws);
    let mut branches = BranchSearch::default();
    track_region(
        model,
        problem,
        ws,
        &probed,
        &mut AirMoves::default(),
        &mut branches,
        cancel,
    )
}

/// [`track_with_safe_air_moves`] over a probed region, starting from (and adding to) the air
/// moves and cuts of `air`.
fn track_region(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    probed: &ProbedRegion,
    air: &mut AirMoves,
    branches: &mut BranchSearch,
    cancel: &AtomicBool,
) -> Result<(CoveragePath, Tracked), PlanError> {
    let lambda = problem.limits.critical_percent;
    let guard = if problem.mode == Mode::Optimal {
        GUARD_BAND_PERCENT
    } else {
        0.0
    };
    loop {
        let cov = match build_path(model, problem, ws, probed, air) {
            Err(PathError::NoTransfer { first_pass, at }) => {
                escalate(air, first_pass, || {
                    format!("no collision-free posture in the air at {at:.3?}")
                });
                continue;
            }
            other => other?,
        };
        let (leg, error) = match track_and_build(
            model,
            problem,
            ws,
            &cov.legs,
            &cov.start_q,
            &cov.reference_q,
            zmp::guarded_line(lambda, guard),
            cancel,
        ) {
            Ok(mut tracked) => {
                let mut cov = cov;
                crate::path::account_footprint(problem, probed, &mut cov);
                if let Some(band) = &problem.band {
                    let (path, rows) = (&tracked.path, &tracked.rows);
                    let line = zmp::guarded_line(lambda, guard);
                    tracked.band = Some(BandRows::build(
                        model, problem, band, path, &cov.legs, rows, line,
                    ));
                }
                return Ok((cov, tracked));
            }
            Err((_, JointPathError::Cancelled)) => return Err(PlanError::Cancelled),
            Err(f) => f,
        };
        let l = &cov.legs[leg];
        let first_pass = cov.first_pass[l.sub_path];
        match (l.kind, l.pass) {
            (LegKind::Air | LegKind::Transfer, _) => {
                escalate(air, first_pass, || error.to_string())
            }
            // A step that fails crosses ground between two passes the joint path cannot
            // follow: reach the next pass by an air move instead.
            (LegKind::Step, Some(pass))
                if !air.splits.contains(&pass) && !air.unsplittable.contains(&pass) =>
            {
                air.splits.push(pass)
            }
            // A stroke the arm cannot follow is tried in other branches, then cut where it
            // failed; a step no air move can replace cuts back the pass it enters, from that
            // end.
            (LegKind::Stroke | LegKind::Step, Some(_)) if air.cuts.len() < MAX_PASS_CUTS => {
                give_up_part(
                    model,
                    problem,
                    probed,
                    air,
                    branches,
                    &cov,
                    leg,
                    &Failure::of(&error),
                );
            }
            _ => return Err(error.into()),
        }
    }
}

/// Most passes cut (or cut again) in one plan before its tracking failure is returned.
const MAX_PASS_CUTS: usize = 64;
/// How much of a pass a cut gives up beyond where the joint path failed (m): the cause
/// (a singularity, a joint limit) builds up before the point where tracking gives up.
const CUT_MARGIN_M: f64 = 2.0 * crate::path::PROBE_SPACING_M;

/// Why and where a leg failed, as a cut reports it.
struct Failure {
    tool: Option<[f64; 3]>,
    reason: Exclusion,
    detail: String,
}

impl Failure {
    fn of(error: &JointPathError) -> Self {
        Failure {
            tool: error.tool(),
            reason: error.exclusion(),
            detail: error.to_string(),
        }
    }
}

/// After `failure` on pass leg `leg` of `cov`: the pass's next branch to try, or, with none
/// left (or none to try: a pass no air move reaches), the cut of its best branch.
fn give_up_part(
    model: &Model,
    problem: &Problem,
    probed: &ProbedRegion,
    air: &mut AirMoves,
    branches: &mut BranchSearch,
    cov: &CoveragePath,
    leg: usize,
    failure: &Failure,
) {
    let l = &cov.legs[leg];
    let pass = failed_pass(cov, leg, failure);
    let cut = cut_pass(problem, probed, air, l, pass, failure);
    if air.unsplittable.contains(&pass) {
        air.cuts.push(cut);
        return;
    }
    let failed = FailedPass {
        pass,
        at_uv: failure
            .tool
            .map(|p| problem.site.surface.coordinates(&Vector3::from(p))),
        reference: l.reference.unwrap_or(cov.reference_q),
        entered_from_air: cov.first_pass[l.sub_path] == pass,
    };
    if let Some(cut) = branches.next(model, problem, probed, air, &failed, cut) {
        air.cuts.push(cut);
    }
}

/// The pass a failure on leg `leg` belongs to: a stroke's own; for a step, the pass it
/// enters, or the one it leaves where it failed nearer that end (cutting the entered pass
/// would not move the step away from the trouble).
fn failed_pass(cov: &CoveragePath, leg: usize, failure: &Failure) -> usize {
    let l = &cov.legs[leg];
    let entered = l.pass.unwrap_or(0);
    let (Some(tool), LegKind::Step) = (failure.tool, l.kind) else {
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
fn cut_pass(
    problem: &Problem,
    probed: &ProbedRegion,
    air: &AirMoves,
    leg: &crate::path::Leg,
    pass: usize,
    error: &Failure,
) -> PassCut {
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
fn escalate(air: &mut AirMoves, g: usize, why: impl FnOnce() -> String) {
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
        air.dropped.push((g, why()));
    }
}

/// Cap on ṡ² at every point: tool and joint speeds, and the emergency stop from it.
fn speed_caps(model: &Model, problem: &Problem, jp: &JointPath, rows: &PathRows) -> Vec<f64> {
    map_stops(model, problem, jp, rows, |leg, i, d| {
        let rows = rows.leg(leg);
        let points = &jp.points[jp.leg_ranges[leg].clone()];
        estop_cap(
            &model.polygon,
            &model.actuators,
            rows,
            points,
            i,
            d,
            rows[i].speed_cap,
        )
    })
}

/// `f(leg, point index in the leg, stop distance)` for the stop from every point, in path
/// order, in one pass over the whole path split over the cores.
fn map_stops<R: Send>(
    model: &Model,
    problem: &Problem,
    jp: &JointPath,
    rows: &PathRows,
    f: impl Fn(usize, usize, f64) -> R + Sync,
) -> Vec<R> {
    let mut at = Vec::with_capacity(jp.points.len());
    for (leg, range) in jp.leg_ranges.iter().enumerate() {
        at.extend((0..range.len()).map(|i| (leg, i)));
    }
    crate::parallel::map_chunks(
        &at,
        |chunk, _| {
            chunk
                .iter()
                .map(|&(leg, i)| {
                    let range = &jp.leg_ranges[leg];
                    let d = stop_distance(
                        problem.limits.stop_distance_m,
                        rows.leg(leg)[i].tool_dir.norm(),
                        jp.points[range.start + i].s,
                        jp.points[range.end - 1].s,
                    );
                    f(leg, i, d)
                })
                .collect::<Vec<R>>()
        },
        &model.robot,
    )
    .into_iter()
    .flatten()
    .collect()
}

/// A plan with a non-finite number is never returned (JSON cannot even hold it).
pub(crate) fn check_finite(plan: &Plan) -> Result<(), PlanError> {
    if !plan.summary.duration_s.is_finite() {
        return Err(PlanError::NonFinite {
            what: "duration",
            sample: plan.samples.len(),
        });
    }
    for (i, s) in plan.samples.iter().enumerate() {
        let scalars = [
            s.t,
            s.s,
            s.sd,
            s.sdd,
            s.normal_force,
            s.s_long,
            s.s_lat,
            s.stop_s_long,
            s.stop_s_lat,
        ];
        let vectors =
            s.q.iter()
                .chain(&s.tau)
                .chain(&s.qd)
                .chain(&s.qdd)
                .chain(&s.dq_ds)
                .chain(&s.d2q_ds2);
        if scalars.iter().chain(vectors).any(|v| !v.is_finite()) {
            return Err(PlanError::NonFinite {
                what: "value",
                sample: i,
            });
        }
    }
    Ok(())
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

/// Worst margins of the emergency stop from every point at its planned speed.
fn stop_margins(
    model: &Model,
    problem: &Problem,
    jp: &JointPath,
    rows: &PathRows,
    x: &[f64],
) -> Vec<Margins> {
    map_stops(model, problem, jp, rows, |leg, i, d| {
        let range = jp.leg_ranges[leg].clone();
        let v2 = x[range.start + i];
        estop_margins(&model.polygon, rows.leg(leg), &jp.points[range], i, d, v2)
    })
}

/// The worst of the planned motion at one corner of a band: its rows at every sample's
/// (s̈, ṡ²), and the stop from every sample.
fn corner_summary(
    model: &Model,
    problem: &Problem,
    jp: &JointPath,
    rows: &PathRows,
    x: &[f64],
    u: &[f64],
    corner: &plan_format::band::Corner,
) -> plan_format::band::CornerSummary {
    let mut worst = Margins {
        s_long: f64::INFINITY,
        s_lat: f64::INFINITY,
    };
    let (mut torque, mut normal) = (0.0f64, f64::INFINITY);
    let effort = &model.robot.effort_limit;
    for (i, r) in rows.iter().enumerate() {
        let t = r.zmp.terms_at(u[i], x[i]);
        let m = t
            .zmp()
            .map_or(Margins::LIFT_OFF, |z| model.polygon.margins(&z));
        worst = worst.worst(&m);
        normal = normal.min(t.n);
        let tau = r.zmp.torque.at(u[i], x[i]);
        for k in 0..model.robot.dof() {
            torque = torque.max(tau[k].abs() / effort[k]);
        }
    }
    let stop = stop_margins(model, problem, jp, rows, x).iter().fold(
        Margins {
            s_long: f64::INFINITY,
            s_lat: f64::INFINITY,
        },
        |w, m| w.worst(m),
    );
    plan_format::band::CornerSummary {
        corner: *corner,
        min_s_long: finite_margin(worst.s_long),
        min_s_lat: finite_margin(worst.s_lat),
        min_stop_s_long: finite_margin(stop.s_long),
        min_stop_s_lat: finite_margin(stop.s_lat),
        max_torque_ratio: torque,
        min_normal_force_n: normal,
    }
}

fn v3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The plan sample at path point `p` with rows `r` on leg `leg`, at time `t`, ṡ² = `x` and
/// s̈ = `u`, with the margins of its stop; and its own margins (not yet made finite). Takes
/// the support polygon and the number of joints, not a scenario: a replan has none.
#[allow(clippy::too_many_arguments)]
pub fn sample_with(
    polygon: &zmp::SupportPolygon,
    n: usize,
    p: &crate::joint_path::PathPoint,
    r: &crate::constraints::PointRows,
    leg: usize,
    contact: bool,
    t: f64,
    x: f64,
    u: f64,
    stop: Margins,
) -> (Sample, Margins) {
    let (sd, sdd) = (x.sqrt(), u);
    let qd = p.dq * sd;
    let qdd = p.dq * sdd + p.ddq * (sd * sd);
    let terms = r.zmp.terms_at(sdd, sd * sd);
    let zmp = terms.zmp();
    let m = zmp.map_or(Margins::LIFT_OFF, |z| polygon.margins(&z));
    let w = &r.wrench;
    let vec = |v: &JointVector| JointValues::from_vector(v, n);
    let tau = r.zmp.torque.at(sdd, sd * sd);
    let sample = Sample {
        t,
        s: p.s,
        sd,
        sdd,
        leg,
        q: vec(&p.q),
        qd: vec(&qd),
        qdd: vec(&qdd),
        dq_ds: vec(&p.dq),
        d2q_ds2: vec(&p.ddq),
        tool_position: v3(&p.tool),
        tool_velocity: v3(&(r.tool_dir * sd)),
        contact,
        force: v3(&w.force),
        torque: v3(&w.torque),
        contact_point: v3(&w.point),
        normal_force: terms.n,
        zmp: zmp.map(|z| [z.x, z.y]),
        s_long: finite_margin(m.s_long),
        s_lat: finite_margin(m.s_lat),
        stop_s_long: finite_margin(stop.s_long),
        stop_s_lat: finite_margin(stop.s_lat),
        tau: vec(&tau),
    };
    (sample, m)
}

/// The plan from the tracked path and its time scaling: samples with their states, wrench,
/// torques, margins and stop margins, the legs and the summary. A stage of [`solve`], public
/// for the per-stage bench.
#[allow(clippy::too_many_arguments)]
pub fn assemble(
    model: &Model,
    problem: &Problem,
    cov: &CoveragePath,
    jp: &JointPath,
    rows: &PathRows,
    clearance: &[crate::clearance::LegClearance],
    band: Option<&BandRows>,
    x: &[f64],
    u: &[f64],
    started: Instant,
) -> Plan {
    let robot = &model.robot;
    let lambda = problem.limits.critical_percent;
    let mut samples = Vec::with_capacity(jp.points.len());
    let mut t = 0.0;
    let stops = stop_margins(model, problem, jp, rows, x);
    let mut summary = Summary {
        min_s_long: f64::INFINITY,
        min_s_lat: f64::INFINITY,
        min_stop_s_long: f64::INFINITY,
        min_stop_s_lat: f64::INFINITY,
        ..Default::default()
    };
    for (leg, range) in jp.leg_ranges.iter().enumerate() {
        let ds = jp.leg_ds[leg];
        let contact = cov.legs[leg].contact();
        for i in range.clone() {
            if i > range.start {
                let dt = crate::interp::segment_time(ds, x[i - 1].sqrt(), x[i].sqrt());
                t += dt;
                if contact {
                    summary.grinding_time_s += dt;
                }
            }
            let (sample, m) = sample_with(
                &model.polygon,
                robot.dof(),
                &jp.points[i],
                &rows[i],
                leg,
                contact,
                t,
                x[i],
                u[i],
                stops[i],
            );
            let stop = stops[i];
            if m.min() < lambda {
                summary.samples_below_critical += 1;
            }
            if stop.min() < lambda {
                summary.stops_below_critical += 1;
            }
            summary.min_s_long = summary.min_s_long.min(m.s_long);
            summary.min_s_lat = summary.min_s_lat.min(m.s_lat);
            summary.min_stop_s_long = summary.min_stop_s_long.min(stop.s_long);
            summary.min_stop_s_lat = summary.min_stop_s_lat.min(stop.s_lat);
            summary.add_torques(&sample.tau[..], &robot.effort_limit);
            samples.push(sample);
        }
        // Tool path length from the samples (transfer legs are not straight in space).
        let len: f64 = range
            .clone()
            .skip(1)
            .map(|i| (jp.points[i].tool - jp.points[i - 1].tool).norm())
            .sum();
        summary.path_length_m += len;
        if contact {
            summary.grinding_length_m += len;
        }
    }
    summary.duration_s = t;
    summary.region_area_m2 = cov.region_area_m2;
    summary.uncovered_area_m2 = cov
        .uncovered
        .iter()
        .map(|u| u.area_m2)
        .sum::<f64>()
        .min(cov.region_area_m2);
    if summary.uncovered_area_m2 <= 0.0 {
        summary.uncovered_area_m2 = 0.0; // no -0.0 in the file
    }
    let covered = cov.region_area_m2 - summary.uncovered_area_m2;
    summary.grinding_time_per_m2_s = if covered > 0.0 {
        summary.grinding_time_s / covered
    } else {
        0.0
    };
    for v in [
        &mut summary.min_s_long,
        &mut summary.min_s_lat,
        &mut summary.min_stop_s_long,
        &mut summary.min_stop_s_lat,
    ] {
        *v = finite_margin(*v);
    }
    let finite = |v: f64| v.is_finite().then_some(v);
    summary.min_air_clearance_m = finite(
        clearance
            .iter()
            .map(|c| c.min_air_m)
            .fold(f64::INFINITY, f64::min),
    );
    summary.min_contact_clearance_m = finite(
        clearance
            .iter()
            .map(|c| c.min_contact_m)
            .fold(f64::INFINITY, f64::min),
    );
    summary.legs = cov.legs.len();
    summary.sample_count = samples.len();
    summary.split = cov.split_note.clone();
    if let Some(band) = band {
        summary.band_corners = (band.corners.iter().zip(&band.rows))
            .map(|(corner, rows)| corner_summary(model, problem, jp, rows, x, u, corner))
            .collect();
    }
    summary.compute_time_s = started.elapsed().as_secs_f64();
    Plan {
        format: PLAN_FORMAT.to_string(),
        version: PLAN_VERSION,
        robot: robot_info(model),
        scenario: problem.name.clone(),
        mode: problem.mode,
        limits: problem.limits,
        process: ProcessInfo {
            normal_force_n: problem.process.normal_force_n,
            friction_coefficient: problem.process.friction_coefficient,
            torque_nm: problem.process.torque_nm,
            spindle_sign: problem.process.spindle_sign,
            band: problem.band,
        },
        surface: SurfaceInfo {
            kind: problem.site.surface.kind,
            origin: v3(&problem.site.surface.origin),
            x_axis: v3(&problem.site.surface.x_axis),
            y_axis: v3(&problem.site.surface.y_axis),
            normal: v3(&problem.site.surface.normal),
            region: [
                problem.region.min.x,
                problem.region.min.y,
                problem.region.max.x,
                problem.region.max.y,
            ],
            region_polygon: problem.region.shape.as_ref().map(|r| r.to_info()),
        },
        room: RoomInfo {
            planes: problem
                .site
                .planes
                .iter()
                .map(|p| PlaneInfo {
                    name: p.name.clone(),
                    point: v3(&p.point),
                    normal: v3(&p.normal),
                })
                .collect(),
            work_plane: problem.site.contact_plane,
        },
        sub_paths: cov.sub_paths.clone(),
        path: PathInfo {
            stroke: problem.stroke,
            split: problem.split,
            disc_diameter_m: problem.tool.disc_diameter_m,
            disc_thickness_m: model.description.disc_thickness_m,
            overlap_m: problem.tool.overlap_m,
            overrun_m: problem.region.overrun_m,
            step_axis: match problem.stroke {
                crate::scenario::Stroke::Vertical => [1.0, 0.0],
                crate::scenario::Stroke::Horizontal => [0.0, 1.0],
            },
        },
        legs: jp
            .leg_ranges
            .iter()
            .zip(&cov.legs)
            .map(|(r, l)| {
                let own = &samples[r.clone()];
                LegInfo {
                    kind: l.kind,
                    sub_path: l.sub_path,
                    first_sample: r.start,
                    end_sample: r.end,
                    start_t: own.first().map(|s| s.t),
                    end_t: own.last().map(|s| s.t),
                }
            })
            .collect(),
        uncovered: cov.uncovered.clone(),
        summary,
        resampled_rate_hz: None,
        samples,
        knots: Vec::new(),
        replan: None,
    }
}

fn robot_info(model: &Model) -> RobotInfo {
    let r = &model.robot;
    let d = &model.description;
    let n = r.dof();
    let names: Vec<String> = r.joint_names().map(String::from).collect();
    RobotInfo {
        name: d.display_name.clone(),
        urdf: absolute(&d.urdf_path),
        sidecar: absolute(&d.path),
        joint_names: names.clone(),
        tool_frame: r.bodies[r.tool_body].name.clone(),
        support_polygon: d.support_polygon.clone(),
        locked: (0..n)
            .filter(|&i| r.is_locked(i))
            .map(|i| (names[i].clone(), r.lower[i]))
            .collect(),
        velocity_limits: r.velocity_limit.as_slice()[..n].to_vec(),
        effort_limits: finite_or_none(&r.effort_limit, n),
        accel_limits: finite_or_none(&r.accel_limit, n),
        lower_limits: d.robot.lower.as_slice()[..n].to_vec(),
        upper_limits: d.robot.upper.as_slice()[..n].to_vec(),
    }
}

/// The first `n` entries, `None` where infinite (no limit).
fn finite_or_none(v: &JointVector, n: usize) -> Vec<Option<f64>> {
    v.as_slice()[..n]
        .iter()
        .map(|&e| e.is_finite().then_some(e))
        .collect()
}

/// Absolute form of a path (so that `verify` works from any directory); as given if the
/// file system cannot resolve it.
fn absolute(p: &std::path::Path) -> String {
    std::fs::canonicalize(p)
        .unwrap_or_else(|_| p.to_path_buf())
        .display()
        .to_string()
}
