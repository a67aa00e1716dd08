//! The continuation's legs, time scaled under the new conditions: the current leg from the
//! state (its remainder's points and rows, the speed and stop caps, the profile), and each
//! later leg from rest to rest.

use std::borrow::Cow;

use rayon::prelude::*;

use super::base::Base;
use super::parts::{admissible, no_profile, LegWork, Loc, Remainder, TransitionAt};
use super::request::{Conditions, ReplanError};
use crate::estop::leg_stop_caps;
use crate::joint_path::PathPoint;
use crate::leg_constraints::LegConstraints;
use crate::model::ActuatorLimits;
use crate::point_rows::PointRows;
use crate::toppra::{self, Pick, Profile, Start};

/// Points per task of the pool (a stop cap is a few microseconds).
const CHUNK: usize = 64;

impl Base {
    /// Rows and points of a whole leg after the current one, and its profile from rest.
    pub(super) fn whole_leg(&self, c: &Conditions, leg: usize) -> Result<LegWork<'_>, ReplanError> {
        self.leg_from(c, leg, self.legs[leg].start)
    }

    /// [`Base::whole_leg`] from its point `first` on (an index into the plan's points: where
    /// a skip lands on a grind leg), from rest.
    pub(super) fn leg_from(
        &self,
        c: &Conditions,
        leg: usize,
        first: usize,
    ) -> Result<LegWork<'_>, ReplanError> {
        let r = first..self.legs[leg].end;
        let points = Cow::Borrowed(&self.points[r.clone()]);
        let rows: Cow<[PointRows]> = if c.rows_changed() {
            Cow::Owned(self.rows_over(c, r.clone()))
        } else {
            Cow::Borrowed(&self.rows[r.clone()])
        };
        let l = &self.plan.legs[leg];
        let work = LegWork {
            leg: Some(leg),
            kind: l.kind,
            sub_path: l.sub_path,
            contact: self.plan.samples[r.start].contact,
            points,
            rows,
            ds: self.leg_ds[leg],
            start: Start::rest(self.leg_ds[leg]),
            profile: no_profile(),
        };
        self.timed_from_rest(c, work, leg)
    }

    /// `work`'s profile from rest to rest (`leg`: the original leg an error names).
    pub(super) fn timed_from_rest<'a>(
        &self,
        c: &Conditions,
        mut work: LegWork<'a>,
        leg: usize,
    ) -> Result<LegWork<'a>, ReplanError> {
        let caps = self.caps(c, &self.actuators, &work.rows, &work.points, None);
        let limits = LegConstraints::new(&work.rows, &caps, c.tool_accel, &self.actuators);
        work.profile = toppra::solve(&limits.set()?, work.ds, work.start)
            .and_then(toppra::check_crossable)
            .map_err(|source| ReplanError::Infeasible { leg, source })?;
        Ok(work)
    }

    /// The rows of the plan's points `range` under `c`, made on the pool.
    fn rows_over(&self, c: &Conditions, range: std::ops::Range<usize>) -> Vec<PointRows> {
        self.rows_on_pool(c, range).collect()
    }

    /// [`Base::rows_over`] as they are made, to be collected where they are kept.
    fn rows_on_pool<'s>(
        &'s self,
        c: &'s Conditions,
        range: std::ops::Range<usize>,
    ) -> impl IndexedParallelIterator<Item = PointRows> + 's {
        range
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|i| self.rows_under(c, i))
    }

    /// ṡ² caps at every point of a leg's remainder: speeds (`lifted` above where braking
    /// from a faster state has not reached them yet), and the stop from each point.
    pub(super) fn caps(
        &self,
        c: &Conditions,
        lim: &ActuatorLimits,
        rows: &[PointRows],
        points: &[PathPoint],
        lifted: Option<&[f64]>,
    ) -> Vec<f64> {
        let start: Vec<f64> = match lifted {
            Some(l) => rows
                .iter()
                .zip(l)
                .map(|(r, l)| r.speed_cap.max(*l))
                .collect(),
            None => rows.iter().map(|r| r.speed_cap).collect(),
        };
        leg_stop_caps(
            &self.ctx.polygon,
            lim,
            rows,
            points,
            c.stop_distance,
            &start,
        )
    }

    /// The current leg from `loc` to the plan's point `end` (exclusive): its profile from the
    /// state, or the transition back into the limits followed by the profile from there.
    pub(super) fn current_leg(
        &self,
        c: &Conditions,
        loc: &Loc,
        end: usize,
    ) -> Result<(LegWork<'_>, Option<TransitionAt>), ReplanError> {
        let leg = loc.leg;
        let rem = self.remaining(c, loc, end);
        let ds = self.leg_ds[leg];
        let infeasible = |source| ReplanError::Infeasible { leg, source };
        if rem.points.len() == 2 && rem.start.x0 == 0.0 {
            // From rest to rest over one segment of constant s̈ the time is infinite (a
            // resume whose stop ended inside the leg's last segment).
            let left = rem.points[1].s - rem.points[0].s;
            return Err(infeasible(toppra::Infeasible {
                index: 0,
                why: format!(
                    "the state is at rest {left:.3e} before the leg's end, less than one segment: too short to move from rest to rest"
                ),
            }));
        }
        let caps = self.caps_from_state(c, &rem);
        let limits = LegConstraints::new(&rem.rows, &caps, c.tool_accel, &self.actuators);
        let set = limits.set()?;
        let sets = toppra::controllable_sets(&set, ds, rem.start).map_err(infeasible)?;
        if admissible(rem.start, &sets) {
            let p = toppra::forward(&set, &sets, ds, rem.start, Pick::Greatest);
            let p = toppra::check_crossable(p).map_err(infeasible)?;
            return Ok((self.current_work(leg, rem, p), None));
        }
        let v_old = self.plan.tool_speed_limit_at(loc.t);
        self.transition(c, leg, v_old, rem, &caps, &sets)
    }

    /// The current leg `leg`'s remainder `rem` with its profile.
    pub(super) fn current_work<'a>(
        &self,
        leg: usize,
        rem: Remainder<'a>,
        profile: Profile,
    ) -> LegWork<'a> {
        let l = &self.plan.legs[leg];
        LegWork {
            leg: Some(leg),
            kind: l.kind,
            sub_path: l.sub_path,
            contact: self.plan.samples[self.legs[leg].start].contact,
            points: rem.points,
            rows: rem.rows,
            ds: self.leg_ds[leg],
            start: rem.start,
            profile,
        }
    }

    /// Whether the state can come to rest at the remaining current leg's point `end - 1`
    /// (an index into the plan's points) within every row: a skip's braking.
    pub(super) fn rests_before(&self, c: &Conditions, loc: &Loc, end: usize) -> bool {
        let rem = self.remaining(c, loc, end);
        if rem.points.len() < 2 {
            return false;
        }
        let caps = self.caps_from_state(c, &rem);
        let limits = LegConstraints::new(&rem.rows, &caps, c.tool_accel, &self.actuators);
        (limits.set().ok())
            .and_then(|set| toppra::controllable_sets(&set, self.leg_ds[loc.leg], rem.start).ok())
            .is_some_and(|sets| admissible(rem.start, &sets))
    }

    /// The speed and stop caps of a remainder: the state's own speed within verify's
    /// tolerance of its cap (a state between two samples can be: the tool gain is not linear
    /// between them) is at it.
    fn caps_from_state(&self, c: &Conditions, rem: &Remainder) -> Vec<f64> {
        let mut at_state = vec![0.0; rem.rows.len()];
        at_state[0] = rem
            .start
            .x0
            .min(rem.rows[0].speed_cap * (1.0 + 2.0 * plan_format::REL_TOL));
        self.caps(c, &self.actuators, &rem.rows, &rem.points, Some(&at_state))
    }

    /// The current leg's remainder from the state to `end` (exclusive, an index into the
    /// plan's points), its rows under `c`.
    fn remaining(&self, c: &Conditions, loc: &Loc, end: usize) -> Remainder<'_> {
        let leg = loc.leg;
        let r = loc.k..end;
        let ds = self.leg_ds[leg];
        let unchanged = !c.rows_changed();
        // The remaining points: the state's own (interpolated between two samples) first.
        if loc.off == 0.0 {
            let rows = if unchanged {
                Cow::Borrowed(&self.rows[loc.k..r.end])
            } else {
                Cow::Owned(self.rows_over(c, loc.k..r.end))
            };
            Remainder {
                points: Cow::Borrowed(&self.points[loc.k..r.end]),
                rows,
                start: Start {
                    x0: loc.sd * loc.sd,
                    first_ds: ds,
                },
            }
        } else {
            let (p, row) = self.point_between(c, loc);
            // A first segment much shorter than the grid's would turn any rounding of the
            // state into a large s̈ on it: the state then joins the sample after the next.
            let mut next = loc.k + 1;
            if self.points[next].s - p.s < 0.5 * ds && next + 1 < r.end {
                next += 1;
            }
            let mut points = Vec::with_capacity(r.end - next + 1);
            points.push(p);
            points.extend_from_slice(&self.points[next..r.end]);
            let mut rows = Vec::with_capacity(r.end - next + 1);
            rows.push(row);
            rows.par_extend(self.rows_on_pool(c, next..r.end));
            let first_ds = self.points[next].s - p.s;
            Remainder {
                points: Cow::Owned(points),
                rows: Cow::Owned(rows),
                start: Start {
                    x0: loc.sd * loc.sd,
                    first_ds,
                },
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estop::{estop_cap, estop_margins, leg_stop_margins_on, stop_distance};
    use plan_format::plan::Changes;

    /// The demo wall's plan and its base.
    fn demo_wall() -> (plan_format::plan::Plan, Base) {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let path = root.join("examples/wall.yaml");
        let text = std::fs::read_to_string(&path).expect("example");
        let sc = crate::Scenario::from_str(&text, &path).expect("scenario");
        let plan = sc.solve().map(crate::Trajectory::into_plan).expect("plan");
        let base = Base::new(&plan).expect("base");
        (plan, base)
    }

    /// Each leg's rows under the plan's own conditions and after a force change, one row
    /// poisoned with a NaN on leg 3.
    fn leg_rows(
        plan: &plan_format::plan::Plan,
        base: &Base,
    ) -> Vec<(Conditions, usize, Vec<PointRows>)> {
        let force = Changes {
            normal_force_n: Some(plan.process.normal_force_n * 1.6),
            ..Default::default()
        };
        let mut out = Vec::new();
        for changes in [Changes::default(), force] {
            let c = Conditions::of(plan, &changes).expect("conditions");
            for (leg, r) in base.legs.iter().enumerate() {
                let mut rows: Vec<PointRows> = r.clone().map(|i| base.rows_under(&c, i)).collect();
                if leg == 3 {
                    let mid = rows.len() / 2;
                    rows[mid].zmp.rows[0].b = f64::NAN;
                    rows[mid + 5].zmp.terms_sd2.num_x = f64::NAN;
                }
                out.push((c, leg, rows));
            }
        }
        out
    }

    /// After a force change a sample's rows get new constants only; they equal the rows
    /// made anew from the changed sums for the plan's line to the last bit.
    #[test]
    fn a_force_change_swaps_the_constants_of_the_rows() {
        let (plan, base) = demo_wall();
        let force = Changes {
            normal_force_n: Some(plan.process.normal_force_n * 1.6),
            ..Default::default()
        };
        let c = Conditions::of(&plan, &force).expect("conditions");
        let mut contact = 0;
        for i in 0..plan.samples.len() {
            let r = base.rows_under(&c, i);
            let anew = super::super::base::relined(&r, &base.ctx.polygon, c.lambda_rows());
            assert_eq!(r.zmp.as_slice(), anew.as_slice(), "sample {i}");
            contact += usize::from(
                plan.samples[i].contact && r.zmp.rows[0].c != base.rows[i].zmp.rows[0].c,
            );
        }
        assert!(contact > 1000, "{contact}");
    }

    /// Every leg's stop caps of the demo wall, with some caps lifted: [`leg_stop_caps`]
    /// leaves rows out and must give [`estop_cap`]'s caps to the last bit.
    #[test]
    fn leg_caps_equal_the_stop_by_stop_caps() {
        let (plan, base) = demo_wall();
        let (mut compared, mut below_speed_cap) = (0, 0);
        for (c, leg, rows) in leg_rows(&plan, &base) {
            let points = &base.points[base.legs[leg].clone()];
            let lifted: Vec<f64> = (0..rows.len())
                .map(|i| {
                    if i % 7 == 0 {
                        3.0 * rows[i].speed_cap
                    } else {
                        0.0
                    }
                })
                .collect();
            let caps = base.caps(&c, &base.actuators, &rows, points, Some(&lifted));
            let s_end = points[points.len() - 1].s;
            for (i, cap) in caps.iter().enumerate() {
                let d = stop_distance(c.stop_distance, rows[i].tool_dir.norm(), points[i].s, s_end);
                let start = rows[i].speed_cap.max(lifted[i]);
                let want = estop_cap(
                    &base.ctx.polygon,
                    &base.actuators,
                    &rows,
                    points,
                    i,
                    d,
                    start,
                );
                assert_eq!(
                    cap.to_bits(),
                    want.to_bits(),
                    "leg {leg} point {i}: {cap} vs {want}"
                );
                compared += 1;
                below_speed_cap += usize::from(want < start);
            }
        }
        // The stop binds somewhere, so the comparison covers rows that cap.
        assert!(
            compared > 10_000 && below_speed_cap > 100,
            "{compared} {below_speed_cap}"
        );
    }

    /// Every leg's stop margins of the demo wall at its planned speeds, and at speeds that
    /// vary from point to point: [`crate::estop::leg_stop_margins`] evaluates the ZMP's
    /// margins from sums projected on the edges, four points at a time where it can (and one
    /// at a time), and must give [`estop_margins`]'s within rounding.
    #[test]
    fn leg_stop_margins_equal_the_stop_by_stop_margins() {
        let (plan, base) = demo_wall();
        let mut compared = 0;
        for (c, leg, rows) in leg_rows(&plan, &base) {
            let r = base.legs[leg].clone();
            let points = &base.points[r.clone()];
            let planned: Vec<f64> = plan.samples[r].iter().map(|s| s.sd * s.sd).collect();
            let uneven: Vec<f64> = (planned.iter().enumerate())
                .map(|(i, x)| x * (1.0 + 0.5 * ((i % 13) as f64 / 13.0 - 0.5)))
                .collect();
            let s_end = points[points.len() - 1].s;
            for (x, simd) in [(planned.clone(), true), (uneven, true), (planned, false)] {
                let polygon = &base.ctx.polygon;
                let got = leg_stop_margins_on(polygon, &rows, points, c.stop_distance, &x, simd);
                for (i, m) in got.iter().enumerate() {
                    let d =
                        stop_distance(c.stop_distance, rows[i].tool_dir.norm(), points[i].s, s_end);
                    let want = estop_margins(&base.ctx.polygon, &rows, points, i, d, x[i]);
                    let close = |a: f64, b: f64| {
                        a == b
                            || (a - b).abs() <= 1e-12 * (1.0 + a.abs())
                            || (a.is_nan() && b.is_nan())
                    };
                    assert!(
                        close(m.s_long, want.s_long) && close(m.s_lat, want.s_lat),
                        "leg {leg} point {i}: {m:?} vs {want:?}"
                    );
                    compared += 1;
                }
            }
        }
        assert!(compared > 20_000, "{compared}");
    }
}
