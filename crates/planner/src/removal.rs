//! The removal map (docs/removal.md): per surface cell, the tool's influence function
//! integrated over the contact motion of a plan's samples, normalised so that 1.0 is the
//! centre line of one straight pass at the tool speed limit; and the region's figures from it
//! (cleared, under, untouched, over, each piece with its outline and why).

use nalgebra::Vector2;
use plan_format::plan::Sample;
use plan_format::removal::{Influence, PieceKind, RemovalPiece, RemovalSummary};
use plan_format::Uncovered;

mod outline;

/// Longest stretch of contact motion deposited at one point (m): the midpoint rule's step.
const STEP_M: f64 = 0.001;
/// Removal below which a cell counts as untouched (rounding of the deposits).
const TOUCHED: f64 = 1e-9;

/// How the disc removes: its radius, the speed that makes 1.0 on a pass's centre line, the
/// influence function.
#[derive(Debug, Clone, Copy)]
pub struct RemovalTool {
    /// Disc radius (m).
    pub r: f64,
    /// The tool speed limit V_tmax (m/s).
    pub v_ref: f64,
    /// How the rate is spread under the disc.
    pub influence: Influence,
}

impl RemovalTool {
    /// Removal per second of a cell at distance `rho` (m) from the disc centre.
    fn rate(&self, rho: f64) -> f64 {
        match self.influence {
            // One pass's centre line is under the disc for 2r/V.
            Influence::Uniform => self.v_ref / (2.0 * self.r),
            // ∫ρ dt over a pass, averaged over its swept width, is π r²/(3V): scaled to π/4,
            // the uniform model's mean (docs/removal.md).
            Influence::Preston => 3.0 * self.v_ref * rho / (4.0 * self.r * self.r),
        }
    }
}

/// The removal on a raster of square cells over a rectangle of the surface.
#[derive(Debug, Clone)]
pub struct RemovalGrid {
    origin: Vector2<f64>,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Row-wise difference array of the uniform deposits (nx + 1 per row).
    runs: Vec<f64>,
    /// Direct deposits (Preston's).
    values: Vec<f64>,
}

impl RemovalGrid {
    /// A grid of `cell`-sized cells covering `min`..`max` (surface coordinates, m).
    pub fn new(min: Vector2<f64>, max: Vector2<f64>, cell: f64) -> Self {
        let n = |a: f64, b: f64| (((b - a) / cell).ceil().max(1.0)) as usize;
        let (nx, ny) = (n(min.x, max.x), n(min.y, max.y));
        RemovalGrid {
            origin: min,
            cell,
            nx,
            ny,
            runs: vec![0.0; (nx + 1) * ny],
            values: vec![0.0; nx * ny],
        }
    }

    /// The centre of cell (i, j).
    pub fn centre(&self, i: usize, j: usize) -> Vector2<f64> {
        self.origin + Vector2::new(i as f64 + 0.5, j as f64 + 0.5) * self.cell
    }

