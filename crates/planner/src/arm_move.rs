//! A planned arm move between two postures of one base placement (a job's stow and unstow,
//! or a move between regions): retract from the surface along its normal where an end is in
//! contact, a joint-space transfer (the air moves' [`crate::path::LegKind::Transfer`]), and
//! the approach back onto the surface. The same machinery as a plan's air moves: tracked
//! joint path, collision and clearance checks against the scenario's room, rows, time
//! scaling within the joint speed, acceleration and effort limits and the critical lines
//! (with its emergency stops), and a plan in the plan format that `verify` checks.
//!
//! The approach is the retract from the end posture, reversed, so the move ends exactly in
//! the posture the next plan starts from (tracking an approach forwards would end wherever
//! the redundancy resolution takes it).

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use kinematics::{forward_kinematics, JointVector, KinState};

use crate::assemble::assemble;
use crate::clearance::LegClearance;
use crate::error::PlanError;
use crate::joint_path::{
    check_collisions, reversed, shifted, track_legs, JointPath, JointPathError, LegsToTrack,
    PathPoint,
};
use crate::model::Model;
use crate::path::{AirMoves, CoveragePath, Leg, LegKind, SubPathInfo};
use crate::pipeline::{leg_clearance, Tracked};
use crate::point_rows::{self, GUARD_BAND_PERCENT};
use crate::problem::Problem;
use crate::settings::Mode;
use crate::timing::time_scale;
use plan_format::plan::Plan;

/// Extra retract distances (m, beyond [`AirMoves::base_lift`]) tried in turn when the
/// transfer collides or comes too close to a surface (the air moves' stages go as far).
const EXTRA_LIFTS_M: [f64; 3] = [0.0, 0.05, 0.15];

/// One end of an arm move: a posture, and where the disc is on a worked surface there (the
/// first or last sample of a plan), the scenario that plan was planned in: the retract is
/// tracked in it, its locked joints (a slider) held. `None`: in the air (the stowed pose).
#[derive(Clone, Copy)]
pub struct MoveEnd<'a> {
    /// The joint positions at this end.
    pub q: JointVector,
    /// The model and problem the plan at this end was planned with.
    pub surface: Option<(&'a Model, &'a Problem)>,
}

/// Plans the move from `from` through the postures `vias` (straight joint-space transfers
/// between them) to `to` in scenario `sc` (its room, limits and robot, every joint that
/// moves free; its region is not used). Where a transfer collides or breaks the clearance,
/// the retracts are made longer (`EXTRA_LIFTS_M`); past the last, the first (straight)
/// stage's error is returned.
pub fn plan_arm_move(
    model: &Model,
    problem: &Problem,
    from: &MoveEnd,
    to: &MoveEnd,
    vias: &[JointVector],
) -> Result<Plan, PlanError> {
    let req = MoveRequest {
        model,
        problem,
        from,
        to,
        vias,
        started: Instant::now(),
    };
    let mut ws = KinState::new(&model.robot);
    let mut first = None;
    for extra in EXTRA_LIFTS_M {
        match try_lift(&req, &mut ws, extra) {
            Ok(plan) => return Ok(plan),
            // Only a collision or clearance shortfall may go away with a longer retract.
            Err(PlanError::JointPath(
                e @ (JointPathError::Collision { .. } | JointPathError::Clearance { .. }),
            )) => {
                first.get_or_insert(PlanError::JointPath(e));
            }
            Err(e) => return Err(first.unwrap_or(e)),
        }
        if from.surface.is_none() && to.surface.is_none() {
            break; // nothing to retract
        }
    }
    Err(first.unwrap_or(PlanError::Cancelled))
}

/// What an arm move is planned from: the scenario, its ends and the postures between.
struct MoveRequest<'a> {
    model: &'a Model,
    problem: &'a Problem,
    from: &'a MoveEnd<'a>,
    to: &'a MoveEnd<'a>,
    vias: &'a [JointVector],
    started: Instant,
}

