//! Between the regions: the stowed pose clear at every base position, the base's drives
//! from position to position and the arm's moves between plans.

use kinematics::{JointVector, KinState};
use planner::{Plan, Scenario};

use crate::base::{lateral_margins, margins_along, max_accel_along, max_lateral_accel, trapezoid};
use crate::file::{err, Job, JobError, SurfaceKind};
use crate::report::{ArmMove, BaseMove, StowInfo};
use crate::scenario_gen::{scenario, Placement};

use super::layouts::Layout;
use super::regions::Planned;
use super::{job_err, Setup};

pub(super) struct Moves {
    pub stow: StowInfo,
    pub base_moves: Vec<BaseMove>,
    pub arm_moves: Vec<ArmMove>,
    /// The arm moves' plans, as `arm_moves` (none where a move could not be planned).
    pub arm_plans: Vec<Option<Plan>>,
    /// How many base positions the job stands at.
    pub positions: usize,
}

/// One scenario per base position (the slider free: the arm moves between levels), the
/// stowed pose clear at all of them, the base drives and the arm moves.
pub(super) fn plan_moves(
    setup: &Setup,
    layout: &Layout,
    planned: &Planned,
) -> Result<Moves, JobError> {
    let job = setup.job;
    let positions = layout.positions();
    let move_scenarios = position_scenarios(setup, layout, &positions)?;
    let position_of: Vec<usize> = (0..layout.pieces.len())
        .map(|k| positions.iter().rposition(|p| p.1 <= k).unwrap_or(0))
        .collect();
    let stow = crate::arm::stowed_pose(&move_scenarios).ok_or_else(|| {
        err(
            &setup.file,
            "robot",
            "no stowed pose is collision-free with the clearance kept at every base position",
        )
    })?;
    let sc_base = &move_scenarios[0];
    let stow_info = stow_info(job, sc_base, &stow);
    let base_moves = base_moves(job, sc_base, &stow.q, &positions);
    let specs = crate::arm::move_specs(&position_of, &planned.plans, &stow.q);
    let (arm_moves, arm_plans) =
        crate::arm::plan_moves(&move_scenarios, &planned.scenarios, &specs, &stow.q);
    Ok(Moves {
        stow: stow_info,
        base_moves,
        arm_moves,
        arm_plans,
        positions: positions.len(),
    })
}

/// The scenario of each base position, at the first piece planned there.
fn position_scenarios(
    setup: &Setup,
    layout: &Layout,
    positions: &[([f64; 2], usize)],
) -> Result<Vec<Scenario>, JobError> {
    let job = setup.job;
    positions
        .iter()
        .enumerate()
        .map(|(i, &(_, k))| {
            let piece = layout.pieces[k];
            let at = Placement {
                slider_m: None,
                ..layout.placement(piece.stop, piece.level)
            };
            let name = format!("{} (arm moves at base position {i})", setup.file);
            scenario(
                job,
                &setup.robot,
                &at,
                &piece.region,
                [0.0; 4],
                job.side_walls,
                &name,
            )
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| job_err(job, e))
}

fn stow_info(job: &Job, sc: &Scenario, stow: &crate::arm::Stow) -> StowInfo {
    let robot = &sc.model.description.robot;
    let mut ws = KinState::new(robot);
    let q = stow.q;
    let lambda = sc.problem.limits.critical_percent;
    let zmp_limit = max_lateral_accel(sc, robot, &mut ws, &q, 20.0, lambda);
    let drive = job.base.drive_accel_m_s2.min(zmp_limit);
    let dm = lateral_margins(sc, robot, &mut ws, &q, drive);
    let em = lateral_margins(sc, robot, &mut ws, &q, job.base.estop_decel_m_s2);
    StowInfo {
        q: q.as_slice()[..robot.dof()].to_vec(),
        method: crate::arm::STOW_METHOD,
        candidates_checked: stow.evaluated,
        start_static_margin: stow.start_margin,
        static_s_long: stow.margins.s_long,
        static_s_lat: stow.margins.s_lat,
        zmp_accel_limit_m_s2: zmp_limit,
        drive_accel_m_s2: drive,
        drive_s_long: dm.s_long,
        drive_s_lat: dm.s_lat,
        estop_decel_m_s2: job.base.estop_decel_m_s2,
        estop_s_long: em.s_long,
        estop_s_lat: em.s_lat,
        estop_ok: em.min() >= lambda,
    }
}

/// The base's drive direction in S's ground plane for a move of `d` in surface coordinates:
/// a wall's u runs along −y_S; a ceiling's u along −x_S, its v along y_S.
fn drive_direction(kind: SurfaceKind, d: [f64; 2]) -> [f64; 2] {
    let n = d[0].hypot(d[1]).max(1e-12);
    match kind {
        SurfaceKind::Wall => [0.0, -d[0] / n],
        SurfaceKind::Ceiling => [-d[0] / n, d[1] / n],
        SurfaceKind::Floor => [d[0] / n, d[1] / n],
    }
}

/// Straight drives between consecutive base `positions`, the arm stowed: each one's
/// acceleration the smaller of the base's limit and what keeps the ZMP inside the critical
/// lines along that direction; the e-stop checked along it.
fn base_moves(
    job: &Job,
    sc: &Scenario,
    stow: &JointVector,
    positions: &[([f64; 2], usize)],
) -> Vec<BaseMove> {
    let robot = &sc.model.description.robot;
    let mut ws = KinState::new(robot);
    let lambda = sc.problem.limits.critical_percent;
    positions
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0].0, w[1].0);
            let d = [b[0] - a[0], b[1] - a[1]];
            let dir = drive_direction(job.kind, d);
            let dist = d[0].hypot(d[1]);
            let limit = max_accel_along(sc, robot, &mut ws, stow, dir, 20.0, lambda);
            let accel = job.base.drive_accel_m_s2.min(limit);
            let (t, peak) = trapezoid(dist, job.base.drive_speed_m_s, accel);
            let dm = margins_along(sc, robot, &mut ws, stow, dir, accel);
            let em = margins_along(sc, robot, &mut ws, stow, dir, job.base.estop_decel_m_s2);
            BaseMove {
                after_placement: w[1].1 - 1,
                from_m: a,
                to_m: b,
                distance_m: dist,
                direction_s: dir,
                zmp_accel_limit_m_s2: limit,
                accel_m_s2: accel,
                peak_speed_m_s: peak,
                duration_s: t,
                drive_s_long: dm.s_long,
                drive_s_lat: dm.s_lat,
                estop_s_long: em.s_long,
                estop_s_lat: em.s_lat,
                estop_ok: em.min() >= lambda,
            }
        })
        .collect()
}
