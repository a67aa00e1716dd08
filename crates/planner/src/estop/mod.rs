//! The emergency stop from every point: how far it brakes, the cap on ṡ² it puts on the
//! plan (its ZMP rows kept [`STOP_EXTRA_PERCENT`] inside the planned line, its actuators
//! within [`crate::point_rows::STOP_TORQUE_USE`]), and its worst margins at the planned speed.

use zmp::{Margins, SupportPolygon};

use crate::joint_path::PathPoint;
use crate::model::ActuatorLimits;
use crate::point_rows::PointRows;

/// Extra margin (percentage points) the emergency stop keeps on top of the guard band: a stop
/// brakes hard over a few samples, and the margins along it vary fastest.
pub(crate) const STOP_EXTRA_PERCENT: f64 = 0.3;

/// Path-parameter distance over which a stop from a point brakes: d_stop of tool travel
/// (`tool_gain` = tool metres per unit of s, 1 on Cartesian legs), or what is left of the
/// leg if that is shorter (the stop follows the path and the path ends there).
pub(crate) fn stop_distance(d_stop_m: f64, tool_gain: f64, s_i: f64, s_leg_end: f64) -> f64 {
    (d_stop_m / tool_gain.max(1e-9)).min(s_leg_end - s_i)
}

/// Points along a stop from point `i` of one leg's `points` over distance `d` where it is
/// evaluated: every sample it passes, and the sample at or after its end (with the end's
/// speed, ṡ = 0), as (distance from the start at which the state is evaluated, index in the
/// leg).
pub(crate) fn stop_points(
    points: &[PathPoint],
    i: usize,
    d: f64,
    mut visit: impl FnMut(f64, usize) -> bool,
) {
    let s_i = points[i].s;
    for (j, p) in points.iter().enumerate().skip(i) {
        let x = (p.s - s_i).min(d);
        if !visit(x, j) || x >= d {
            return;
        }
    }
}

mod caps;
mod margins;
mod window;

pub(crate) use caps::leg_stop_caps;
pub(crate) use margins::leg_stop_margins;
#[cfg(test)]
pub(crate) use margins::leg_stop_margins_on;

/// Cap on ṡ² at point `i` (at most `cap`: the point's speed cap, or a replan's lifted one
/// where a faster state is still braking towards it) so that a category-1 stop (constant
/// deceleration over the stop distance d, along the path) keeps every row satisfied,
/// [`STOP_EXTRA_PERCENT`] inside the planned line: ṡ²(x) = v²(1 − x/d), s̈ = −v²/(2d), both
/// linear in v². `rows` and `points` are one leg's, `i` indexes them. (A whole leg's caps
/// are [`leg_stop_caps`]: the same values, each point's rows made once.)
#[cfg(test)]
pub(crate) fn estop_cap(
    polygon: &SupportPolygon,
    lim: &ActuatorLimits,
    rows: &[PointRows],
    points: &[PathPoint],
    i: usize,
    d: f64,
    cap: f64,
) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let half_inv_d = 0.5 / d;
    // Starting from the point's speed cap (the caller takes the minimum anyway) lets the
    // actuator shortcut below apply from the first stop point on.
    let mut cap = cap;
    stop_points(points, i, d, |x, j| {
        let f = 1.0 - x / d;
        let z = &rows[j].zmp;
        // The plan's lines moved in by the stop's extra margin, and N ≥ N_min as it is.
        let zmp_rows = z
            .edge_rows_inset(polygon, STOP_EXTRA_PERCENT)
            .chain(z.normal_row().iter().copied());
        for zmp::LinearRow { a, b, c } in zmp_rows {
            if !lower_cap(&mut cap, -a * half_inv_d + b * f, c) {
                return false;
            }
        }
        actuator_rows_cap(lim, &rows[j], &mut cap, half_inv_d, f)
    });
    cap
}

