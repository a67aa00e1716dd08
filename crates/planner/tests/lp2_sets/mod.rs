//! Shared by the lp2 tests and bench: the solver lp2 had before Seidel's (a reference), random
//! row sets of every kind the tests need, and a feasibility check of a returned end.
#![allow(dead_code)]
use planner::lp2::{u_interval, Row2, TOL};
use rand::rngs::StdRng;
use rand::Rng;

/// The former `lp2::x_range`: ternary search for a feasible x, then bisection to each end
/// (up to ~330 evaluations of every row). Its ends are feasible in floating point.
pub fn bisection_x_range(rows: &[Row2], x_min: f64, x_max: f64) -> Option<(f64, f64)> {
    let slack = |x: f64| {
        let (lo, hi) = u_interval(rows, x);
        if lo == f64::INFINITY {
            f64::NEG_INFINITY
        } else {
            hi - lo
        }
    };
    let feasible = |x: f64| slack(x) >= 0.0;
    let start = if feasible(x_min) {
        x_min
    } else if feasible(x_max) {
        x_max
    } else {
        let (mut a, mut b) = (x_min, x_max);
        for _ in 0..100 {
            let m1 = a + (b - a) / 3.0;
            let m2 = b - (b - a) / 3.0;
            if slack(m1) < slack(m2) {
                a = m1;
            } else {
                b = m2;
            }
        }
        let m = 0.5 * (a + b);
        if !feasible(m) {
            return None;
        }
        m
    };
    let bisect = |mut good: f64, mut bad: f64| {
        for _ in 0..64 {
            let mid = 0.5 * (good + bad);
            if mid == good || mid == bad {
                break;
            }
            if feasible(mid) {
                good = mid;
            } else {
                bad = mid;
            }
        }
        good
    };
    let hi = if feasible(x_max) {
        x_max
    } else {
        bisect(start, x_max)
    };
    let lo = if feasible(x_min) {
        x_min
    } else {
        bisect(start, x_min)
    };
    Some((lo, hi))
}

