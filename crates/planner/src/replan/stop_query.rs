//! "Can I stop here?" by the plan's own stop model: the margins of a category-1 stop from a
//! state on the plan, evaluated as the planner evaluates the stop from every sample (the
//! samples' `stop_s_long` and `stop_s_lat`): the state's own point by the dynamics there
//! (one forward kinematics), then every sample the stop passes from its stored rows, and
//! the sample at or after its end at rest. From a sample, the query gives that sample's
//! stop margins; verify's own stop model (`model::stop_query`, direct dynamics at evenly
//! spaced points) agrees within its resolution.

use kinematics::{forward_kinematics, tool_jacobian, Jacobian6, JointVector};
use zmp::Margins;

use super::base::Base;

impl Base {
    /// The stop from path position `s` at speed `sd` on leg `leg`: its worst margins, path
    /// distance, duration and end. Allocates nothing.
    pub fn stop_query(&self, leg: usize, s: f64, sd: f64) -> Result<model::StopFrom, String> {
        let samples = &self.plan.samples;
        let model::OnLeg { from, end } = model::state_on_leg(&self.plan, leg, s, sd)?;
        let s1 = samples[end].s;
        // The state on its segment.
        let (a, b) = (&samples[from], &samples[(from + 1).min(end)]);
        let (q, dq, ddq) = plan_format::interp::between_samples(a, b, s - a.s);
        // A poisoned lock only means another query panicked: the workspace is rewritten
        // from q by every query.
        let mut guard = self.stop_ctx.lock().unwrap_or_else(|e| e.into_inner());
        let c = &mut *guard;
        forward_kinematics(&c.robot, &mut c.ws, &q);
        let w = model::wrench_at(a, c.ws.tool_pose(&c.robot).translation.vector);
        let v2 = sd * sd;
        let mut jac = Jacobian6::zeros();
        tool_jacobian(&c.robot, &c.ws, &mut jac);
        let gain = (jac.fixed_rows::<3>(0) * dq).norm();
        let d = model::stop_distance(self.plan.limits.stop_distance_m, gain, s, s1);
        if v2 == 0.0 || d <= 0.0 {
            // Standing still (or at the leg's end): the pose's own margins.
            let zero = JointVector::zeros();
            let m = c.evaluate_at_current_pose(&zero, &zero, &w).margins;
            return Ok(model::StopFrom {
                margins: m,
                distance: 0.0,
                duration_s: 0.0,
                end_s: s,
            });
        }
        let sdd = -v2 / (2.0 * d);
        let mut worst = c
            .evaluate_at_current_pose(&(dq * sd), &(dq * sdd + ddq * v2), &w)
            .margins;
        drop(guard);
        let polygon = &self.ctx.polygon;
        let passed = samples[from + 1..=end]
            .iter()
            .zip(&self.rows[from + 1..=end]);
        for (p, r) in passed {
            let x = (p.s - s).min(d);
            let t = r.zmp.terms_at(sdd, v2 * (1.0 - x / d));
            worst = worst.worst(&t.zmp().map_or(Margins::LIFT_OFF, |z| polygon.margins(&z)));
            if x >= d {
                break;
            }
        }
        Ok(model::StopFrom {
            margins: worst,
            distance: d,
            // Constant deceleration from ṡ to rest over d: mean speed ṡ/2.
            duration_s: 2.0 * d / sd,
            end_s: s + d,
        })
    }
}
