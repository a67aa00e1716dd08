//! Simple polygons in surface coordinates (a region's outline, its keep-outs): validation,
//! and what a straight line (a pass, a raster row) has inside them. Pure geometry, shared
//! with the job crate.

use nalgebra::Vector2;

/// Coordinates closer than this are one (m).
pub(crate) const EPS: f64 = 1e-9;

/// The most vertices a polygon may have: the simplicity check compares every pair of edges
/// and every pass meets every edge, so a huge list would stall the planner, not inform it.
const MAX_VERTICES: usize = 1000;

/// A closed polygon: the last vertex joins the first; simple (checked by `check_simple`).
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    /// The vertices in order (surface coordinates, m).
    pub vertices: Vec<Vector2<f64>>,
}

/// Why a vertex list is not a simple polygon: `vertex` names the offending one.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PolygonFault {
    pub(crate) vertex: Option<usize>,
    pub(crate) reason: String,
}

/// A closed interval [lo, hi] along a line.
pub(crate) type Interval = (f64, f64);

impl Polygon {
    /// The rectangle `lo`–`hi`, counter-clockwise from `lo`.
    pub fn rectangle(lo: &Vector2<f64>, hi: &Vector2<f64>) -> Polygon {
        Polygon {
            vertices: vec![
                Vector2::new(lo.x, lo.y),
                Vector2::new(hi.x, lo.y),
                Vector2::new(hi.x, hi.y),
                Vector2::new(lo.x, hi.y),
            ],
        }
    }

    /// The edges (start, end), the closing one last.
    pub(crate) fn edges(&self) -> impl Iterator<Item = (Vector2<f64>, Vector2<f64>)> + '_ {
        let n = self.vertices.len();
        (0..n).map(move |i| (self.vertices[i], self.vertices[(i + 1) % n]))
    }

    /// Shoelace area, positive counter-clockwise.
    fn signed_area(&self) -> f64 {
        0.5 * self
            .edges()
            .map(|(p, q)| p.x * q.y - q.x * p.y)
            .sum::<f64>()
    }

    /// [min, max] corners.
    pub fn bbox(&self) -> (Vector2<f64>, Vector2<f64>) {
        let first = self.vertices.first().copied().unwrap_or_default();
        self.vertices
            .iter()
            .fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p)))
    }

    /// Even-odd containment of `p` (a point on an edge may fall either way).
    pub fn contains(&self, p: &Vector2<f64>) -> bool {
        let mut inside = false;
        for (a, b) in self.edges() {
            if (a.y > p.y) != (b.y > p.y) {
                let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
                if p.x < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Distance from `p` to the outline.
    pub fn boundary_distance(&self, p: &Vector2<f64>) -> f64 {
        self.edges()
            .map(|(a, b)| point_segment_distance(p, &a, &b))
            .fold(f64::INFINITY, f64::min)
    }

    /// The parts of the line {x · `step` = c} inside the polygon, as intervals of x · `stroke`
    /// (`step`, `stroke`: the unit surface axes). A line through a vertex or along an edge
    /// counts as inside there (the even-odd crossings of the line nudged either way, united).
    pub(crate) fn line_intervals(
        &self,
        step: &Vector2<f64>,
        stroke: &Vector2<f64>,
        c: f64,
    ) -> Vec<Interval> {
        let pts: Vec<(f64, f64)> = self
            .vertices
            .iter()
            .map(|p| (p.dot(step), p.dot(stroke)))
            .collect();
        let crossings = |below: &dyn Fn(f64) -> bool| {
            let n = pts.len();
            let mut xs: Vec<f64> = (0..n)
                .filter_map(|i| {
                    let (p, q) = (pts[i], pts[(i + 1) % n]);
                    (below(p.0) != below(q.0)).then(|| p.1 + (c - p.0) / (q.0 - p.0) * (q.1 - p.1))
                })
                .collect();
            xs.sort_by(f64::total_cmp);
            xs.chunks_exact(2).map(|w| (w[0], w[1])).collect::<Vec<_>>()
        };
        let right = crossings(&|x| x <= c);
        let left = crossings(&|x| x < c);
        union(right.into_iter().chain(left).collect())
    }
}

/// The union of `intervals` as disjoint sorted intervals.
pub(crate) fn union(mut intervals: Vec<Interval>) -> Vec<Interval> {
    intervals.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<Interval> = Vec::with_capacity(intervals.len());
    for (lo, hi) in intervals {
        match out.last_mut() {
            Some(last) if lo <= last.1 => last.1 = last.1.max(hi),
            _ => out.push((lo, hi)),
        }
    }
    out
}

/// `set` (disjoint, sorted) with the open interval `cut` taken out.
pub(crate) fn subtract(set: &[Interval], (lo, hi): Interval) -> Vec<Interval> {
    let mut out = Vec::with_capacity(set.len() + 1);
    for &(a, b) in set {
        if hi <= a || lo >= b {
            out.push((a, b));
            continue;
        }
        if lo > a {
            out.push((a, lo));
        }
        if hi < b {
            out.push((hi, b));
        }
    }
    out
}

/// `a` ∩ `b` (both disjoint, sorted).
pub(crate) fn intersect(a: &[Interval], b: &[Interval]) -> Vec<Interval> {
    let mut out = Vec::new();
    for &(a0, a1) in a {
        for &(b0, b1) in b {
            let (lo, hi) = (a0.max(b0), a1.min(b1));
            if hi >= lo {
                out.push((lo, hi));
            }
        }
    }
    union(out)
}

fn point_segment_distance(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let d = b - a;
    let len2 = d.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + d * t)).norm()
}

