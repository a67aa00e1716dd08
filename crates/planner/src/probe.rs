//! Stability probes of single tool positions: the building block of direction rules and
//! stable-zone clipping.

use kinematics::{
    joint_accel_for_tool_accel, solve_ik, CollisionScene, IkError, IkOptions, IkTarget, IkTask,
    JointVector, KinState, PostureObjective,
};
use nalgebra::{Vector2, Vector3};
use zmp::{evaluate, Margins, Wrench};

use crate::estop::STOP_EXTRA_PERCENT;
use crate::model::Model;
use crate::path::{Lane, Pass, PassGeometry, Uncovered, PROBE_SPACING_M};
use crate::point_rows::{GUARD_BAND_PERCENT, STOP_TORQUE_USE};
use crate::problem::{Problem, Site};
use crate::settings::Mode;

pub use plan_format::Exclusion;

pub(crate) use crate::joint_path::MAX_JOINT_RATE_PER_M;

/// What a probe found at one point.
#[derive(Debug, Clone, Copy)]
pub struct Probe {
    /// The posture found: the joint positions with the disc at the point.
    pub q: JointVector,
}

/// IK iterations a probe may take.
const PROBE_IK_ITERATIONS: usize = 40;

/// Restarts tried before a point is declared unreachable or colliding.
const PROBE_RESTARTS: usize = 24;

