//! A region that is not a plain rectangle: an outline polygon, clipped to a rectangle where
//! one is given with it (a job's slab of a wall), with keep-out polygons cut out. Keep-outs
//! may reach over the outline's edge (a door standing on the floor): the region is what
//! is inside the outline and outside every keep-out.
//!
//! What a pass has of it: the disc centre's intervals along the pass line with the disc
//! kept inside the region — closer than the disc radius to no edge, less the overrun
//! (`region.overrun_m`) on edges along the bounding box's sides.

use nalgebra::Vector2;

use crate::polygon::{intersect, subtract, union, Interval, Polygon, EPS};

/// Pass stretches shorter than this are not kept (m): the disc would only dab a spot.
const MIN_STRETCH_M: f64 = 1e-6;

/// A region that is not a plain rectangle: an outline, clipped to a rectangle or not, less
/// its keep-outs (surface coordinates, m).
#[derive(Debug, Clone, PartialEq)]
pub struct RegionShape {
    /// The region's outline.
    pub outline: Polygon,
    /// The rectangle [min, max] the outline is clipped to, if any.
    pub clip: Option<(Vector2<f64>, Vector2<f64>)>,
    /// Areas inside the outline that must not be ground.
    pub keep_outs: Vec<Polygon>,
}

/// An edge bounding the region with the overrun the disc may use past it.
type ClearedEdge = (Vector2<f64>, Vector2<f64>, f64);

impl RegionShape {
    /// The bounding box [min, max]: the outline's, within the clip rectangle.
    pub(crate) fn bbox(&self) -> (Vector2<f64>, Vector2<f64>) {
        let (lo, hi) = self.outline.bbox();
        match self.clip {
            Some((a, b)) => (lo.sup(&a), hi.inf(&b)),
            None => (lo, hi),
        }
    }

    /// As the plan file records it.
    pub(crate) fn to_info(&self) -> plan_format::plan::RegionPolygon {
        let pts = |p: &Polygon| p.vertices.iter().map(|v| [v.x, v.y]).collect();
        plan_format::plan::RegionPolygon {
            outline: pts(&self.outline),
            clip: self.clip.map(|(lo, hi)| [lo.x, lo.y, hi.x, hi.y]),
            keep_outs: self.keep_outs.iter().map(pts).collect(),
        }
    }

    /// Whether `p` is in the region (inside the outline and the clip, outside the keep-outs).
    pub fn contains(&self, p: &Vector2<f64>) -> bool {
        let (lo, hi) = self.bbox();
        p.x >= lo.x
            && p.x <= hi.x
            && p.y >= lo.y
            && p.y <= hi.y
            && self.outline.contains(p)
            && !self.keep_outs.iter().any(|k| k.contains(p))
    }

    /// The parts of the line {x · `step` = c} in the region, as intervals of x · `stroke`.
    fn line_intervals(&self, step: &Vector2<f64>, stroke: &Vector2<f64>, c: f64) -> Vec<Interval> {
        let mut set = self.outline.line_intervals(step, stroke, c);
        if let Some((lo, hi)) = self.clip {
            let clip = Polygon::rectangle(&lo, &hi).line_intervals(step, stroke, c);
            set = intersect(&set, &clip);
        }
        for k in &self.keep_outs {
            for cut in k.line_intervals(step, stroke, c) {
                set = subtract(&set, cut);
            }
        }
        set
    }

    /// Every edge that can bound the region, with its overrun: outline edges along a side
    /// of the bounding box and the clip rectangle's sides take that side's overrun
    /// ([u min, u max, v min, v max]); other outline edges and every keep-out's none.
    fn cleared_edges(&self, overrun: &[f64; 4]) -> Vec<ClearedEdge> {
        let (lo, hi) = self.bbox();
        let side_overrun = |p: &Vector2<f64>, q: &Vector2<f64>| {
            let vertical = (p.x - q.x).abs() <= EPS;
            let horizontal = (p.y - q.y).abs() <= EPS;
            if vertical && (p.x - lo.x).abs() <= EPS {
                overrun[0]
            } else if vertical && (p.x - hi.x).abs() <= EPS {
                overrun[1]
            } else if horizontal && (p.y - lo.y).abs() <= EPS {
                overrun[2]
            } else if horizontal && (p.y - hi.y).abs() <= EPS {
                overrun[3]
            } else {
                0.0
            }
        };
        let mut edges: Vec<ClearedEdge> = self
            .outline
            .edges()
            .map(|(p, q)| (p, q, side_overrun(&p, &q)))
            .collect();
        if self.clip.is_some() {
            edges.extend(
                Polygon::rectangle(&lo, &hi)
                    .edges()
                    .map(|(p, q)| (p, q, side_overrun(&p, &q))),
            );
        }
        for k in &self.keep_outs {
            edges.extend(k.edges().map(|(p, q)| (p, q, 0.0)));
        }
        edges
    }

