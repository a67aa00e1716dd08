//! Skipping the rest of a pass or of a sub-path in a replan: from the state, brake to rest
//! on the stroke at the first sample every row allows, lift the disc off along the surface
//! normal, move straight in joint space above where the plan goes on, approach, and continue
//! with the original's legs from there. Only these air legs are new: tracked, checked for
//! collisions and clearance and time scaled as the planner's own; everything after them is
//! the original joint path, re-timed under the changes.

use std::borrow::Cow;
use std::time::Instant;

use nalgebra::Vector3;
use plan_format::plan::{Changes, ReplanInfo, Skip};
use plan_format::{Exclusion, Uncovered};
use rayon::prelude::*;

use super::base::Base;
use super::outcome::ReplanOutcome;
use super::parts::{no_profile, LegWork};
use super::parts::{Loc, StartAt};
use super::request::{Conditions, From, ReplanError};
use crate::joint_path::PathPoint;
use crate::model::Model;
use crate::path::LegKind;
use crate::problem::Problem;
use crate::toppra::Start;
use plan_format::plan::Plan;

mod air;

/// Fewest samples of a grind leg a skip goes on with after its landing.
const MIN_LEFT_SAMPLES: usize = 4;

/// Where a skip goes on: the original's leg `leg` from its point `point` (an index into the
/// plan's points: the leg's first, or on a grind leg the first of the next pass's stroke)
/// and everything after it; with `own_approach`, `leg` is the original's air approach to a
/// sub-path, which the transfer goes to the start of (else the skip adds an approach to
/// `point`).
#[derive(Debug, Clone, Copy)]
struct Target {
    leg: usize,
    point: usize,
    own_approach: bool,
}

impl Base {
    /// [`Base::replan`] with `changes.skip` set: the rest of the current pass (or sub-path)
    /// is left, reported in the new plan's `uncovered` as [`Exclusion::Skipped`]. `sc` is the
    /// plan's scenario (its collision scene and limits shape the air moves).
    pub fn replan_skipping(
        &self,
        model: &Model,
        problem: &Problem,
        from: From,
        changes: &Changes,
    ) -> Result<ReplanOutcome, ReplanError> {
        let started = Instant::now();
        let Some(skip) = changes.skip else {
            return self.replan(from, changes);
        };
        self.check_scenario(model, problem)?;
        let c = Conditions::of(&self.plan, changes)?;
        let StartAt { loc, stop, at_t } = self.start_at(from)?;
        let leg = loc.leg;
        let kind = self.plan.legs[leg].kind;
        if !matches!(kind, LegKind::Stroke | LegKind::Grind) {
            return Err(ReplanError::Skip(format!(
                "the state is on leg {leg}, a {kind:?} leg; only the rest of a stroke or of a \
                 grind leg can be skipped"
            )));
        }
        // Braking to rest on the stroke first, unless the state is at rest already (a
        // resume): the air legs then start where it is.
        let (mut work, transition, rest_at) = if loc.sd > 0.0 {
            let end = self.braking_end(&c, &loc);
            let (cut, transition) = self.current_leg(&c, &loc, end)?;
            let rest_at = cut.points[cut.points.len() - 1];
            (vec![cut], transition, rest_at)
        } else if loc.off == 0.0 {
            (Vec::new(), None, self.points[loc.k])
        } else {
            (Vec::new(), None, self.point_between(&c, &loc).0)
        };
        let targets = self.skip_targets(leg, rest_at.s, skip);
        let (air, target) = self.air_legs(model, problem, &rest_at, &targets)?;
        let sub_path = self.plan.legs[leg].sub_path;
        for a in air {
            let rows = self.air_rows(&c, &a.points);
            let w = LegWork {
                leg: None,
                kind: a.kind,
                sub_path: target.map_or(sub_path, |t| self.plan.legs[t.leg].sub_path),
                contact: false,
                points: Cow::Owned(a.points),
                rows: Cow::Owned(rows),
                ds: a.ds,
                start: Start::rest(a.ds),
                profile: no_profile(),
            };
            work.push(self.timed_from_rest(&c, w, leg)?);
        }
        if let Some(t) = target {
            work.push(self.leg_from(&c, t.leg, t.point)?);
            let rest: Result<Vec<_>, _> = (t.leg + 1..self.legs.len())
                .into_par_iter()
                .map(|l| self.whole_leg(&c, l))
                .collect();
            work.extend(rest?);
        }
        let legs_of_original = work.iter().map(|w| w.leg).collect();
        let mut plan = self.assemble(
            &c,
            &work,
            &loc,
            ReplanInfo {
                first_leg: leg,
                at_t,
                resume: matches!(from, From::Resume(_)),
                changes: *changes,
                legs_of_original,
                slow_down: None,
            },
            started,
        );
        self.report_skipped(&mut plan, &rest_at, leg, target);
        Ok(self.outcome(&c, plan, &work, transition, stop))
    }

