//! Exact two-variable linear programs for the time scaling: rows α·u + β·x ≤ r in the path
//! acceleration u = s̈ and the squared path speed x = ṡ².
//!
//! [`x_range`] finds the least and the greatest feasible x by Seidel's incremental algorithm
//! (as TOPP-RA's `seidel` solver): the optimum of a box is taken, then each row in turn either
//! holds there or moves the optimum onto its own line, where a one-variable LP over the box and
//! the rows before it gives the new optimum. The order is fixed, so results are deterministic:
//! the two rows that defined the last vertex first ([`Warm`]), then the others by index. Along
//! a path the active rows rarely change, so almost every row costs one check. A bound that
//! is itself feasible needs no solve at all. No allocation.
//!
//! Tolerances, relative so that they mean the same in any units (ε = 2.2e-16):
//! - [`TOL`] = 1e-12: a row holds at (u, x) when α·u + β·x − r ≤ TOL·(|α·u| + |β·x| + |r|). A
//!   vertex computed from two rows misses them by a few ε of those magnitudes whatever the
//!   angle between them, so ~4500 ε never mistakes rounding for a violation (which would
//!   send a degenerate vertex through one-variable LPs of noise), and it is far below anything
//!   physical (the ZMP rows keep a guard band of 0.2 % of the polygon's half-width).
//! - `TOL_PARALLEL` = 1e-12: two rows are parallel when their cross product is within
//!   TOL_PARALLEL of its terms' size. Rounding leaves a few ε there (rows scaled by 3), and
//!   the "intersection" computed from that noise would be an arbitrary bound.
//! - `U_BOX` = 1e6: |u| ≤ U_BOX bounds every subproblem. No real optimum comes near it
//!   (10⁵ g); the planner's rows bound u anyway (the next point's controllable set does).

/// α·u + β·x ≤ r.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Row2 {
    /// Coefficient of u (s̈).
    pub alpha: f64,
    /// Coefficient of x (ṡ²).
    pub beta: f64,
    /// Right-hand side.
    pub r: f64,
}

/// Relative tolerance of a row's residual (see the module docs).
pub const TOL: f64 = 1e-12;
/// Relative size under which a cross product of two rows counts as zero.
const TOL_PARALLEL: f64 = 1e-12;
/// Bound on |u| that keeps every subproblem bounded.
const U_BOX: f64 = 1e6;

/// No row: a vertex made by the box.
const NONE: usize = usize::MAX;

/// The rows that defined the last vertex of each end, tried first by the next
/// [`x_range_warm`]. Any value is valid (indices past the rows are ignored).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Warm {
    max: [usize; 2],
    min: [usize; 2],
}

impl Default for Warm {
    fn default() -> Self {
        Warm {
            max: [NONE; 2],
            min: [NONE; 2],
        }
    }
}

/// Interval of u allowed at a given x (may be empty: lo > hi).
pub fn u_interval(rows: &[Row2], x: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for row in rows {
        let rhs = row.r - row.beta * x;
        if row.alpha > 0.0 {
            hi = hi.min(rhs / row.alpha);
        } else if row.alpha < 0.0 {
            lo = lo.max(rhs / row.alpha);
        } else if rhs < 0.0 {
            return (f64::INFINITY, f64::NEG_INFINITY);
        }
    }
    (lo, hi)
}

/// One end of the feasible range: x, and u's interval there as [`u_interval`] gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct End {
    /// The end's ṡ².
    pub x: f64,
    /// The interval of s̈ feasible at `x`, (low, high).
    pub u: (f64, f64),
}

impl End {
    fn at(rows: &[Row2], x: f64) -> End {
        End {
            x,
            u: u_interval(rows, x),
        }
    }

    /// Whether some u satisfies every row here, in floating point.
    pub fn feasible(&self) -> bool {
        self.u.0 <= self.u.1
    }
}

/// Least and greatest x in [x_min, x_max] for which some u satisfies every row, or `None`
/// when there is none (or a bound is not finite, or a row has a NaN or an infinite α, β or
/// r = −∞; r = +∞ is a row that always holds). Cold start: see [`x_range_warm`].
pub fn x_range(rows: &[Row2], x_min: f64, x_max: f64) -> Option<(f64, f64)> {
    x_range_warm(rows, x_min, x_max, &mut Warm::default()).map(|(lo, hi)| (lo.x, hi.x))
}