    /// Where on the line {x · `step` = c} a disc of radius `r` may have its centre, as
    /// intervals of x · `stroke`: in the region, and closer than `r` less the edge's
    /// overrun to no edge.
    pub(crate) fn pass_intervals(
        &self,
        step: &Vector2<f64>,
        stroke: &Vector2<f64>,
        c: f64,
        r: f64,
        overrun: &[f64; 4],
    ) -> Vec<Interval> {
        let (lo, hi) = self.bbox();
        // Within rounding of the bounding box: on it (passes at a side with a full overrun).
        let (c_lo, c_hi) = (lo.dot(step), hi.dot(step));
        let c = if c < c_lo && c > c_lo - EPS {
            c_lo
        } else if c > c_hi && c < c_hi + EPS {
            c_hi
        } else {
            c
        };
        let mut set = self.line_intervals(step, stroke, c);
        for (p, q, over) in self.cleared_edges(overrun) {
            let (p, q) = ((p.dot(step), p.dot(stroke)), (q.dot(step), q.dot(stroke)));
            if let Some(cut) = capsule_cut(p, q, c, r, over) {
                set = subtract(&set, cut);
            }
        }
        set.retain(|(a, b)| b - a >= MIN_STRETCH_M);
        set
    }

    /// Whether a disc of radius `r` moving from `p` to `q` stays in the region: the segment
    /// is in it and no closer than `r` less the edge's overrun to any edge.
    pub(crate) fn segment_clear(
        &self,
        p: &Vector2<f64>,
        q: &Vector2<f64>,
        r: f64,
        overrun: &[f64; 4],
    ) -> bool {
        // In the region (its edges included): within one interval of the segment's line.
        let d = q - p;
        let len = d.norm();
        let inside = if len <= EPS {
            self.contains(p)
        } else {
            let dir = d / len;
            let normal = Vector2::new(-dir.y, dir.x);
            let (a, b) = (p.dot(&dir), q.dot(&dir));
            self.line_intervals(&normal, &dir, p.dot(&normal))
                .iter()
                .any(|(lo, hi)| *lo <= a.min(b) + EPS && *hi >= a.max(b) - EPS)
        };
        inside
            && self
                .cleared_edges(overrun)
                .iter()
                .all(|(a, b, over)| crate::polygon::segment_distance(p, q, a, b) >= r - over - 1e-6)
    }

    /// Step coordinates of the passes that run along the region's inner sides parallel to
    /// the strokes (a keep-out's, an outline's edge off the bounding box), a disc radius
    /// off them on the side the region is: uniformly spaced passes leave a strip beside
    /// such a side.
    pub(crate) fn side_columns(&self, step: &Vector2<f64>, r: f64) -> Vec<f64> {
        let (lo, hi) = self.bbox();
        let (c_lo, c_hi) = (lo.dot(step), hi.dot(step));
        let mut edges: Vec<(Vector2<f64>, Vector2<f64>)> = self
            .outline
            .edges()
            .filter(|(p, _)| {
                let c = p.dot(step);
                (c - c_lo).abs() > EPS && (c - c_hi).abs() > EPS
            })
            .collect();
        for k in &self.keep_outs {
            edges.extend(k.edges());
        }
        // Just beside the side's middle: whether the region is there.
        const BESIDE_M: f64 = 1e-4;
        edges
            .iter()
            .filter(|(p, q)| (p.dot(step) - q.dot(step)).abs() <= EPS)
            .flat_map(|(p, q)| {
                let m = (p + q) / 2.0;
                [-1.0, 1.0]
                    .into_iter()
                    .filter(move |s| self.contains(&(m + step * (s * BESIDE_M))))
                    .map(move |s| p.dot(step) + s * r)
            })
            .collect()
    }

