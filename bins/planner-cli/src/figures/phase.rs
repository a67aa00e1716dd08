//! The phase plane's (s, ṡ) and the ṡ limits the plan file alone gives; the curves that
//! need the robot's masses are [`super::limit_curves`].

use nalgebra::Vector3;
use planner::path::LegKind;
use planner::plan::{Plan, Sample};

use super::{leg_kind, leg_ranges};

/// One leg in the phase plane: the plan's (s, ṡ) and the ṡ limits the plan file alone
/// gives, sample by sample. NaN where a limit does not bind (e.g. a joint that does not
/// move along the path there).
pub struct PhaseLeg {
    /// The leg's index.
    pub leg: usize,
    /// Its kind.
    pub kind: LegKind,
    /// Path position per sample.
    pub s: Vec<f64>,
    /// Path speed per sample.
    pub sd: Vec<f64>,
    /// ṡ at which the tool speed |J_v q′| ṡ equals `limits.tool_speed_m_s`.
    pub tool_speed_cap: Vec<f64>,
    /// Per joint: ṡ at which |q′_i| ṡ equals the joint's velocity limit.
    pub joint_speed_cap: Vec<Vec<f64>>,
    /// Samples where a limit whose ṡ cap the file cannot give is reached (this one and the
    /// next two): a joint torque at its effort limit (from [`TORQUE_BINDS`] of it).
    pub torque_at_limit: Vec<bool>,
    /// Samples whose smaller margin is at most λ_DC + [`LINE_NEAR_PERCENT`].
    pub zmp_near_line: Vec<bool>,
    /// Samples whose smaller e-stop margin is at most λ_DC + [`LINE_NEAR_PERCENT`].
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

/// The phase plane of every leg with samples, in order.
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