/// [`x_range`] with u's interval at each end, trying the rows in `warm` first and leaving
/// there the rows of this answer.
///
/// The returned ends are feasible points: u's interval is non-empty at each (every row holds
/// in floating point) wherever such an x lies within [`TOL`] (relative) of the exact vertex;
/// only where the set is thinner than that do they hold every row to [`TOL`] instead.
pub fn x_range_warm(rows: &[Row2], x_min: f64, x_max: f64, warm: &mut Warm) -> Option<(End, End)> {
    let valid = x_min.is_finite() && x_max.is_finite() && x_min <= x_max;
    if !valid || rows.iter().any(poisoned) {
        return None;
    }
    // A bound that is feasible is that end's optimum (in the planner, the speed cap and
    // rest almost everywhere): one pass over the rows instead of a solve.
    let (top, bottom) = (End::at(rows, x_max), End::at(rows, x_min));
    let b = Bounds { x_min, x_max };
    let hi = if top.feasible() {
        x_max
    } else {
        extreme(rows, b, 1.0, &mut warm.max)?
    };
    let lo = if bottom.feasible() {
        x_min
    } else {
        extreme(rows, b, -1.0, &mut warm.min)?
    };
    // Within rounding of a single point, the two solves may cross.
    let (lo, hi) = if lo <= hi {
        (lo, hi)
    } else {
        let m = 0.5 * (lo + hi);
        (m, m)
    };
    let lo_end = if bottom.feasible() {
        bottom
    } else {
        settle(rows, lo, hi)
    };
    let hi_end = if top.feasible() {
        top
    } else {
        settle(rows, hi, lo)
    };
    Some((lo_end, hi_end))
}

/// A row no finite point can be checked against.
fn poisoned(row: &Row2) -> bool {
    !(row.alpha.is_finite() && row.beta.is_finite()) || row.r.is_nan() || row.r == f64::NEG_INFINITY
}

/// `x` if it is feasible, else the first feasible point of steps growing from ε to
/// [`TOL`] times the ends' size towards `inner` (at most half-way), else `x`: a computed
/// vertex can miss its rows by rounding, and callers rely on a non-empty u interval at the
/// ends. The cap keeps a set thinner than rounding from trading optimality for a lucky
/// rounding farther in.
fn settle(rows: &[Row2], x: f64, inner: f64) -> End {
    let end = End::at(rows, x);
    if end.feasible() {
        return end;
    }
    let (width, dir) = ((inner - x).abs(), (inner - x).signum());
    let scale = x.abs().max(inner.abs());
    let reach = (TOL * scale).min(0.5 * width);
    let mut step = f64::EPSILON * scale;
    // At most 7 steps (4⁶ ε ≈ TOL); none when the range is a point.
    while step > 0.0 && step <= reach {
        let inside = End::at(rows, x + dir * step);
        if inside.feasible() {
            return inside;
        }
        step *= 4.0;
    }
    end
}

#[derive(Debug, Clone, Copy)]
struct Bounds {
    x_min: f64,
    x_max: f64,
}

#[derive(Debug, Clone, Copy)]
struct Point {
    u: f64,
    x: f64,
}

/// Whether `row` holds at `z` to [`TOL`].
fn holds(row: &Row2, z: Point) -> bool {
    let (a, b) = (row.alpha * z.u, row.beta * z.x);
    a + b - row.r <= TOL * (a.abs() + b.abs() + row.r.abs())
}

/// Visiting order: up to two warm rows, then the others by index (skipping those two).
struct Order {
    first: [usize; 2],
    sorted: [usize; 2],
    len: usize,
}

impl Order {
    fn new(n: usize, warm: [usize; 2]) -> Order {
        let mut first = [NONE; 2];
        let mut len = 0;
        for w in warm {
            if w < n && !first[..len].contains(&w) {
                first[len] = w;
                len += 1;
            }
        }
        let mut sorted = first;
        sorted[..len].sort_unstable();
        Order { first, sorted, len }
    }

    /// Row index at position p.
    fn at(&self, p: usize) -> usize {
        if p < self.len {
            return self.first[p];
        }
        let mut j = p - self.len;
        for &s in &self.sorted[..self.len] {
            if j >= s {
                j += 1;
            }
        }
        j
    }
}