    /// Adds the removal of the contact motion of `samples`, whose tool positions `to_uv`
    /// maps onto the surface. Between two samples in contact the disc moves straight with
    /// constant s̈ (the plan's time law); a stretch of at most [`STEP_M`] deposits its time
    /// at its midpoint.
    pub fn add_samples(
        &mut self,
        samples: &[Sample],
        to_uv: impl Fn(&[f64; 3]) -> Vector2<f64>,
        tool: &RemovalTool,
    ) {
        for w in samples.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let dt = b.t - a.t;
            if !(a.contact && b.contact) || dt <= 0.0 {
                continue;
            }
            let (p, q) = (to_uv(&a.tool_position), to_uv(&b.tool_position));
            let len = (q - p).norm();
            // (a segment of exactly Δs = STEP_M is one step, not two)
            let m = ((len / STEP_M - 1e-6).ceil() as usize).max(1);
            let mut t_before = 0.0;
            for k in 0..m {
                let f = (k + 1) as f64 / m as f64;
                let t_here = dt * time_fraction(a.sd, b.sd, f);
                let mid = p + (q - p) * ((k as f64 + 0.5) / m as f64);
                self.deposit(&mid, t_here - t_before, tool);
                t_before = t_here;
            }
        }
    }

    /// `dt` seconds of the disc centred at `c`.
    fn deposit(&mut self, c: &Vector2<f64>, dt: f64, tool: &RemovalTool) {
        let (cell, r) = (self.cell, tool.r);
        let rel = (c - self.origin) / cell;
        let j0 = ((rel.y - r / cell - 0.5).ceil().max(0.0)) as usize;
        let j1 = (rel.y + r / cell - 0.5).floor();
        if j1 < 0.0 {
            return;
        }
        let j1 = (j1 as usize).min(self.ny.saturating_sub(1));
        for j in j0..=j1 {
            let dy = (j as f64 + 0.5 - rel.y) * cell;
            let half = (r * r - dy * dy).max(0.0).sqrt() / cell;
            let i0 = (rel.x - half - 0.5).ceil().max(0.0);
            let i1 = (rel.x + half - 0.5).floor().min(self.nx as f64 - 1.0);
            if i1 < i0 {
                continue;
            }
            let (i0, i1) = (i0 as usize, i1 as usize);
            match tool.influence {
                Influence::Uniform => {
                    let w = dt * tool.rate(0.0);
                    let row = j * (self.nx + 1);
                    self.runs[row + i0] += w;
                    self.runs[row + i1 + 1] -= w;
                }
                Influence::Preston => {
                    for i in i0..=i1 {
                        let rho = (self.centre(i, j) - c).norm();
                        self.values[j * self.nx + i] += dt * tool.rate(rho);
                    }
                }
            }
        }
    }

    /// The removal of every cell, row by row (nx per row).
    pub fn removal(&self) -> Vec<f64> {
        let mut out = self.values.clone();
        for j in 0..self.ny {
            let mut acc = 0.0;
            for i in 0..self.nx {
                acc += self.runs[j * (self.nx + 1) + i];
                out[j * self.nx + i] += acc;
            }
        }
        out
    }

    /// Another grid's removal added to this one's (the same raster: a job's placements).
    pub fn add(&mut self, other: &RemovalGrid) {
        for (a, b) in self.runs.iter_mut().zip(&other.runs) {
            *a += b;
        }
        for (a, b) in self.values.iter_mut().zip(&other.values) {
            *a += b;
        }
    }
}

/// The share of a segment's time spent by fraction `f` of its length, under constant
/// acceleration from path speed `v0` to `v1`.
fn time_fraction(v0: f64, v1: f64, f: f64) -> f64 {
    let vf = (v0 * v0 + f * (v1 * v1 - v0 * v0)).max(0.0).sqrt();
    if v0 + v1 < 1e-12 || v0 + vf < 1e-15 {
        return f;
    }
    (f * (v0 + v1) / (v0 + vf)).min(1.0)
}

/// What a cell got, against the targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Class {
    Outside,
    Untouched,
    Under,
    Cleared,
    Over,
}

/// The targets and what the reasons are drawn from.
pub struct RemovalContext<'a> {
    /// Least removal that clears a cell.
    pub min: f64,
    /// Most removal before a cell is over-ground.
    pub max: f64,
    /// Whether a point of the surface is in the region.
    pub in_region: &'a dyn Fn(&Vector2<f64>) -> bool,
    /// The stretches the planner left out, with why.
    pub uncovered: &'a [Uncovered],
    /// The samples whose removal the grid holds (to tell why a piece is over-ground).
    pub samples: &'a [Sample],
    /// The samples' tool positions on the surface.
    pub to_uv: &'a dyn Fn(&[f64; 3]) -> Vector2<f64>,
    /// The tool the removal is for.
    pub tool: RemovalTool,
}

