//! Time-optimal path parameterisation by reachability analysis (TOPP-RA): a backward pass
//! of controllable sets, then a forward pass of greatest acceleration. Rows are enforced at
//! both ends of every segment (the segment's constant s̈ with ṡ² at each end). The rows come
//! from a [`RowSet`]: this module never knows which limit made a row.

use crate::lp2::{u_interval, x_range_warm, End, Row2, Warm};
use crate::row_source::{RowBuf, RowSet, POINT_ROWS};

/// Rows of one segment: every source's rows at both ends, two bounds on s̈, the controllable
/// set of the next point and the cap on ṡ².
const MAX_ROWS: usize = 2 * POINT_ROWS + 5;

/// Result over one leg: ṡ² at every point and s̈ on every segment (len − 1).
pub struct Profile {
    /// ṡ² at every point (m²/s²).
    pub x: Vec<f64>,
    /// s̈ on every segment (m/s²).
    pub u: Vec<f64>,
}

/// Why the time scaling found no profile: the point of the leg it got stuck at, and why.
#[derive(Debug, thiserror::Error)]
#[error("no safe speed profile exists from point {index} of the leg on: {why}")]
pub struct Infeasible {
    pub(crate) index: usize,
    pub(crate) why: String,
}

/// The buffers of one pass: a point's rows as the sources write them, and a segment's in
/// (u, x_i). Made once per pass, so the loop over the segments allocates nothing.
struct Scratch {
    point: RowBuf,
    segment: [Row2; MAX_ROWS],
}

impl Scratch {
    fn new() -> Box<Self> {
        Box::new(Scratch {
            point: RowBuf::default(),
            segment: [Row2::default(); MAX_ROWS],
        })
    }
}

/// Rows of segment i→i+1 in (u, x_i), `x_cap` the cap on ṡ² at point i: the sources' rows
/// at point i, then at point i + 1 (the lazy sources' only `with_lazy`), the sources' bounds
/// on s̈, the next point's controllable set `next` and the cap. Returns the row count.
fn segment_rows(
    set: &RowSet<'_>,
    i: usize,
    ds: f64,
    next: (f64, f64),
    x_cap: f64,
    with_lazy: bool,
    buf: &mut Scratch,
) -> usize {
    let out = &mut buf.segment;
    let mut n = 0;
    // MAX_ROWS holds two points' worth of POINT_ROWS (which the set's sources fit, checked
    // when it was made) and the five rows below.
    let mut push = |r: Row2| {
        out[n] = r;
        n += 1;
    };
    for (end, k) in [i, i + 1].into_iter().enumerate() {
        let rows = if with_lazy {
            buf.point.clear();
            set.all_rows(k, &mut buf.point);
            buf.point.as_slice()
        } else {
            set.eager_rows(k)
        };
        for row in rows {
            // At the far end x_{i+1} = x + 2·ds·u.
            let alpha = if end == 0 {
                row.a
            } else {
                row.a + 2.0 * ds * row.b
            };
            push(Row2 {
                alpha,
                beta: row.b,
                r: -row.c,
            });
        }
    }
    let (u_lo, u_hi) = set.u_bounds(i);
    // (A NaN bound is pushed: it poisons the rows, never vanishes.)
    if u_hi != f64::INFINITY {
        push(Row2 {
            alpha: 1.0,
            beta: 0.0,
            r: u_hi,
        });
    }
    if u_lo != f64::NEG_INFINITY {
        push(Row2 {
            alpha: -1.0,
            beta: 0.0,
            r: -u_lo,
        });
    }
    push(Row2 {
        alpha: 2.0 * ds,
        beta: 1.0,
        r: next.1,
    });
    push(Row2 {
        alpha: -2.0 * ds,
        beta: -1.0,
        r: -next.0,
    });
    push(Row2 {
        alpha: 0.0,
        beta: 1.0,
        r: x_cap,
    });
    n
}

