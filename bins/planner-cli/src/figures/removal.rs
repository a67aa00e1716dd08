//! The removal map behind `plot --kind removal` and the job's removal picture: per raster
//! cell, the removal of the contact motion (docs/removal.md), which cells are in the region,
//! and the figures with their pieces. A plan's map is recomputed from its samples with the
//! planner's own grid on the cells, tool and influence its `summary.removal` names, so the
//! picture shows what the summary counts.

use nalgebra::Vector2;
use plan_format::removal::RemovalSummary;
use planner::plan::Plan;
use planner::polygon::Polygon;
use planner::region::RegionShape;
use planner::removal::{RemovalGrid, RemovalTool};

use super::surface::surface_uv;

/// Most cells a plan's map may have: a region of 10 m × 10 m at 5 mm. A plan file asking
/// for more (a tiny `cell_m`) is refused rather than allocated.
const MAX_CELLS: f64 = 4e6;

/// Removal on a raster of square cells.
pub struct RemovalMap {
    /// Lower corner of cell (0, 0) in surface coordinates (m).
    pub origin: [f64; 2],
    /// Cell side (m).
    pub cell_m: f64,
    /// Cells along u.
    pub nu: usize,
    /// Cells along v.
    pub nv: usize,
    /// Removal per cell, row-major (`iv * nu + iu`); 1.0 is one pass's centre line at V_tmax.
    pub values: Vec<f64>,
    /// Per cell: its centre lies in the region the figures are over.
    pub in_region: Vec<bool>,
    /// The figures and pieces.
    pub summary: RemovalSummary,
}

/// Areas of the in-region cells by class (m²), counted as the planner counts them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassAreas {
    /// Removal ≥ min (over-ground cells included).
    pub cleared_m2: f64,
    /// Touched, removal < min.
    pub under_m2: f64,
    /// Never under the disc.
    pub untouched_m2: f64,
    /// Removal > max.
    pub over_m2: f64,
}

/// Removal below which a cell counts as untouched (the planner's rounding threshold).
pub const TOUCHED: f64 = 1e-9;

impl RemovalMap {
    /// The class areas of the map's in-region cells under its summary's targets.
    pub fn class_areas(&self) -> ClassAreas {
        let cell = self.cell_m * self.cell_m;
        let (min, max) = (self.summary.min, self.summary.max);
        let mut a = ClassAreas {
            cleared_m2: 0.0,
            under_m2: 0.0,
            untouched_m2: 0.0,
            over_m2: 0.0,
        };
        for (&v, _) in self.values.iter().zip(&self.in_region).filter(|(_, r)| **r) {
            if v < TOUCHED {
                a.untouched_m2 += cell;
            } else if v < min {
                a.under_m2 += cell;
            } else {
                a.cleared_m2 += cell;
                if v > max {
                    a.over_m2 += cell;
                }
            }
        }
        a
    }

    /// Lower and upper corner of cell (iu, iv).
    pub fn cell_corners(&self, iu: usize, iv: usize) -> ([f64; 2], [f64; 2]) {
        let c = self.cell_m;
        let lo = [
            self.origin[0] + iu as f64 * c,
            self.origin[1] + iv as f64 * c,
        ];
        (lo, [lo[0] + c, lo[1] + c])
    }
}

/// The plan's removal map, or why there is none (no `summary.removal`: a replanned
/// remainder; or figures the samples cannot be rasterised for).
pub fn plan_removal(plan: &Plan) -> Result<RemovalMap, String> {
    let Some(summary) = &plan.summary.removal else {
        return Err(
            "summary.removal: absent (a replanned remainder has none); the removal \
                    picture needs the plan's removal figures"
                .into(),
        );
    };
    let [u0, v0, u1, v1] = plan.surface.region;
    let cell = summary.cell_m;
    if !(cell.is_finite() && cell > 0.0) {
        return Err(format!(
            "summary.removal.cell_m: {cell} is not a positive size"
        ));
    }
    if !([u0, v0, u1, v1].iter().all(|x| x.is_finite()) && u1 > u0 && v1 > v0) {
        return Err(format!(
            "surface.region: {:?} is not a rectangle",
            plan.surface.region
        ));
    }
    let count = |a: f64, b: f64| ((b - a) / cell).ceil().max(1.0);
    if count(u0, u1) * count(v0, v1) > MAX_CELLS {
        return Err(format!(
            "summary.removal.cell_m: {cell} m cells over the region would be more than {MAX_CELLS} cells"
        ));
    }
    let (nu, nv) = (count(u0, u1) as usize, count(v0, v1) as usize);
    let r = plan.path.disc_diameter_m / 2.0;
    let v_ref = plan.limits.tool_speed_m_s;
    if !(r.is_finite() && r > 0.0 && v_ref.is_finite() && v_ref > 0.0) {
        return Err(format!(
            "path.disc_diameter_m {} and limits.tool_speed_m_s {v_ref} must be positive",
            plan.path.disc_diameter_m
        ));
    }
    let tool = RemovalTool {
        r,
        v_ref,
        influence: summary.influence,
    };
    let mut grid = RemovalGrid::new(Vector2::new(u0, v0), Vector2::new(u1, v1), cell);
    grid.add_samples(&plan.samples, |p| Vector2::from(surface_uv(plan, p)), &tool);
    let values = grid.removal();
    if values.len() != nu * nv {
        return Err(format!(
            "the removal raster has {} cells, not {nu} × {nv}",
            values.len()
        ));
    }
    let shape = region_shape(plan);
    let in_region = (0..nv)
        .flat_map(|j| (0..nu).map(move |i| (i, j)))
        .map(|(i, j)| {
            let c = grid.centre(i, j);
            match &shape {
                Some(s) => s.contains(&c),
                None => c.x >= u0 && c.x <= u1 && c.y >= v0 && c.y <= v1,
            }
        })
        .collect();
    Ok(RemovalMap {
        origin: [u0, v0],
        cell_m: cell,
        nu,
        nv,
        values,
        in_region,
        summary: summary.clone(),
    })
}

/// The plan's polygon region, if it has one.
fn region_shape(plan: &Plan) -> Option<RegionShape> {
    let p = plan.surface.region_polygon.as_ref()?;
    let poly = |v: &[[f64; 2]]| Polygon {
        vertices: v.iter().map(|p| Vector2::new(p[0], p[1])).collect(),
    };
    Some(RegionShape {
        outline: poly(&p.outline),
        clip: p
            .clip
            .map(|c| (Vector2::new(c[0], c[1]), Vector2::new(c[2], c[3]))),
        keep_outs: p.keep_outs.iter().map(|k| poly(k)).collect(),
    })
}

/// The job's removal map: its grid on the coverage raster's cells, the clearable cells as
/// the region, the report's figures.
pub fn job_removal(o: &job::JobOutcome) -> RemovalMap {
    let ras = &o.raster;
    RemovalMap {
        origin: [0.0, 0.0],
        cell_m: ras.cell,
        nu: ras.nu,
        nv: ras.nv,
        values: o.removal.removal(),
        in_region: ras.clearable.clone(),
        summary: o.report.coverage.removal.clone(),
    }
}
