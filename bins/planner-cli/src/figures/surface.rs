//! Figures in a plane: the ZMP in the support polygon, and the surface's (u, v) with the
//! time each cell spends under the disc.

use nalgebra::{Vector2, Vector3};
use planner::plan::Plan;

/// The support polygon and the λ_DC and static lines, as the planner defines margins
/// (the polygon scaled about S, `zmp::SupportPolygon::critical_polygon`).
pub struct ZmpFigure {
    /// (t, x, y) of every sample with a ZMP.
    pub trace: Vec<(f64, f64, f64)>,
    /// The support polygon's vertices (m, in S).
    pub polygon: Vec<[f64; 2]>,
    /// The λ_DC line's vertices.
    pub critical: Vec<[f64; 2]>,
    /// The static limit's line's vertices.
    pub static_line: Vec<[f64; 2]>,
}

/// The ZMP figure of `plan`.
pub fn zmp_figure(plan: &Plan) -> Result<ZmpFigure, String> {
    let poly = zmp::SupportPolygon::new(&plan.robot.support_polygon)
        .map_err(|e| format!("robot.support_polygon: {e}"))?;
    let pts = |v: Vec<Vector2<f64>>| v.iter().map(|p| [p.x, p.y]).collect();
    Ok(ZmpFigure {
        trace: plan
            .samples
            .iter()
            .filter_map(|s| s.zmp.map(|z| (s.t, z[0], z[1])))
            .collect(),
        polygon: plan.robot.support_polygon.clone(),
        critical: pts(poly.critical_polygon(plan.limits.critical_percent)),
        static_line: pts(poly.critical_polygon(plan.limits.static_percent)),
    })
}

/// Surface coordinates (u, v) of a point in S.
pub fn surface_uv(plan: &Plan, p: &[f64; 3]) -> [f64; 2] {
    let d = Vector3::from(*p) - Vector3::from(plan.surface.origin);
    [
        d.dot(&Vector3::from(plan.surface.x_axis)),
        d.dot(&Vector3::from(plan.surface.y_axis)),
    ]
}

/// Time each surface cell spends under the disc, over `surface.region`.
pub struct DwellMap {
    /// Region corner [u_min, v_min] and cell size (m).
    pub origin: [f64; 2],
    /// Cell size (m).
    pub cell_m: f64,
    /// Cells along u.
    pub nu: usize,
    /// Cells along v.
    pub nv: usize,
    /// Seconds, row-major: index `iv * nu + iu`.
    pub seconds: Vec<f64>,
}

impl DwellMap {
    /// The value at fraction `p` ∈ [0, 1] of the sorted cells (nearest rank).
    pub fn percentile(&self, p: f64) -> f64 {
        let mut v = self.seconds.clone();
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            return f64::NAN;
        }
        v[((p * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)]
    }
    /// The largest value (NaN for no cells).
    pub fn max(&self) -> f64 {
        self.seconds.iter().copied().fold(f64::NAN, f64::max)
    }
}

/// Spreads each contact segment's time (from a contact sample to the next one of its leg)
/// over the cells whose centre is under the disc, the disc's centre moving linearly along
/// the segment in steps of at most half a cell (time split equally: a segment is short and
/// s̈ constant on it).
pub fn dwell(plan: &Plan, cell_m: f64) -> DwellMap {
    let [u0, v0, u1, v1] = plan.surface.region;
    let nu = ((u1 - u0) / cell_m).ceil().max(1.0) as usize;
    let nv = ((v1 - v0) / cell_m).ceil().max(1.0) as usize;
    let mut seconds = vec![0.0; nu * nv];
    let r = plan.path.disc_diameter_m / 2.0;
    let mut stamp = |c: [f64; 2], dt: f64| {
        let iu0 = (((c[0] - r - u0) / cell_m).floor().max(0.0)) as usize;
        let iv0 = (((c[1] - r - v0) / cell_m).floor().max(0.0)) as usize;
        let iu1 = ((((c[0] + r - u0) / cell_m).ceil()) as isize).clamp(0, nu as isize) as usize;
        let iv1 = ((((c[1] + r - v0) / cell_m).ceil()) as isize).clamp(0, nv as isize) as usize;
        for iv in iv0..iv1 {
            let y = v0 + (iv as f64 + 0.5) * cell_m - c[1];
            for iu in iu0..iu1 {
                let x = u0 + (iu as f64 + 0.5) * cell_m - c[0];
                if x * x + y * y <= r * r {
                    seconds[iv * nu + iu] += dt;
                }
            }
        }
    };
    for w in plan.samples.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if !a.contact || a.leg != b.leg {
            continue;
        }
        let dt = b.t - a.t;
        let (pa, pb) = (
            surface_uv(plan, &a.tool_position),
            surface_uv(plan, &b.tool_position),
        );
        let len = ((pb[0] - pa[0]).powi(2) + (pb[1] - pa[1]).powi(2)).sqrt();
        let steps = ((len / (0.5 * cell_m)).ceil() as usize).max(1);
        for k in 0..steps {
            let f = (k as f64 + 0.5) / steps as f64;
            let c = [pa[0] + (pb[0] - pa[0]) * f, pa[1] + (pb[1] - pa[1]) * f];
            stamp(c, dt / steps as f64);
        }
    }
    DwellMap {
        origin: [u0, v0],
        cell_m,
        nu,
        nv,
        seconds,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_is_nearest_rank() {
        let m = DwellMap {
            origin: [0.0, 0.0],
            cell_m: 1.0,
            nu: 5,
            nv: 1,
            seconds: vec![4.0, 0.0, 3.0, 1.0, 2.0],
        };
        assert_eq!(m.percentile(0.0), 0.0);
        assert_eq!(m.percentile(0.5), 2.0);
        assert_eq!(m.percentile(1.0), 4.0);
        assert_eq!(m.max(), 4.0);
    }
}
