//! Thesis Algorithm 2 (Appendix A), the one-pass forward baseline, on the same joint path.
//!
//! As written, with its gaps filled as follows (each marked "gap" below):
//! - The first segment of each leg starts from rest: Δt_1 = 2Δs/V_t1 (A.7), tried with
//!   V_t1 = V_tmax, and reaches V_1 = 2Δs/Δt_1. Intermediate segments are tried with
//!   Δt = Δs/V_tmax and reach V_{i+1} = Δs/Δt_{i+1}. gap: the text gives segment times,
//!   not a time law; the plan crosses each segment at uniform acceleration between the
//!   point speeds (time 2Δs/(V_i + V_{i+1})), so that q, q̇, q̈ are consistent.
//! - Stability "acc"/"dec" (λ_{D_Lo}, λ_{D_Lt}): the ZMP with CoM accelerations ±Δc_i/Δt²
//!   (A.9, no L̇) and — gap: A.8 omits it — the process wrench of eq. 4.2 (spec-corrected).
//! - A value below λ_DC gives Δt_x (A.11) or Δt_y (A.12) from the critical ZMP on the side
//!   that was crossed, solved exactly from A.10 with the wrench; gap: when several values
//!   are low the largest Δt is used, and when no Δt can restore the line (the violation is
//!   not caused by acceleration) Δt stays as tried.
//! - gap: the text breaks off at "if tool translational velocity is less than, …"; speeds
//!   are also capped by the joint speed limits (hardware limits no plan may exceed).
//! - The last segment stops with Δt_n = 2Δs/V_{n−1} (A.13), unchecked, as in the thesis.
//! - The emergency stop is evaluated and reported, not enforced (Algorithm 2 only says to
//!   evaluate it).

use kinematics::{forward_kinematics, KinState};
use nalgebra::Vector3;
use zmp::{Margins, Wrench, GRAVITY};

use crate::joint_path::JointPath;
use crate::model::Model;
use crate::point_rows::PathRows;
use crate::problem::Problem;

/// Quasi-static ZMP of eq. A.9 with CoM accelerations `sign`·Δcᵢ/Δt².
struct A9 {
    /// Σ mᵢ, Σ mᵢxᵢ, Σ mᵢyᵢ, Σ mᵢΔzᵢ, Σ mᵢΔzᵢxᵢ, Σ mᵢΔzᵢyᵢ, Σ mᵢΔxᵢzᵢ, Σ mᵢΔyᵢzᵢ
    m: f64,
    mx: f64,
    my: f64,
    mdz: f64,
    mdzx: f64,
    mdzy: f64,
    mdxz: f64,
    mdyz: f64,
    /// Wrench: vertical force f_z and moment terms of eq. 4.2 ([`zmp::wrench_terms`]).
    fz: f64,
    wx: f64,
    wy: f64,
}

impl A9 {
    fn new(model: &Model, ws: &mut KinState, path: &JointPath, i: usize, wrench: &Wrench) -> Self {
        let robot = &model.robot;
        forward_kinematics(robot, ws, &path.points[i + 1].q);
        let next: Vec<Vector3<f64>> = ws.com.clone();
        forward_kinematics(robot, ws, &path.points[i].q);
        let mut a = A9 {
            m: 0.0,
            mx: 0.0,
            my: 0.0,
            mdz: 0.0,
            mdzx: 0.0,
            mdzy: 0.0,
            mdxz: 0.0,
            mdyz: 0.0,
            fz: 0.0,
            wx: 0.0,
            wy: 0.0,
        };
        for (k, b) in robot.bodies.iter().enumerate() {
            let c = ws.com[k];
            let d = next[k] - c;
            a.m += b.mass;
            a.mx += b.mass * c.x;
            a.my += b.mass * c.y;
            a.mdz += b.mass * d.z;
            a.mdzx += b.mass * d.z * c.x;
            a.mdzy += b.mass * d.z * c.y;
            a.mdxz += b.mass * d.x * c.z;
            a.mdyz += b.mass * d.y * c.z;
        }
        // The wrench's share of the ZMP sums, as every other ZMP evaluation takes it.
        let w = zmp::wrench_terms(wrench);
        a.fz = -w.n;
        a.wx = w.num_x;
        a.wy = w.num_y;
        a
    }