/// Whether every lazy source's rows of segment i→i+1 hold at (u, x_i = x), by their slack
/// at both points alone ([`crate::row_source::RowSource::slack`]).
fn lazy_rows_slack(set: &RowSet<'_>, i: usize, ds: f64, u: f64, x: f64) -> bool {
    let x_next = x + 2.0 * ds * u;
    u.abs().max(x.abs()) <= set.slack(i) && u.abs().max(x_next.abs()) <= set.slack(i + 1)
}

/// Where a leg's time scaling starts: the leg's first point, at ṡ² = `x0` (0: at rest,
/// as every planned leg starts), `first_ds` before its second point. A replan from a moving
/// state starts between two grid points: the first segment is then shorter than the others.
#[derive(Debug, Clone, Copy)]
pub struct Start {
    pub(crate) x0: f64,
    pub(crate) first_ds: f64,
}

impl Start {
    /// At rest on a uniform grid of spacing `ds`.
    pub fn rest(ds: f64) -> Self {
        Start {
            x0: 0.0,
            first_ds: ds,
        }
    }
}

/// Relative slack with which a start speed counts as inside the first controllable set: a
/// state read back from a plan file (ṡ, not ṡ², to 17 digits) lies a rounding above the set
/// it was planned in, and one between two samples up to about 1e-9 above the speed cap
/// there (the tool gain |J_v q′| is not linear between samples).
pub(crate) const START_TOL: f64 = 1e-7;

/// Minimum-time profile over one leg under the rows of `set` from `start` to rest.
///
/// The lazy sources' rows (the actuators': two per joint and end, most of each segment's
/// rows) are built only where they might bind: each step first solves without them and
/// keeps that answer when their slack shows they hold at it. The answer is then exactly the
/// one with every row: a set whose two ends satisfy every row is the whole set (it is an
/// interval and can only shrink), and a greatest s̈ that satisfies them is still the greatest.
pub fn solve(set: &RowSet<'_>, ds: f64, start: Start) -> Result<Profile, Infeasible> {
    let sets = controllable_sets(set, ds, start)?;
    let x0 = start.x0;
    if sets[0].0 > x0 || x0 > sets[0].1 * (1.0 + START_TOL) {
        return Err(Infeasible {
            index: 0,
            why: if x0 == 0.0 {
                "the leg cannot start from rest".into()
            } else {
                format!(
                    "the leg cannot continue from ṡ² = {x0:.6e} (its controllable set is [{:.6e}, {:.6e}])",
                    sets[0].0, sets[0].1
                )
            },
        });
    }
    Ok(forward(set, &sets, ds, start, Pick::Greatest))
}

/// Segment length of segment i (the first one's from `start`).
fn seg_ds(ds: f64, start: Start, i: usize) -> f64 {
    if i == 0 {
        start.first_ds
    } else {
        ds
    }
}

/// Backward pass: K_{n−1} = {0}; K_i = x reachable into K_{i+1}, as (lowest, highest ṡ²).
/// Each row set (without and with the lazy sources) starts from the rows that bounded it at
/// the point before.
pub(crate) fn controllable_sets(
    set: &RowSet<'_>,
    ds: f64,
    start: Start,
) -> Result<Vec<(f64, f64)>, Infeasible> {
    let n = set.len();
    let mut sets = vec![(0.0, 0.0); n];
    let mut buf = Scratch::new();
    let at_rest = |i: usize| {
        Infeasible {
        index: i,
        why: "the critical lines cannot be kept even at rest here (check λ_DC, the force and the region)".into(),
    }
    };
    let (mut warm, mut warm_lazy) = (Warm::default(), Warm::default());
    for i in (0..n - 1).rev() {
        let ds = seg_ds(ds, start, i);
        let cap = set.x_cap(i);
        let x_max = cap.max(0.0);
        let m = segment_rows(set, i, ds, sets[i + 1], cap, false, &mut buf);
        let rows = &buf.segment[..m];
        let (lo, hi) = x_range_warm(rows, 0.0, x_max, &mut warm).ok_or_else(|| at_rest(i))?;
        // The u closest to 0 at each end of the set (the lazy rows are loosest there).
        let u_at = |end: &End| 0.0f64.max(end.u.0).min(end.u.1);
        sets[i] = if lazy_rows_slack(set, i, ds, u_at(&lo), lo.x)
            && lazy_rows_slack(set, i, ds, u_at(&hi), hi.x)
        {
            (lo.x, hi.x)
        } else {
            let m = segment_rows(set, i, ds, sets[i + 1], cap, true, &mut buf);
            let rows = &buf.segment[..m];
            let (lo, hi) =
                x_range_warm(rows, 0.0, x_max, &mut warm_lazy).ok_or_else(|| at_rest(i))?;
            (lo.x, hi.x)
        };
    }
    Ok(sets)
}

