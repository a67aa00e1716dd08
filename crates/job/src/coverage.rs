//! What the whole job grinds: the disc's footprint along every contact segment of every
//! placement's plan, rasterised over the surface (cells counted by their centres), and the
//! clearable cells it misses. The footprint follows the samples, so a leg that curves
//! (a blended corner) is covered along its curve, not its chord.

use planner::polygon::Polygon;
use planner::Plan;

use crate::geometry::Rect;

/// Raster cell of the job's coverage (m).
pub(crate) const JOB_CELL_M: f64 = 0.005;

/// A raster over the wall: which cells are clearable and which the footprint covers.
#[derive(Debug, Clone)]
pub struct Raster {
    /// Cell size (m).
    pub cell: f64,
    /// Cells along u.
    pub nu: usize,
    /// Cells along v.
    pub nv: usize,
    /// Per cell (row-major, v rows): inside the outline and outside every keep-out.
    pub clearable: Vec<bool>,
    /// Per cell: under the footprint.
    pub covered: Vec<bool>,
}

impl Raster {
    /// Over `wall`'s rectangle, a cell clearable where its centre is inside `outline` and
    /// outside every keep-out.
    pub(crate) fn new(wall: &Rect, outline: &Polygon, keep_outs: &[Polygon]) -> Raster {
        let cell = JOB_CELL_M;
        let nu = (wall.width() / cell).round() as usize;
        let nv = (wall.height() / cell).round() as usize;
        let mut clearable = vec![true; nu * nv];
        for j in 0..nv {
            for i in 0..nu {
                let (u, v) = ((i as f64 + 0.5) * cell, (j as f64 + 0.5) * cell);
                clearable[j * nu + i] = crate::shape::clearable(outline, keep_outs, u, v);
            }
        }
        Raster {
            cell,
            nu,
            nv,
            clearable,
            covered: vec![false; nu * nv],
        }
    }

    pub(crate) fn centre(&self, i: usize, j: usize) -> (f64, f64) {
        ((i as f64 + 0.5) * self.cell, (j as f64 + 0.5) * self.cell)
    }