    /// The region's area (m²): the lengths of its vertical lines integrated between every
    /// vertex's and edge crossing's u, where they change linearly (the midpoint rule is
    /// exact there).
    pub fn area(&self) -> f64 {
        let (lo, hi) = self.bbox();
        if hi.x <= lo.x || hi.y <= lo.y {
            return 0.0;
        }
        let mut polys: Vec<Polygon> = vec![self.outline.clone()];
        if self.clip.is_some() {
            polys.push(Polygon::rectangle(&lo, &hi));
        }
        polys.extend(self.keep_outs.iter().cloned());
        let mut us: Vec<f64> = polys
            .iter()
            .flat_map(|p| p.vertices.iter().map(|v| v.x))
            .collect();
        for (i, a) in polys.iter().enumerate() {
            for b in &polys[i + 1..] {
                for (p, q) in a.edges() {
                    for (s, t) in b.edges() {
                        if let Some(x) = crossing_u(&p, &q, &s, &t) {
                            us.push(x);
                        }
                    }
                }
            }
        }
        us.retain(|u| *u >= lo.x && *u <= hi.x);
        us.push(lo.x);
        us.push(hi.x);
        us.sort_by(f64::total_cmp);
        us.dedup();
        let (step, stroke) = (Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0));
        us.windows(2)
            .map(|w| {
                let length: f64 = self
                    .line_intervals(&step, &stroke, 0.5 * (w[0] + w[1]))
                    .iter()
                    .map(|(a, b)| b - a)
                    .sum();
                length * (w[1] - w[0])
            })
            .sum()
    }

    /// The region's intervals along the horizontal line v = `v` (a raster row), in u.
    pub(crate) fn row(&self, v: f64) -> Vec<Interval> {
        let intervals = self.line_intervals(&Vector2::new(0.0, 1.0), &Vector2::new(1.0, 0.0), v);
        union(intervals)
    }
}

/// u where the segments p–q and s–t cross, if they cross at one point.
fn crossing_u(
    p: &Vector2<f64>,
    q: &Vector2<f64>,
    s: &Vector2<f64>,
    t: &Vector2<f64>,
) -> Option<f64> {
    let (d, e) = (q - p, t - s);
    let den = d.perp(&e);
    if den.abs() <= 1e-15 {
        return None;
    }
    let a = (s - p).perp(&e) / den;
    let b = (s - p).perp(&d) / den;
    ((0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b)).then(|| p.x + a * d.x)
}

