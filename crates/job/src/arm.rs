//! The arm between plans: the stowed pose (collision-free with the clearance at every base
//! position, statically most stable) and the planned moves to and from it and between
//! regions at one stop, each a plan of the planner's own arm-move machinery
//! ([`planner::arm_move`]: retract, joint-space transfer, approach; collision-, clearance-,
//! ZMP- and torque-checked, time-scaled within the joint limits and the critical lines).

use kinematics::{forward_kinematics, JointVector, KinState};
use planner::arm_move::{plan_arm_move, MoveEnd};
use planner::{Plan, Scenario};
use rayon::prelude::*;

use crate::base::lateral_margins;
use crate::report::ArmMove;

/// How the stowed pose is chosen, as job.json reports it.
pub(crate) const STOW_METHOD: &str = "the start candidate (home posture, arm joints halved, slider at home or near its bottom) with the best worst static margin that is collision-free with the clearance at every base position, improved by a compass search (steps 0.2, 0.1, 0.05, 0.02 rad or m per joint, 0.05 inside the limits, preferring poses where every joint can move 0.1 either way without a collision, never giving that up) that accepts only steps raising the worst static margin while staying clear everywhere: a local maximum of the static margin";

/// Compass-search steps of the stow search (rad, or m for a slider), coarse to fine.
pub(crate) const STOW_STEPS: [f64; 4] = [0.2, 0.1, 0.05, 0.02];
/// How far inside its limits a stowed joint stays (rad or m).
pub(crate) const STOW_LIMIT_MARGIN: f64 = 0.05;
/// How far every joint of the stowed pose may move either way and stay collision-free (rad
/// or m).
pub(crate) const STOW_PAD: f64 = 0.1;
/// Most compass-search rounds per step size.
const STOW_ROUNDS: usize = 50;

/// The stowed pose found: posture, static margin (worst of both), postures evaluated.
pub(crate) struct Stow {
    pub q: JointVector,
    pub margins: zmp::Margins,
    pub evaluated: usize,
    /// The best starting candidate's static margin (before the search improved it).
    pub start_margin: f64,
}

/// True when `q` is collision-free and keeps the clearance from every room plane but the
/// floor (the base stands on it) in scenario `sc`.
pub(crate) fn clear_in(sc: &Scenario, ws: &mut KinState, q: &JointVector) -> bool {
    let robot = &sc.model.robot;
    if robot.limit_violation(q, 0.0).is_some() {
        return false;
    }
    forward_kinematics(robot, ws, q);
    let model = sc.model.collision();
    if model
        .check(robot, ws, &sc.problem.site.planes, None)
        .is_some()
    {
        return false;
    }
    let need = sc.problem.limits.clearance_m;
    (0..model.shape_count()).all(|k| {
        sc.problem
            .site
            .planes
            .iter()
            .filter(|p| p.name != "ground")
            .all(|p| model.plane_distance(ws, k, p, need) >= need)
    })
}

/// The stowed pose: of the start candidates (the sidecar's home posture and its arm joints
/// halved, each with the slider at home and near its bottom) clear at every base position
/// (`scenarios`, one per position, the slider free), the one with the best static margin,
/// then a compass search over every free joint that keeps the pose clear everywhere and
/// [`STOW_LIMIT_MARGIN`] inside the limits and only accepts a step that raises the worst
/// static margin. Poses where every joint can move [`STOW_PAD`] either way without a
/// collision rank above all others (and the search never leaves them once in). It ends where
/// no step of the finest size improves it: a local maximum of the static margin over
/// collision-free postures.
pub(crate) fn stowed_pose(scenarios: &[Scenario]) -> Option<Stow> {
    let sc = scenarios.first()?;
    let robot = &sc.model.robot;
    let mut ws = KinState::new(robot);
    let home = sc.model.description.home_q;
    let slider = robot.first_prismatic();
    let mut candidates = Vec::new();
    for scale in [1.0, 0.5] {
        for low in [false, true] {
            let mut q = home;
            for i in 0..robot.dof() {
                if Some(i) == slider {
                    if low {
                        q[i] = robot.lower[i] + STOW_LIMIT_MARGIN;
                    }
                } else {
                    q[i] *= scale;
                }
            }
            candidates.push(q);
        }
    }
    let mut evaluated = 0;
    let mut score = |ws: &mut KinState, q: &JointVector| -> Option<f64> {
        evaluated += 1;
        let inside = (0..robot.dof()).all(|i| {
            robot.is_locked(i)
                || (q[i] >= robot.lower[i] + STOW_LIMIT_MARGIN
                    && q[i] <= robot.upper[i] - STOW_LIMIT_MARGIN)
        });
        if !inside || !scenarios.iter().all(|s| clear_in(s, ws, q)) {
            return None;
        }
        // Room to move: every joint STOW_PAD either way still collision-free, so the
        // joint-space moves to and from the pose do not graze a link on the way in.
        let padded = (0..robot.dof()).filter(|&i| !robot.is_locked(i)).all(|i| {
            [STOW_PAD, -STOW_PAD].iter().all(|d| {
                let mut t = *q;
                t[i] = (t[i] + d).clamp(robot.lower[i], robot.upper[i]);
                forward_kinematics(robot, ws, &t);
                sc.model
                    .collision()
                    .check(robot, ws, &sc.problem.site.planes, None)
                    .is_none()
            })
        });
        // Padded poses first, then the worst static margin.
        let m = lateral_margins(sc, robot, ws, q, 0.0).min();
        Some(if padded { 1000.0 + m } else { m })
    };
    let mut best: Option<(JointVector, f64)> = None;
    for q in candidates {
        if let Some(m) = score(&mut ws, &q) {
            if best.is_none_or(|b| m > b.1) {
                best = Some((q, m));
            }
        }
    }
    let (mut q, mut m) = best?;
    let start_margin = lateral_margins(sc, robot, &mut ws, &q, 0.0).min();
    for step in STOW_STEPS {
        for _ in 0..STOW_ROUNDS {
            let mut improved = false;
            for i in (0..robot.dof()).filter(|&i| !robot.is_locked(i)) {
                for sign in [1.0, -1.0] {
                    let mut t = q;
                    t[i] += sign * step;
                    if let Some(mt) = score(&mut ws, &t) {
                        if mt > m + 1e-9 {
                            (q, m) = (t, mt);
                            improved = true;
                        }
                    }
                }
            }
            if !improved {
                break;
            }
        }
    }
    let margins = lateral_margins(sc, robot, &mut ws, &q, 0.0);
    Some(Stow {
        q,
        margins,
        evaluated,
        start_margin,
    })
}

