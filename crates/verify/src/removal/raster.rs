//! The removal raster: square cells over a rectangle of the surface, each holding the
//! removal its centre got from the contact motion and whether the disc ever covered it.
//!
//! Verify's own integration, not the planner's: for every cell near a segment the interval
//! of the chord over which the centre lies under the disc is solved exactly (a circle meets
//! a line), the time law turns its ends into instants, and the cell gets that dwell
//! (uniform) or the quadrature of ρ over it (Preston).

use plan_format::plan::Sample;
use plan_format::removal::Influence;

use super::motion::Segment;
use super::RemovalError;

/// Most cells a raster may have (a 5 mm raster of 1250 m²): beyond it a plan's region is
/// refused rather than allocated.
pub const MAX_CELLS: usize = 50_000_000;

/// Chord length² below which a segment is a rest at one point (m²).
const STILL_M2: f64 = 1e-18;

/// Gauss–Legendre nodes and weights on [−1, 1] (5 points: exact to degree 9).
const GAUSS: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// The disc as a remover.
#[derive(Debug, Clone, Copy)]
pub struct Tool {
    /// Disc radius (m).
    pub radius_m: f64,
    /// The speed whose straight pass gives 1.0 on its centre line: V_tmax (m/s).
    pub reference_speed_m_s: f64,
    /// How the rate is spread under the disc.
    pub influence: Influence,
}

impl Tool {
    /// The tool of a plan: half its disc diameter, its tool speed limit.
    pub fn of_plan(
        plan: &plan_format::plan::Plan,
        influence: Influence,
    ) -> Result<Tool, RemovalError> {
        let tool = Tool {
            radius_m: plan.path.disc_diameter_m / 2.0,
            reference_speed_m_s: plan.limits.tool_speed_m_s,
            influence,
        };
        let ok = |x: f64| x.is_finite() && x > 0.0;
        if ok(tool.radius_m) && ok(tool.reference_speed_m_s) {
            Ok(tool)
        } else {
            Err(RemovalError::Tool(format!(
                "disc diameter {} m and tool speed limit {} m/s must be positive",
                plan.path.disc_diameter_m, plan.limits.tool_speed_m_s
            )))
        }
    }

    /// Removal per second at a point under the disc whose integral of ρ is `rho_dt` (m·s)
    /// over a dwell of `dt` seconds.
    fn removal(&self, dt: f64, rho_dt: f64) -> f64 {
        let (r, v) = (self.radius_m, self.reference_speed_m_s);
        match self.influence {
            // A pass's centre line is under the disc for 2r/V.
            Influence::Uniform => dt * v / (2.0 * r),
            // Rate ∝ ρ, scaled so that a pass's mean over its swept width, π r²/(3V) before
            // scaling, is π/4 like the uniform model's.
            Influence::Preston => rho_dt * 3.0 * v / (4.0 * r * r),
        }
    }
}

/// Square cells over a rectangle of the surface, row by row from its lower-left corner.
#[derive(Debug, Clone)]
pub struct Raster {
    origin: [f64; 2],
    cell: f64,
    nx: usize,
    ny: usize,
    removal: Vec<f64>,
    touched: Vec<bool>,
    contact_time_s: f64,
}

impl Raster {
    /// Cells of side `cell` (m) from the corner (u_min, v_min) of `bounds` = [u_min, v_min,
    /// u_max, v_max] until they cover it.
    pub fn new(bounds: [f64; 4], cell: f64) -> Result<Raster, RemovalError> {
        let [u0, v0, u1, v1] = bounds;
        let finite = bounds.iter().all(|x| x.is_finite());
        if !finite || u1 < u0 || v1 < v0 || !(cell.is_finite() && cell > 0.0) {
            return Err(RemovalError::Region(format!(
                "bounds {bounds:?} with cells of {cell} m"
            )));
        }
        // (a hair under a whole number of cells is that number)
        let count = |len: f64| (len / cell - 1e-9).ceil().clamp(1.0, 1e12) as usize;
        let (nx, ny) = (count(u1 - u0), count(v1 - v0));
        let cells = nx.saturating_mul(ny);
        if cells > MAX_CELLS {
            return Err(RemovalError::TooLarge { cells });
        }
        Ok(Raster {
            origin: [u0, v0],
            cell,
            nx,
            ny,
            removal: vec![0.0; cells],
            touched: vec![false; cells],
            contact_time_s: 0.0,
        })
    }

    /// Cells along u and along v.
    pub fn size(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Side of a cell (m).
    pub fn cell_m(&self) -> f64 {
        self.cell
    }

    /// The centre of cell (i, j) in surface coordinates (m).
    pub fn centre(&self, i: usize, j: usize) -> [f64; 2] {
        [
            self.origin[0] + (i as f64 + 0.5) * self.cell,
            self.origin[1] + (j as f64 + 0.5) * self.cell,
        ]
    }

    /// The removal of cell (i, j) (nominal passes).
    pub fn removal(&self, i: usize, j: usize) -> f64 {
        self.removal[j * self.nx + i]
    }

    /// Whether the disc ever covered the centre of cell (i, j) for a while.
    pub fn touched(&self, i: usize, j: usize) -> bool {
        self.touched[j * self.nx + i]
    }

    /// The cells whose centres lie in `bounds` = [u_min, v_min, u_max, v_max]: their index
    /// ranges ((i0, i1), (j0, j1)), inclusive; None if there are none.
    pub fn cells_in_box(&self, bounds: &[f64; 4]) -> Option<((usize, usize), (usize, usize))> {
        if !bounds.iter().all(|x| x.is_finite()) {
            return None;
        }
        let i = index_range(bounds[0], bounds[2], self.origin[0], self.cell, self.nx)?;
        let j = index_range(bounds[1], bounds[3], self.origin[1], self.cell, self.ny)?;
        Some((i, j))
    }

    /// Seconds of contact motion added so far.
    pub fn contact_time_s(&self) -> f64 {
        self.contact_time_s
    }

    /// Adds the contact motion of `samples`: every pair of consecutive samples both in
    /// contact that takes time, the tool positions mapped onto the surface by `to_uv`.
    pub fn add_contact_motion(
        &mut self,
        samples: &[Sample],
        to_uv: &dyn Fn(&[f64; 3]) -> [f64; 2],
        tool: &Tool,
    ) {
        for w in samples.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            if !(a.contact && b.contact) {
                continue;
            }
            let (p, q) = (to_uv(&a.tool_position), to_uv(&b.tool_position));
            if let Some(seg) = Segment::new(p, q, a.sd, b.sd, b.t - a.t) {
                self.add_segment(&seg, tool);
            }
        }
    }