    /// Marks what a disc of radius `r` covers moving straight from `a` to `b` (uv).
    pub(crate) fn add_capsule(&mut self, a: [f64; 2], b: [f64; 2], r: f64) {
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        let idx = |x: f64, n: usize| ((x / self.cell - 0.5).max(0.0) as usize).min(n);
        let (i0, i1) = (
            idx(a[0].min(b[0]) - r, self.nu),
            idx(a[0].max(b[0]) + r + self.cell, self.nu),
        );
        let (j0, j1) = (
            idx(a[1].min(b[1]) - r, self.nv),
            idx(a[1].max(b[1]) + r + self.cell, self.nv),
        );
        for j in j0..j1 {
            for i in i0..i1 {
                let (u, v) = self.centre(i, j);
                let t = if len2 > 0.0 {
                    (((u - a[0]) * d[0] + (v - a[1]) * d[1]) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (du, dv) = (u - a[0] - d[0] * t, v - a[1] - d[1] * t);
                if du * du + dv * dv <= r * r {
                    self.covered[j * self.nu + i] = true;
                }
            }
        }
    }

    /// Every contact stretch of `plan` (consecutive contact samples of one leg): a capsule
    /// along each straight run of it, a run ending where the path leaves the line the run
    /// started along by more than [`RUN_TOLERANCE_M`] (a blended corner, a curve), so a
    /// straight leg is one capsule and a curved one a chain of short ones; `offset` added to
    /// the plan's surface coordinates gives the raster's.
    pub(crate) fn add_plan(&mut self, plan: &Plan, r: f64, offset: [f64; 2]) {
        let uv = surface_uv(plan);
        let at = |s: &planner::Sample| {
            let p = uv(&s.tool_position);
            [p[0] + offset[0], p[1] + offset[1]]
        };
        let mut run: Option<Run> = None;
        for (k, s) in plan.samples.iter().enumerate() {
            let joins = k > 0 && s.contact && plan.samples[k - 1].contact;
            let same_leg = k > 0 && plan.samples[k - 1].leg == s.leg;
            let p = at(s);
            run = match run.take() {
                Some(mut open) if joins && same_leg => {
                    if open.strays(p) {
                        self.add_capsule(open.start, open.end, r);
                        open = Run::new(open.end);
                    }
                    open.extend(p);
                    Some(open)
                }
                other => {
                    if let Some(open) = other {
                        self.add_capsule(open.start, open.end, r);
                    }
                    s.contact.then(|| Run::new(p))
                }
            };
        }
        if let Some(open) = run {
            self.add_capsule(open.start, open.end, r);
        }
    }

    /// Cell `k` is clearable and not covered.
    pub fn missed(&self, k: usize) -> bool {
        self.clearable[k] && !self.covered[k]
    }

    pub(crate) fn clearable_m2(&self) -> f64 {
        self.clearable.iter().filter(|c| **c).count() as f64 * self.cell * self.cell
    }

    pub(crate) fn missed_m2(&self) -> f64 {
        (0..self.covered.len()).filter(|&k| self.missed(k)).count() as f64 * self.cell * self.cell
    }
}

/// How far a straight run of the footprint may leave the line it started along (m): well
/// under a raster cell, so the chord of a run covers what the disc covers.
pub(crate) const RUN_TOLERANCE_M: f64 = 0.0005;

/// A straight run of contact samples: where it starts, its direction, where it ends now.
#[derive(Debug)]
struct Run {
    start: [f64; 2],
    /// Unit direction of its first step (none before it moves).
    dir: Option<[f64; 2]>,
    /// How far along `dir` it has come (m).
    reach: f64,
    end: [f64; 2],
}

impl Run {
    fn new(start: [f64; 2]) -> Run {
        Run {
            start,
            dir: None,
            reach: 0.0,
            end: start,
        }
    }

    /// `p` relative to the start: (along the run's direction, across it).
    fn local(&self, p: [f64; 2], d: [f64; 2]) -> (f64, f64) {
        let (x, y) = (p[0] - self.start[0], p[1] - self.start[1]);
        (x * d[0] + y * d[1], x * d[1] - y * d[0])
    }

    /// Whether `p` leaves the run: farther than the tolerance from its line, or back along
    /// it (a reversal). Along a convex curve the distance from the start's tangent grows
    /// monotonically, so every sample before `p` is within the tolerance of the chord too.
    fn strays(&self, p: [f64; 2]) -> bool {
        let Some(d) = self.dir else { return false };
        let (along, across) = self.local(p, d);
        across.abs() > RUN_TOLERANCE_M || along < self.reach - RUN_TOLERANCE_M
    }

    fn extend(&mut self, p: [f64; 2]) {
        if self.dir.is_none() {
            let (x, y) = (p[0] - self.start[0], p[1] - self.start[1]);
            let n = x.hypot(y);
            if n > 1e-9 {
                self.dir = Some([x / n, y / n]);
            }
        }
        if let Some(d) = self.dir {
            self.reach = self.reach.max(self.local(p, d).0);
        }
        self.end = p;
    }
}

/// Surface coordinates of a point of the plan's frame S on its worked surface.
pub fn surface_uv(plan: &Plan) -> impl Fn(&[f64; 3]) -> [f64; 2] + '_ {
    let s = &plan.surface;
    move |p| {
        let d = [p[0] - s.origin[0], p[1] - s.origin[1], p[2] - s.origin[2]];
        let dot = |a: &[f64; 3]| d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
        [dot(&s.x_axis), dot(&s.y_axis)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The runs a polyline is cut into: their (start, end).
    fn runs(points: &[[f64; 2]]) -> Vec<([f64; 2], [f64; 2])> {
        let mut out = Vec::new();
        let mut run = Run::new(points[0]);
        for &p in &points[1..] {
            if run.strays(p) {
                out.push((run.start, run.end));
                run = Run::new(run.end);
            }
            run.extend(p);
        }
        out.push((run.start, run.end));
        out
    }

    #[test]
    fn a_straight_leg_is_one_run() {
        let pts: Vec<[f64; 2]> = (0..=1000).map(|k| [0.1, k as f64 * 0.001]).collect();
        assert_eq!(runs(&pts), vec![([0.1, 0.0], [0.1, 1.0])]);
    }

    #[test]
    fn a_curve_is_chords_within_the_tolerance_and_a_reversal_cuts() {
        // A quarter circle of 5 cm in 1 mm steps: every sample within the tolerance of its
        // run's chord.
        let rho = 0.05;
        let n = (rho * std::f64::consts::FRAC_PI_2 / 0.001) as usize;
        let pts: Vec<[f64; 2]> = (0..=n)
            .map(|k| {
                let a = k as f64 / n as f64 * std::f64::consts::FRAC_PI_2;
                [rho * a.sin(), rho * (1.0 - a.cos())]
            })
            .collect();
        let cut = runs(&pts);
        assert!(cut.len() > 3, "{}", cut.len());
        for p in &pts {
            let near = cut.iter().any(|(a, b)| {
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                let len2 = dx * dx + dy * dy;
                let t =
                    (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2.max(1e-18)).clamp(0.0, 1.0);
                (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy) <= RUN_TOLERANCE_M + 1e-12
            });
            assert!(near, "{p:?} is off every run");
        }
        // Down 10 cm and back up 5 cm on one line: two runs, the first reaching the bottom.
        let mut line: Vec<[f64; 2]> = (0..=100).map(|k| [0.0, -(k as f64) * 0.001]).collect();
        line.extend((1..=50).map(|k| [0.0, -0.1 + k as f64 * 0.001]));
        let cut = runs(&line);
        assert_eq!(cut.len(), 2);
        assert!((cut[0].1[1] + 0.1).abs() < 1e-12, "{cut:?}");
    }
}
