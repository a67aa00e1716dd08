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
use crate::model::Model;
use crate::path::LegKind;
use crate::problem::Problem;
use crate::toppra::Start;
use plan_format::plan::Plan;

mod air;

/// Where a skip goes on: the original's leg `leg` and everything after it; with
/// `own_approach`, `leg` is the original's air approach to a sub-path, which the transfer
/// goes to the start of (else the skip adds an approach to `leg`'s first point).
#[derive(Debug, Clone, Copy)]
struct Target {
    leg: usize,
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
        if kind != LegKind::Stroke {
            return Err(ReplanError::Skip(format!(
                "the state is on leg {leg}, a {kind:?} leg; only a stroke's rest can be skipped"
            )));
        }
        let targets = self.skip_targets(leg, skip);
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
            let rest: Result<Vec<_>, _> = (t.leg..self.legs.len())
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
            },
            started,
        );
        self.report_skipped(&mut plan, &rest_at.tool, leg, target.map(|t| t.leg));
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

    /// Where the plan goes on: the stroke after the next step of this sub-path (next pass),
    /// else a later sub-path's approach (the original's own air leg down to its first
    /// stroke, or the start of the transfers before it), the candidates in the order they
    /// are tried; `[None]` when nothing is left.
    fn skip_targets(&self, leg: usize, skip: Skip) -> Vec<Option<Target>> {
        let legs = &self.plan.legs;
        let sub_path = legs[leg].sub_path;
        let next_pass = || {
            (leg + 1..legs.len())
                .take_while(|&l| legs[l].sub_path == sub_path)
                .find(|&l| legs[l].kind == LegKind::Step)
                .map(|step| step + 1)
                .filter(|&l| l < legs.len() && legs[l].kind == LegKind::Stroke)
                .map(|leg| Target {
                    leg,
                    own_approach: false,
                })
        };
        let next_sub_path = || {
            let stroke = (leg + 1..legs.len())
                .find(|&l| legs[l].sub_path != sub_path && legs[l].kind == LegKind::Stroke)?;
            if legs[stroke - 1].kind != LegKind::Air {
                return Some(vec![Target {
                    leg: stroke,
                    own_approach: false,
                }]);
            }
            // Straight to the original's approach, else to the start of its transfers
            // (above the end of the sub-path it leaves) and along them.
            let mut first_transfer = stroke - 1;
            while first_transfer > leg + 1 && legs[first_transfer - 1].kind == LegKind::Transfer {
                first_transfer -= 1;
            }
            let own = |leg| Target {
                leg,
                own_approach: true,
            };
            let mut v = vec![own(stroke - 1)];
            if first_transfer < stroke - 1 {
                v.push(own(first_transfer));
            }
            Some(v)
        };
        match skip {
            Skip::NextPass => next_pass().map(|t| vec![t]).or_else(next_sub_path),
            Skip::NextSubPath => next_sub_path(),
        }
        .map_or(vec![None], |v| v.into_iter().map(Some).collect())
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

    /// Adds what the skip leaves to `plan.uncovered`: the stroke from tool point `rest`
    /// to its leg's end, and every stroke between that leg and `target` (all later ones without
    /// a target). Each stretch's area is its length times the pass spacing.
    fn report_skipped(
        &self,
        plan: &mut Plan,
        rest: &Vector3<f64>,
        leg: usize,
        target: Option<usize>,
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
        let mut stretch = |a: &Vector3<f64>, l: usize| {
            let b = &self.points[self.legs[l].end - 1].tool;
            let length = (b - a).norm();
            if length <= 1e-9 {
                return;
            }
            let area = length * spacing;
            plan.uncovered.push(Uncovered {
                pass: self.pass_of(l),
                from_uv: uv(a),
                to_uv: uv(b),
                area_m2: area,
                reason: Exclusion::Skipped,
                detail: Some(format!("skipped by a replan at t = {t0:.3} s")),
                polygon_uv: Vec::new(),
            });
            plan.summary.uncovered_area_m2 += area;
        };
        stretch(rest, leg);
        let last = target.unwrap_or(old.legs.len());
        for l in leg + 1..last {
            if old.legs[l].kind == LegKind::Stroke {
                stretch(&self.points[self.legs[l].start].tool, l);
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
