//! The data series behind `planner-cli plot`: pure functions of a plan file, so what the
//! pictures show can be tested against the plan itself (the drawing is `plan_plots`).
//! One module per figure group; the phase plane's curves that need the robot's masses
//! load it from the files the plan names, as verify does.

use planner::path::LegKind;
use planner::plan::Plan;

pub mod curves;
pub mod estop;
pub mod limit_curves;
pub mod phase;
pub mod removal;
pub mod surface;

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