/// Which s̈ the forward pass takes among those that stay controllable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Pick<'a> {
    /// The greatest: the time-optimal profile.
    Greatest,
    /// The one closest to reaching ṡ² = `target[i + 1]` at the next point: a transition back
    /// into the sets of stricter rows, braking as hard as it must and no harder.
    Toward(&'a [f64]),
}

/// Forward pass from `start.x0` through `sets` (from [`controllable_sets`] of the same set)
/// to rest at the last point.
pub(crate) fn forward(
    set: &RowSet<'_>,
    sets: &[(f64, f64)],
    ds: f64,
    start: Start,
    pick: Pick<'_>,
) -> Profile {
    let n = set.len();
    let mut buf = Scratch::new();
    let mut x = vec![0.0; n];
    let mut u = vec![0.0; n - 1];
    x[0] = start.x0;
    for i in 0..n - 1 {
        let ds = seg_ds(ds, start, i);
        // x_i is given here: its cap row only must not reject a start admitted within
        // START_TOL (planned points are never above their cap, and get the same row).
        let cap = set.x_cap(i).max(x[i]);
        let m = segment_rows(set, i, ds, sets[i + 1], cap, false, &mut buf);
        let (mut lo, mut hi) = u_interval(&buf.segment[..m], x[i]);
        let want = match pick {
            Pick::Greatest => f64::INFINITY,
            Pick::Toward(target) => (target[i + 1] - x[i]) / (2.0 * ds),
        };
        // (No clamp: a NaN bound must not panic; it fails the slack test below instead.)
        let slack_at = if want >= hi { hi } else { want.max(lo) };
        if !(hi >= lo && lazy_rows_slack(set, i, ds, slack_at, x[i])) {
            let m = segment_rows(set, i, ds, sets[i + 1], cap, true, &mut buf);
            (lo, hi) = u_interval(&buf.segment[..m], x[i]);
        }
        let ui = if hi >= lo {
            want.clamp(lo, hi)
        } else {
            lo.min(hi)
        };
        let next = (x[i] + 2.0 * ds * ui).clamp(sets[i + 1].0, sets[i + 1].1);
        u[i] = (next - x[i]) / (2.0 * ds);
        x[i + 1] = next;
    }
    x[n - 1] = 0.0;
    u[n - 2] = -x[n - 2] / (2.0 * seg_ds(ds, start, n - 2));
    Profile { x, u }
}

/// Two consecutive points at rest (the last segment's included): the path cannot be crossed
/// there (a stop cap of zero), and the time to it would be infinite.
pub(crate) fn check_crossable(p: Profile) -> Result<Profile, Infeasible> {
    match (1..p.x.len()).find(|&k| p.x[k] <= 0.0 && p.x[k - 1] <= 0.0) {
        Some(index) => Err(Infeasible {
            index,
            why: "no speed keeps the emergency stop safe here, even creeping".into(),
        }),
        None => Ok(p),
    }
}