/// Whether the closed segments a–b and c–d share a point.
fn segments_touch(a: &Vector2<f64>, b: &Vector2<f64>, c: &Vector2<f64>, d: &Vector2<f64>) -> bool {
    let cross = |o: &Vector2<f64>, p: &Vector2<f64>, q: &Vector2<f64>| {
        // The distance of q from the line o–p, against the tolerance.
        let v = (p - o).perp(&(q - o));
        if v.abs() <= EPS * (p - o).norm() {
            0.0
        } else {
            v.signum()
        }
    };
    let on = |o: &Vector2<f64>, p: &Vector2<f64>, q: &Vector2<f64>| {
        q.x >= o.x.min(p.x) - EPS
            && q.x <= o.x.max(p.x) + EPS
            && q.y >= o.y.min(p.y) - EPS
            && q.y <= o.y.max(p.y) + EPS
    };
    let (d1, d2, d3, d4) = (
        cross(c, d, a),
        cross(c, d, b),
        cross(a, b, c),
        cross(a, b, d),
    );
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return true;
    }
    (d1 == 0.0 && on(c, d, a))
        || (d2 == 0.0 && on(c, d, b))
        || (d3 == 0.0 && on(a, b, c))
        || (d4 == 0.0 && on(a, b, d))
}

/// Distance between the segments a–b and c–d.
pub(crate) fn segment_distance(
    a: &Vector2<f64>,
    b: &Vector2<f64>,
    c: &Vector2<f64>,
    d: &Vector2<f64>,
) -> f64 {
    if segments_touch(a, b, c, d) {
        return 0.0;
    }
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
}

