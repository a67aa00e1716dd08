//! Which stops of a leg pass a point: each point's stop distance, and for each point j the
//! first point whose stop may reach it, so that a bound over every stop passing j is a
//! sliding-window extreme.

use std::collections::VecDeque;

use super::stop_distance;
use crate::joint_path::PathPoint;
use crate::point_rows::PointRows;

/// One leg's stop distances and the windows of stops passing each point.
pub(super) struct LegWindows {
    /// The stop distance from each point.
    pub(super) d: Vec<f64>,
    /// For each point j, the first point whose stop may reach j.
    lo: Vec<usize>,
    /// Each point's path position.
    pub(super) s: Vec<f64>,
}

impl LegWindows {
    /// The windows of the leg's `rows` and `points` for a stop of `d_stop_m` of tool travel.
    pub(super) fn new(rows: &[PointRows], points: &[PathPoint], d_stop_m: f64) -> Self {
        let s_end = points[points.len() - 1].s;
        let d: Vec<f64> = (rows.iter().zip(points))
            .map(|(r, p)| stop_distance(d_stop_m, r.tool_dir.norm(), p.s, s_end))
            .collect();
        let lo = window_starts(points, &d);
        let s = points.iter().map(|p| p.s).collect();
        LegWindows { d, lo, s }
    }

    /// 1/(2d) of the stop from point `i`, none where no stop is evaluated (d ≤ 0).
    pub(super) fn half_inv_d(&self, i: usize) -> Option<f64> {
        let d = self.d[i];
        if d <= 0.0 {
            None
        } else {
            Some(0.5 / d)
        }
    }

    /// For each point j, the largest `value(i)` over the points i whose stops may pass j
    /// (a superset of them), NaN if any is NaN.
    pub(super) fn max_over(&self, value: impl Fn(usize) -> f64) -> Vec<f64> {
        window_max(&self.lo, value)
    }
}

/// For each point j, the first point i whose stop may reach j: every stop from i reaching
/// j (j > i) passes j − 1 less than its distance from i, at most the leg's largest (one
/// point earlier than that bound, for rounding).
fn window_starts(points: &[PathPoint], d: &[f64]) -> Vec<usize> {
    let any_nan = d.iter().any(|x| x.is_nan());
    let d_max = d.iter().copied().fold(0.0f64, f64::max);
    let mut lo = 0;
    (0..points.len())
        .map(|j| {
            if any_nan {
                return 0;
            }
            if j > 0 {
                while lo < j && points[lo].s <= points[j - 1].s - d_max {
                    lo += 1;
                }
            }
            lo.saturating_sub(1)
        })
        .collect()
}

/// For each j, the largest `value(i)` over i in `lo[j]..=j` (`lo` non-decreasing), NaN if
/// any is NaN: a sliding-window maximum.
fn window_max(lo: &[usize], value: impl Fn(usize) -> f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(lo.len());
    // Indices of decreasing values; the last NaN seen, which poisons its windows.
    let mut queue: VecDeque<(usize, f64)> = VecDeque::new();
    let mut nan_at: Option<usize> = None;
    for (j, &start) in lo.iter().enumerate() {
        let v = value(j);
        if v.is_nan() {
            nan_at = Some(j);
        } else {
            while queue.back().is_some_and(|&(_, b)| b <= v) {
                queue.pop_back();
            }
            queue.push_back((j, v));
        }
        while queue.front().is_some_and(|&(i, _)| i < start) {
            queue.pop_front();
        }
        out.push(if nan_at.is_some_and(|k| k >= start) {
            f64::NAN
        } else {
            queue.front().map_or(f64::NEG_INFINITY, |&(_, v)| v)
        });
    }
    out
}
