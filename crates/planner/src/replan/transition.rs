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
    /// and the time-optimal rest of the leg from where the state is back inside. `v_old` is
    /// the tool speed limit in force at the state.
    pub(super) fn transition<'a>(
        &self,
        c: &Conditions,
        leg: usize,
        v_old: f64,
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
        let robot = &self.ctx.robot;
        let before: Vec<f64> = (rows.iter())
            .map(|r| speed_cap(robot, v_old, &r.tool_dir, &r.dq))
            .collect();
        let lift: Vec<f64> = before.iter().zip(&brake).map(|(a, b)| a.max(*b)).collect();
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
        let n = rows.len();
        let (mut kind, mut profile, mut back_at) = (kind, least, n - 1);
        // Back inside the new limits where the state enters the sets of the new rows and
        // speed caps; from there the time-optimal profile.
        if let Some(m) = (1..n).find(|&m| profile.x[m] <= sets[m].1 && profile.x[m] >= sets[m].0) {
            profile = self.then_greatest(c, rows, caps, sets, profile, m, ds)?;
            back_at = m;
        }
        let mut profile = toppra::check_crossable(profile).map_err(infeasible)?;
        let mut keeps = self.keeps_limits(c, &rem, &profile, back_at, &before);
        // Relaxing the rows leaves a limit: braking at the e-stop's deceleration until back
        // inside may keep them all (the rows are stricter than the limits: the guard band,
        // the rows' share of the actuators, the stops' extra margin).
        if kind == TransitionKind::BelowCritical && !keeps {
            if let Some((p, m)) = self.stop_braking(c, &rem, caps, sets, ds)? {
                if self.keeps_limits(c, &rem, &p, m, &before) {
                    (kind, profile, back_at, keeps) = (TransitionKind::StopBraking, p, m, true);
                }
            }
        }
        let at = TransitionAt {
            kind,
            relaxed_by: if kind == TransitionKind::StopBraking {
                0.0
            } else {
                eps
            },
            back_at,
            tool_speed_before: v_old,
            keeps_every_limit: keeps,
        };
        Ok((self.current_work(leg, rem, profile), Some(at)))
    }

    /// `head` up to point `m` (where it is back inside the new sets `sets`), then the
    /// time-optimal profile from there under the new rows and caps.
    #[allow(clippy::too_many_arguments)]
    fn then_greatest(
        &self,
        c: &Conditions,
        rows: &[PointRows],
        caps: &[f64],
        sets: &[(f64, f64)],
        head: Profile,
        m: usize,
        ds: f64,
    ) -> Result<Profile, ReplanError> {
        if m + 1 >= rows.len() {
            return Ok(head);
        }
        let rest = Start {
            x0: head.x[m],
            first_ds: ds,
        };
        let limits = LegConstraints::new(&rows[m..], &caps[m..], c.tool_accel, &self.actuators);
        let tail = toppra::forward(&limits.set()?, &sets[m..], ds, rest, Pick::Greatest);
        let mut x = head.x[..m].to_vec();
        x.extend_from_slice(&tail.x);
        let mut u = head.u[..m].to_vec();
        u.extend_from_slice(&tail.u);
        Ok(Profile { x, u })
    }

    /// The category-1 stop's braking from the state (ṡ² = ṡ₀²(1 − Δs/d)) until it is back
    /// inside the new sets, then the time-optimal profile; with that point. None when the
    /// stop comes to rest first outside them.
    fn stop_braking(
        &self,
        c: &Conditions,
        rem: &Remainder,
        caps: &[f64],
        sets: &[(f64, f64)],
        ds: f64,
    ) -> Result<Option<(Profile, usize)>, ReplanError> {
        let (points, rows, x0) = (&rem.points[..], &rem.rows[..], rem.start.x0);
        let s0 = points[0].s;
        let s_end = points[points.len() - 1].s;
        let d = stop_distance(c.stop_distance, rows[0].tool_dir.norm(), s0, s_end);
        if d <= 0.0 {
            return Ok(None);
        }
        let x: Vec<f64> = (points.iter())
            .map(|p| x0 * (1.0 - (p.s - s0) / d).max(0.0))
            .collect();
        let Some(m) = (1..x.len()).find(|&m| x[m] <= sets[m].1 && x[m] >= sets[m].0) else {
            return Ok(None);
        };
        let u: Vec<f64> = (0..x.len() - 1)
            .map(|i| (x[i + 1] - x[i]) / (2.0 * (points[i + 1].s - points[i].s)))
            .collect();
        let p = self.then_greatest(c, rows, caps, sets, Profile { x, u }, m, ds)?;
        Ok(Some((p, m)))
    }

    /// Whether profile `p` over `rem` up to point `m` keeps every limit — not the rows'
    /// guard band, share of the actuators or the stops' extra margin, but what verify holds
    /// a plan to: margins ≥ λ_DC at both ends of every segment and of the stops from every
    /// point, the actuators within their limits (moving and stopping), and the speed caps
    /// `before` (with verify's slack: the state's own speed within the interpolation error).
    fn keeps_limits(
        &self,
        c: &Conditions,
        rem: &Remainder,
        p: &Profile,
        m: usize,
        before: &[f64],
    ) -> bool {
        let (points, rows) = (&rem.points[..], &rem.rows[..]);
        let (polygon, lim, lambda) = (&self.ctx.polygon, &self.actuators, c.critical);
        let margin = |i: usize, u: f64, x: f64| {
            let t = rows[i].zmp.terms_at(u, x);
            finite_margin(
                t.zmp()
                    .map_or(Margins::LIFT_OFF, |z| polygon.margins(&z))
                    .min(),
            )
        };
        let s_end = points[points.len() - 1].s;
        let m = m.min(rows.len() - 1);
        (0..=m).all(|i| {
            let (u, x) = (p.u[i.min(p.u.len() - 1)], p.x[i]);
            let segment = i == m || margin(i + 1, u, p.x[i + 1]) >= lambda;
            let t = &rows[i].zmp.torque;
            let moving = lim.use_of(
                &(t.constant + t.sdd * u + t.sd2 * x),
                &(rows[i].dq * u + rows[i].ddq * x),
            );
            let d = stop_distance(c.stop_distance, rows[i].tool_dir.norm(), points[i].s, s_end);
            let stop_m = estop_margins(polygon, rows, points, i, d, x).min();
            let stop_use = estop_actuator_use(lim, rows, points, i, d, x);
            // The state is the old plan's motion between two of its samples, over the cap
            // the rows give there by at most the interpolation's error, which verify allows.
            let tol = if i == 0 { 1e-4 } else { plan_format::REL_TOL };
            let speed = x <= before[i] * (1.0 + tol).powi(2);
            margin(i, u, x) >= lambda
                && segment
                && moving <= 1.0
                && finite_margin(stop_m) >= lambda
                && stop_use <= 1.0
                && speed
        })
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