/// Seeds tried for the reference posture.
const REFERENCE_SEEDS: usize = 48;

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
pub(crate) fn postures_at(model: &Model, problem: &Problem, uv: &Vector2<f64>) -> Vec<JointVector> {
    let target = tool_target(&problem.site, &problem.site.surface.point(uv));
    let scene = collision_scene(&problem.site, model);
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
        &KinState::new(&model.robot),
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
    let target = tool_target(&problem.site, &problem.site.surface.point(uv));
    let scene = collision_scene(&problem.site, model);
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
                return Ok(Probe { q: sol.q });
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
    let target = tool_target(&problem.site, point);
    let posture = PostureObjective {
        reference: *reference,
        gain: 0.05,
    };
    let scene = collision_scene(&problem.site, model);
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

/// Collision environment: the room's planes, the tool allowed to touch the worked surface.
fn collision_scene<'a>(site: &'a Site, model: &'a Model) -> CollisionScene<'a> {
    CollisionScene {
        model: model.collision(),
        planes: &site.planes,
        contact_plane: Some(site.contact_plane),
    }
}

/// IK target with the tool at `point` (S) and the disc flat on the worked surface.
fn tool_target(site: &Site, point: &Vector3<f64>) -> IkTarget {
    IkTarget {
        position: *point,
        axis: site.surface.tool_axis(),
    }
}

/// A probed pass: what of it is workable, the stretches left out, and the reference posture
/// of its branch where that is not the path's.
type ProbedLane = (Pass, Vec<Uncovered>, Option<JointVector>);

/// Every lane probed (in parallel: each is warm-started from the reference posture alone) in
/// its best branch, and that reference: the best-conditioned posture at the region's
/// `centre` (the home posture if none is found there).
pub(crate) fn probe_lanes(
    model: &Model,
    problem: &Problem,
    g: &PassGeometry,
    lanes: &[Lane],
    centre: &Vector2<f64>,
) -> (JointVector, Vec<ProbedLane>) {
    let reference = postures_at(model, problem, centre)
        .first()
        .copied()
        .unwrap_or(model.home_q());
    let ks: Vec<usize> = (0..lanes.len()).collect();
    let probed = crate::parallel::map_heavy_chunks(
        &ks,
        |chunk, ws| {
            chunk
                .iter()
                .map(|&k| probe_in_best_branch(model, problem, ws, g, k, &lanes[k], &reference))
                .collect::<Vec<_>>()
        },
        &KinState::new(&model.robot),
    );
    (reference, probed.into_iter().flatten().collect())
}

/// Pass `k` (`lane`) probed in the branch of `reference`, and where that leaves part of it
/// out, in the distinct best-conditioned branches at the middle of what is left out: the
/// branch whose workable interval is longest (its reference posture, if not `reference`).
fn probe_in_best_branch(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    g: &PassGeometry,
    k: usize,
    lane: &Lane,
    reference: &JointVector,
) -> ProbedLane {
    let (pass, gaps) = probe_pass(model, problem, ws, g, k, lane, reference);
    let length = |p: &Pass| p.interval.map_or(-1.0, |(a0, a1)| a1 - a0);
    let full = lane.range.1 - lane.range.0;
    let Some(gap) = gaps.first() else {
        return (pass, gaps, None);
    };
    if length(&pass) >= full - 1e-9 {
        return (pass, gaps, None);
    }
    let middle = (Vector2::from(gap.from_uv) + Vector2::from(gap.to_uv)) / 2.0;
    let mut best = (pass, gaps, None);
    for q in distinct_branches(model, problem, &middle, reference) {
        let (p, gaps) = probe_pass(model, problem, ws, g, k, lane, &q);
        if length(&p) > length(&best.0) + PROBE_SPACING_M {
            best = (p, gaps, Some(q));
        }
    }
    best
}

/// What holding still must satisfy at a probed point: the critical line (%) and the fraction
/// of the effort limits. In the optimal mode the emergency stop's rows apply at rest too (its
/// extra margin on the guard band, its fraction of the effort limits): a point that passes
/// the probe but not those could only be crossed at zero speed.
struct Hold {
    lam: f64,
    torque_use: f64,
}

impl Hold {
    fn of(problem: &Problem) -> Self {
        match problem.mode {
            Mode::Optimal => Hold {
                lam: problem.limits.critical_percent + GUARD_BAND_PERCENT + STOP_EXTRA_PERCENT,
                torque_use: STOP_TORQUE_USE,
            },
            Mode::AppendixA => Hold {
                lam: problem.limits.critical_percent,
                torque_use: 1.0,
            },
        }
    }
}

/// Probes pass `k` (`lane`): its longest workable interval along the stroke axis, the step
/// directions allowed all along it, and the stretches left out.
fn probe_pass(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    g: &PassGeometry,
    k: usize,
    lane: &Lane,
    reference: &JointVector,
) -> (Pass, Vec<Uncovered>) {
    let (c, (a_lo, a_hi), n_probe) = (lane.c, lane.range, lane.n_probe);
    let uv = |c: f64, a: f64| g.step_axis * c + g.stroke_axis * a;
    let a_of = |i: usize| a_lo + (a_hi - a_lo) * i as f64 / n_probe as f64;
    let hold = Hold::of(problem);
    let mut seed = *reference;
    let mut ok: Vec<Option<JointVector>> = Vec::with_capacity(n_probe + 1);
    let mut reasons = Vec::with_capacity(n_probe + 1);
    for i in 0..=n_probe {
        // Restarts only until the pass has a first workable point: after that the joint path
        // follows one branch continuously, so a point reachable only on another branch is not
        // workable for it either.
        let fallback = !ok.iter().any(|p| p.is_some());
        let res = probe_static(
            model,
            problem,
            ws,
            &uv(c, a_of(i)),
            &seed,
            reference,
            fallback,
        )
        .and_then(|p| workable(model, problem, ws, g, &hold, p));
        match res {
            Ok(p) => {
                seed = p.q;
                ok.push(Some(p.q));
                reasons.push(None);
            }
            Err(e) => {
                ok.push(None);
                reasons.push(Some(e));
            }
        }
    }
    let best = longest_run(&ok);
    let mut gaps = Vec::new();
    let mut report = |i0: usize, i1: usize| {
        // Probes i0..=i1 are outside the run.
        let reason = reasons[i0..=i1]
            .iter()
            .flatten()
            .next()
            .copied()
            .unwrap_or(Exclusion::Unreachable);
        let (a0, a1) = (a_of(i0), a_of(i1));
        let len = (a1 - a0).abs() + (a_hi - a_lo) / n_probe as f64;
        gaps.push(Uncovered {
            pass: k,
            from_uv: uv(c, a0).into(),
            to_uv: uv(c, a1).into(),
            area_m2: len.min(a_hi - a_lo + 2.0 * g.r) * lane.width,
            reason,
            detail: None,
            polygon_uv: Vec::new(),
        });
    };
    let interval = match best {
        Some((s, e)) => {
            if s > 0 {
                report(0, s - 1);
            }
            if e < ok.len() - 1 {
                report(e + 1, ok.len() - 1);
            }
            Some((a_of(s), a_of(e)))
        }
        None => {
            report(0, ok.len() - 1);
            None
        }
    };
    let (mut plus, mut minus) = (interval.is_some(), interval.is_some());
    if let Some((s, e)) = best {
        for q in ok[s..=e].iter().flatten() {
            plus &= direction_allowed(model, problem, ws, q, &g.step_axis, g.accel);
            minus &= direction_allowed(model, problem, ws, q, &(-g.step_axis), g.accel);
        }
    }
    let pass = Pass {
        c,
        range: lane.range,
        interval,
        step_plus: plus,
        step_minus: minus,
    };
    (pass, gaps)
}

/// The first and last index of the longest run of workable probes, if any (ties to the
/// first).
fn longest_run(ok: &[Option<JointVector>]) -> Option<(usize, usize)> {
    let (mut best, mut run_start) = (None::<(usize, usize)>, None);
    for i in 0..=ok.len() {
        let good = i < ok.len() && ok[i].is_some();
        match (good, run_start) {
            (true, None) => run_start = Some(i),
            (false, Some(s)) => {
                if best.is_none_or(|(bs, be)| i - 1 - s > be - bs) {
                    best = Some((s, i - 1));
                }
                run_start = None;
            }
            _ => {}
        }
    }
    best
}

/// A statically stable probe `p` checked for the rest of what makes it workable: not near a
/// singularity, stable while grinding along the strokes at rest, and holding the pose at
/// rest (in the air and grinding in any direction of the zigzag) within the effort limits.
fn workable(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    g: &PassGeometry,
    hold: &Hold,
    p: Probe,
) -> Result<Probe, Exclusion> {
    // One forward kinematics for both checks.
    kinematics::forward_kinematics(&model.robot, ws, &p.q);
    let surface = &problem.site.surface;
    let rate = [g.stroke_axis, g.step_axis]
        .iter()
        .map(|d| joint_accel_for_tool_accel(&model.robot, ws, &surface.direction(d)).amax())
        .fold(0.0, f64::max);
    if rate > MAX_JOINT_RATE_PER_M {
        return Err(Exclusion::NearSingular);
    }
    // Grinding at rest: the static terms with each direction's wrench.
    let tool = ws.tool_pose(&model.robot).translation.vector;
    let grinding =
        |d: &Vector2<f64>| Wrench::grinding(surface, &problem.process, &surface.direction(d), tool);
    let grind_ok = [g.stroke_axis, -g.stroke_axis].iter().all(|d| {
        zmp::static_terms(&model.robot, ws, &grinding(d))
            .zmp()
            .is_some_and(|z| model.polygon.margins(&z).min() >= hold.lam)
    });
    if !grind_ok {
        return Err(Exclusion::UnstableWhileGrinding);
    }
    let holds = |w: &Wrench| {
        let tau = kinematics::static_torques(&model.robot, ws, &w.external());
        (0..model.robot.dof())
            .all(|k| tau[k].abs() <= hold.torque_use * model.robot.effort_limit[k])
    };
    let dirs = [g.stroke_axis, -g.stroke_axis, g.step_axis, -g.step_axis];
    let torque_ok = holds(&Wrench::zero(tool)) && dirs.iter().all(|d| holds(&grinding(d)));
    if torque_ok {
        Ok(p)
    } else {
        Err(Exclusion::Torque)
    }
}

/// Branches tried for one pass (re-seeding in its own branch included).
pub(crate) const MAX_BRANCHES_PER_PASS: usize = 4;
/// Two reference postures count as different branches when some free joint differs by more
/// than this (rad, or m for a slider).
const BRANCH_SEPARATION: f64 = 0.3;

/// The best-conditioned postures at `uv` in other branches than `reference`'s and each
/// other's, at most [`MAX_BRANCHES_PER_PASS`] − 1.
fn distinct_branches(
    model: &Model,
    problem: &Problem,
    uv: &Vector2<f64>,
    reference: &JointVector,
) -> Vec<JointVector> {
    let mut out: Vec<JointVector> = Vec::new();
    for q in postures_at(model, problem, uv) {
        if out.len() + 1 >= MAX_BRANCHES_PER_PASS {
            break;
        }
        if differs(model, &q, reference) && out.iter().all(|o| differs(model, &q, o)) {
            out.push(q);
        }
    }
    out
}

/// True when some free joint of `a` and `b` differs by more than [`BRANCH_SEPARATION`].
pub(crate) fn differs(model: &Model, a: &JointVector, b: &JointVector) -> bool {
    let robot = &model.robot;
    (0..robot.dof()).any(|j| !robot.is_locked(j) && (a[j] - b[j]).abs() > BRANCH_SEPARATION)
}