/// The stroke coordinates at which a disc centre on the line at step coordinate `c` is
/// closer than `r − over` to the segment p–q (in (step, stroke) coordinates): an interval,
/// the capsule round the segment being convex.
fn capsule_cut(p: (f64, f64), q: (f64, f64), c: f64, r: f64, over: f64) -> Option<Interval> {
    let re = r - over;
    if re <= EPS {
        return None;
    }
    let disc = |e: (f64, f64)| {
        let dc = (c - e.0).abs();
        (dc < re - EPS).then(|| {
            let w = (re * re - dc * dc).sqrt();
            (e.1 - w, e.1 + w)
        })
    };
    let hull = |parts: &[Option<Interval>]| {
        parts
            .iter()
            .flatten()
            .fold(None, |acc: Option<Interval>, &(a, b)| {
                Some(acc.map_or((a, b), |(x, y)| (x.min(a), y.max(b))))
            })
    };
    if p.1 == q.1 {
        // Across the line: within its span the cut is the rectangle's inset, in the same
        // arithmetic as a rectangle region's (the end discs lie inside it).
        if c >= p.0.min(q.0) && c <= p.0.max(q.0) {
            return Some(((p.1 - r) + over, (p.1 + r) - over));
        }
        return hull(&[disc(p), disc(q)]);
    }
    if p.0 == q.0 {
        // Along the line.
        let dc = (c - p.0).abs();
        if dc >= re - EPS {
            return None;
        }
        let w = (re * re - dc * dc).sqrt();
        return Some((p.1.min(q.1) - w, p.1.max(q.1) + w));
    }
    // Slanted: the strip beside the segment (its projection on the segment inside it, its
    // distance below re), and the end discs.
    let d = (q.0 - p.0, q.1 - p.1);
    let len2 = d.0 * d.0 + d.1 * d.1;
    let len = len2.sqrt();
    let dc = c - p.0;
    let (t0, t1) = (p.1 - dc * d.0 / d.1, p.1 + (len2 - dc * d.0) / d.1);
    let rr = re - EPS;
    let (s0, s1) = (
        p.1 + (-rr * len + dc * d.1) / d.0,
        p.1 + (rr * len + dc * d.1) / d.0,
    );
    let lo = t0.min(t1).max(s0.min(s1));
    let hi = t0.max(t1).min(s0.max(s1));
    let strip = (hi > lo).then_some((lo, hi));
    hull(&[strip, disc(p), disc(q)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::polygon::check_simple;

    fn shape(outline: &[[f64; 2]], holes: &[&[[f64; 2]]]) -> RegionShape {
        RegionShape {
            outline: check_simple(outline).unwrap(),
            clip: None,
            keep_outs: holes.iter().map(|h| check_simple(h).unwrap()).collect(),
        }
    }

    #[test]
    fn area_of_a_rectangle_with_a_diagonal_keep_out_crossing_its_edge() {
        // 2 × 1 minus a triangle reaching out over the right and top edges: inside the
        // outline it covers the square u ∈ [1, 2] (its hypotenuse u + v = 3 passes (2, 1)).
        let s = shape(
            &[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]],
            &[&[[1.0, 0.0], [3.0, 0.0], [1.0, 2.0]]],
        );
        assert!((s.area() - 1.0).abs() < 1e-12, "{}", s.area());
        // A diamond hole inside: area 2 − 0.08.
        let s = shape(
            &[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]],
            &[&[[0.5, 0.3], [0.7, 0.5], [0.5, 0.7], [0.3, 0.5]]],
        );
        assert!((s.area() - (2.0 - 0.08)).abs() < 1e-12, "{}", s.area());
    }

    #[test]
    fn passes_keep_a_disc_radius_from_slanted_edges() {
        // A right triangle (0,0), (2,0), (0,2): on the line u = 0.5 the disc centre (r = 0.1)
        // must stay 0.1 above v = 0, 0.1 off u = 0 (0.5 is), and 0.1 from u + v = 2:
        // v ≤ 1.5 − 0.1·√2.
        let s = shape(&[[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]], &[]);
        let (x, y) = (Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0));
        let iv = s.pass_intervals(&x, &y, 0.5, 0.1, &[0.0; 4]);
        assert_eq!(iv.len(), 1);
        assert!((iv[0].0 - 0.1).abs() < 1e-12);
        assert!((iv[0].1 - (1.5 - 0.1 * 2f64.sqrt())).abs() < 1e-8, "{iv:?}");
        // The bottom edge lies on the bounding box's side: its overrun applies.
        let iv = s.pass_intervals(&x, &y, 0.5, 0.1, &[0.0, 0.0, 0.1, 0.0]);
        assert!(iv[0].0.abs() < 1e-12, "{iv:?}");
    }

    #[test]
    fn a_keep_out_splits_a_pass_into_two_stretches() {
        let s = shape(
            &[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]],
            &[&[[0.8, 0.8], [1.2, 0.8], [1.2, 1.2], [0.8, 1.2]]],
        );
        let (x, y) = (Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0));
        let iv = s.pass_intervals(&x, &y, 1.0, 0.1, &[0.1; 4]);
        assert_eq!(iv.len(), 2, "{iv:?}");
        assert!((iv[0].1 - 0.7).abs() < 1e-12 && (iv[1].0 - 1.3).abs() < 1e-12);
        // Beside the keep-out, closer than r to its corner: the corner disc cuts.
        let iv = s.pass_intervals(&x, &y, 0.75, 0.1, &[0.1; 4]);
        assert_eq!(iv.len(), 2, "{iv:?}");
        let w = (0.01f64 - 0.0025).sqrt();
        assert!((iv[0].1 - (0.8 - w)).abs() < 1e-9, "{iv:?}");
        // Clear of it.
        assert_eq!(s.pass_intervals(&x, &y, 0.65, 0.1, &[0.1; 4]).len(), 1);
    }
}
