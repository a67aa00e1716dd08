//! Stability probes of single tool positions: the building block of direction rules and
//! stable-zone clipping.

use kinematics::{
    joint_accel_for_tool_accel, solve_ik, IkError, IkOptions, IkTask, JointVector, KinState,
    PostureObjective,
};
use nalgebra::{Vector2, Vector3};
use zmp::{evaluate, Margins, Wrench};

use crate::model::Model;
use crate::problem::Problem;

pub use plan_format::Exclusion;

/// Largest joint motion per metre of tool motion accepted on the path (rad/m or m/m). Beyond
/// it the arm is near a singularity: joint speeds would cap the tool to a crawl and the joint
/// path's curvature outgrows any practical segment length.
pub const MAX_JOINT_RATE_PER_M: f64 = 12.0;

/// What a probe found at one point.
#[derive(Debug, Clone, Copy)]
pub struct Probe {
    pub q: JointVector,
    pub static_margins: Margins,
}

/// IK iterations a probe may take.
pub const PROBE_IK_ITERATIONS: usize = 40;

/// Restarts tried before a point is declared unreachable or colliding.
pub const PROBE_RESTARTS: usize = 24;

/// Seeds tried for the reference posture.
pub const REFERENCE_SEEDS: usize = 48;

/// The posture the redundancy is pulled towards: of the collision-free IK solutions at `uv`
/// from the home posture and from spread seeds, the best-conditioned one (largest inverse
/// condition number of the 5-DoF task), so that the joint path starts far from singularities.
pub fn reference_posture(
    model: &Model,
    problem: &Problem,
    _ws: &mut KinState,
    uv: &Vector2<f64>,
) -> Option<JointVector> {
    postures_at(model, problem, uv).first().copied()
}

/// The collision-free IK solutions at `uv` from the home posture and from spread seeds
/// ([`REFERENCE_SEEDS`]), best-conditioned first (ties to the earlier seed). Several may be
/// the same posture.
pub fn postures_at(model: &Model, problem: &Problem, uv: &Vector2<f64>) -> Vec<JointVector> {
    let target = problem.site.tool_target(&problem.site.surface.point(uv));
    let scene = problem.site.collision_scene(model.collision());
    let seeds: Vec<usize> = (0..=REFERENCE_SEEDS).collect();
    // Seeds are independent: solve them on all cores, keep the best-conditioned solution
    // (ties to the earliest seed, so the result does not depend on the core count).
    let found = crate::parallel::map_chunks(
        &seeds,
        |chunk, ws| {
            chunk
                .iter()
                .filter_map(|&k| {
                    let seed = if k == 0 {
                        model.home_q()
                    } else {
                        kinematics::restart_seed(&model.robot, k)
                    };
                    let sol = solve_ik(
                        &model.robot,
                        ws,
                        &target,
                        &seed,
                        &IkOptions::default(),
                        None,
                        Some(&scene),
                    )
                    .ok()?;
                    kinematics::forward_kinematics(&model.robot, ws, &sol.q);
                    Some((
                        kinematics::manipulability_5dof(&model.robot, ws).inverse_condition,
                        k,
                        sol.q,
                    ))
                })
                .collect::<Vec<_>>()
        },
        &model.robot,
    );
    let mut found: Vec<_> = found.into_iter().flatten().collect();
    found.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    found.into_iter().map(|(_, _, q)| q).collect()
}

/// IK (warm-started from `seed`; with `fallback`, then from `reference` and restarts) and
/// static check at surface point `uv`. Minimum-norm steps from the warm seed resolve the redundancy by
/// continuity, as the joint path does.
pub fn probe_static(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    uv: &Vector2<f64>,
    seed: &JointVector,
    reference: &JointVector,
    fallback: bool,
) -> Result<Probe, Exclusion> {
    let target = problem.site.tool_target(&problem.site.surface.point(uv));
    let scene = problem.site.collision_scene(model.collision());
    // A probe 2 cm from a solved neighbour converges in a handful of iterations; one that
    // needs dozens is at a singularity or out of reach, so stop early.
    let opts = IkOptions {
        max_iterations: PROBE_IK_ITERATIONS,
        ..IkOptions::default()
    };
    let mut last = Exclusion::Unreachable;
    let attempts: &[(JointVector, usize)] = if fallback {
        &[(*seed, 0), (*reference, PROBE_RESTARTS)]
    } else {
        &[(*seed, 0)]
    };
    for &(s, restarts) in attempts {
        let task = IkTask {
            target: &target,
            objective: None,
            scene: Some(&scene),
        };
        match task.solve_with_restarts(&model.robot, ws, &s, &opts, restarts) {
            Ok(sol) => {
                let zero = JointVector::zeros();
                let m = evaluate(
                    &model.robot,
                    ws,
                    &sol.q,
                    &zero,
                    &zero,
                    &Wrench::zero(target.position),
                    &model.polygon,
                )
                .margins;
                if m.min() < problem.limits.static_percent {
                    return Err(Exclusion::StaticallyUnstable);
                }
                return Ok(Probe {
                    q: sol.q,
                    static_margins: m,
                });
            }
            Err(IkError::Collision(_)) => last = Exclusion::Colliding,
            Err(_) => {}
        }
    }
    Err(last)
}

/// Margins while grinding at `q` moving along surface direction `dir`, for tool
/// accelerations `accels` (m/s², signed along `dir`) from rest: one forward kinematics and
/// one task inverse (q̈ is linear in the tool acceleration).
fn grinding_margins_at<const N: usize>(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    q: &JointVector,
    dir: &Vector2<f64>,
    accels: &[f64; N],
) -> [Margins; N] {
    let robot = &model.robot;
    kinematics::forward_kinematics(robot, ws, q);
    kinematics::update_world_inertias(robot, ws);
    let tool = ws.tool_pose(robot).translation.vector;
    let d: Vector3<f64> = problem.site.surface.direction(dir);
    let unit_qdd = joint_accel_for_tool_accel(robot, ws, &d);
    let w = Wrench::grinding(&problem.site.surface, &problem.process, &d, tool);
    let zero = JointVector::zeros();
    accels.map(|a| {
        kinematics::motion_at_current_pose(robot, ws, &zero, &(unit_qdd * a));
        zmp::zmp_terms(robot, ws, &w)
            .zmp()
            .map_or(Margins::LIFT_OFF, |z| model.polygon.margins(&z))
    })
}

/// True when moving along `dir` at `q` keeps the ZMP inside the critical lines at rest and
/// when accelerating or braking at `accel` m/s² (the direction rule of thesis §5.7).
pub fn direction_allowed(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    q: &JointVector,
    dir: &Vector2<f64>,
    accel: f64,
) -> bool {
    let lambda = problem.limits.critical_percent;
    grinding_margins_at(model, problem, ws, q, dir, &[0.0, accel, -accel])
        .iter()
        .all(|m| m.min() >= lambda)
}

/// A collision-free posture with the tool at `point` (off the surface) and the disc axis
/// normal to the surface, in the branch of `reference`.
pub fn air_posture(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    point: &Vector3<f64>,
    reference: &JointVector,
) -> Option<JointVector> {
    let target = problem.site.tool_target(point);
    let posture = PostureObjective {
        reference: *reference,
        gain: 0.05,
    };
    let scene = problem.site.collision_scene(model.collision());
    let task = IkTask {
        target: &target,
        objective: Some(&posture),
        scene: Some(&scene),
    };
    task.solve_with_restarts(
        &model.robot,
        ws,
        reference,
        &IkOptions::default(),
        PROBE_RESTARTS,
    )
    .ok()
    .map(|s| s.q)
}
