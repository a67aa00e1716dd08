//! A state the new conditions do not admit: the least violation that continues (braking
//! towards the new speed limits, or every row relaxed alike by the least ε found by
//! bisection), the time-optimal rest of the leg from where the state is back inside, and
//! the error when not even the support polygon's edge can be kept.

use zmp::Margins;

use super::base::{relined, Base};
use super::parts::{admissible, LegWork, Remainder, TransitionAt, TransitionKind};
use super::request::{Conditions, ReplanError};
use crate::estop::{estop_actuator_use, estop_margins, stop_distance};
use crate::leg_constraints::LegConstraints;
use crate::model::ActuatorLimits;
use crate::point_rows::{speed_cap, PointRows};
use crate::toppra::{self, Pick, Profile, Start};
use plan_format::plan::finite_margin;

/// The remainder's rows, caps and actuator limits relaxed by some ε, and the controllable
/// sets from the state under them (none if the rows admit no motion).
struct Relaxed {
    rows: Vec<PointRows>,
    caps: Vec<f64>,
    sets: Option<Vec<(f64, f64)>>,
    lim: ActuatorLimits,
}

impl Base {
    /// The state is not admissible in the new sets `sets` (under the speed and stop caps
    /// `caps`) of current leg `leg`'s remainder `rem`: the least violation that continues,
    /// and the time-optimal rest of the leg from where the state is back inside.
    pub(super) fn transition<'a>(
        &self,
        c: &Conditions,
        leg: usize,
        rem: Remainder<'a>,
        caps: &[f64],
        sets: &[(f64, f64)],
    ) -> Result<(LegWork<'a>, Option<TransitionAt>), ReplanError> {
        let ds = self.leg_ds[leg];
        let infeasible = |source| ReplanError::Infeasible { leg, source };
        let a_max = c.tool_accel;
        let lim = &self.actuators;
        let (points, rows, start) = (&rem.points[..], &rem.rows[..], rem.start);
        // Faster than the new speed caps allow: until the state is back under them, the
        // original's speed limits hold (and the category-1 stop's deceleration from the
        // state, where the rows changed too), and it brakes as hard as the rows allow.
        let brake = braking(c, &rem);
        let v_old = self.plan.limits.tool_speed_m_s;
        let robot = &self.ctx.robot;
        let lift: Vec<f64> = (rows.iter().zip(&brake))
            .map(|(r, b)| speed_cap(robot, v_old, &r.tool_dir, &r.dq).max(*b))
            .collect();
        let caps_l = self.caps(c, lim, rows, points, Some(&lift));
        let limits_l = LegConstraints::new(rows, &caps_l, a_max, lim);
        let set_l = limits_l.set()?;
        let sets_l = toppra::controllable_sets(&set_l, ds, start).map_err(infeasible)?;
        let (kind, eps, relaxed) = if admissible(start, &sets_l) {
            (TransitionKind::SlowingDown, 0.0, None)
        } else {
            let (eps, relaxed) = self.least_relaxation(c, &rem, &brake, ds)?;
            (TransitionKind::BelowCritical, eps, Some(relaxed))
        };
        // The transition: brake towards the sets of the new rows (as hard as the relaxed
        // rows allow, no harder than needed) until the state is inside them, then the
        // time-optimal profile from there.
        let target: Vec<f64> = sets.iter().map(|s| s.1).collect();
        let toward = Pick::Toward(&target);
        let least = match &relaxed {
            Some(Relaxed {
                rows: rr,
                caps: rc,
                sets: Some(rs),
                lim: rl,
            }) => {
                let limits = LegConstraints::new(rr, rc, a_max, rl);
                toppra::forward(&limits.set()?, rs, ds, start, toward)
            }
            _ => toppra::forward(&set_l, &sets_l, ds, start, toward),
        };
        // Back inside the new limits where the state enters the sets of the new rows and
        // speed caps.
        let n = rows.len();
        let back = (1..n).find(|&m| least.x[m] <= sets[m].1 && least.x[m] >= sets[m].0);
        let profile = match back {
            Some(m) if m + 1 < n => {
                let rest = Start {
                    x0: least.x[m],
                    first_ds: ds,
                };
                let limits = LegConstraints::new(&rows[m..], &caps[m..], a_max, lim);
                let tail = toppra::forward(&limits.set()?, &sets[m..], ds, rest, Pick::Greatest);
                let mut x = least.x[..m].to_vec();
                x.extend_from_slice(&tail.x);
                let mut u = least.u[..m].to_vec();
                u.extend_from_slice(&tail.u);
                Profile { x, u }
            }
            _ => least,
        };
        let back_at = back.unwrap_or(n - 1);
        let profile = toppra::check_crossable(profile).map_err(infeasible)?;
        let at = TransitionAt {
            kind,
            relaxed_by: eps,
            back_at,
        };
        Ok((self.current_work(leg, rem, profile), Some(at)))
    }

    /// Below the line or over an actuator limit: the least relaxation ε from which the
    /// state can be continued, by bisection (the sets grow with ε), and the rows so relaxed.
    /// Every row is relaxed by the same ε, in its own percent: the critical line is moved
    /// out by ε points, the actuator limits raised by ε % (a stop from a fast state can need
    /// more torque than the drives have while the ZMP is far inside).
    fn least_relaxation(
        &self,
        c: &Conditions,
        rem: &Remainder,
        brake: &[f64],
        ds: f64,
    ) -> Result<(f64, Relaxed), ReplanError> {
        let lambda = c.lambda_rows();
        let ok = |e: f64| {
            let r = self.relaxed(c, rem, brake, ds, e);
            r.sets.is_some_and(|s| admissible(rem.start, &s))
        };
        if !ok(lambda) {
            return Err(self.unrecoverable(c, rem, lambda));
        }
        let (mut lo, mut hi) = (0.0, lambda);
        while hi - lo > 1e-6 {
            let mid = 0.5 * (lo + hi);
            if ok(mid) {
                hi = mid
            } else {
                lo = mid
            }
        }
        Ok((hi, self.relaxed(c, rem, brake, ds, hi)))
    }

    /// `rem`'s rows with the critical line moved out by `eps` points and the actuator
    /// limits raised by `eps` %, their caps (lifted to `brake`) and sets.
    fn relaxed(
        &self,
        c: &Conditions,
        rem: &Remainder,
        brake: &[f64],
        ds: f64,
        eps: f64,
    ) -> Relaxed {
        let lambda = c.lambda_rows();
        let rows: Vec<PointRows> = rem
            .rows
            .iter()
            .map(|r| {
                let mut r = *r;
                r.zmp = relined(&r, &self.ctx.polygon, lambda - eps);
                r
            })
            .collect();
        let lim = self.actuators.scaled(1.0 + eps / 100.0);
        let caps = self.caps(c, &lim, &rows, &rem.points, Some(brake));
        let limits = LegConstraints::new(&rows, &caps, c.tool_accel, &lim);
        let sets =
            (limits.set().ok()).and_then(|set| toppra::controllable_sets(&set, ds, rem.start).ok());
        Relaxed {
            rows,
            caps,
            sets,
            lim,
        }
    }

    /// The error when not even the support polygon's edge can be kept: the margins at the
    /// state (with the least harmful s̈ the rows see) and of the stop from it.
    fn unrecoverable(&self, c: &Conditions, rem: &Remainder, relaxed_by: f64) -> ReplanError {
        let (rows, points, start) = (&rem.rows[..], &rem.points[..], rem.start);
        let r = &rows[0];
        let polygon = &self.ctx.polygon;
        let margin = |t: zmp::ZmpTerms| {
            t.zmp()
                .map_or(Margins::LIFT_OFF, |z| polygon.margins(&z))
                .min()
        };
        // Best over a range of s̈ the rows could take (braking hard to accelerating hard).
        let a = c.tool_accel.unwrap_or(10.0);
        let best = (-20..=20)
            .map(|k| margin(r.zmp.terms_at(a * k as f64 / 20.0, start.x0)))
            .fold(f64::NEG_INFINITY, f64::max);
        let s_end = points[points.len() - 1].s;
        let d = stop_distance(c.stop_distance, r.tool_dir.norm(), points[0].s, s_end);
        let stop = estop_margins(polygon, rows, points, 0, d, start.x0).min();
        let stop_use = estop_actuator_use(&self.actuators, rows, points, 0, d, start.x0);
        ReplanError::Unrecoverable {
            margin_percent: finite_margin(best),
            stop_margin_percent: finite_margin(stop),
            stop_actuator_use_percent: 100.0 * stop_use,
            actuator_cap_percent: 100.0 + relaxed_by,
        }
    }
}

/// ṡ² along `rem` under the category-1 stop's deceleration from the state (the plan's stop
/// from here, so its states are the ones the stop caps have kept inside the lines): what
/// the speed caps are lifted to until the state gets below them.
fn braking(c: &Conditions, rem: &Remainder) -> Vec<f64> {
    let (points, rows) = (&rem.points, &rem.rows);
    let s0 = points[0].s;
    let d = stop_distance(
        c.stop_distance,
        rows[0].tool_dir.norm(),
        s0,
        points[points.len() - 1].s,
    );
    points
        .iter()
        .map(|p| rem.start.x0 * (1.0 - (p.s - s0) / d).max(0.0))
        .collect()
}