/// One end of a move: a posture and, where the disc is on the surface there, the placement
/// whose plan starts or ends there (its scenario tracks the retract).
#[derive(Debug, Clone, Copy)]
pub(crate) struct End {
    pub q: JointVector,
    pub placement: Option<usize>,
}

/// One arm move to plan: at base position `position` (index into the scenarios), from
/// `from` to `to`.
#[derive(Debug, Clone)]
pub(crate) struct MoveSpec {
    pub position: usize,
    pub after_placement: Option<usize>,
    pub before_placement: Option<usize>,
    pub what: &'static str,
    pub from: End,
    pub to: End,
}

/// Where arm move `index`'s plan is written, relative to job.json.
pub(crate) fn arm_move_file_name(index: usize) -> String {
    format!("arm-move-{index:02}.json")
}

/// A plan sample's joint values as a joint vector.
fn vector(q: &[f64]) -> JointVector {
    JointVector::from_iterator(
        q.iter()
            .copied()
            .chain(std::iter::repeat(0.0))
            .take(kinematics::MAX_DOF),
    )
}

/// The moves between the plans, in execution order: `plans[k]` stands at base position
/// `positions[k]`. The arm unstows after every base stop, moves directly between regions
/// planned at one stop, and stows before every base drive and at the end.
pub(crate) fn move_specs(
    positions: &[usize],
    plans: &[Option<Plan>],
    stow: &JointVector,
) -> Vec<MoveSpec> {
    let air = End {
        q: *stow,
        placement: None,
    };
    let mut out = Vec::new();
    // (placement, its last posture, its position) of the last plan done.
    let mut last: Option<(usize, End, usize)> = None;
    for (k, (plan, &pos)) in plans.iter().zip(positions).enumerate() {
        let Some(p) = plan else { continue };
        let (Some(first), Some(final_)) = (p.samples.first(), p.samples.last()) else {
            continue;
        };
        let at = |q: &[f64]| End {
            q: vector(q),
            placement: Some(k),
        };
        let (start, finish) = (at(&first.q[..]), at(&final_.q[..]));
        match last {
            Some((j, e, at)) if at == pos => out.push(MoveSpec {
                position: pos,
                after_placement: Some(j),
                before_placement: Some(k),
                what: "between regions at one stop",
                from: e,
                to: start,
            }),
            other => {
                if let Some((j, e, at)) = other {
                    out.push(MoveSpec {
                        position: at,
                        after_placement: Some(j),
                        before_placement: None,
                        what: "stow before the base drives",
                        from: e,
                        to: air,
                    });
                }
                out.push(MoveSpec {
                    position: pos,
                    after_placement: None,
                    before_placement: Some(k),
                    what: "unstow after the base stops",
                    from: air,
                    to: start,
                });
            }
        }
        last = Some((k, finish, pos));
    }
    if let Some((j, e, at)) = last {
        out.push(MoveSpec {
            position: at,
            after_placement: Some(j),
            before_placement: None,
            what: "stow at the end",
            from: e,
            to: air,
        });
    }
    out
}