impl RemovalGrid {
    /// The region's figures: areas by class, the 95th percentile and peak, the pieces.
    pub fn summarize(&self, ctx: &RemovalContext) -> RemovalSummary {
        let removal = self.removal();
        let class: Vec<Class> = (0..self.ny)
            .flat_map(|j| (0..self.nx).map(move |i| (i, j)))
            .map(|(i, j)| {
                let v = removal[j * self.nx + i];
                if !(ctx.in_region)(&self.centre(i, j)) {
                    Class::Outside
                } else if v < TOUCHED {
                    Class::Untouched
                } else if v < ctx.min {
                    Class::Under
                } else if v > ctx.max {
                    Class::Over
                } else {
                    Class::Cleared
                }
            })
            .collect();
        let cell_area = self.cell * self.cell;
        let count =
            |f: &dyn Fn(Class) -> bool| class.iter().filter(|c| f(**c)).count() as f64 * cell_area;
        let mut inside: Vec<f64> = removal
            .iter()
            .zip(&class)
            .filter(|(_, c)| **c != Class::Outside)
            .map(|(v, _)| *v)
            .collect();
        let peak = inside.iter().copied().fold(0.0, f64::max);
        let p95 = match inside.len() {
            0 => 0.0,
            n => {
                *inside
                    .select_nth_unstable_by(((n as f64 * 0.95) as usize).min(n - 1), f64::total_cmp)
                    .1
            }
        };
        let pieces = self.pieces(&class, &removal, ctx);
        RemovalSummary {
            influence: ctx.tool.influence,
            min: ctx.min,
            max: ctx.max,
            cell_m: self.cell,
            region_m2: count(&|c| c != Class::Outside),
            cleared_m2: count(&|c| matches!(c, Class::Cleared | Class::Over)),
            under_m2: count(&|c| c == Class::Under),
            untouched_m2: count(&|c| c == Class::Untouched),
            over_m2: count(&|c| c == Class::Over),
            p95,
            peak,
            pieces,
        }
    }

    /// The connected (4-neighbour) pieces of each kind, with outline and reason.
    fn pieces(&self, class: &[Class], removal: &[f64], ctx: &RemovalContext) -> Vec<RemovalPiece> {
        let mut label = vec![usize::MAX; class.len()];
        let mut pieces = Vec::new();
        for start in 0..class.len() {
            let kind = match class[start] {
                Class::Under => PieceKind::Under,
                Class::Untouched => PieceKind::Untouched,
                Class::Over => PieceKind::Over,
                _ => continue,
            };
            if label[start] != usize::MAX {
                continue;
            }
            let cells = self.flood(class, &mut label, start, pieces.len());
            pieces.push(self.piece(kind, &cells, class, removal, ctx));
        }
        pieces
    }

    /// The cells of `start`'s class connected to it, labelled `id`.
    fn flood(&self, class: &[Class], label: &mut [usize], start: usize, id: usize) -> Vec<usize> {
        let (nx, ny) = (self.nx, self.ny);
        let mut cells = vec![start];
        label[start] = id;
        let mut k = 0;
        while k < cells.len() {
            let c = cells[k];
            k += 1;
            let (i, j) = (c % nx, c / nx);
            let mut visit = |n: usize| {
                if label[n] == usize::MAX && class[n] == class[start] {
                    label[n] = id;
                    cells.push(n);
                }
            };
            if i > 0 {
                visit(c - 1);
            }
            if i + 1 < nx {
                visit(c + 1);
            }
            if j > 0 {
                visit(c - nx);
            }
            if j + 1 < ny {
                visit(c + nx);
            }
        }
        cells
    }

    fn piece(
        &self,
        kind: PieceKind,
        cells: &[usize],
        class: &[Class],
        removal: &[f64],
        ctx: &RemovalContext,
    ) -> RemovalPiece {
        let nx = self.nx;
        let pick = |a: &&usize, b: &&usize| removal[**a].total_cmp(&removal[**b]);
        let extreme_cell = match kind {
            PieceKind::Over => cells.iter().max_by(pick),
            _ => cells.iter().min_by(pick),
        }
        .copied()
        .unwrap_or(cells[0]);
        let at_edge = cells.iter().any(|&c| {
            let (i, j) = (c % nx, c / nx);
            i == 0
                || j == 0
                || i + 1 == nx
                || j + 1 == self.ny
                || [c - 1, c + 1, c - nx, c + nx]
                    .iter()
                    .any(|&n| class[n] == Class::Outside)
        });
        let centre = self.centre(extreme_cell % nx, extreme_cell / nx);
        let rings = outline::rings(cells, nx, self.ny)
            .into_iter()
            .map(|ring| {
                ring.iter()
                    .map(|&(i, j)| {
                        let p = self.origin + Vector2::new(i as f64, j as f64) * self.cell;
                        [p.x, p.y]
                    })
                    .collect()
            })
            .collect();
        RemovalPiece {
            kind,
            rings,
            area_m2: cells.len() as f64 * self.cell * self.cell,
            extreme: removal[extreme_cell],
            reason: reason(kind, &centre, at_edge, ctx),
        }
    }
}

