//! What the disc actually grinds: its footprint along every contact leg rasterised over the
//! region, so that the area reported as left out is the area the disc misses — stretches
//! left out with their reasons, and what a round disc cannot reach (the region's corners,
//! the scallops between passes at stroke ends where no step runs).

use nalgebra::Vector2;
use plan_format::LegKind;

use crate::path::{CoveragePath, ProbedRegion, Uncovered, PROBE_SPACING_M};
use crate::problem::{Problem, Region};
use plan_format::Exclusion;

/// Raster cell size (m): 2 mm, fine enough that the area's error stays well below 0.1 % of a
/// region (cells are counted by their centres, so the errors along an edge cancel).
const CELL_M: f64 = 0.002;

/// Which cells of the region the disc's footprint covers.
struct Footprint {
    min: Vector2<f64>,
    nu: usize,
    nv: usize,
    covered: Vec<bool>,
}

impl Footprint {
    /// An empty footprint over the rectangle `min`–`max` (surface coordinates).
    fn new(min: Vector2<f64>, max: Vector2<f64>) -> Self {
        let nu = (((max.x - min.x) / CELL_M).round() as usize).max(1);
        let nv = (((max.y - min.y) / CELL_M).round() as usize).max(1);
        Footprint {
            min,
            nu,
            nv,
            covered: vec![false; nu * nv],
        }
    }

    /// Leaves out of the count every cell whose centre is outside `shape` (marked covered:
    /// neither missed nor claimed), so that misses count against the region's own area.
    fn restrict_to(&mut self, shape: &crate::region::RegionShape) {
        for j in 0..self.nv {
            let v = self.centre(0, j).y;
            let mut inside = vec![false; self.nu];
            for (lo, hi) in shape.row(v) {
                for i in Self::cells(self.min.x, self.nu, lo, hi) {
                    inside[i] = true;
                }
            }
            for (i, inside) in inside.into_iter().enumerate() {
                if !inside {
                    self.covered[j * self.nu + i] = true;
                }
            }
        }
    }

    fn centre(&self, i: usize, j: usize) -> Vector2<f64> {
        self.min + Vector2::new((i as f64 + 0.5) * CELL_M, (j as f64 + 0.5) * CELL_M)
    }

    /// Index range of cells whose centres lie in [lo, hi] along one axis (`n` cells from `o`).
    fn cells(o: f64, n: usize, lo: f64, hi: f64) -> std::ops::Range<usize> {
        let first = ((lo - o) / CELL_M - 0.5).ceil().max(0.0) as usize;
        let end = (((hi - o) / CELL_M - 0.5).floor() + 1.0).clamp(0.0, n as f64) as usize;
        first.min(end)..end
    }

