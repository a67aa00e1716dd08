//! What the job comes to: the coverage over the whole surface with the left-out areas, the
//! configurations probed, the lower bounds and the times.

use std::time::Instant;

use planner::removal::{RemovalGrid, RemovalTool};

use crate::coverage::Raster;
use crate::leftout::{Context, RegionOutcome};
use crate::reach::{Cell, ReachMap};
use crate::removal::{job_removal, Placed};
use crate::report::{ConfigInfo, CoverageInfo, JobSummary, LeftOut, LowerBounds};

use super::layouts::{Config, Layout};
use super::moves::Moves;
use super::regions::Planned;
use super::Setup;

pub(super) struct Coverage {
    pub raster: Raster,
    pub removal: RemovalGrid,
    pub left_out: Vec<LeftOut>,
    pub info: CoverageInfo,
}

/// The stages' compute times (s), each measured from `started`.
pub(super) struct StageTimes {
    pub started: Instant,
    pub probe_s: f64,
    pub layout_s: f64,
    pub plan_s: f64,
    pub moves_s: f64,
}

/// Coverage over the whole surface and what is left out, and why; the removal map over it.
pub(super) fn cover(
    setup: &Setup,
    layout: &Layout,
    planned: &Planned,
    maps: &[ReachMap],
) -> Coverage {
    let (job, r) = (setup.job, setup.r);
    let keep_out_polygons: Vec<_> = job.keep_outs.iter().map(|k| k.polygon()).collect();
    let mut raster = Raster::new(&setup.wall, &crate::shape::outline(job), &keep_out_polygons);
    for (pl, p) in planned.placements.iter().zip(&planned.plans) {
        if let Some(p) = p {
            raster.add_plan(p, r, pl.uv_offset_m);
        }
    }
    let regions: Vec<RegionOutcome> = planned
        .placements
        .iter()
        .zip(&planned.plans)
        .zip(&planned.slabs)
        .map(|((pl, p), slab)| RegionOutcome {
            region: pl.region,
            shape: slab.shape.as_ref(),
            uv_offset_m: pl.uv_offset_m,
            plan: p.as_ref(),
            error: pl.error.as_deref(),
        })
        .collect();
    let keep_outs: Vec<(String, planner::polygon::Polygon)> = job
        .keep_outs
        .iter()
        .map(|k| (k.name.clone(), k.polygon()))
        .collect();
    let ctx = Context {
        raster: &raster,
        regions: &regions,
        keep_outs: &keep_outs,
        stops: &layout.stops,
        levels: &layout.levels,
        maps,
        kind: job.kind,
        width_m: job.width_m,
        height_m: job.height_m,
        r,
    };
    let left_out = ctx.entries();
    let placed: Vec<Placed> = planned
        .placements
        .iter()
        .zip(&planned.plans)
        .filter_map(|(pl, p)| {
            Some(Placed {
                index: pl.index,
                plan: p.as_ref()?,
                offset: pl.uv_offset_m,
            })
        })
        .collect();
    let tool = RemovalTool {
        r,
        v_ref: setup.v_tmax,
        influence: setup.influence,
    };
    let (removal, removal_summary) = job_removal(&placed, tool, setup.targets, &ctx);
    let info = CoverageInfo {
        cell_m: raster.cell,
        clearable_area_m2: raster.clearable_m2(),
        ground_area_m2: raster.clearable_m2() - raster.missed_m2(),
        left_out_area_m2: raster.missed_m2(),
        coverage_percent: 100.0 * (1.0 - raster.missed_m2() / raster.clearable_m2()),
        removal: removal_summary,
    };
    Coverage {
        raster,
        removal,
        left_out,
        info,
    }
}

/// Every configuration probed, as the report lists it.
pub(super) fn config_infos(configs: &[Config], r: f64) -> Vec<ConfigInfo> {
    configs
        .iter()
        .map(|c| ConfigInfo {
            distance_m: c.distance_m,
            slider_m: c.slider_m,
            centre_rect: c.centre,
            footprint_area_m2: c
                .centre
                .map_or(0.0, |x| (x.width() + 2.0 * r) * (x.height() + 2.0 * r)),
            probes: c.map.cells.len(),
            workable_probes: c.map.cells.iter().filter(|x| **x == Cell::Workable).count(),
        })
        .collect()
}

/// Σ grinding time of the placements' plans (s).
fn grinding_s(planned: &Planned) -> f64 {
    planned.placements.iter().map(|p| p.grinding_time_s).sum()
}

pub(super) fn lower_bounds(
    setup: &Setup,
    configurations: &[ConfigInfo],
    coverage: &CoverageInfo,
    planned: &Planned,
) -> LowerBounds {
    let placements = &planned.placements;
    let largest = configurations
        .iter()
        .map(|c| c.footprint_area_m2)
        .fold(0.0, f64::max);
    let vtmax_only: f64 =
        placements.iter().map(|p| p.grinding_length_m).sum::<f64>() / setup.v_tmax;
    LowerBounds {
        largest_placement_area_m2: largest,
        placements: (coverage.clearable_area_m2 / largest).ceil() as usize,
        placements_used: placements.len(),
        vtmax_only_grinding_s: vtmax_only,
        grinding_time_ratio: grinding_s(planned) / vtmax_only,
    }
}

pub(super) fn summary(
    setup: &Setup,
    planned: &Planned,
    moves: &Moves,
    coverage: &CoverageInfo,
    times: &StageTimes,
) -> JobSummary {
    let plans_s: f64 = planned.placements.iter().map(|p| p.duration_s).sum();
    let base_drive_s: f64 = moves.base_moves.iter().map(|m| m.duration_s).sum();
    let arm_s: f64 = moves.arm_moves.iter().map(|m| m.duration_s).sum();
    let setup_s = moves.positions as f64 * setup.job.base.setup_time_s;
    let total = plans_s + base_drive_s + arm_s + setup_s;
    let elapsed = || times.started.elapsed().as_secs_f64();
    JobSummary {
        total_time_s: total,
        grinding_time_s: grinding_s(planned),
        moving_time_s: base_drive_s + arm_s,
        base_drive_s,
        arm_moves_s: arm_s,
        arm_moves_unplanned: moves.arm_moves.iter().filter(|m| !m.planned).count(),
        setup_time_s: setup_s,
        plans_time_s: plans_s,
        coverage_percent: coverage.coverage_percent,
        cleared_percent: coverage.removal.cleared_percent(),
        over_percent: coverage.removal.over_percent(),
        m2_per_h: coverage.ground_area_m2 / total * 3600.0,
        cleared_m2_per_h: coverage.removal.cleared_m2 / total * 3600.0,
        compute_time_s: elapsed(),
        probe_time_s: times.probe_s,
        layout_time_s: times.layout_s,
        plan_compute_s: times.plan_s,
        moves_time_s: times.moves_s,
        coverage_time_s: elapsed() - times.probe_s - times.layout_s - times.plan_s - times.moves_s,
    }
}
