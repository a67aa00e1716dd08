//! Probing the region: its pass lines laid out (axes, columns, the stretches inside a
//! polygon, the strip each pass covers), each probed point by point ([`crate::probe`]) for
//! its longest workable stretch in the best branch and its allowed step directions. Done
//! once per plan.

use nalgebra::Vector2;

use crate::model::Model;
use crate::path::{Lane, PassGeometry, ProbedRegion};
use crate::probe::probe_lanes;
use crate::problem::Problem;
use crate::settings::Stroke;

/// The pass lines from `c_lo` to `c_hi`, equally spaced at most `spacing` apart: every seam
/// gets the same removal, and no last pass squeezed in beside its neighbour re-grinds most
/// of it (docs/removal.md).
fn pass_columns(c_lo: f64, c_hi: f64, spacing: f64) -> Vec<f64> {
    let width = c_hi - c_lo;
    if width < crate::corners::MIN_BLEND_LEG_M {
        // Two passes closer than that would turn on a step too short to blend: one in the
        // middle (its edges a few millimetres short of the target, reported).
        return vec![0.5 * (c_lo + c_hi)];
    }
    let gaps = ((width / spacing) - 1e-9).ceil().max(1.0) as usize;
    (0..=gaps)
        .map(|k| {
            if k == gaps {
                c_hi
            } else {
                c_lo + width * k as f64 / gaps as f64
            }
        })
        .collect()
}

/// How far past a side edge (one parallel to the strokes) the disc of radius `r` must reach
/// for the edge to get `min`: one straight pass removes √(1 − (x/r)²) at a distance x from
/// its centre line (the uniform model, docs/removal.md), so its centre may stay
/// r·√(1 − min²) inside the edge. Going further out would cost a pass's time and re-grind
/// nothing that needs it.
fn side_over(r: f64, min: f64) -> f64 {
    r * (1.0 - (1.0 - min * min).max(0.0).sqrt())
}

