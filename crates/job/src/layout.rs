//! Choosing placements along the wall. The base only translates sideways, so one
//! configuration (distance, slider height) has the same workable rectangle wherever it
//! stands; the job is laid out as slider levels (v) × base stops (u):
//!
//! - levels: a greedy interval cover of the wall's height by the configurations' workable
//!   v-ranges (floor upwards, each next level the one reaching highest among those that
//!   join the last without a gap the discs' overrun cannot close);
//! - stops: the fewest equal-width stops whose common workable u-range covers the wall's
//!   width (optimal for equal widths: each stop adds at most that width), the slack spread
//!   evenly, each clamped to the corridor.
//!
//! Neighbouring slabs meet at an edge where each region's disc grinds a radius past it
//! (overrun), so neighbours' footprints overlap by a disc diameter, more than the pass
//! overlap.

use crate::geometry::Rect;

/// How far a stop boundary may move to meet a keep-out's edge (m).
pub(crate) const SNAP_M: f64 = 0.25;

/// One slider level: the configuration's workable disc-centre rectangle (u relative to the
/// robot's centre line) and the wall band it is responsible for. Below a ceiling, one row
/// of base stops (all at one slider height) and the ceiling band it is responsible for.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Level {
    /// The slider height (m); None for a robot without a slider.
    pub slider_m: Option<f64>,
    /// Index into the probed configurations.
    pub config: usize,
    /// The configuration's workable disc-centre rectangle (u relative to the centre line).
    pub centre: Rect,
    /// The band of v it is responsible for (m).
    pub slab_v: [f64; 2],
    /// Where S stands along v: 0 on a wall (a level is a slider height); below a ceiling a
    /// level is a row of stops at this v.
    pub base_v_m: f64,
}

/// One base stop and the wall band it is responsible for.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Stop {
    /// Where the robot's centre line stands along u (m).
    pub lateral_m: f64,
    /// The band of u it is responsible for (m).
    pub slab_u: [f64; 2],
}

/// A probed configuration that has a workable region: where it can stand a level.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Candidate {
    /// Index into the probed configurations.
    pub config: usize,
    pub slider_m: Option<f64>,
    /// Its workable disc-centre rectangle.
    pub centre: Rect,
}

/// The levels covering `[0, height]`, bottom first, from the candidates' centre rectangles;
/// `r` the disc radius.
pub(crate) fn choose_levels(candidates: &[Candidate], height: f64, r: f64) -> Vec<Level> {
    let mut chosen: Vec<Candidate> = Vec::new();
    // The disc centre must reach r above the floor (no overrun into the floor).
    let mut reach = r;
    let mut first = true;
    loop {
        let joins = |c: &Rect| {
            if first {
                c.v[0] <= reach + 1e-9
            } else {
                c.v[0] <= reach + 2.0 * r + 1e-9
            }
        };
        let unused = candidates
            .iter()
            .filter(|c| !chosen.iter().any(|d| d.config == c.config));
        let above = unused.clone().filter(|c| c.centre.v[1] > reach + 1e-9);
        let next = above
            .clone()
            .filter(|c| joins(&c.centre))
            .max_by(|a, b| a.centre.v[1].total_cmp(&b.centre.v[1]))
            // A gap no level closes: the lowest level above it (the gap is left out).
            .or_else(|| above.min_by(|a, b| a.centre.v[0].total_cmp(&b.centre.v[0])));
        let Some(next) = next else { break };
        reach = next.centre.v[1];
        chosen.push(*next);
        first = false;
        if reach >= height - r - 1e-9 {
            break;
        }
    }
    chosen.sort_by(|a, b| a.centre.v[0].total_cmp(&b.centre.v[0]));
    let n = chosen.len();
    let mut levels: Vec<Level> = chosen
        .iter()
        .map(|c| Level {
            slider_m: c.slider_m,
            config: c.config,
            centre: c.centre,
            slab_v: c.centre.v,
            base_v_m: 0.0,
        })
        .collect();
    for k in 0..n {
        if k == 0 && levels[0].centre.v[0] <= r + 1e-9 {
            levels[0].slab_v[0] = 0.0;
        }
        if k + 1 == n && levels[k].centre.v[1] >= height - r - 1e-9 {
            levels[k].slab_v[1] = height;
        }
        if k + 1 < n {
            let (lo, hi) = (levels[k].centre.v[1], levels[k + 1].centre.v[0]);
            if hi <= lo {
                // Overlapping ranges: meet in the middle of the overlap.
                let b = 0.5 * (lo + hi);
                levels[k].slab_v[1] = b;
                levels[k + 1].slab_v[0] = b;
            }
        }
    }
    levels
}

