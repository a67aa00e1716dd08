//! What the whole job grinds: the disc's footprint along every contact segment of every
//! placement's plan, rasterised over the surface (cells counted by their centres), and the
//! clearable cells it misses.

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

    /// Every contact leg of `plan`: legs are straight, so one capsule from a leg's first to
    /// its last contact sample (consecutive samples of one leg); `offset` added to the plan's
    /// surface coordinates gives the raster's.
    pub(crate) fn add_plan(&mut self, plan: &Plan, r: f64, offset: [f64; 2]) {
        let uv = surface_uv(plan);
        let mut run: Option<(usize, [f64; 2], [f64; 2])> = None;
        for s in &plan.samples {
            let p = uv(&s.tool_position);
            let p = [p[0] + offset[0], p[1] + offset[1]];
            run = match run {
                Some((leg, a, _)) if s.contact && s.leg == leg => Some((leg, a, p)),
                other => {
                    if let Some((_, a, b)) = other {
                        self.add_capsule(a, b, r);
                    }
                    s.contact.then_some((s.leg, p, p))
                }
            };
        }
        if let Some((_, a, b)) = run {
            self.add_capsule(a, b, r);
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

/// Surface coordinates of a point of the plan's frame S on its worked surface.
pub fn surface_uv(plan: &Plan) -> impl Fn(&[f64; 3]) -> [f64; 2] + '_ {
    let s = &plan.surface;
    move |p| {
        let d = [p[0] - s.origin[0], p[1] - s.origin[1], p[2] - s.origin[2]];
        let dot = |a: &[f64; 3]| d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
        [dot(&s.x_axis), dot(&s.y_axis)]
    }
}
