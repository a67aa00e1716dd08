//! The data series behind `planner-cli plot`: pure functions of a plan file, so what the
//! pictures show can be tested against the plan itself (the drawing lives in the CLI).

use nalgebra::{Vector2, Vector3};

use crate::path::LegKind;
use crate::plan::{Plan, Sample, LIFT_OFF_MARGIN};

/// One leg in the phase plane: the plan's (s, ṡ) and the ṡ limits the plan file alone
/// gives, sample by sample. NaN where a limit does not bind (e.g. a joint that does not
/// move along the path there).
pub struct PhaseLeg {
    pub leg: usize,
    pub kind: LegKind,
    pub s: Vec<f64>,
    pub sd: Vec<f64>,
    /// ṡ at which the tool speed |J_v q′| ṡ equals `limits.tool_speed_m_s`.
    pub tool_speed_cap: Vec<f64>,
    /// Per joint: ṡ at which |q′_i| ṡ equals the joint's velocity limit.
    pub joint_speed_cap: Vec<Vec<f64>>,
    /// Samples where a limit whose ṡ cap the file cannot give is reached: a joint torque
    /// at its effort limit, the sample's margins or its e-stop's near λ_DC.
    pub torque_at_limit: Vec<bool>,
    pub zmp_near_line: Vec<bool>,
    pub stop_near_line: Vec<bool>,
}

/// A torque is "at its limit" from this fraction of the effort limit on.
pub const TORQUE_BINDS: f64 = 0.999;
/// A margin is "near the line" within this many percentage points above λ_DC (the
/// planner keeps a small back-off above the line, so equality is never seen).
pub const LINE_NEAR_PERCENT: f64 = 1.0;

/// |J_v q′| at sample `i`: the stored tool velocity over ṡ while moving; at rest (ṡ ≈ 0,
/// where v/ṡ is 0/0) the tool chord over the path chord to the neighbouring sample.
fn tool_gain(samples: &[Sample], i: usize, leg: (usize, usize)) -> f64 {
    let s = &samples[i];
    if s.sd > 1e-9 {
        return Vector3::from(s.tool_velocity).norm() / s.sd;
    }
    let j = if i + 1 < leg.1 {
        i + 1
    } else {
        i.saturating_sub(1)
    };
    let (a, b) = (&samples[i.min(j)], &samples[i.max(j)]);
    let ds = b.s - a.s;
    if j == i || ds <= 0.0 {
        return f64::NAN;
    }
    (Vector3::from(b.tool_position) - Vector3::from(a.tool_position)).norm() / ds
}

/// Sample ranges `[start, end)` of each leg that has samples, in order.
pub fn leg_ranges(plan: &Plan) -> Vec<(usize, usize, usize)> {
    let mut out = Vec::new();
    let mut i0 = 0;
    let n = plan.samples.len();
    for i in 1..=n {
        if i == n || plan.samples[i].leg != plan.samples[i0].leg {
            out.push((plan.samples[i0].leg, i0, i));
            i0 = i;
        }
    }
    out
}

fn leg_kind(plan: &Plan, leg: usize) -> LegKind {
    plan.legs.get(leg).map_or(LegKind::Air, |l| l.kind)
}

pub fn phase_plane(plan: &Plan) -> Vec<PhaseLeg> {
    let n = plan.robot.joint_names.len();
    let v_max = plan.limits.tool_speed_m_s;
    let lam = plan.limits.critical_percent;
    let cap = |limit: f64, gain: f64| {
        if gain.is_finite() && gain > 1e-12 {
            limit / gain
        } else {
            f64::NAN
        }
    };
    leg_ranges(plan)
        .into_iter()
        .map(|(leg, a, b)| {
            let run = &plan.samples[a..b];
            PhaseLeg {
                leg,
                kind: leg_kind(plan, leg),
                s: run.iter().map(|s| s.s).collect(),
                sd: run.iter().map(|s| s.sd).collect(),
                tool_speed_cap: (a..b)
                    .map(|i| cap(v_max, tool_gain(&plan.samples, i, (a, b))))
                    .collect(),
                joint_speed_cap: (0..n)
                    .map(|k| {
                        run.iter()
                            .map(|s| cap(plan.robot.velocity_limits[k], s.dq_ds[k].abs()))
                            .collect()
                    })
                    .collect(),
                torque_at_limit: run
                    .iter()
                    .map(|s| {
                        s.tau
                            .iter()
                            .zip(&plan.robot.effort_limits)
                            .any(|(t, e)| e.is_some_and(|e| t.abs() >= TORQUE_BINDS * e))
                    })
                    .collect(),
                zmp_near_line: run
                    .iter()
                    .map(|s| s.s_long.min(s.s_lat) <= lam + LINE_NEAR_PERCENT)
                    .collect(),
                stop_near_line: run
                    .iter()
                    .map(|s| s.stop_s_long.min(s.stop_s_lat) <= lam + LINE_NEAR_PERCENT)
                    .collect(),
            }
        })
        .collect()
}