    /// One segment's removal on every cell whose centre comes within the disc radius.
    fn add_segment(&mut self, seg: &Segment, tool: &Tool) {
        self.contact_time_s += seg.dt;
        let r = tool.radius_m;
        let (p, d) = (seg.from, seg.chord);
        let reach = [
            p[0].min(p[0] + d[0]) - r,
            p[1].min(p[1] + d[1]) - r,
            p[0].max(p[0] + d[0]) + r,
            p[1].max(p[1] + d[1]) + r,
        ];
        let Some(((i0, i1), (j0, j1))) = self.cells_in_box(&reach) else {
            return;
        };
        let a = d[0] * d[0] + d[1] * d[1];
        for j in j0..=j1 {
            for i in i0..=i1 {
                let c = self.centre(i, j);
                let rel = [p[0] - c[0], p[1] - c[1]];
                let Some((f0, f1)) = under_disc(rel, d, a, r) else {
                    continue;
                };
                let (t0, t1) = (seg.time_at(f0), seg.time_at(f1));
                if t1 <= t0 {
                    continue;
                }
                let rho_dt = match tool.influence {
                    Influence::Uniform => 0.0,
                    Influence::Preston => rho_integral(seg, rel, a, (f0, f1), (t0, t1)),
                };
                let k = j * self.nx + i;
                self.touched[k] = true;
                self.removal[k] += tool.removal(t1 - t0, rho_dt);
            }
        }
    }

    /// Adds another raster's removal cell by cell (the same cells: a job's placements on
    /// one surface raster).
    pub fn add(&mut self, other: &Raster) -> Result<(), RemovalError> {
        if (self.nx, self.ny, self.origin, self.cell)
            != (other.nx, other.ny, other.origin, other.cell)
        {
            return Err(RemovalError::Region("rasters of different cells".into()));
        }
        for (a, b) in self.removal.iter_mut().zip(&other.removal) {
            *a += b;
        }
        for (a, b) in self.touched.iter_mut().zip(&other.touched) {
            *a |= b;
        }
        self.contact_time_s += other.contact_time_s;
        Ok(())
    }
}

/// The cells whose centres lie in [lo, hi] along one axis, clamped to the raster.
fn index_range(lo: f64, hi: f64, origin: f64, cell: f64, n: usize) -> Option<(usize, usize)> {
    let first = ((lo - origin) / cell - 0.5).ceil().max(0.0);
    let last = ((hi - origin) / cell - 0.5).floor().min(n as f64 - 1.0);
    (first <= last).then_some((first as usize, last as usize))
}

/// The fractions [f0, f1] of the chord `d` (|d|² = `a`) over which a point at offset
/// −`rel` from its start lies within `r` of the disc centre; None if it never does for a
/// while.
fn under_disc(rel: [f64; 2], d: [f64; 2], a: f64, r: f64) -> Option<(f64, f64)> {
    let c = rel[0] * rel[0] + rel[1] * rel[1] - r * r;
    if a < STILL_M2 {
        return (c <= 0.0).then_some((0.0, 1.0));
    }
    // |rel + f·d|² = r²: a·f² + 2b·f + c = 0.
    let b = rel[0] * d[0] + rel[1] * d[1];
    let disc = b * b - a * c;
    if disc <= 0.0 {
        return None;
    }
    let root = disc.sqrt();
    let (f0, f1) = (((-b - root) / a).max(0.0), ((-b + root) / a).min(1.0));
    (f1 > f0).then_some((f0, f1))
}

/// ∫ ρ dτ over the dwell [t0, t1] (fractions [f0, f1]): Gauss–Legendre on each side of the
/// closest approach, where ρ has its kink.
fn rho_integral(seg: &Segment, rel: [f64; 2], a: f64, f: (f64, f64), t: (f64, f64)) -> f64 {
    let rho = |tau: f64| {
        let k = seg.fraction_at(tau);
        (rel[0] + k * seg.chord[0]).hypot(rel[1] + k * seg.chord[1])
    };
    if a < STILL_M2 {
        return rho(0.0) * (t.1 - t.0);
    }
    let b = rel[0] * seg.chord[0] + rel[1] * seg.chord[1];
    let t_near = seg.time_at((-b / a).clamp(f.0, f.1));
    let gauss = |from: f64, to: f64| {
        let (mid, half) = (0.5 * (from + to), 0.5 * (to - from));
        GAUSS
            .iter()
            .map(|(x, w)| w * rho(mid + half * x))
            .sum::<f64>()
            * half
    };
    gauss(t.0, t_near) + gauss(t_near, t.1)
}
