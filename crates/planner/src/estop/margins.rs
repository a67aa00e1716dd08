//! The worst margins of the stop from every point of a leg at its planned speed. Each
//! point's ZMP sums are projected once on the polygon's edges (N and gₑ·num, each affine in
//! s̈ and ṡ²), so a stop state's margins cost one division and a few multiply-adds per
//! edge instead of the ZMP's two divisions and a pass over the polygon.

use rayon::prelude::*;
use zmp::{Margins, SupportPolygon, ZmpRows, ZmpTerms};

use super::window::LegWindows;
use crate::joint_path::PathPoint;
use crate::point_rows::PointRows;

/// Points per task of the pool.
const CHUNK: usize = 64;

/// [`super::estop_margins`] from every point of one leg (`rows` and `points` its own, the
/// stop `d_stop_m` of tool travel) at its planned ṡ² `x[i]`.
pub(crate) fn leg_stop_margins(
    polygon: &SupportPolygon,
    rows: &[PointRows],
    points: &[PathPoint],
    d_stop_m: f64,
    x: &[f64],
) -> Vec<Margins> {
    if rows.is_empty() {
        return Vec::new();
    }
    let w = LegWindows::new(rows, points, d_stop_m);
    let projected = Projected::of(polygon, rows);
    (0..rows.len())
        .into_par_iter()
        .with_min_len(CHUNK)
        .map(|i| {
            let (d, v2) = (w.d[i], x[i]);
            if d <= 0.0 || v2 == 0.0 {
                return projected.worst_over(std::iter::once((0.0, i)), 0.0, |_| 0.0);
            }
            let decel = -v2 / (2.0 * d);
            projected.worst_over(w.stop(i), decel, |x| v2 * (1.0 - x / d))
        })
        .collect()
}

/// Every point's N and gₑ·num per edge (the longitudinal edges first), each as its (s̈,
/// ṡ², constant) coefficients, point after point.
struct Projected {
    sums: Vec<[f64; 3]>,
    /// Sums per point: N, then one per edge.
    stride: usize,
    /// Longitudinal edges (the first of each point's edge sums).
    n_long: usize,
}

impl Projected {
    fn of(polygon: &SupportPolygon, rows: &[PointRows]) -> Self {
        let edges = polygon.edges();
        let gradients = polygon.gradients();
        let stride = 1 + edges.len();
        let long: Vec<usize> = (0..edges.len()).filter(|&e| edges[e].2).collect();
        let order: Vec<usize> = long
            .iter()
            .copied()
            .chain((0..edges.len()).filter(|&e| !edges[e].2))
            .collect();
        let mut sums = Vec::with_capacity(rows.len() * stride);
        for r in rows {
            let ZmpRows {
                terms_sdd: a,
                terms_sd2: b,
                terms_const: c,
                ..
            } = r.zmp;
            sums.push([a.n, b.n, c.n]);
            let along = |g: &nalgebra::Vector2<f64>, t: &ZmpTerms| g.x * t.num_x + g.y * t.num_y;
            sums.extend(order.iter().map(|&e| {
                let g = &gradients[e];
                [along(g, &a), along(g, &b), along(g, &c)]
            }));
        }
        Projected {
            sums,
            stride,
            n_long: long.len(),
        }
    }

    /// The worst margins over the states (s̈, ṡ²) = (`sdd`, `sd2(x)`) at the stop points
    /// `(x, j)` of `stop`: 100 − gₑ·num/N per edge at point j, the least of each kind,
    /// lift-off where N ≤ 0; a NaN margin is passed over (as `f64::min` does). The least
    /// margin is the largest ratio p/N, found by comparing p·N' > p'·N (N, N' > 0) without
    /// a division and without branches on the values (which edge is worst changes
    /// unpredictably from point to point); one division at the end.
    #[inline]
    fn worst_over(
        &self,
        stop: impl Iterator<Item = (f64, usize)>,
        sdd: f64,
        sd2: impl Fn(f64) -> f64,
    ) -> Margins {
        // The largest ratio of each kind so far as (p, N); −∞ (margin +∞) before any.
        let (mut long, mut lat) = ((f64::NEG_INFINITY, 1.0), (f64::NEG_INFINITY, 1.0));
        for (x, j) in stop {
            let sums = &self.sums[j * self.stride..(j + 1) * self.stride];
            let sd2 = sd2(x);
            let at = |t: &[f64; 3]| t[0] * sdd + t[1] * sd2 + t[2];
            let n = at(&sums[0]);
            if n.is_nan() || n <= 0.0 {
                return Margins::LIFT_OFF;
            }
            let (long_edges, lat_edges) = sums[1..].split_at(self.n_long);
            let raise = |best: (f64, f64), edges: &[[f64; 3]]| {
                let mut best = best;
                for t in edges {
                    let p = at(t);
                    best = if p * best.1 > best.0 * n {
                        (p, n)
                    } else {
                        best
                    };
                }
                best
            };
            long = raise(long, long_edges);
            lat = raise(lat, lat_edges);
        }
        let margin = |(p, n): (f64, f64)| 100.0 - p / n;
        Margins {
            s_long: margin(long),
            s_lat: margin(lat),
        }
    }
}