/// The move with its retracts made `extra` longer: the joint path, checked for collisions
/// and clearance, then time scaled into a plan.
fn try_lift(req: &MoveRequest, ws: &mut KinState, extra: f64) -> Result<Plan, PlanError> {
    let (model, problem) = (req.model, req.problem);
    let lift = AirMoves::base_lift(&problem.limits);
    let never = AtomicBool::new(false);
    let (path, legs) = joint_path_of(req, ws, lift, extra, &never)?;
    check_collisions(model, problem, &path)?;
    let clearance = checked_clearance(model, problem, ws, &path, &legs)?;
    let guard = if problem.mode == Mode::Optimal {
        GUARD_BAND_PERCENT
    } else {
        0.0
    };
    let line = zmp::guarded_line(problem.limits.critical_percent, guard);
    let rows = point_rows::build(model, problem, &path, &legs, line);
    let cov = CoveragePath {
        legs,
        first_pass: vec![0],
        sub_paths: vec![SubPathInfo {
            name: "arm move".to_string(),
            step_direction: 1.0,
            passes: Vec::new(),
        }],
        uncovered: Vec::new(),
        region_area_m2: 0.0,
        split_note: format!("arm move (retract {lift:.3} m)"),
        diagonal_steps: Vec::new(),
        contact_stops: Vec::new(),
        start_q: req.from.q,
        reference_q: req.from.q,
    };
    let tracked = Tracked {
        path,
        rows,
        clearance,
        band: None,
    };
    let started = req.started;
    let profile = time_scale(model, problem, ws, &cov, &tracked, &never)?;
    let plan = assemble(model, problem, &cov, &tracked, &profile, started);
    crate::assemble::check_finite(&plan)?;
    Ok(plan)
}

/// The whole joint path and its legs: the retract from the start, the transfers through
/// the vias, the reversed retract from the end (the approach).
fn joint_path_of(
    req: &MoveRequest,
    ws: &mut KinState,
    lift: f64,
    extra: f64,
    never: &AtomicBool,
) -> Result<(JointPath, Vec<Leg>), PlanError> {
    let (model, problem) = (req.model, req.problem);
    let (from, to) = (req.from, req.to);
    let retract_from = retract(ws, from, lift, extra, never)?;
    let retract_to = retract(ws, to, lift, extra, never)?;
    let q_a = retract_from.last().map_or(from.q, |(_, p)| last_q(p));
    let q_b = retract_to.last().map_or(to.q, |(_, p)| last_q(p));
    let transfers = transfers(model, ws, q_a, req.vias, q_b);
    let moved = track_legs(
        model,
        problem,
        ws,
        LegsToTrack {
            legs: &transfers,
            start_q: &q_a,
            reference: &q_a,
            ds_max: 1.0,
        },
        never,
        |_, _| {},
    )
    .map_err(|(_, e)| PlanError::JointPath(e))?;

    let mut legs = Vec::new();
    let mut path = JointPath {
        points: Vec::new(),
        leg_ranges: Vec::new(),
        leg_ds: Vec::new(),
    };
    for (leg, p) in &retract_from {
        append(&mut path, &mut legs, leg.clone(), p, false);
    }
    for (leg, range) in transfers.iter().zip(&moved.leg_ranges) {
        append(
            &mut path,
            &mut legs,
            leg.clone(),
            &moved.points[range.clone()],
            false,
        );
    }
    for (leg, p) in retract_to.iter().rev() {
        let approach = Leg {
            start: leg.end,
            end: leg.start,
            ..leg.clone()
        };
        append(&mut path, &mut legs, approach, p, true);
    }
    Ok((path, legs))
}

/// Straight joint-space transfers from `q_a` through the postures `vias` to `q_b`.
fn transfers(
    model: &Model,
    ws: &mut KinState,
    q_a: JointVector,
    vias: &[JointVector],
    q_b: JointVector,
) -> Vec<Leg> {
    let mut transfers = Vec::new();
    let tool = |ws: &mut KinState, q: &JointVector| {
        forward_kinematics(&model.robot, ws, q);
        ws.tool_pose(&model.robot).translation.vector
    };
    let mut at = (q_a, tool(ws, &q_a));
    for q in vias.iter().chain([&q_b]) {
        let end = tool(ws, q);
        transfers.push(Leg {
            start: at.1,
            end,
            kind: LegKind::Transfer,
            sub_path: 0,
            joint_target: Some(*q),
            pass: None,
            reference: None,
            pieces: Vec::new(),
        });
        at = (*q, end);
    }
    transfers
}