/// Largest relative residual, residual / (|α·u| + |β·x| + |r|), of the rows at x with the
/// best u: the middle of the u interval the rows with α ≠ 0 leave (or of its crossed ends
/// when that is empty). ≤ 0: every row holds in floating point.
pub fn violation_at(rows: &[Row2], x: f64) -> f64 {
    let moving: Vec<Row2> = rows.iter().copied().filter(|r| r.alpha != 0.0).collect();
    let (lo, hi) = u_interval(&moving, x);
    let u = match (lo.is_finite(), hi.is_finite()) {
        (true, true) => 0.5 * (lo + hi),
        (true, false) => lo,
        (false, true) => hi,
        (false, false) => 0.0,
    };
    rows.iter()
        .map(|row| {
            let (a, b) = (row.alpha * u, row.beta * x);
            let scale = a.abs() + b.abs() + row.r.abs();
            (a + b - row.r) / scale.max(f64::MIN_POSITIVE)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Whether x is a feasible end: u_interval non-empty, or every row within lp2's TOL (the
/// documented fallback for sets thinner than rounding), with a factor 2 for the u this
/// check picks instead of the vertex's.
pub fn feasible_end(rows: &[Row2], x: f64) -> bool {
    let (lo, hi) = u_interval(rows, x);
    lo <= hi || violation_at(rows, x) <= 2.0 * TOL
}

fn row(alpha: f64, beta: f64, r: f64) -> Row2 {
    Row2 { alpha, beta, r }
}

/// |u| ≤ 20: keeps the set bounded like the planner's acceleration rows.
pub fn u_bounds(rows: &mut Vec<Row2>) {
    rows.push(row(1.0, 0.0, 20.0));
    rows.push(row(-1.0, 0.0, 20.0));
}

/// ZMP-like rows with coefficients in [−1, 1] and r in [−0.2, 1], and |u| ≤ 20.
pub fn random_rows(rng: &mut StdRng, n: usize) -> Vec<Row2> {
    let mut rows: Vec<Row2> = (0..n)
        .map(|_| {
            row(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-0.2..1.0),
            )
        })
        .collect();
    u_bounds(&mut rows);
    rows
}

/// Random rows around a point (u_c, x_c) they leave slack in [−0.05, 1] (mostly feasible,
/// sometimes not), and |u| ≤ 20.
pub fn centred_rows(rng: &mut StdRng, n: usize) -> Vec<Row2> {
    let (uc, xc) = (rng.gen_range(-5.0..5.0), rng.gen_range(0.0..5.0));
    let mut rows: Vec<Row2> = (0..n)
        .map(|_| {
            let (alpha, beta) = (rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
            row(
                alpha,
                beta,
                alpha * uc + beta * xc + rng.gen_range(-0.05..1.0),
            )
        })
        .collect();
    u_bounds(&mut rows);
    rows
}

/// Random rows, some repeated exactly, some repeated scaled by a factor that rounds.
pub fn duplicated_rows(rng: &mut StdRng, n: usize) -> Vec<Row2> {
    let mut rows = centred_rows(rng, n);
    for _ in 0..n {
        let k = rng.gen_range(0..rows.len());
        let f = if rng.gen_bool(0.5) {
            1.0
        } else {
            rng.gen_range(0.3..3.0)
        };
        let r = rows[k];
        rows.insert(
            rng.gen_range(0..=rows.len()),
            row(f * r.alpha, f * r.beta, f * r.r),
        );
    }
    rows
}

/// Rows through one point (u₀, x₀), r = α·u₀ + β·x₀ as rounded, plus two that make it the
/// greatest x of their cone, and a few random rows. Half the sets have every normal
/// pointing up in x (the set is a cone below the vertex), half any way (often the vertex
/// alone, or nothing).
pub fn concurrent_rows(rng: &mut StdRng, n: usize) -> Vec<Row2> {
    let (u0, x0) = (rng.gen_range(-3.0..3.0), rng.gen_range(0.2..4.0));
    let through = |alpha: f64, beta: f64| row(alpha, beta, alpha * u0 + beta * x0);
    let mut rows = vec![through(1.0, 0.7), through(-0.6, 1.3)];
    let beta_min = if rng.gen_bool(0.5) { 0.0 } else { -1.0 };
    for _ in 0..n {
        rows.push(through(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(beta_min..1.0),
        ));
    }
    rows.extend(random_rows(rng, 2));
    rows
}

/// Families of parallel rows (one normal, several r) around a point (u_c, x_c), and
/// antiparallel pairs that make strips: some empty (width < 0), some of zero width.
pub fn parallel_rows(rng: &mut StdRng, n: usize) -> Vec<Row2> {
    let (uc, xc) = (rng.gen_range(-5.0..5.0), rng.gen_range(0.0..5.0));
    let mut rows = Vec::new();
    u_bounds(&mut rows);
    // A family or pair per 3 rows: more zero-width strips than two leave nothing.
    for _ in 0..n.div_ceil(3) {
        let beta = rng.gen_range(-1.0..1.0);
        let alpha = if rng.gen_bool(0.2) {
            0.0
        } else {
            rng.gen_range(-1.0..1.0)
        };
        let r = alpha * uc + beta * xc + rng.gen_range(-0.01..0.5);
        rows.push(row(alpha, beta, r));
        match rng.gen_range(0..10) {
            0..=2 => rows.push(row(alpha, beta, r + rng.gen_range(0.0..0.5))),
            3..=5 => rows.push(row(-alpha, -beta, -r + rng.gen_range(-0.01..0.5))),
            6 => rows.push(row(-2.0 * alpha, -2.0 * beta, -2.0 * r)),
            _ => {}
        }
    }
    rows
}

/// Rows that leave u unbounded below (α ≥ 0) and x bounds (α = 0): x is clipped by those and
/// by [x_min, x_max] only.
pub fn unbounded_rows(rng: &mut StdRng, n: usize) -> Vec<Row2> {
    (0..n)
        .map(|_| {
            let alpha = if rng.gen_bool(0.4) {
                0.0
            } else {
                rng.gen_range(0.1..1.0)
            };
            row(alpha, rng.gen_range(-1.0..1.0), rng.gen_range(-0.5..1.5))
        })
        .collect()
}

/// A set of one family by index (for loops over all of them), with n rows of it.
pub fn family(k: usize, rng: &mut StdRng, n: usize) -> Vec<Row2> {
    match k % 5 {
        0 => centred_rows(rng, n),
        1 => duplicated_rows(rng, n),
        2 => concurrent_rows(rng, n),
        3 => parallel_rows(rng, n),
        _ => unbounded_rows(rng, n),
    }
}

pub const FAMILIES: [&str; 5] = [
    "random",
    "duplicated",
    "concurrent",
    "parallel",
    "unbounded",
];
