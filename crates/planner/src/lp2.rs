//! Two-variable linear feasibility for time scaling: rows α·u + β·x ≤ r in the path
//! acceleration u = s̈ and the squared path speed x = ṡ². Exact enough and allocation-free;
//! each call sees at most a few dozen rows.

/// α·u + β·x ≤ r.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Row2 {
    pub alpha: f64,
    pub beta: f64,
    pub r: f64,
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

/// Slack of the feasibility test at x (≥ 0 ⇔ some u satisfies every row). Concave in x.
fn slack(rows: &[Row2], x: f64) -> f64 {
    let (lo, hi) = u_interval(rows, x);
    if lo == f64::INFINITY {
        return f64::NEG_INFINITY;
    }
    hi - lo
}

/// Largest and smallest x in [x_min, x_max] for which some u satisfies every row, or
/// `None` when there is none. The returned ends are feasible points (bisection keeps the
/// feasible side of the bracket).
pub fn x_range(rows: &[Row2], x_min: f64, x_max: f64) -> Option<(f64, f64)> {
    let feasible = |x: f64| slack(rows, x) >= 0.0;
    // Find one feasible x: the slack is concave, so test the ends, then its maximiser by
    // ternary search.
    let start = if feasible(x_min) {
        x_min
    } else if feasible(x_max) {
        x_max
    } else {
        let (mut a, mut b) = (x_min, x_max);
        for _ in 0..100 {
            let m1 = a + (b - a) / 3.0;
            let m2 = b - (b - a) / 3.0;
            if slack(rows, m1) < slack(rows, m2) {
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