/// Margins over time; lift-off rows (no ZMP) are NaN rather than −1000 %.
pub struct MarginSeries {
    pub t: Vec<f64>,
    pub s_long: Vec<f64>,
    pub s_lat: Vec<f64>,
    pub stop_s_long: Vec<f64>,
    pub stop_s_lat: Vec<f64>,
    /// (start t, end t, kind) per leg.
    pub legs: Vec<(f64, f64, LegKind)>,
}

pub fn margins(plan: &Plan) -> MarginSeries {
    let m = |v: f64| if v <= LIFT_OFF_MARGIN { f64::NAN } else { v };
    let col = |f: fn(&Sample) -> f64| plan.samples.iter().map(|s| m(f(s))).collect();
    MarginSeries {
        t: plan.samples.iter().map(|s| s.t).collect(),
        s_long: col(|s| s.s_long),
        s_lat: col(|s| s.s_lat),
        stop_s_long: col(|s| s.stop_s_long),
        stop_s_lat: col(|s| s.stop_s_lat),
        legs: leg_ranges(plan)
            .into_iter()
            .map(|(leg, a, b)| {
                let info = plan.legs.get(leg);
                let t0 = info.and_then(|l| l.start_t).unwrap_or(plan.samples[a].t);
                let t1 = info.and_then(|l| l.end_t).unwrap_or(plan.samples[b - 1].t);
                (t0, t1, leg_kind(plan, leg))
            })
            .collect(),
    }
}

/// The support polygon and the λ_DC and static lines, as the planner defines margins
/// (the polygon scaled about S, `zmp::SupportPolygon::critical_polygon`).
pub struct ZmpFigure {
    /// (t, x, y) of every sample with a ZMP.
    pub trace: Vec<(f64, f64, f64)>,
    pub polygon: Vec<[f64; 2]>,
    pub critical: Vec<[f64; 2]>,
    pub static_line: Vec<[f64; 2]>,
}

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

/// Joint position, speed and torque normalised by their limits: position −1 at the lower
/// and +1 at the upper limit; speed and torque as signed fractions of the limit (torque
/// None for a joint without an effort limit).
pub struct JointSeries {
    pub t: Vec<f64>,
    pub position: Vec<Vec<f64>>,
    pub speed: Vec<Vec<f64>>,
    pub torque: Vec<Option<Vec<f64>>>,
}

pub fn joints(plan: &Plan) -> JointSeries {
    let r = &plan.robot;
    let n = r.joint_names.len();
    let col = |f: &dyn Fn(&Sample) -> f64| plan.samples.iter().map(f).collect::<Vec<_>>();
    JointSeries {
        t: col(&|s| s.t),
        position: (0..n)
            .map(|k| {
                let (lo, hi) = (r.lower_limits[k], r.upper_limits[k]);
                col(&|s| (2.0 * s.q[k] - lo - hi) / (hi - lo))
            })
            .collect(),
        speed: (0..n)
            .map(|k| col(&|s| s.qd[k] / r.velocity_limits[k]))
            .collect(),
        torque: (0..n)
            .map(|k| r.effort_limits[k].map(|e| col(&|s| s.tau[k] / e)))
            .collect(),
    }
}

/// Time each surface cell spends under the disc, over `surface.region`.
pub struct DwellMap {
    /// Region corner [u_min, v_min] and cell size (m).
    pub origin: [f64; 2],
    pub cell_m: f64,
    pub nu: usize,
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
