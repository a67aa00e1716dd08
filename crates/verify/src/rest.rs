//! Where the disc may stand still on the surface: a disc at rest in contact grinds a
//! disc-sized spot for as long as it rests (docs/verify.md), so a contact sample at rest
//! must begin or end its run of contact samples (a landing, a lift-off, an emergency stop's
//! end, a replan resuming from rest). While the plan's corner tolerance is 0 the zigzag
//! stops at its corners by design, so a rest where two contact legs meet passes too.

use plan_format::plan::{Plan, Sample};

use crate::VerifyReport;

/// Path speed at or below which the disc is at rest (m/s).
pub(crate) const AT_REST_M_S: f64 = 1e-9;

/// Flags `rest-in-contact` at every contact sample of `trajectory` (the planner's samples:
/// the plan's, or a resampled plan's knots) at rest where none may be.
pub(crate) fn check_rests(plan: &Plan, trajectory: &[Sample], rep: &mut VerifyReport) {
    let corners_stop = plan.limits.corner_tolerance_m == 0.0;
    let n = trajectory.len();
    for (i, s) in trajectory.iter().enumerate() {
        if !s.contact || s.sd > AT_REST_M_S {
            continue;
        }
        let lands = i == 0 || !trajectory[i - 1].contact;
        let lifts = i + 1 == n || !trajectory[i + 1].contact;
        if lands || lifts {
            continue;
        }
        // Both neighbours are in contact: a leg boundary here joins two contact legs.
        let junction = trajectory[i - 1].leg != s.leg || trajectory[i + 1].leg != s.leg;
        if junction && corners_stop {
            continue;
        }
        rep.flag("rest-in-contact", i, s.t, s.sd, AT_REST_M_S);
    }
}
