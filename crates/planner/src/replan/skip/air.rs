//! The air legs a skip adds: the retract from where the stroke was left, the joint-space
//! transfer above where the plan goes on and the approach to it, tracked and checked for
//! collisions and clearance as the planner's own air moves, with their rows.

use std::sync::atomic::AtomicBool;

use kinematics::{forward_kinematics, JointVector, KinState};
use zmp::Wrench;

use super::Target;
use crate::joint_path::{collision_at, reversed, shifted, track_legs, LegsToTrack, PathPoint};
use crate::model::Model;
use crate::path::{AirMoves, AirStage, Leg, LegKind, AIR_STAGES};
use crate::pipeline::kind_clearance;
use crate::point_rows::PointRows;
use crate::problem::Problem;
use crate::replan::base::Base;
use crate::replan::request::{Conditions, ReplanError};

/// A leg the skip adds: its kind and points, and its segment length.
pub(super) struct AirLeg {
    pub(super) kind: LegKind,
    pub(super) points: Vec<PathPoint>,
    pub(super) ds: f64,
}

impl Base {
    /// The retract from `rest_at`, and (with a target leg) the joint-space transfer above
    /// its first sample and the approach to it, for the first of `targets` and the first of
    /// the planner's air stages
    /// ([`AIR_STAGES`]: retracted further, through a via posture further out) that keeps
    /// clear of every plane. The approach is the retract from the target's own posture,
    /// reversed, so the plan joins the target leg exactly.
    pub(super) fn air_legs(
        &self,
        model: &Model,
        problem: &Problem,
        rest_at: &PathPoint,
        targets: &[Option<Target>],
    ) -> Result<(Vec<AirLeg>, Option<Target>), ReplanError> {
        let mut last = None;
        for &target in targets {
            for stage in &AIR_STAGES {
                match self.air_legs_in(model, problem, rest_at, target, stage) {
                    Ok(legs) => return Ok((legs, target)),
                    Err(e) => last = Some(e),
                }
            }
        }
        Err(last.unwrap_or_else(|| ReplanError::Skip("no air stage".into())))
    }

    /// [`Base::air_legs`] in one air stage.
    fn air_legs_in(
        &self,
        model: &Model,
        problem: &Problem,
        rest_at: &PathPoint,
        target: Option<Target>,
        stage: &AirStage,
    ) -> Result<Vec<AirLeg>, ReplanError> {
        let normal = problem.site.surface.normal.into_inner();
        let lift = normal * (AirMoves::base_lift(&problem.limits) + stage.extra_lift_m);
        let sub_path = self.plan.legs[rest_at.leg].sub_path;
        let mut ws = KinState::new(&model.robot);
        let never = AtomicBool::new(false);
        let track = |ws: &mut KinState, legs: &[Leg], q: &JointVector| {
            track_legs(
                model,
                problem,
                ws,
                LegsToTrack {
                    legs,
                    start_q: q,
                    reference: q,
                    ds_max: problem.limits.segment_m,
                },
                &never,
                |_, _| {},
            )
            .map_err(|(_, e)| ReplanError::Skip(format!("the air move: {e}")))
        };
        let a = rest_at.tool + lift;
        let mut legs = vec![Leg::new(rest_at.tool, a, LegKind::Air, sub_path)];
        let mut approach = None;
        if let Some(t) = target {
            let at = &self.points[t.point];
            let (above, b) = if t.own_approach {
                (at.q, at.tool)
            } else {
                let up = Leg::new(at.tool, at.tool + lift, LegKind::Air, sub_path);
                let path = track(&mut ws, std::slice::from_ref(&up), &at.q)?;
                approach = Some((reversed(&path.points, 0.0), path.leg_ds[0]));
                (path.points[path.points.len() - 1].q, up.end)
            };
            if stage.via_m > 0.0 {
                let m = (a + b) / 2.0 + normal * stage.via_m;
                let q_m = crate::probe::air_posture(model, problem, &mut ws, &m, &above)
                    .ok_or_else(|| {
                        ReplanError::Skip(format!("no air posture at the via point {m:?}"))
                    })?;
                legs.push(Leg {
                    joint_target: Some(q_m),
                    ..Leg::new(a, m, LegKind::Transfer, sub_path)
                });
            }
            let from = legs[legs.len() - 1].end;
            legs.push(Leg {
                joint_target: Some(above),
                ..Leg::new(from, b, LegKind::Transfer, sub_path)
            });
        }
        let path = track(&mut ws, &legs, &rest_at.q)?;
        let mut out: Vec<AirLeg> = path
            .leg_ranges
            .iter()
            .zip(&path.leg_ds)
            .zip(&legs)
            .map(|((r, &ds), l)| AirLeg {
                kind: l.kind,
                points: shifted(&path.points[r.clone()], 0.0),
                ds,
            })
            .collect();
        if let Some((points, ds)) = approach {
            out.push(AirLeg {
                kind: LegKind::Air,
                points,
                ds,
            });
        }
        // Each added leg's s continues from the rest on the stroke.
        let mut s0 = rest_at.s;
        for a in &mut out {
            self.check_air(model, problem, &mut ws, a, a.kind)?;
            for p in &mut a.points {
                p.s += s0;
            }
            s0 = a.points[a.points.len() - 1].s;
        }
        Ok(out)
    }

    /// Collisions and clearance of an added air leg, as the planner checks its own.
    fn check_air(
        &self,
        model: &Model,
        problem: &Problem,
        ws: &mut KinState,
        a: &AirLeg,
        kind: LegKind,
    ) -> Result<(), ReplanError> {
        for p in &a.points {
            forward_kinematics(&model.robot, ws, &p.q);
            if let Some(e) = collision_at(model, problem, ws, p) {
                return Err(ReplanError::Skip(format!("the air move: {e}")));
            }
        }
        match kind_clearance(model, problem, ws, kind, &a.points).shortfall {
            Some(s) => Err(ReplanError::Skip(format!("the air move: {s}"))),
            None => Ok(()),
        }
    }

    /// Rows of an added air leg's points (no wrench) under the replan's conditions.
    pub(super) fn air_rows(&self, c: &Conditions, points: &[PathPoint]) -> Vec<PointRows> {
        let rc = self.row_context(c);
        let mut ws = KinState::new(&self.ctx.robot);
        points
            .iter()
            .map(|p| rc.point_rows(&mut ws, p, Wrench::zero(p.tool)))
            .collect()
    }
}
