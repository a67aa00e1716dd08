//! "Can I stop here?": the margins of a category-1 stop from any state on a plan, by the same
//! model and evaluation as the stop from every sample ([`crate::stop_worst`]).

use kinematics::{forward_kinematics, tool_jacobian, Jacobian6};
use plan_format::plan::Plan;
use zmp::Margins;

use crate::{stop_distance, stop_worst, wrench_at, Ctx, Stop};

/// A category-1 stop from a state: constant deceleration over the plan's stop distance of
/// tool travel, or what is left of the leg.
#[derive(Debug, Clone, Copy)]
pub struct StopFrom {
    /// Worst margins along the stop (at rest: the pose's own, standing still).
    pub margins: Margins,
    /// Path distance (m) the stop takes.
    pub distance: f64,
    /// Time (s) the stop takes.
    pub duration_s: f64,
    /// Path position (m) where the stop ends.
    pub end_s: f64,
}

/// Where a state (s, ṡ) on a leg of a plan is: the sample starting the segment it is on
/// and the leg's last sample.
#[derive(Debug, Clone, Copy)]
pub struct OnLeg {
    /// The sample that starts the segment the state is on.
    pub from: usize,
    /// The leg's last sample.
    pub end: usize,
}

/// The state at path position `s` and speed `sd` on leg `leg` of `plan` (its own samples,
/// not a resampled plan's), or why it is not one.
pub fn state_on_leg(plan: &Plan, leg: usize, s: f64, sd: f64) -> Result<OnLeg, String> {
    let l = plan
        .legs
        .get(leg)
        .ok_or_else(|| format!("leg {leg} is not in the plan ({} legs)", plan.legs.len()))?;
    let samples = &plan.samples;
    if plan.resampled_rate_hz.is_some()
        || l.end_sample <= l.first_sample
        || l.end_sample > samples.len()
    {
        return Err(format!("leg {leg} has no planner samples to stop along"));
    }
    let (first, end) = (l.first_sample, l.end_sample - 1);
    let (s0, s1) = (samples[first].s, samples[end].s);
    if !((s0..=s1).contains(&s) && sd.is_finite() && sd >= 0.0) {
        return Err(format!(
            "state (s = {s}, ṡ = {sd}) is not on leg {leg} (s from {s0} to {s1}, ṡ ≥ 0)"
        ));
    }
    let from = (first + samples[first..=end].partition_point(|p| p.s <= s))
        .saturating_sub(1)
        .clamp(first, end);
    Ok(OnLeg { from, end })
}

/// The stop from path position `s` at speed `sd` on leg `leg` of `plan` (its own samples,
/// not a resampled plan's). Allocates nothing.
pub fn stop_query(
    c: &mut Ctx,
    plan: &Plan,
    leg: usize,
    s: f64,
    sd: f64,
) -> Result<StopFrom, String> {
    let OnLeg { from, end } = state_on_leg(plan, leg, s, sd)?;
    let samples = &plan.samples;
    let s1 = samples[end].s;
    let (a, b) = (&samples[from], &samples[(from + 1).min(end)]);
    let (q, dq, _) = plan_format::interp::between_samples(a, b, s - a.s);
    forward_kinematics(&c.robot, &mut c.ws, &q);
    let v2 = sd * sd;
    if v2 == 0.0 {
        let zero = kinematics::JointVector::zeros();
        let point = c.ws.tool_pose(&c.robot).translation.vector;
        let (m, _) = c.margins(&q, &zero, &zero, &wrench_at(a, point));
        return Ok(StopFrom {
            margins: m,
            distance: 0.0,
            duration_s: 0.0,
            end_s: s,
        });
    }
    let mut jac = Jacobian6::zeros();
    tool_jacobian(&c.robot, &c.ws, &mut jac);
    let gain = (jac.fixed_rows::<3>(0) * dq).norm();
    let d = stop_distance(plan.limits.stop_distance_m, gain, s, s1);
    let mut points = 0;
    let stop = Stop {
        from,
        end,
        s0: s,
        v2,
        d,
    };
    let worst = stop_worst(c, samples, &stop, a, &mut points, None);
    Ok(StopFrom {
        margins: worst.margins,
        distance: d.max(0.0),
        // Constant deceleration from ṡ to rest over d: mean speed ṡ/2.
        duration_s: 2.0 * d.max(0.0) / sd,
        end_s: s + d.max(0.0),
    })
}
