//! Planning every region of the layout, in parallel (each is its own scenario; results keep
//! their order), and each one's entry in the report.

use std::time::Instant;

use planner::{Plan, Scenario};
use rayon::prelude::*;

use crate::geometry::{overrun, Rect};
use crate::report::PlacementInfo;
use crate::scenario_gen::region_scenario;
use crate::shape::{slab_region, SlabRegion};

use super::layouts::{Layout, Piece};
use super::Setup;

/// Every region's outcome, in placement order.
pub(super) struct Planned {
    pub placements: Vec<PlacementInfo>,
    pub plans: Vec<Option<Plan>>,
    /// The scenarios, kept for the arm moves (their retracts from its plan's ends).
    pub scenarios: Vec<Option<Scenario>>,
    /// Each slab's region in the job's coordinates (the planner's own is in the plan's).
    pub slabs: Vec<SlabRegion>,
}

/// One region's outcome: the plan or the planner's error, the overruns, the compute time (s)
/// and the scenario.
struct RegionPlan {
    plan: Option<Plan>,
    error: Option<String>,
    overrun_m: [f64; 4],
    compute_s: f64,
    scenario: Option<Scenario>,
}

/// Where placement `index`'s plan is written, relative to job.json.
pub(crate) fn plan_file_name(index: usize) -> String {
    format!("placement-{index:02}.json")
}

pub(super) fn plan_regions(setup: &Setup, layout: &Layout) -> Planned {
    let outcomes: Vec<RegionPlan> = layout
        .pieces
        .par_iter()
        .enumerate()
        .map(|(index, piece)| plan_region(setup, layout, index, piece))
        .collect();
    let slabs: Vec<SlabRegion> = layout
        .pieces
        .iter()
        .map(|p| slab_region(setup.job, &p.region))
        .collect();
    let mut placements = Vec::new();
    let mut plans = Vec::new();
    let mut scenarios = Vec::new();
    for (index, (outcome, piece)) in outcomes.into_iter().zip(&layout.pieces).enumerate() {
        placements.push(placement_info(
            setup,
            layout,
            index,
            piece,
            &outcome,
            &slabs[index],
        ));
        plans.push(outcome.plan);
        scenarios.push(outcome.scenario);
    }
    Planned {
        placements,
        plans,
        scenarios,
        slabs,
    }
}

fn plan_region(setup: &Setup, layout: &Layout, index: usize, piece: &Piece) -> RegionPlan {
    let t0 = Instant::now();
    let job = setup.job;
    let region = piece.region;
    let at = layout.placement(piece.stop, piece.level);
    // Keep-outs the planner cuts out of the region keep the disc off by themselves;
    // the others stop it short of the edges they lie beyond.
    let cut = slab_region(job, &region).cut;
    let beyond: Vec<Rect> = (0..setup.holes.len())
        .filter(|k| !cut.contains(k))
        .map(|k| setup.holes[k])
        .collect();
    let over = overrun(&region, &setup.wall, &beyond, setup.r);
    let name = format!("{} (placement {index})", setup.file);
    let sc = region_scenario(job, &setup.robot, &at, &region, over, job.side_walls, &name);
    let planned = sc.as_ref().map_err(|e| e.to_string()).and_then(|sc| {
        kinematics::contain::contain_panic(|| {
            planner::solve(&sc.model, &sc.problem).map(planner::Trajectory::into_plan)
        })
        .map_err(|p| format!("internal error while planning: {p}"))?
        .map_err(|e| e.to_string())
    });
    let (plan, error) = match planned {
        Ok(p) => (Some(p), None),
        Err(e) => (None, Some(e)),
    };
    RegionPlan {
        plan,
        error,
        overrun_m: over,
        compute_s: t0.elapsed().as_secs_f64(),
        scenario: sc.ok(),
    }
}

fn placement_info(
    setup: &Setup,
    layout: &Layout,
    index: usize,
    piece: &Piece,
    outcome: &RegionPlan,
    slab: &SlabRegion,
) -> PlacementInfo {
    let placement = layout.placement(piece.stop, piece.level);
    let plan = outcome.plan.as_ref();
    let s = plan.map(|p| p.summary.clone()).unwrap_or_default();
    PlacementInfo {
        index,
        stop: piece.stop,
        level: piece.level,
        placement,
        region: piece.region,
        uv_offset_m: placement.uv_offset(setup.job.kind),
        overrun_m: outcome.overrun_m,
        plan_file: plan.map(|_| plan_file_name(index)),
        error: outcome.error.clone(),
        duration_s: s.duration_s,
        grinding_time_s: s.grinding_time_s,
        grinding_length_m: s.grinding_length_m,
        region_area_m2: slab.area_m2,
        cut_by: slab
            .cut
            .iter()
            .map(|&k| setup.job.keep_outs[k].name.clone())
            .collect(),
        plan_left_out_m2: s.uncovered_area_m2,
        min_s_long: s.min_s_long,
        min_s_lat: s.min_s_lat,
        min_stop_s_long: s.min_stop_s_long,
        min_stop_s_lat: s.min_stop_s_lat,
        compute_s: outcome.compute_s,
    }
}