/// Greatest σ·x (σ = ±1) over the box and the rows, by Seidel's algorithm; leaves in `warm`
/// the rows that made the vertex.
fn extreme(rows: &[Row2], b: Bounds, sigma: f64, warm: &mut [usize; 2]) -> Option<f64> {
    let order = Order::new(rows.len(), *warm);
    let x0 = if sigma > 0.0 { b.x_max } else { b.x_min };
    let mut z = Point { u: 0.0, x: x0 };
    let mut active = [NONE; 2];
    for p in 0..rows.len() {
        let k = order.at(p);
        if holds(&rows[k], z) {
            continue;
        }
        let line = Line::new(&rows[k])?;
        let (next, by) = line.best(rows, &order, p, b, sigma, z)?;
        z = next;
        active = [by, k];
    }
    if active[1] != NONE {
        *warm = active;
    }
    // max/min, not clamp: no panic path even for a NaN.
    Some(z.x.max(b.x_min).min(b.x_max))
}

/// A row's line p·o + q·t = r, parametrised by t, the coordinate along which it runs
/// farther (x where |α| ≥ |β|, else u); o is the other coordinate.
struct Line {
    by_x: bool,
    p: f64,
    q: f64,
    r: f64,
}

/// Bounds on t with the rows that set them.
struct Interval {
    lo: f64,
    lo_by: usize,
    hi: f64,
    hi_by: usize,
}

impl Line {
    /// `None` for α = β = 0 (a violated such row, r < 0, holds nowhere).
    fn new(row: &Row2) -> Option<Line> {
        let by_x = row.alpha.abs() >= row.beta.abs();
        let (p, q) = if by_x {
            (row.alpha, row.beta)
        } else {
            (row.beta, row.alpha)
        };
        (p != 0.0).then_some(Line {
            by_x,
            p,
            q,
            r: row.r,
        })
    }

    /// The point at parameter t.
    fn point(&self, t: f64) -> Point {
        let o = (self.r - self.q * t) / self.p;
        if self.by_x {
            Point { u: o, x: t }
        } else {
            Point { u: t, x: o }
        }
    }

    /// t's interval from the box: its own coordinate's bounds directly (so a bound is
    /// returned exactly), the other's as rows.
    fn box_interval(&self, b: Bounds) -> Option<Interval> {
        let [x_hi, x_lo, u_hi, u_lo] = box_rows(b);
        let (lo, hi, others) = if self.by_x {
            (b.x_min, b.x_max, [u_hi, u_lo])
        } else {
            (-U_BOX, U_BOX, [x_hi, x_lo])
        };
        let mut iv = Interval {
            lo,
            lo_by: NONE,
            hi,
            hi_by: NONE,
        };
        for row in &others {
            self.clip(row, NONE, &mut iv)?;
        }
        Some(iv)
    }

    /// Narrows `iv` by row `j`; `None` when the row is parallel to the line and excludes it.
    fn clip(&self, row: &Row2, j: usize, iv: &mut Interval) -> Option<()> {
        let (ct, co) = if self.by_x {
            (row.beta, row.alpha)
        } else {
            (row.alpha, row.beta)
        };
        // On the line the row reads c·t ≤ rhs (multiplied through by |p|).
        let s = self.p.signum();
        let (pt, qo) = (self.p * ct, self.q * co);
        let c = s * (pt - qo);
        let (pr, or) = (self.p * row.r, co * self.r);
        let rhs = s * (pr - or);
        if c.abs() <= TOL_PARALLEL * (pt.abs() + qo.abs()) {
            // Parallel: rhs is the row's slack along the whole line.
            return (rhs >= -TOL * (pr.abs() + or.abs())).then_some(());
        }
        let t = rhs / c;
        if c > 0.0 {
            if t < iv.hi {
                (iv.hi, iv.hi_by) = (t, j);
            }
        } else if t > iv.lo {
            (iv.lo, iv.lo_by) = (t, j);
        }
        Some(())
    }

    /// Best point on the line over the box and the rows at positions before `p`, with the
    /// row that bounds it there.
    fn best(
        &self,
        rows: &[Row2],
        order: &Order,
        p: usize,
        b: Bounds,
        sigma: f64,
        z: Point,
    ) -> Option<(Point, usize)> {
        let mut iv = self.box_interval(b)?;
        for q in 0..p {
            let j = order.at(q);
            self.clip(&rows[j], j, &mut iv)?;
        }
        if iv.lo > iv.hi {
            // Crossed: empty, or a point within rounding (rows through one vertex).
            let z = self.point(0.5 * (iv.lo + iv.hi));
            let all = (0..p).all(|q| holds(&rows[order.at(q)], z));
            return (all && in_box(z, b)).then_some((z, iv.hi_by));
        }
        Some(self.pick(&iv, sigma, z))
    }