/// Plans every move (in parallel) in its base position's scenario (`scenarios`), retracts
/// in the placements' own (`placements`, by placement index). Each move is tried straight,
/// then through via postures: the stowed pose (between regions) and the sidecar's home
/// posture. Returns the report entries and plans in execution order.
pub(crate) fn plan_moves(
    scenarios: &[Scenario],
    placements: &[Option<Scenario>],
    specs: &[MoveSpec],
    stow: &JointVector,
) -> (Vec<ArmMove>, Vec<Option<Plan>>) {
    let planned: Vec<(Result<Plan, String>, usize)> = specs
        .par_iter()
        .map(|m| {
            let sc = &scenarios[m.position];
            let end = |e: &End| MoveEnd {
                q: e.q,
                surface: e
                    .placement
                    .and_then(|k| placements.get(k)?.as_ref())
                    .map(|sc| (sc.model.as_ref(), &sc.problem)),
            };
            let home = sc.model.description.home_q;
            let mut tries: Vec<Vec<JointVector>> = vec![Vec::new()];
            if m.from.placement.is_some() && m.to.placement.is_some() {
                tries.push(vec![*stow]);
            }
            tries.push(vec![home]);
            let mut errors = Vec::new();
            for (n, vias) in tries.iter().enumerate() {
                let r = kinematics::contain::contain_panic(|| {
                    plan_arm_move(&sc.model, &sc.problem, &end(&m.from), &end(&m.to), vias)
                })
                .map_err(|p| format!("internal error while planning the arm move: {p}"))
                .and_then(|r| r.map_err(|e| e.to_string()));
                match r {
                    Ok(p) => return (Ok(p), n),
                    Err(e) => errors.push(e),
                }
            }
            let names = [
                "straight",
                "through the stowed pose",
                "through the home posture",
            ];
            let named: Vec<String> = errors
                .iter()
                .enumerate()
                .map(|(n, e)| {
                    let k = if n == 0 || tries.len() == 3 { n } else { 2 };
                    format!("{}: {e}", names[k])
                })
                .collect();
            (Err(named.join("; ")), tries.len())
        })
        .collect();
    let mut moves = Vec::new();
    let mut plans = Vec::new();
    for (spec, (result, tried)) in specs.iter().zip(planned) {
        let index = moves.len();
        let robot = &scenarios[spec.position].model.robot;
        let (plan, error) = match result {
            Ok(p) => (Some(p), None),
            Err(e) => (None, Some(e)),
        };
        let mut info = arm_move_info(index, spec, robot, plan.as_ref(), error);
        info.via = match (plan.is_some(), tried) {
            (false, _) | (true, 0) => None,
            (true, n) if n == 1 && spec.from.placement.is_some() && spec.to.placement.is_some() => {
                Some("the stowed pose")
            }
            (true, _) => Some("the sidecar's home posture"),
        };
        moves.push(info);
        plans.push(plan);
    }
    (moves, plans)
}

/// Straight joint-space move time with every joint at most at its speed limit: what an
/// arm move that could not be planned is counted with.
pub(crate) fn estimate_s(robot: &kinematics::Robot, a: &JointVector, b: &JointVector) -> f64 {
    (0..robot.dof())
        .map(|i| (a[i] - b[i]).abs() / robot.velocity_limit[i])
        .fold(0.0, f64::max)
}

fn arm_move_info(
    index: usize,
    spec: &MoveSpec,
    robot: &kinematics::Robot,
    plan: Option<&Plan>,
    error: Option<String>,
) -> ArmMove {
    let s = plan.map(|p| p.summary.clone()).unwrap_or_default();
    let n = robot.dof();
    let max_speed = plan.map_or(0.0, |p| {
        p.samples
            .iter()
            .flat_map(|x| (0..n).map(move |i| x.qd[i].abs() / robot.velocity_limit[i]))
            .fold(0.0, f64::max)
    });
    ArmMove {
        index,
        after_placement: spec.after_placement,
        before_placement: spec.before_placement,
        what: spec.what,
        planned: plan.is_some(),
        via: None,
        plan_file: plan.map(|_| arm_move_file_name(index)),
        error,
        duration_s: match plan {
            Some(_) => s.duration_s,
            None => estimate_s(robot, &spec.from.q, &spec.to.q),
        },
        path_length_m: s.path_length_m,
        min_s_long: s.min_s_long,
        min_s_lat: s.min_s_lat,
        min_stop_s_long: s.min_stop_s_long,
        min_stop_s_lat: s.min_stop_s_lat,
        max_torque_ratio: s.max_torque_ratio,
        max_joint_speed_ratio: max_speed,
        min_air_clearance_m: s.min_air_clearance_m,
        samples: s.sample_count,
    }
}
