//! The worst margins of the stop from every point of a leg at its planned speed. Each
//! point's ZMP sums are projected once on the polygon's edges (N and gₑ·num, each affine in
//! s̈ and ṡ²), so a stop state's margins cost one division and a few multiply-adds per
//! edge instead of the ZMP's two divisions and a pass over the polygon. The sums are kept
//! coefficient by coefficient over the points, so that four points of a stop are evaluated
//! at once where the processor has AVX2 (checked when the program runs; the same arithmetic
//! one point at a time elsewhere).

use std::ops::Range;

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
    leg_stop_margins_on(polygon, rows, points, d_stop_m, x, true)
}

/// [`leg_stop_margins`], four points at a time where the processor can (`simd`) or one at
/// a time.
pub(crate) fn leg_stop_margins_on(
    polygon: &SupportPolygon,
    rows: &[PointRows],
    points: &[PathPoint],
    d_stop_m: f64,
    x: &[f64],
    simd: bool,
) -> Vec<Margins> {
    if rows.is_empty() {
        return Vec::new();
    }
    let w = LegWindows::new(rows, points, d_stop_m);
    let mut projected = Projected::of(polygon, rows);
    projected.simd = simd;
    let s = &w.s;
    (0..rows.len())
        .into_par_iter()
        .with_min_len(CHUNK)
        .map(|i| {
            let (d, v2) = (w.d[i], x[i]);
            let mut worst = Worst::new();
            if d <= 0.0 || v2 == 0.0 {
                // Standing still: ṡ² = v²·(1 − 0/∞) = 0 and s̈ = 0 at the point itself.
                projected.lower(&mut worst, s, i..i + 1, s[i], f64::INFINITY, 0.0, 0.0);
            } else {
                let decel = -v2 / (2.0 * d);
                projected.lower(&mut worst, s, stop_range(s, i, d), s[i], d, decel, v2);
            }
            worst.margins()
        })
        .collect()
}

/// The points of the stop from point `i` over distance `d` ([`super::stop_points`]): every
/// point up to the first at least `d` past `i` (or the leg's last).
fn stop_range(s: &[f64], i: usize, d: f64) -> Range<usize> {
    let s_i = s[i];
    let end = (i..s.len())
        .find(|&j| (s[j] - s_i).min(d) >= d)
        .map_or(s.len(), |j| j + 1);
    i..end
}

/// The worst margins so far of one stop: the least of each kind, or lift-off.
struct Worst {
    long: f64,
    lat: f64,
    lifted: bool,
}

impl Worst {
    fn new() -> Self {
        Worst {
            long: f64::INFINITY,
            lat: f64::INFINITY,
            lifted: false,
        }
    }

    fn margins(&self) -> Margins {
        if self.lifted {
            Margins::LIFT_OFF
        } else {
            Margins {
                s_long: self.long,
                s_lat: self.lat,
            }
        }
    }
}

/// A minimum that keeps `w` where `m` is NaN (as `f64::min` does, and AVX's `min_pd(m, w)`).
#[inline]
fn min_keep(m: f64, w: f64) -> f64 {
    if m < w {
        m
    } else {
        w
    }
}

/// Every point's N and gₑ·num per edge (the longitudinal edges first), each as its (s̈, ṡ²,
/// constant) coefficients: coefficient c of sum k at point j is `soa[(3k + c)·n + j]`.
struct Projected {
    soa: Vec<f64>,
    /// Points.
    n: usize,
    /// Sums per point: N, then one per edge.
    sums: usize,
    /// Longitudinal edges (the first of the edge sums).
    n_long: usize,
    /// Whether four points are evaluated at once where the processor can.
    simd: bool,
}

impl Projected {
    fn of(polygon: &SupportPolygon, rows: &[PointRows]) -> Self {
        let edges = polygon.edges();
        let gradients = polygon.gradients();
        let long: Vec<usize> = (0..edges.len()).filter(|&e| edges[e].2).collect();
        let order: Vec<usize> = long
            .iter()
            .copied()
            .chain((0..edges.len()).filter(|&e| !edges[e].2))
            .collect();
        let (n, sums) = (rows.len(), 1 + edges.len());
        let mut soa = vec![0.0; 3 * sums * n];
        let along = |g: &nalgebra::Vector2<f64>, t: &ZmpTerms| g.x * t.num_x + g.y * t.num_y;
        for (j, r) in rows.iter().enumerate() {
            let ZmpRows {
                terms_sdd: a,
                terms_sd2: b,
                terms_const: c,
                ..
            } = r.zmp;
            let mut put = |k: usize, v: [f64; 3]| {
                for (coef, value) in v.into_iter().enumerate() {
                    soa[(3 * k + coef) * n + j] = value;
                }
            };
            put(0, [a.n, b.n, c.n]);
            for (k, &e) in order.iter().enumerate() {
                let g = &gradients[e];
                put(1 + k, [along(g, &a), along(g, &b), along(g, &c)]);
            }
        }
        Projected {
            soa,
            n,
            sums,
            n_long: long.len(),
            simd: true,
        }
    }