    /// The end of `iv` that is best for σ·x; on a line of constant x, the t nearest `z`'s.
    fn pick(&self, iv: &Interval, sigma: f64, z: Point) -> (Point, usize) {
        let slope = if self.by_x {
            sigma
        } else {
            -sigma * self.q * self.p.signum()
        };
        if slope > 0.0 {
            (self.point(iv.hi), iv.hi_by)
        } else if slope < 0.0 {
            (self.point(iv.lo), iv.lo_by)
        } else {
            (self.point(z.u.max(iv.lo).min(iv.hi)), NONE)
        }
    }
}

/// The box as rows: x ≤ x_max, −x ≤ −x_min, u ≤ U_BOX, −u ≤ U_BOX.
fn box_rows(b: Bounds) -> [Row2; 4] {
    let row = |alpha, beta, r| Row2 { alpha, beta, r };
    [
        row(0.0, 1.0, b.x_max),
        row(0.0, -1.0, -b.x_min),
        row(1.0, 0.0, U_BOX),
        row(-1.0, 0.0, U_BOX),
    ]
}

/// Whether `z` is inside the box to [`TOL`].
fn in_box(z: Point, b: Bounds) -> bool {
    box_rows(b).iter().all(|row| holds(row, z))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(alpha: f64, beta: f64, r: f64) -> Row2 {
        Row2 { alpha, beta, r }
    }

    #[test]
    fn a_triangle() {
        // u ≤ 1 − x, u ≥ x − 1 ⇒ x ≤ 1; x ≥ 0.25 by an α = 0 row.
        let rows = [
            row(1.0, 1.0, 1.0),
            row(-1.0, 1.0, 1.0),
            row(0.0, -1.0, -0.25),
        ];
        assert_eq!(x_range(&rows, 0.0, 5.0), Some((0.25, 1.0)));
        assert_eq!(x_range(&rows, 0.0, 0.5), Some((0.25, 0.5)));
        assert_eq!(x_range(&rows, 2.0, 5.0), None);
    }

    #[test]
    fn warm_rows_give_the_same_answer() {
        let rows = [
            row(1.0, 0.3, 2.0),
            row(-0.5, 1.0, 0.7),
            row(0.2, -1.0, 0.1),
            row(-1.0, -0.1, 3.0),
        ];
        let cold = x_range_warm(&rows, 0.0, 10.0, &mut Warm::default());
        let mut warm = Warm::default();
        for _ in 0..3 {
            assert_eq!(x_range_warm(&rows, 0.0, 10.0, &mut warm), cold);
        }
        let mut junk = Warm {
            max: [7, 7],
            min: [2, usize::MAX - 1],
        };
        assert_eq!(x_range_warm(&rows, 0.0, 10.0, &mut junk), cold);
    }

    #[test]
    fn seidel_alone_finds_a_feasible_bound() {
        // x_range skips the solve where a bound is feasible; the solve must agree there.
        let rows = [
            row(1.0, 1.0, 4.0),
            row(-1.0, 0.5, 3.0),
            row(0.0, -1.0, -0.5),
        ];
        let b = Bounds {
            x_min: 0.0,
            x_max: 2.0,
        };
        assert!(End::at(&rows, 2.0).feasible() && !End::at(&rows, 0.0).feasible());
        assert_eq!(extreme(&rows, b, 1.0, &mut [NONE; 2]), Some(2.0));
        assert_eq!(extreme(&rows, b, -1.0, &mut [NONE; 2]), Some(0.5));
    }

    #[test]
    fn bad_input_is_infeasible_not_a_panic() {
        let ok = row(1.0, 1.0, 1.0);
        assert_eq!(x_range(&[ok, row(f64::NAN, 1.0, 1.0)], 0.0, 1.0), None);
        assert_eq!(
            x_range(&[ok, row(0.0, 0.0, f64::NEG_INFINITY)], 0.0, 1.0),
            None
        );
        assert_eq!(x_range(&[ok], 0.0, f64::INFINITY), None);
        assert_eq!(x_range(&[ok], 1.0, 0.0), None);
        assert_eq!(x_range(&[row(0.0, 0.0, -1.0)], 0.0, 1.0), None);
        // r = +∞ always holds; 0·u + 0·x ≤ 1 too.
        let free = [ok, row(1.0, -2.0, f64::INFINITY), row(0.0, 0.0, 1.0)];
        assert_eq!(x_range(&free, 0.0, 1.0), Some((0.0, 1.0)));
    }
}