/// Row coef·v² + c ≤ 0 of a stop: cap ← min(cap, −c/coef), dividing only when the cap
/// shrinks; written so that a NaN row gives cap 0 (NaN.max(0) = 0), never no cap. False
/// when the row fails even at rest (cap 0, nothing more to look at).
// The negated comparisons are deliberate: a NaN row must cap the speed, not vanish.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn lower_cap(cap: &mut f64, coef: f64, c: f64) -> bool {
    if coef > 0.0 {
        if !(-c >= *cap * coef) {
            *cap = (-c / coef).max(0.0);
        }
    } else if !(c <= 0.0) {
        *cap = 0.0;
        return false;
    }
    true
}

/// The actuator rows of a stop at point `p` (1/(2d) = `half_inv_d`, ṡ² = v²·`f`): a
/// category-1 stop brakes under power, the drives' torques (and accelerations) stay within
/// their limits, |value₀ + coef·v²| ≤ limit as two rows per joint. False as
/// [`lower_cap`].
fn actuator_rows_cap(
    lim: &ActuatorLimits,
    p: &PointRows,
    cap: &mut f64,
    half_inv_d: f64,
    f: f64,
) -> bool {
    if cap.is_finite() && *cap * half_inv_d.max(1.0) <= p.actuator_slack {
        // Every |s̈| ≤ ṡ²/(2d) and ṡ² ≤ cap along the stop keeps each actuator row slack.
        return true;
    }
    let t = &p.zmp.torque;
    for k in 0..lim.dof {
        let effort = p.stop_torque_use() * lim.effort[k];
        if effort.is_finite() {
            let coef = -t.sdd[k] * half_inv_d + t.sd2[k] * f;
            if !lower_cap(cap, coef, t.constant[k] - effort)
                || !lower_cap(cap, -coef, -t.constant[k] - effort)
            {
                return false;
            }
        }
        let accel = p.stop_torque_use() * lim.accel[k];
        if accel.is_finite() {
            let coef = -p.dq[k] * half_inv_d + p.ddq[k] * f;
            if !lower_cap(cap, coef, -accel) || !lower_cap(cap, -coef, -accel) {
                return false;
            }
        }
    }
    true
}

/// The largest share of an actuator limit ([`ActuatorLimits::use_of`]) the stop from point
/// `i` at speed² `v2` needs (at the points of [`estop_cap`]); at rest, standing still.
pub(crate) fn estop_actuator_use(
    lim: &ActuatorLimits,
    rows: &[PointRows],
    points: &[PathPoint],
    i: usize,
    d: f64,
    v2: f64,
) -> f64 {
    let use_at = |j: usize, sdd: f64, x: f64| {
        let (r, t) = (&rows[j], &rows[j].zmp.torque);
        let tau = t.constant + t.sdd * sdd + t.sd2 * x;
        lim.use_of(&tau, &(r.dq * sdd + r.ddq * x))
    };
    if d <= 0.0 || v2 == 0.0 {
        return use_at(i, 0.0, 0.0);
    }
    let decel = -v2 / (2.0 * d);
    let mut worst = 0.0f64;
    stop_points(points, i, d, |x, j| {
        worst = worst.max(use_at(j, decel, v2 * (1.0 - x / d)));
        true
    });
    worst
}

/// Worst margins reached by the stop from point `i` at speed² `v2` (at the points of
/// [`estop_cap`]); at rest, the margins standing still.
pub(crate) fn estop_margins(
    polygon: &SupportPolygon,
    rows: &[PointRows],
    points: &[PathPoint],
    i: usize,
    d: f64,
    v2: f64,
) -> Margins {
    let margins = |t: zmp::ZmpTerms| t.zmp().map_or(Margins::LIFT_OFF, |z| polygon.margins(&z));
    if d <= 0.0 || v2 == 0.0 {
        return margins(rows[i].zmp.terms_at(0.0, 0.0));
    }
    let mut worst = Margins {
        s_long: f64::INFINITY,
        s_lat: f64::INFINITY,
    };
    let decel = -v2 / (2.0 * d);
    stop_points(points, i, d, |x, j| {
        worst = worst.worst(&margins(rows[j].zmp.terms_at(decel, v2 * (1.0 - x / d))));
        true
    });
    worst
}