/// The rows of base stops covering a ceiling's `[0, depth]` along v: the stops of
/// [`choose_stops`] along v as levels of configuration `c` (its centre relative to S).
pub(crate) fn ceiling_rows(
    depth: f64,
    c: Candidate,
    corridor_v: [f64; 2],
    r: f64,
    snaps: &[f64],
    push_ends: bool,
) -> Vec<Level> {
    choose_stops(depth, c.centre.v, corridor_v, r, snaps, push_ends)
        .into_iter()
        .map(|s| Level {
            slider_m: c.slider_m,
            config: c.config,
            centre: c.centre,
            slab_v: s.slab_u,
            base_v_m: s.lateral_m,
        })
        .collect()
}

/// The stops covering `[0, width]` (`push_ends`: the end stops as close to the ends as
/// still reaches their share) with the common workable u-range `[a, b]` (relative to the
/// centre line) of every level; laterals clamped to `corridor`.
/// Interior boundaries move to a keep-out edge in `snaps` within [`SNAP_M`] where every
/// stop's share still fits its reach (no sliver of wall between a boundary and a window).
pub(crate) fn choose_stops(
    width: f64,
    [a, b]: [f64; 2],
    corridor: [f64; 2],
    r: f64,
    snaps: &[f64],
    push_ends: bool,
) -> Vec<Stop> {
    let w = b - a;
    if w <= 0.0 {
        return Vec::new();
    }
    let span = (width - 2.0 * r).max(0.0);
    let n = ((span / w) - 1e-9).ceil().max(1.0) as usize;
    let mut c: Vec<f64> = (0..=n).map(|k| r + span * k as f64 / n as f64).collect();
    for k in 1..n {
        let near = snaps
            .iter()
            .filter(|&&s| (s - c[k]).abs() <= SNAP_M)
            .min_by(|x, y| (*x - c[k]).abs().total_cmp(&(*y - c[k]).abs()));
        if let Some(&s) = near {
            if s - c[k - 1] <= w && c[k + 1] - s <= w && s > c[k - 1] && s < c[k + 1] {
                c[k] = s;
            }
        }
    }
    (1..=n)
        .map(|k| {
            let (c0, c1) = (c[k - 1], c[k]);
            // With `push_ends`, the end stops stand as close to the surface's ends as still
            // reaches their share (a ceiling's far edges come within the corridor); interior
            // ones, and all without it, centred on theirs.
            let centred = 0.5 * (c0 + c1) - 0.5 * (a + b);
            let lateral = if n == 1 || !push_ends {
                centred
            } else if k == 1 {
                c1 - b
            } else if k == n {
                c0 - a
            } else {
                centred
            }
            .clamp(corridor[0], corridor[1]);
            // What this stop's disc centre reaches of its share.
            let (lo, hi) = (c0.max(lateral + a), c1.min(lateral + b));
            let lo = if k == 1 && lo <= r + 1e-9 { 0.0 } else { lo };
            let hi = if k == n && hi >= width - r - 1e-9 {
                width
            } else {
                hi
            };
            Stop {
                lateral_m: lateral,
                slab_u: [lo, hi.max(lo)],
            }
        })
        .collect()
}