    /// Coefficient `coef` of sum `k` at every point.
    fn coef(&self, k: usize, coef: usize) -> &[f64] {
        &self.soa[(3 * k + coef) * self.n..][..self.n]
    }

    /// `worst` lowered by the margins at the points `range` of a stop from path position
    /// `s_i` over `d` at s̈ = `sdd` from ṡ² = `v2`: at point j, ṡ² = v2·(1 − x/d) with
    /// x = min(s_j − s_i, d); 100 − gₑ·num/N per edge, lift-off where N ≤ 0.
    // j indexes the path positions and every coefficient array alike.
    #[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
    fn lower(
        &self,
        worst: &mut Worst,
        s: &[f64],
        range: Range<usize>,
        s_i: f64,
        d: f64,
        sdd: f64,
        v2: f64,
    ) {
        let mut j = range.start;
        #[cfg(target_arch = "x86_64")]
        if self.simd && range.len() >= 4 && std::arch::is_x86_feature_detected!("avx2") {
            let blocks = range.start + range.len() / 4 * 4;
            // SAFETY: AVX2 is there (checked just above); `lower4` indexes its slices with
            // bounds checks, so it reads nothing outside them.
            unsafe { avx2::lower4(self, worst, s, range.start..blocks, s_i, d, sdd, v2) };
            j = blocks;
        }
        for j in j..range.end {
            if worst.lifted {
                return;
            }
            let x = (s[j] - s_i).min(d);
            let sd2 = v2 * (1.0 - x / d);
            let at =
                |k: usize| self.coef(k, 0)[j] * sdd + self.coef(k, 1)[j] * sd2 + self.coef(k, 2)[j];
            let n = at(0);
            if n.is_nan() || n <= 0.0 {
                worst.lifted = true;
                return;
            }
            let inv_n = 1.0 / n;
            for k in 1..self.sums {
                let m = 100.0 - at(k) * inv_n;
                if k <= self.n_long {
                    worst.long = min_keep(m, worst.long);
                } else {
                    worst.lat = min_keep(m, worst.lat);
                }
            }
        }
    }
}

/// [`Projected::lower`] four points at a time (AVX2; the same multiplications, divisions and
/// additions in the same order, no fused multiply-adds).
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;
    use std::ops::Range;

    use super::{min_keep, Projected, Worst};

    /// `range.len()` is a multiple of four.
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn lower4(
        p: &Projected,
        worst: &mut Worst,
        s: &[f64],
        range: Range<usize>,
        s_i: f64,
        d: f64,
        sdd: f64,
        v2: f64,
    ) {
        let load = |v: &[f64], j: usize| {
            let four: &[f64; 4] = v[j..j + 4].try_into().expect("four values");
            // SAFETY: `four` is four readable f64s.
            unsafe { _mm256_loadu_pd(four.as_ptr()) }
        };
        let (vs_i, vd, vsdd, vv2) = (
            _mm256_set1_pd(s_i),
            _mm256_set1_pd(d),
            _mm256_set1_pd(sdd),
            _mm256_set1_pd(v2),
        );
        let (one, hundred, zero) = (
            _mm256_set1_pd(1.0),
            _mm256_set1_pd(100.0),
            _mm256_setzero_pd(),
        );
        let mut long = _mm256_set1_pd(worst.long);
        let mut lat = _mm256_set1_pd(worst.lat);
        for j in range.step_by(4) {
            // x = min(s − s_i, d) (a NaN difference gives d, as f64::min).
            let x = _mm256_min_pd(_mm256_sub_pd(load(s, j), vs_i), vd);
            let sd2 = _mm256_mul_pd(vv2, _mm256_sub_pd(one, _mm256_div_pd(x, vd)));
            let at = |k: usize| {
                let a = _mm256_mul_pd(load(p.coef(k, 0), j), vsdd);
                let b = _mm256_mul_pd(load(p.coef(k, 1), j), sd2);
                _mm256_add_pd(_mm256_add_pd(a, b), load(p.coef(k, 2), j))
            };
            let n = at(0);
            // Lift-off where N ≤ 0 or NaN in any of the four.
            if _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(n, zero)) != 0b1111 {
                worst.lifted = true;
                return;
            }
            let inv_n = _mm256_div_pd(one, n);
            for k in 1..p.sums {
                let m = _mm256_sub_pd(hundred, _mm256_mul_pd(at(k), inv_n));
                // min_pd(m, w) is w where m is NaN.
                if k <= p.n_long {
                    long = _mm256_min_pd(m, long);
                } else {
                    lat = _mm256_min_pd(m, lat);
                }
            }
        }
        let lanes = |v: __m256d| {
            let mut out = [0.0; 4];
            // SAFETY: `out` is four writable f64s.
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v) };
            out
        };
        worst.long = lanes(long)
            .into_iter()
            .fold(worst.long, |w, m| min_keep(m, w));
        worst.lat = lanes(lat)
            .into_iter()
            .fold(worst.lat, |w, m| min_keep(m, w));
    }
}