/// Each leg's clearance; the first shortfall is an error.
fn checked_clearance(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    path: &JointPath,
    legs: &[Leg],
) -> Result<Vec<LegClearance>, PlanError> {
    let clearance: Vec<LegClearance> = path
        .leg_ranges
        .iter()
        .zip(legs)
        .map(|(r, l)| leg_clearance(model, problem, ws, l, &path.points[r.clone()]))
        .collect();
    for (c, r) in clearance.iter().zip(&path.leg_ranges) {
        if let Some(s) = &c.shortfall {
            let p = &path.points[r.start + s.point];
            return Err(PlanError::JointPath(JointPathError::Clearance {
                at_m: p.s,
                tool: p.tool.into(),
                what: s.to_string(),
            }));
        }
    }
    Ok(clearance)
}

fn last_q(points: &[PathPoint]) -> JointVector {
    points.last().map(|p| p.q).unwrap_or_default()
}

/// The retract of `end` along its surface's normal (tracked in its scenario from its
/// posture, the redundancy pulled towards it): an air leg of `lift` (the disc leaves the
/// surface flat, the air moves' rules) and, with `extra` > 0, a further straight stretch
/// under the transfers' rules (everything at the clearance from every plane); none for an
/// end in the air. Each leg with its points.
fn retract(
    ws: &mut KinState,
    end: &MoveEnd,
    lift: f64,
    extra: f64,
    never: &AtomicBool,
) -> Result<Vec<(Leg, Vec<PathPoint>)>, PlanError> {
    let Some((model, problem)) = end.surface else {
        return Ok(Vec::new());
    };
    forward_kinematics(&model.robot, ws, &end.q);
    let start = ws.tool_pose(&model.robot).translation.vector;
    let n = problem.site.surface.normal.into_inner();
    let leg = |a: f64, b: f64, kind: LegKind| Leg {
        start: start + n * a,
        end: start + n * b,
        kind,
        sub_path: 0,
        joint_target: None,
        pass: None,
        reference: Some(end.q),
        pieces: Vec::new(),
    };
    let mut legs = vec![leg(0.0, lift, LegKind::Air)];
    if extra > 0.0 {
        legs.push(leg(lift, lift + extra, LegKind::Transfer));
    }
    let p = track_legs(
        model,
        problem,
        ws,
        LegsToTrack {
            legs: &legs,
            start_q: &end.q,
            reference: &end.q,
            ds_max: problem.limits.segment_m,
        },
        never,
        |_, _| {},
    )
    .map_err(|(_, e)| PlanError::JointPath(e))?;
    Ok(legs
        .into_iter()
        .zip(&p.leg_ranges)
        .map(|(l, r)| (l, p.points[r.clone()].to_vec()))
        .collect())
}

/// Appends one tracked leg's points (s from 0) to `path` as its next leg; `reversed`: run
/// them backwards (q′ changes sign, q″ does not).
fn append(path: &mut JointPath, legs: &mut Vec<Leg>, leg: Leg, points: &[PathPoint], rev: bool) {
    let index = legs.len();
    let s0 = path.points.last().map_or(0.0, |p| p.s);
    let (a, b) = match (points.first(), points.last()) {
        (Some(a), Some(b)) => (a.s, b.s),
        _ => return,
    };
    let first = path.points.len();
    let mut ordered = if rev {
        reversed(points, s0)
    } else {
        shifted(points, s0)
    };
    for p in &mut ordered {
        p.leg = index;
    }
    let ds = (b - a) / (points.len().max(2) - 1) as f64;
    path.points.extend(ordered);
    path.leg_ranges.push(first..path.points.len());
    path.leg_ds.push(ds);
    legs.push(leg);
}