    /// The scenario must be the plan's: the same joints and the same surface.
    fn check_scenario(&self, model: &Model, problem: &Problem) -> Result<(), ReplanError> {
        let same_joints = model.robot.dof() == self.ctx.robot.dof();
        let n: Vector3<f64> = problem.site.surface.normal.into_inner();
        let same_surface = (n - Vector3::from(self.plan.surface.normal)).amax() < 1e-9;
        if same_joints && same_surface {
            Ok(())
        } else {
            Err(ReplanError::Skip(
                "the scenario given is not the plan's (other joints or another surface)".into(),
            ))
        }
    }

    /// Where the plan goes on from the rest at path position `s_rest` on leg `leg`: the next
    /// pass's stroke (on a stroke leg the stroke after the next step of its sub-path, on a
    /// grind leg its next stroke piece of another pass), else a later sub-path's approach
    /// (the original's own air leg down to its first contact leg, or the start of the
    /// transfers before it), the candidates in the order they are tried; `[None]` when
    /// nothing is left.
    fn skip_targets(&self, leg: usize, s_rest: f64, skip: Skip) -> Vec<Option<Target>> {
        let legs = &self.plan.legs;
        let sub_path = legs[leg].sub_path;
        let at_start = |leg: usize, own_approach: bool| Target {
            leg,
            point: self.legs[leg].start,
            own_approach,
        };
        let next_pass = || match legs[leg].kind {
            LegKind::Grind => self.next_stroke_piece(leg, s_rest).map(|point| Target {
                leg,
                point,
                own_approach: false,
            }),
            _ => (leg + 1..legs.len())
                .take_while(|&l| legs[l].sub_path == sub_path)
                .find(|&l| legs[l].kind == LegKind::Step)
                .map(|step| step + 1)
                .filter(|&l| l < legs.len() && legs[l].kind == LegKind::Stroke)
                .map(|l| at_start(l, false)),
        };
        let next_sub_path = || {
            let first = (leg + 1..legs.len()).find(|&l| {
                legs[l].sub_path != sub_path
                    && matches!(legs[l].kind, LegKind::Stroke | LegKind::Grind)
            })?;
            if legs[first - 1].kind != LegKind::Air {
                return Some(vec![at_start(first, false)]);
            }
            // Straight to the original's approach, else to the start of its transfers
            // (above the end of the sub-path it leaves) and along them.
            let mut first_transfer = first - 1;
            while first_transfer > leg + 1 && legs[first_transfer - 1].kind == LegKind::Transfer {
                first_transfer -= 1;
            }
            let mut v = vec![at_start(first - 1, true)];
            if first_transfer < first - 1 {
                v.push(at_start(first_transfer, true));
            }
            Some(v)
        };
        match skip {
            Skip::NextPass => next_pass().map(|t| vec![t]).or_else(next_sub_path),
            Skip::NextSubPath => next_sub_path(),
        }
        .map_or(vec![None], |v| v.into_iter().map(Some).collect())
    }

    /// On grind leg `leg`, after path position `s`: the first sample (an index into the
    /// plan's points) of the first stroke piece that starts there and runs along another pass
    /// than the one at `s` (the last stroke begun by then), with a few samples left after it.
    fn next_stroke_piece(&self, leg: usize, s: f64) -> Option<usize> {
        let pieces = &self.plan.legs[leg].pieces;
        let stroke = |p: &&plan_format::PieceInfo| p.kind == LegKind::Stroke;
        let current = pieces
            .iter()
            .filter(stroke)
            .take_while(|p| p.s_start <= s)
            .last()
            .and_then(|p| p.pass);
        let next = pieces
            .iter()
            .filter(stroke)
            .find(|p| p.s_start > s && p.pass != current)?;
        let r = self.legs[leg].clone();
        let k = r.start + self.points[r.clone()].partition_point(|p| p.s < next.s_start);
        (k + MIN_LEFT_SAMPLES < r.end).then_some(k)
    }