/// Why a piece got what it got, from the planner's left-out stretches and the motion over
/// its extreme cell.
fn reason(kind: PieceKind, at: &Vector2<f64>, at_edge: bool, ctx: &RemovalContext) -> String {
    if kind != PieceKind::Over {
        let left_out = ctx
            .uncovered
            .iter()
            .find(|u| polygon_of(&u.polygon_uv).is_some_and(|p| p.contains(at)));
        return match (left_out, at_edge) {
            (Some(u), _) => match &u.detail {
                Some(d) => format!("left out: {} ({d})", u.reason),
                None => format!("left out: {}", u.reason),
            },
            (None, true) => "at the region's edge: the disc's path does not reach far enough \
                             past it"
                .into(),
            (None, false) => "a seam between passes: only the discs' rims pass over it".into(),
        };
    }
    let visits = Visits::over(at, ctx);
    if visits.slowest < 1e-6 {
        "the disc comes to rest in contact within its reach (a corner, a landing or a lift-off)"
            .into()
    } else if visits.count >= 2 {
        format!("ground {} times: the passes over it overlap", visits.count)
    } else {
        format!(
            "the disc slows to {:.3} m/s over it (limit {:.3} m/s)",
            visits.slowest, ctx.tool.v_ref
        )
    }
}

/// How the disc passed over a point: separate passes, the slowest speed.
struct Visits {
    count: usize,
    slowest: f64,
}

fn polygon_of(vertices: &[[f64; 2]]) -> Option<crate::polygon::Polygon> {
    (vertices.len() >= 3).then(|| crate::polygon::Polygon {
        vertices: vertices.iter().map(|p| Vector2::new(p[0], p[1])).collect(),
    })
}

impl Visits {
    fn over(at: &Vector2<f64>, ctx: &RemovalContext) -> Visits {
        let mut v = Visits {
            count: 0,
            slowest: f64::INFINITY,
        };
        let mut inside_before = false;
        for a in ctx.samples {
            let inside = a.contact && ((ctx.to_uv)(&a.tool_position) - at).norm() <= ctx.tool.r;
            if inside && !inside_before {
                v.count += 1;
            }
            inside_before = inside;
            if inside {
                v.slowest = v.slowest.min(a.sd);
            }
        }
        v
    }
}

/// The removal of a plan's samples over its problem's region.
pub(crate) fn of_plan(
    problem: &crate::problem::Problem,
    samples: &[Sample],
    uncovered: &[Uncovered],
) -> RemovalSummary {
    let region = &problem.region;
    let surface = &problem.site.surface;
    let to_uv = |p: &[f64; 3]| surface.coordinates(&nalgebra::Vector3::from(*p));
    let in_region = |p: &Vector2<f64>| match &region.shape {
        Some(shape) => shape.contains(p),
        None => {
            p.x >= region.min.x && p.x <= region.max.x && p.y >= region.min.y && p.y <= region.max.y
        }
    };
    let tool = RemovalTool {
        r: problem.tool.disc_diameter_m / 2.0,
        v_ref: problem.limits.tool_speed_m_s,
        influence: problem.tool.influence,
    };
    let mut grid = RemovalGrid::new(region.min, region.max, plan_format::removal::REMOVAL_CELL_M);
    grid.add_samples(samples, to_uv, &tool);
    grid.summarize(&RemovalContext {
        min: problem.removal.min,
        max: problem.removal.max,
        in_region: &in_region,
        uncovered,
        samples,
        to_uv: &to_uv,
        tool,
    })
}

#[cfg(test)]
mod tests;
