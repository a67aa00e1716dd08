//! Series over time: the stability margins and the joints normalised by their limits.

use planner::path::LegKind;
use planner::plan::{Plan, Sample, LIFT_OFF_MARGIN};

use super::{leg_kind, leg_ranges};

/// Margins over time; lift-off rows (no ZMP) are NaN rather than −1000 %.
pub struct MarginSeries {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Longitudinal margin per sample (%).
    pub s_long: Vec<f64>,
    /// Lateral margin per sample (%).
    pub s_lat: Vec<f64>,
    /// Longitudinal stop margin per sample (%).
    pub stop_s_long: Vec<f64>,
    /// Lateral stop margin per sample (%).
    pub stop_s_lat: Vec<f64>,
    /// (start t, end t, kind) per leg.
    pub legs: Vec<(f64, f64, LegKind)>,
}

/// The margins of `plan`'s samples over time.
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

/// Joint position, speed and torque normalised by their limits: position −1 at the lower
/// and +1 at the upper limit; speed and torque as signed fractions of the limit (torque
/// None for a joint without an effort limit).
pub struct JointSeries {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Per joint: the position per sample, −1 at the lower limit, +1 at the upper.
    pub position: Vec<Vec<f64>>,
    /// Per joint: the speed per sample as a signed fraction of its limit.
    pub speed: Vec<Vec<f64>>,
    /// Per joint: the torque per sample as a signed fraction of its effort limit.
    pub torque: Vec<Option<Vec<f64>>>,
}

/// The joints of `plan`'s samples over time.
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