    /// Marks what a disc of radius `r` covers with its centre moving from `a` to `b`.
    fn add_capsule(&mut self, a: &Vector2<f64>, b: &Vector2<f64>, r: f64) {
        // Strokes and steps run along the surface axes: then each row's covered cells are one
        // interval, found without a distance test per cell.
        const STRAIGHT: f64 = 1e-9;
        let d = b - a;
        if d.x.abs() <= STRAIGHT || d.y.abs() <= STRAIGHT {
            let (lo, hi) = (a.inf(b), a.sup(b));
            let along_v = d.x.abs() <= STRAIGHT;
            let x = 0.5 * (a.x + b.x);
            let y = 0.5 * (a.y + b.y);
            for j in Self::cells(self.min.y, self.nv, lo.y - r, hi.y + r) {
                let cy = self.centre(0, j).y;
                let (x0, x1) = if along_v {
                    // Distance along v to the segment, then the disc's half-width there.
                    let dy = (lo.y - cy).max(cy - hi.y).max(0.0);
                    if dy > r {
                        continue;
                    }
                    let w = (r * r - dy * dy).sqrt();
                    (x - w, x + w)
                } else {
                    let dy = (cy - y).abs();
                    if dy > r {
                        continue;
                    }
                    let w = (r * r - dy * dy).sqrt();
                    (lo.x - w, hi.x + w)
                };
                let row = j * self.nu;
                for i in Self::cells(self.min.x, self.nu, x0, x1) {
                    self.covered[row + i] = true;
                }
            }
            return;
        }
        let len2 = d.norm_squared();
        let us = Self::cells(self.min.x, self.nu, a.x.min(b.x) - r, a.x.max(b.x) + r);
        let vs = Self::cells(self.min.y, self.nv, a.y.min(b.y) - r, a.y.max(b.y) + r);
        for j in vs {
            for i in us.clone() {
                let p = self.centre(i, j);
                let t = if len2 > 0.0 {
                    ((p - a).dot(&d) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                if (p - (a + d * t)).norm_squared() <= r * r {
                    self.covered[j * self.nu + i] = true;
                }
            }
        }
    }

    /// Area of the region the footprint misses (m²); the tests' measure of coverage.
    #[cfg(test)]
    fn missed_m2(&self) -> f64 {
        self.covered.iter().filter(|c| !**c).count() as f64 * CELL_M * CELL_M
    }

    /// The left-out entries with their areas replaced by the area of the disc's misses in
    /// each one's `rects` (surface-coordinate rectangles [min, max], the first entry claiming
    /// a cell keeps it; entries left with nothing are dropped), then one entry per connected
    /// patch of misses no entry claims, with reason [`Exclusion::DiscShape`]; `pass_of`
    /// gives the pass nearest a point.
    fn account(
        &self,
        entries: Vec<(Uncovered, [Vector2<f64>; 2])>,
        pass_of: impl Fn(&Vector2<f64>) -> usize,
    ) -> Vec<Uncovered> {
        let cell_area = CELL_M * CELL_M;
        let mut claimed = self.covered.clone();
        let mut out = Vec::new();
        for (mut entry, [lo, hi]) in entries {
            let mut n = 0usize;
            for j in Self::cells(self.min.y, self.nv, lo.y, hi.y) {
                for i in Self::cells(self.min.x, self.nu, lo.x, hi.x) {
                    let c = &mut claimed[j * self.nu + i];
                    if !*c {
                        *c = true;
                        n += 1;
                    }
                }
            }
            if n > 0 {
                entry.area_m2 = n as f64 * cell_area;
                entry.polygon_uv = rectangle(&lo, &hi);
                out.push(entry);
            }
        }
        // Patches nobody claims, by flood fill (4-neighbours).
        let mut stack = Vec::new();
        for start in 0..claimed.len() {
            if claimed[start] {
                continue;
            }
            claimed[start] = true;
            stack.push(start);
            let (mut n, mut lo, mut hi) = (0usize, (usize::MAX, usize::MAX), (0, 0));
            while let Some(k) = stack.pop() {
                let (i, j) = (k % self.nu, k / self.nu);
                n += 1;
                lo = (lo.0.min(i), lo.1.min(j));
                hi = (hi.0.max(i), hi.1.max(j));
                let mut visit = |ii: usize, jj: usize| {
                    let kk = jj * self.nu + ii;
                    if !claimed[kk] {
                        claimed[kk] = true;
                        stack.push(kk);
                    }
                };
                if i > 0 {
                    visit(i - 1, j);
                }
                if i + 1 < self.nu {
                    visit(i + 1, j);
                }
                if j > 0 {
                    visit(i, j - 1);
                }
                if j + 1 < self.nv {
                    visit(i, j + 1);
                }
            }
            let half = Vector2::new(CELL_M, CELL_M) * 0.5;
            let (a, b) = (
                self.centre(lo.0, lo.1) - half,
                self.centre(hi.0, hi.1) + half,
            );
            out.push(Uncovered {
                pass: pass_of(&((a + b) / 2.0)),
                from_uv: a.into(),
                to_uv: b.into(),
                area_m2: n as f64 * cell_area,
                reason: Exclusion::DiscShape,
                detail: None,
                polygon_uv: rectangle(&a, &b),
            });
        }
        out
    }
}

/// The rectangle `lo`–`hi` as a polygon (counter-clockwise).
fn rectangle(lo: &Vector2<f64>, hi: &Vector2<f64>) -> Vec<[f64; 2]> {
    vec![[lo.x, lo.y], [hi.x, lo.y], [hi.x, hi.y], [lo.x, hi.y]]
}

/// The region rectangle a left-out stretch of pass `k` between stroke coordinates `a0`
/// and `a1` stands for: the pass's strip, from a probe spacing before the stretch to one
/// after it (to the region's edge where the stretch reaches the pass's end).
fn stretch_rect(
    probed: &ProbedRegion,
    region: &Region,
    k: usize,
    a0: f64,
    a1: f64,
) -> [Vector2<f64>; 2] {
    let g = &probed.geometry;
    let (lo, hi) = (region.min, region.max);
    let (s_lo, s_hi) = (lo.dot(&g.stroke_axis), hi.dot(&g.stroke_axis));
    let (mut b0, mut b1) = (a0.min(a1) - PROBE_SPACING_M, a0.max(a1) + PROBE_SPACING_M);
    // Reaching the pass's end: to the region's edge — a polygon's pass a disc radius
    // past its stretch (not across a keep-out to the pass's other stretch).
    let (r_lo, r_hi) = probed.passes[k].range;
    let shaped = region.shape.is_some();
    if b0 <= r_lo {
        b0 = if shaped && r_lo - g.r > s_lo + 1e-9 {
            r_lo - g.r
        } else {
            s_lo
        };
    }
    if b1 >= r_hi {
        b1 = if shaped && r_hi + g.r < s_hi - 1e-9 {
            r_hi + g.r
        } else {
            s_hi
        };
    }
    let (c0, c1) = probed.bands[k];
    let corner = |c: f64, a: f64| g.step_axis * c + g.stroke_axis * a;
    let (p, q) = (corner(c0, b0.max(s_lo)), corner(c1, b1.min(s_hi)));
    [p.inf(&q), p.sup(&q)]
}

/// Replaces the left-out entries of `cov` by what the disc's footprint along its contact legs
/// actually misses ([`crate::footprint`]): each entry keeps the misses in its stretch's
/// rectangle, and the rest of the misses are reported as [`Exclusion::DiscShape`].
pub(crate) fn account_footprint(problem: &Problem, probed: &ProbedRegion, cov: &mut CoveragePath) {
    let mut f = Footprint::new(problem.region.min, problem.region.max);
    if let Some(shape) = &problem.region.shape {
        f.restrict_to(shape);
    }
    let r = problem.tool.disc_diameter_m / 2.0;
    let uv = |p: &nalgebra::Vector3<f64>| problem.site.surface.coordinates(p);
    for leg in cov.legs.iter().filter(|l| l.contact()) {
        if leg.pieces.is_empty() {
            f.add_capsule(&uv(&leg.start), &uv(&leg.end), r);
            continue;
        }
        // A grind leg's pieces, a blend as chords of at most a millimetre.
        for p in &leg.pieces {
            let n = match p.kind {
                LegKind::Blend => ((p.length() / 1e-3).ceil() as usize).max(1),
                _ => 1,
            };
            for k in 0..n {
                let a = p.at(p.length() * k as f64 / n as f64).0;
                let b = p.at(p.length() * (k + 1) as f64 / n as f64).0;
                f.add_capsule(&uv(&a), &uv(&b), r);
            }
        }
    }
    let entries = cov
        .uncovered
        .drain(..)
        .map(|u| {
            let a = |uv: [f64; 2]| probed.stroke_coordinate(&Vector2::from(uv));
            let rect = stretch_rect(probed, &problem.region, u.pass, a(u.from_uv), a(u.to_uv));
            (u, rect)
        })
        .collect();
    cov.uncovered = f.account(entries, |uv| probed.pass_at(uv));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stroke_inside_a_strip_misses_the_corners_by_the_quarter_discs() {
        // A 0.2 × 1 m strip, one disc of radius 0.1 from (0.1, 0.1) to (0.1, 0.9): it misses
        // the four corners, r²(1 − π/4) each.
        let mut f = Footprint::new(Vector2::new(0.0, 0.0), Vector2::new(0.2, 1.0));
        f.add_capsule(&Vector2::new(0.1, 0.1), &Vector2::new(0.1, 0.9), 0.1);
        let exact = 4.0 * 0.01 * (1.0 - std::f64::consts::FRAC_PI_4);
        assert!(
            (f.missed_m2() - exact).abs() < 2e-4 * exact.max(1.0),
            "{} vs {exact}",
            f.missed_m2()
        );
        // The four corners are four patches of reason disc-shape, each in its own corner.
        let out = f.account(Vec::new(), |_| 0);
        assert_eq!(out.len(), 4);
        for u in &out {
            assert_eq!(u.reason, Exclusion::DiscShape);
            assert!((u.area_m2 - exact / 4.0).abs() < 1e-4, "{}", u.area_m2);
        }
    }

    #[test]
    fn row_intervals_cover_what_the_distance_test_covers() {
        // An axis-aligned capsule (row intervals) against the same capsule tilted by 1e-7
        // (per-cell distance test): the same cells but for a few on the rounding edge.
        for (a, b) in [
            (Vector2::new(0.31, 0.2), Vector2::new(0.31, 0.7)),
            (Vector2::new(0.2, 0.43), Vector2::new(0.8, 0.43)),
        ] {
            let mut fast = Footprint::new(Vector2::new(0.0, 0.0), Vector2::new(1.0, 1.0));
            fast.add_capsule(&a, &b, 0.1);
            let mut slow = Footprint::new(Vector2::new(0.0, 0.0), Vector2::new(1.0, 1.0));
            slow.add_capsule(&a, &(b + Vector2::new(1e-7, 1e-7)), 0.1);
            let differ = fast
                .covered
                .iter()
                .zip(&slow.covered)
                .filter(|(x, y)| x != y)
                .count();
            assert!(differ < 20, "{differ} cells differ");
            assert!(
                fast.missed_m2() < 1.0 - 0.09,
                "the capsule covers something"
            );
        }
    }

    #[test]
    fn entries_keep_what_falls_in_their_rectangles() {
        let mut f = Footprint::new(Vector2::new(0.0, 0.0), Vector2::new(1.0, 1.0));
        // Cover the left half only.
        f.add_capsule(&Vector2::new(0.25, -1.0), &Vector2::new(0.25, 2.0), 0.25);
        let entry = Uncovered {
            pass: 1,
            from_uv: [0.75, 0.0],
            to_uv: [0.75, 1.0],
            area_m2: 123.0,
            reason: Exclusion::NearSingular,
            detail: None,
            polygon_uv: Vec::new(),
        };
        let out = f.account(
            vec![(entry, [Vector2::new(0.5, 0.0), Vector2::new(1.0, 0.5)])],
            |_| 1,
        );
        assert_eq!(out.len(), 2);
        assert!((out[0].area_m2 - 0.25).abs() < 1e-9, "{}", out[0].area_m2);
        assert_eq!(out[1].reason, Exclusion::DiscShape);
        assert!((out[1].area_m2 - 0.25).abs() < 1e-9);
        assert!((f.missed_m2() - 0.5).abs() < 1e-9);
    }
}