/// Probes every pass of the region (in parallel).
pub fn probe_region(model: &Model, problem: &Problem) -> ProbedRegion {
    let [left, right, bottom, top] = problem.region.overrun_m;
    // Axes, and the overruns at the low and high end of each.
    let (stroke_axis, step_axis, stroke_over, step_over) = match problem.stroke {
        Stroke::Vertical => (
            Vector2::new(0.0, 1.0),
            Vector2::new(1.0, 0.0),
            (bottom, top),
            (left, right),
        ),
        Stroke::Horizontal => (
            Vector2::new(1.0, 0.0),
            Vector2::new(0.0, 1.0),
            (left, right),
            (bottom, top),
        ),
    };
    let (lo, hi) = (problem.region.min, problem.region.max);
    let r = problem.tool.disc_diameter_m / 2.0;
    let spacing = problem.tool.disc_diameter_m - problem.tool.overlap_m;
    // The disc centre's range: its footprint reaches `over` past each edge.
    let inset = |a: f64, b: f64, (over_a, over_b): (f64, f64)| {
        let (a_in, b_in) = (a + r - over_a, b - r + over_b);
        if b_in > a_in {
            (a_in, b_in)
        } else {
            ((a + b) / 2.0, (a + b) / 2.0)
        }
    };
    let (a_lo, a_hi) = inset(lo.dot(&stroke_axis), hi.dot(&stroke_axis), stroke_over);
    // The outer passes need not go as far out as allowed: their centre may stay inside the
    // edge by as much as one pass's removal stays above the target.
    let (c_lo, c_hi, mut cs);
    if problem.blended() {
        let side = side_over(r, problem.removal.min);
        let step_over = (step_over.0.min(side), step_over.1.min(side));
        (c_lo, c_hi) = inset(lo.dot(&step_axis), hi.dot(&step_axis), step_over);
        cs = pass_columns(c_lo, c_hi, spacing);
    } else {
        // Stops at the corners: passes `spacing` apart from one side, the last at the other.
        (c_lo, c_hi) = inset(lo.dot(&step_axis), hi.dot(&step_axis), step_over);
        cs = Vec::new();
        let mut c = c_lo;
        while c < c_hi - 1e-9 {
            cs.push(c);
            c += spacing;
        }
        cs.push(c_hi);
    }
    if let Some(shape) = &problem.region.shape {
        // Passes along the inner sides parallel to the strokes, where not one already.
        for c in shape.side_columns(&step_axis, r) {
            if c > c_lo && c < c_hi && cs.iter().all(|x| (x - c).abs() > 1e-3) {
                cs.push(c);
            }
        }
        cs.sort_by(f64::total_cmp);
    }
    let band_edges = |k: usize| -> (f64, f64) {
        // The region strip this pass is responsible for.
        let left = if k == 0 {
            lo.dot(&step_axis)
        } else {
            (cs[k - 1] + cs[k]) / 2.0
        };
        let right = if k + 1 == cs.len() {
            hi.dot(&step_axis)
        } else {
            (cs[k] + cs[k + 1]) / 2.0
        };
        (left, right)
    };
    let band = |k: usize| {
        let (left, right) = band_edges(k);
        right - left
    };
    let accel = problem
        .limits
        .tool_accel_m_s2
        .unwrap_or(problem.map.accel_m_s2);

    // One pass per stretch of a pass line in the region: the rectangle's whole line, a
    // polygon's every stretch with the disc kept inside it.
    let lanes: Vec<Lane> = match &problem.region.shape {
        None => (0..cs.len())
            .map(|k| Lane::new(k, cs[k], (a_lo, a_hi), band(k)))
            .collect(),
        Some(shape) => (0..cs.len())
            .flat_map(|k| {
                shape
                    .pass_intervals(
                        &step_axis,
                        &stroke_axis,
                        cs[k],
                        r,
                        &problem.region.overrun_m,
                    )
                    .into_iter()
                    .map(move |range| (k, range))
                    .collect::<Vec<_>>()
            })
            .map(|(k, range)| Lane::new(k, cs[k], range, band(k)))
            .collect(),
    };
    let centre = (lo + hi) / 2.0;
    let geometry = PassGeometry {
        stroke_axis,
        step_axis,
        r,
        accel,
    };
    let (reference, probed) = probe_lanes(model, problem, &geometry, &lanes, &centre);
    let mut uncovered = Vec::new();
    let mut passes = Vec::new();
    let mut branches = Vec::new();
    for (k, (pass, mut gaps, branch)) in probed.into_iter().enumerate() {
        passes.push(pass);
        uncovered.append(&mut gaps);
        if let Some(q) = branch {
            branches.push((k, q));
        }
    }
    ProbedRegion {
        passes,
        uncovered,
        geometry,
        bands: lanes.iter().map(|l| band_edges(l.column)).collect(),
        reference,
        branches,
    }
}

#[cfg(test)]
mod tests {
    use super::pass_columns;

    #[test]
    fn a_side_pass_reaches_out_as_far_as_its_edge_needs() {
        // r = 0.1, min 0.75: the centre 0.0661 inside the edge, where √(1 − 0.661²) = 0.75.
        let over = super::side_over(0.1, 0.75);
        let x = 0.1 - over;
        assert!(((1.0 - (x / 0.1) * (x / 0.1)).sqrt() - 0.75).abs() < 1e-12);
        assert_eq!(super::side_over(0.1, 1.0), 0.1);
        assert_eq!(super::side_over(0.1, 2.0), 0.1);
    }

    #[test]
    fn passes_are_spaced_equally_and_never_wider_than_asked() {
        // 1.18 m at most 0.16 apart: 8 gaps of 0.1475 (not 7 of 0.16 and one of 0.06).
        let cs = pass_columns(-0.59, 0.59, 0.16);
        assert_eq!(cs.len(), 9);
        for w in cs.windows(2) {
            assert!((w[1] - w[0] - 0.1475).abs() < 1e-12);
        }
        assert_eq!(cs[8], 0.59);
        // A width that is a whole number of spacings keeps them.
        assert_eq!(pass_columns(0.0, 0.32, 0.16).len(), 3);
        // A strip as narrow as the disc: one pass; barely wider, still one, in the middle.
        assert_eq!(pass_columns(0.3, 0.3, 0.16), vec![0.3]);
        assert_eq!(pass_columns(0.3, 0.302, 0.16), vec![0.301]);
    }
}