/// Checks `vertices` form a simple polygon: at least three, finite, no repeated neighbour,
/// no two edges touching but neighbours at their shared vertex, a non-zero area. Returns it
/// counter-clockwise.
pub(crate) fn check_simple(vertices: &[[f64; 2]]) -> Result<Polygon, PolygonFault> {
    let fault = |vertex: Option<usize>, reason: String| PolygonFault { vertex, reason };
    if vertices.len() < 3 {
        return Err(fault(
            None,
            format!("needs at least 3 vertices, has {}", vertices.len()),
        ));
    }
    if vertices.len() > MAX_VERTICES {
        return Err(fault(
            None,
            format!("has {} vertices, at most {MAX_VERTICES}", vertices.len()),
        ));
    }
    for (i, v) in vertices.iter().enumerate() {
        if !v.iter().all(|x| x.is_finite()) {
            return Err(fault(Some(i), format!("{v:?} has a non-finite value")));
        }
    }
    let pts: Vec<Vector2<f64>> = vertices.iter().map(|v| Vector2::new(v[0], v[1])).collect();
    let n = pts.len();
    for i in 0..n {
        let j = (i + 1) % n;
        if (pts[j] - pts[i]).norm() <= EPS {
            return Err(fault(
                Some(j),
                format!(
                    "repeats vertex {i} ({:?}): an edge of zero length",
                    vertices[i]
                ),
            ));
        }
    }
    // Every pair of edges: neighbours may share only their common vertex (no fold back),
    // others nothing. O(n²), fine for hand-written outlines.
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        for j in i + 1..n {
            let (c, d) = (pts[j], pts[(j + 1) % n]);
            let neighbours = j == i + 1 || (i == 0 && j == n - 1);
            let bad = if neighbours {
                // Shared vertex: b == c (j = i + 1) or d == a (closing edge). They fold back
                // when the far ends lie on the other edge.
                let (shared, p, q) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
                let (e1, e2) = (p - shared, q - shared);
                e1.perp(&e2).abs() <= EPS * e1.norm() * e2.norm() && e1.dot(&e2) > 0.0
            } else {
                segments_touch(&a, &b, &c, &d)
            };
            if bad {
                return Err(fault(
                    Some(j),
                    format!(
                        "the edge from vertex {j} to {} meets the edge from vertex {i} to {}: the polygon must not touch or cross itself",
                        (j + 1) % n,
                        (i + 1) % n
                    ),
                ));
            }
        }
    }
    let mut poly = Polygon { vertices: pts };
    let area = poly.signed_area();
    if area.abs() <= EPS {
        return Err(fault(None, "has no area".into()));
    }
    if area < 0.0 {
        poly.vertices.reverse();
    }
    Ok(poly)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(v: &[[f64; 2]]) -> Result<Polygon, PolygonFault> {
        check_simple(v)
    }

    #[test]
    fn faults_name_the_vertex() {
        assert_eq!(poly(&[[0.0, 0.0], [1.0, 0.0]]).unwrap_err().vertex, None);
        let e = poly(&[[0.0, 0.0], [1.0, 0.0], [f64::NAN, 1.0]]).unwrap_err();
        assert_eq!(e.vertex, Some(2));
        let e = poly(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).unwrap_err();
        assert_eq!(e.vertex, Some(2));
        // A bow tie: the edge 2→3 crosses the edge 0→1.
        let e = poly(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]).unwrap_err();
        assert_eq!(e.vertex, Some(2), "{}", e.reason);
        // Folding back along its own edge.
        let e = poly(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]]).unwrap_err();
        assert!(e.vertex.is_some(), "{}", e.reason);
        // Collinear vertices do not fold back.
        assert!(poly(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0]]).is_ok());
    }

    #[test]
    fn clockwise_input_comes_back_counter_clockwise() {
        let p = poly(&[[0.0, 0.0], [0.0, 1.0], [2.0, 1.0], [2.0, 0.0]]).unwrap();
        assert!((p.signed_area() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn line_intervals_of_an_l_shape() {
        // An L: 2 wide, 2 high, the top-right 1 × 1 square cut away.
        let l = poly(&[
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ])
        .unwrap();
        let (x, y) = (Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0));
        assert_eq!(l.line_intervals(&x, &y, 0.5), vec![(0.0, 2.0)]);
        assert_eq!(l.line_intervals(&x, &y, 1.5), vec![(0.0, 1.0)]);
        // Through the inner corner's vertical edge: inside on its left.
        assert_eq!(l.line_intervals(&x, &y, 1.0), vec![(0.0, 2.0)]);
        // Along the outline's edges at both ends.
        assert_eq!(l.line_intervals(&x, &y, 0.0), vec![(0.0, 2.0)]);
        assert_eq!(l.line_intervals(&x, &y, 2.0), vec![(0.0, 1.0)]);
        assert!(l.line_intervals(&x, &y, 2.5).is_empty());
        // Horizontal lines.
        assert_eq!(l.line_intervals(&y, &x, 1.5), vec![(0.0, 1.0)]);
        assert!(l.contains(&Vector2::new(0.5, 1.5)) && !l.contains(&Vector2::new(1.5, 1.5)));
    }

    #[test]
    fn interval_arithmetic() {
        assert_eq!(
            subtract(&[(0.0, 4.0)], (1.0, 2.0)),
            vec![(0.0, 1.0), (2.0, 4.0)]
        );
        assert_eq!(subtract(&[(0.0, 4.0)], (-1.0, 5.0)), vec![]);
        assert_eq!(
            intersect(&[(0.0, 2.0), (3.0, 5.0)], &[(1.0, 4.0)]),
            vec![(1.0, 2.0), (3.0, 4.0)]
        );
        assert_eq!(union(vec![(2.0, 3.0), (0.0, 2.5)]), vec![(0.0, 3.0)]);
    }
}
