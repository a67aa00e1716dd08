//! The stop caps of a whole leg at once: each point's stop rows are made once (not once per
//! stop passing it), and the rows that cannot cap any stop passing the point are left out.
//!
//! A row is left out only where no stop can change the cap with it: for every stop whose
//! points include it, its coefficient of v² is at most the bound taken over those stops'
//! 1/(2d) and their caps, and the row holds there. Floating-point rounding is monotone, so
//! the bound holds for the computed values too: the caps are those of [`super::estop_cap`]
//! to the last bit (the rows kept are evaluated in the same order, the rows left out would
//! not have changed the cap).

use zmp::{LinearRow, SupportPolygon};

use super::window::LegWindows;
use super::STOP_EXTRA_PERCENT;
use crate::joint_path::PathPoint;
use crate::model::ActuatorLimits;
use crate::point_rows::PointRows;

/// The ṡ² caps of every point of one leg (`rows` and `points` its own, the stop `d_stop_m`
/// of tool travel): the stop from each point ([`super::estop_cap`]) starting from
/// `start[i]` (its speed cap, or a replan's lifted one).
pub(crate) fn leg_stop_caps(
    polygon: &SupportPolygon,
    lim: &ActuatorLimits,
    rows: &[PointRows],
    points: &[PathPoint],
    d_stop_m: f64,
    start: &[f64],
) -> Vec<f64> {
    if rows.is_empty() {
        return Vec::new();
    }
    let stops = LegStops::new(polygon, lim, rows, points, d_stop_m, start);
    (0..rows.len()).map(|i| stops.cap(i, start[i])).collect()
}

/// One leg's stop distances and, per point, the stop rows that may cap a stop passing it.
struct LegStops<'a> {
    lim: &'a ActuatorLimits,
    rows: &'a [PointRows],
    points: &'a [PathPoint],
    /// The stop distance from each point.
    d: Vec<f64>,
    /// The kept ZMP rows of every point, point after point; point j's are
    /// `zmp_rows[first[j]..first[j + 1]]`.
    zmp_rows: Vec<LinearRow>,
    first: Vec<usize>,
    /// Whether a stop passing the point may need its actuator rows.
    actuators: Vec<bool>,
    /// The first point at or after each with a row kept (the leg's length if none).
    next_live: Vec<usize>,
}

impl<'a> LegStops<'a> {
    fn new(
        polygon: &SupportPolygon,
        lim: &'a ActuatorLimits,
        rows: &'a [PointRows],
        points: &'a [PathPoint],
        d_stop_m: f64,
        start: &[f64],
    ) -> Self {
        let n = rows.len();
        let w = LegWindows::new(rows, points, d_stop_m);
        // Points from which no stop is evaluated (d ≤ 0: the cap is 0) are left out of the
        // bounds; a NaN spreads to the bounds of the points it may reach, which then keep
        // all their rows.
        let h_max = w.max_over(|i| w.half_inv_d(i).unwrap_or(0.0));
        let h_min = w.max_over(|i| w.half_inv_d(i).map_or(f64::NEG_INFINITY, |h| -h));
        let cap_max = w.max_over(|i| {
            if w.half_inv_d(i).is_some() {
                start[i]
            } else {
                0.0
            }
        });
        let mut zmp_rows = Vec::with_capacity(n * 2);
        let mut first = Vec::with_capacity(n + 1);
        let mut actuators = Vec::with_capacity(n);
        for j in 0..n {
            first.push(zmp_rows.len());
            let (h_hi, h_lo, cap) = (h_max[j], -h_min[j], cap_max[j]);
            let z = &rows[j].zmp;
            let all = z
                .edge_rows_inset(polygon, STOP_EXTRA_PERCENT)
                .chain(z.normal_row().iter().copied());
            zmp_rows.extend(all.filter(|r| may_cap(r, h_lo, h_hi, cap)));
            // The shortcut of estop_cap at its loosest over the stops passing j.
            let slack = cap.is_finite() && cap * h_hi.max(1.0) <= rows[j].actuator_slack;
            actuators.push(!slack);
        }
        first.push(zmp_rows.len());
        let mut next_live = vec![n; n + 1];
        for j in (0..n).rev() {
            let live = actuators[j] || first[j + 1] > first[j];
            next_live[j] = if live { j } else { next_live[j + 1] };
        }
        LegStops {
            lim,
            rows,
            points,
            d: w.d,
            zmp_rows,
            first,
            actuators,
            next_live,
        }
    }

    /// [`super::estop_cap`] from point `i` at most `cap`, on the kept rows: the points of
    /// its stop ([`super::stop_points`], with the same arithmetic) that keep none are passed
    /// over.
    fn cap(&self, i: usize, cap: f64) -> f64 {
        let d = self.d[i];
        if d <= 0.0 {
            return 0.0;
        }
        let half_inv_d = 0.5 / d;
        let s_i = self.points[i].s;
        let x_at = |j: usize| (self.points[j].s - s_i).min(d);
        let mut cap = cap;
        let mut j = self.next_live[i];
        // Point j > i is on the stop while the point before it is short of its end.
        while j < self.rows.len() && (j == i || x_at(j - 1) < d) {
            let x = x_at(j);
            let f = 1.0 - x / d;
            for r in &self.zmp_rows[self.first[j]..self.first[j + 1]] {
                if !super::lower_cap(&mut cap, -r.a * half_inv_d + r.b * f, r.c) {
                    return cap;
                }
            }
            if self.actuators[j]
                && !super::actuator_rows_cap(self.lim, &self.rows[j], &mut cap, half_inv_d, f)
            {
                return cap;
            }
            if x >= d {
                break;
            }
            j = self.next_live[j + 1];
        }
        cap
    }
}

/// Whether row `r` can lower a stop cap of at most `cap` at 1/(2d) from `h_lo` to `h_hi`: its
/// v² coefficient −a/(2d) + b·f (f in [0, 1]) is at most `coef` below, in floating point
/// too (rounding is monotone), so a row that holds at rest with −c ≥ cap·coef never does.
/// Any NaN keeps the row.
fn may_cap(r: &LinearRow, h_lo: f64, h_hi: f64, cap: f64) -> bool {
    let h = if -r.a > 0.0 { h_hi } else { h_lo };
    let coef = -r.a * h + r.b.max(0.0);
    let holds = r.c <= 0.0 && (coef <= 0.0 || -r.c >= cap * coef);
    !holds
}