    /// The first sample of the current leg (an index into the plan's points, exclusive end)
    /// at which the state can be at rest within every row: by doubling, then bisection
    /// (braking further is never harder). The leg's end when no earlier one is.
    fn braking_end(&self, c: &Conditions, loc: &Loc) -> usize {
        let leg_end = self.legs[loc.leg].end;
        let first = (loc.k + 3).min(leg_end);
        if self.rests_before(c, loc, first) {
            return first;
        }
        let (mut lo, mut step) = (first, 2);
        let hi = loop {
            let at = (lo + step).min(leg_end);
            if at == leg_end || self.rests_before(c, loc, at) {
                break at;
            }
            lo = at;
            step *= 2;
        };
        let (mut lo, mut hi) = (lo, hi);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if self.rests_before(c, loc, mid) {
                hi = mid
            } else {
                lo = mid
            }
        }
        hi
    }

    /// Adds what the skip leaves to `plan.uncovered`: every stretch of a stroke (a stroke
    /// leg, or a grind leg's stroke piece) from the rest `rest` on leg `leg` to where the plan
    /// goes on at `target` (all later ones without a target). Each stretch's area is its
    /// length times the pass spacing.
    fn report_skipped(
        &self,
        plan: &mut Plan,
        rest: &PathPoint,
        leg: usize,
        target: Option<Target>,
    ) {
        let old = &self.plan;
        let spacing = old.path.disc_diameter_m - old.path.overlap_m;
        let s = &old.surface;
        let (o, x, y) = (
            Vector3::from(s.origin),
            Vector3::from(s.x_axis),
            Vector3::from(s.y_axis),
        );
        let uv = |p: &Vector3<f64>| [(p - o).dot(&x), (p - o).dot(&y)];
        let t0 = plan.samples.first().map_or(0.0, |p| p.t);
        let last = target.map_or(old.legs.len() - 1, |t| t.leg);
        for l in leg..=last {
            // The stretch of leg `l` the skip leaves: after the rest on its own leg, before
            // where the plan goes on on the target's.
            let lo = if l == leg { rest.s } else { f64::NEG_INFINITY };
            let hi = match target {
                Some(t) if t.leg == l => self.points[t.point].s,
                _ => f64::INFINITY,
            };
            // A grind leg's landing is the first sample on its stroke: the stroke before it
            // (less than a segment) is not a skipped stretch.
            let shortest = match old.legs[l].kind {
                LegKind::Grind => old.limits.segment_m,
                _ => 1e-9,
            };
            for (pass, a, b) in self.strokes_of(l) {
                let (a, b) = (a.max(lo), b.min(hi));
                if b - a <= shortest {
                    continue;
                }
                let r = self.legs[l].clone();
                let pts = &self.points[r];
                let ia = pts.partition_point(|p| p.s < a).min(pts.len() - 1);
                let ib = (pts.partition_point(|p| p.s <= b).max(1) - 1).max(ia);
                let from = if a == lo { rest.tool } else { pts[ia].tool };
                let to = pts[ib].tool;
                let length = (to - from).norm();
                let area = length * spacing;
                plan.uncovered.push(Uncovered {
                    pass,
                    from_uv: uv(&from),
                    to_uv: uv(&to),
                    area_m2: area,
                    reason: Exclusion::Skipped,
                    detail: Some(format!("skipped by a replan at t = {t0:.3} s")),
                    polygon_uv: Vec::new(),
                });
                plan.summary.uncovered_area_m2 += area;
            }
        }
        let sm = &mut plan.summary;
        let covered = sm.region_area_m2 - sm.uncovered_area_m2;
        sm.grinding_time_per_m2_s = if covered > 0.0 {
            sm.grinding_time_s / covered
        } else {
            0.0
        };
    }

    /// The strokes of leg `l` as (pass, path position of the start, of the end): a stroke
    /// leg's whole, a grind leg's stroke pieces; none on other legs.
    fn strokes_of(&self, l: usize) -> Vec<(usize, f64, f64)> {
        let leg = &self.plan.legs[l];
        match leg.kind {
            LegKind::Stroke => {
                let r = &self.legs[l];
                let (a, b) = (self.points[r.start].s, self.points[r.end - 1].s);
                vec![(self.pass_of(l), a, b)]
            }
            LegKind::Grind => (leg.pieces.iter())
                .filter(|p| p.kind == LegKind::Stroke)
                .map(|p| (p.pass.unwrap_or(0), p.s_start, p.s_end))
                .collect(),
            _ => Vec::new(),
        }
    }

    /// The pass stroke leg `l` runs along: its sub-path's passes in order, one per step.
    fn pass_of(&self, l: usize) -> usize {
        let legs = &self.plan.legs;
        let sp = legs[l].sub_path;
        let steps = (0..l)
            .filter(|&k| legs[k].sub_path == sp && legs[k].kind == LegKind::Step)
            .count();
        let passes = self.plan.sub_paths.get(sp).map(|p| p.passes.as_slice());
        passes.and_then(|p| p.get(steps)).copied().unwrap_or(0)
    }
}