    /// ZMP for accelerations sign·Δc/Δt², or None on lift-off.
    fn zmp(&self, dt: f64, sign: f64) -> Option<(f64, f64)> {
        let k = sign / (dt * dt);
        let n = k * self.mdz + GRAVITY * self.m - self.fz;
        (n > 0.0).then(|| {
            let nx = k * self.mdzx + GRAVITY * self.mx - k * self.mdxz + self.wx;
            let ny = k * self.mdzy + GRAVITY * self.my - k * self.mdyz + self.wy;
            (nx / n, ny / n)
        })
    }

    /// Δt making the ZMP coordinate (x if `along_x`) equal `crit` (A.10–A.12 with the wrench).
    fn dt_for(&self, crit: f64, along_x: bool, sign: f64) -> Option<f64> {
        let (mdz_c, m_c, mdc_z, w) = if along_x {
            (self.mdzx, self.mx, self.mdxz, self.wx)
        } else {
            (self.mdzy, self.my, self.mdyz, self.wy)
        };
        // crit·(s·Σ mΔz/Δt² + g M − f_z) = s·Σ mΔz c/Δt² + g Σ m c − s·Σ mΔc z/Δt² + W
        let num = sign * (mdz_c - mdc_z - crit * self.mdz);
        let den = crit * (GRAVITY * self.m - self.fz) - GRAVITY * m_c - w;
        let dt2 = num / den;
        (dt2.is_finite() && dt2 > 0.0).then(|| dt2.sqrt())
    }
}

/// Speeds V at each point of one leg (points `range` of the joint path).
pub(crate) fn solve(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    path: &JointPath,
    rows: &PathRows,
    range: &std::ops::Range<usize>,
    ds: f64,
) -> Vec<f64> {
    let n = range.len();
    let lambda = problem.limits.critical_percent;
    let v_max = problem.limits.tool_speed_m_s;
    let poly = &model.polygon;
    // Critical ZMP coordinates: the λ lines of the support polygon's x and y extents.
    let k = 1.0 - lambda / 100.0;
    let x_front = poly
        .vertices()
        .iter()
        .map(|v| v.x)
        .fold(f64::NEG_INFINITY, f64::max)
        * k;
    let x_rear = poly
        .vertices()
        .iter()
        .map(|v| v.x)
        .fold(f64::INFINITY, f64::min)
        * k;
    let y_left = poly
        .vertices()
        .iter()
        .map(|v| v.y)
        .fold(f64::NEG_INFINITY, f64::max)
        * k;
    let y_right = poly
        .vertices()
        .iter()
        .map(|v| v.y)
        .fold(f64::INFINITY, f64::min)
        * k;
    let mut v = vec![0.0; n];
    for li in 0..n - 1 {
        let i = range.start + li;
        if li == n - 2 {
            // A.13: the stop segment, unchecked.
            v[li + 1] = 0.0;
            break;
        }
        let start = li == 0;
        let base_dt = if start { 2.0 * ds / v_max } else { ds / v_max };
        let a9 = A9::new(model, ws, path, i, &rows[i].wrench);
        let mut dt = base_dt;
        for sign in [1.0, -1.0] {
            let Some((x, y)) = a9.zmp(base_dt, sign) else {
                continue;
            };
            let m: Margins = poly.margins(&nalgebra::Vector2::new(x, y));
            if m.s_long < lambda {
                let crit = if x > 0.0 { x_front } else { x_rear };
                if let Some(t) = a9.dt_for(crit, true, sign) {
                    dt = dt.max(t);
                }
            }
            if m.s_lat < lambda {
                let crit = if y > 0.0 { y_left } else { y_right };
                if let Some(t) = a9.dt_for(crit, false, sign) {
                    dt = dt.max(t);
                }
            }
        }
        let cap = rows[i + 1].speed_cap.sqrt();
        let reached = if start { 2.0 * ds / dt } else { ds / dt };
        v[li + 1] = reached.min(cap).min(v_max);
    }
    v
}
