//! The job pipeline: probe the configurations, lay out levels × stops, plan every region,
//! the stowed pose and base moves, coverage and left-out areas, times.

use std::time::Instant;

use kinematics::{JointVector, KinState};
use planner::Plan;
use planner::{Model, Scenario};
use rayon::prelude::*;

use crate::base::{lateral_margins, margins_along, max_accel_along, max_lateral_accel, trapezoid};
use crate::coverage::Raster;
use crate::file::{err, EndStops, Job, JobError, SurfaceKind};
use crate::geometry::{overrun, Rect};
use crate::layout::{ceiling_rows, choose_levels, choose_stops, Level, Stop};
use crate::leftout::{Context, RegionOutcome};
use crate::reach::{Cell, ReachMap, Sweep};
use crate::report::*;
use crate::scenario_gen::{region_scenario, scenario, Placement};
use crate::shape::{slab_region, SlabRegion, MIN_REGION_M2};

pub const METHOD: &str = "levels: greedy interval cover of the wall height by the probed configurations' workable v-ranges; stops: fewest equal-width stops covering the width with the levels' common workable u-range, slack spread evenly; distance: the candidate covering most, then fastest by estimate";

/// The ceiling probe grid in the scenario's ceiling frame above S (u towards the rear: the
/// arm reaches forward, to negative u), generous around what V1 reaches.
pub const CEILING_PROBE_U_M: [f64; 2] = [-1.8, 0.4];
pub const CEILING_PROBE_V_M: [f64; 2] = [-1.0, 1.0];
/// The floor probe grid in the scenario's ground frame (S's x and y): ahead of the base's
/// front face, generous around what V1 reaches.
pub const FLOOR_PROBE_U_M: [f64; 2] = [0.4, 1.6];
pub const FLOOR_PROBE_V_M: [f64; 2] = [-1.0, 1.0];

/// The job's report with what it was made of (plans in placement order, the raster, the
/// probe maps by configuration).
pub struct JobOutcome {
    pub report: JobReport,
    pub plans: Vec<Option<Plan>>,
    /// The arm moves' plans, as `report.arm_moves` (none where a move could not be planned).
    pub arm_plans: Vec<Option<Plan>>,
    pub raster: Raster,
    pub maps: Vec<ReachMap>,
}

struct Config {
    distance_m: f64,
    slider_m: Option<f64>,
    map: ReachMap,
    centre: Option<Rect>,
}

struct Layout {
    distance_m: f64,
    levels: Vec<Level>,
    stops: Vec<Stop>,
    /// (stop, level, region) in execution order.
    pieces: Vec<(usize, usize, Rect)>,
}

/// One region's outcome: the plan or the planner's error, the overruns, the compute time (s).
/// The scenario is kept for the arm moves (their retracts from its plan's ends).
type Planned = (
    Option<Plan>,
    Option<String>,
    [f64; 4],
    f64,
    Option<Scenario>,
);

impl Layout {
    /// Where the base stands and the slider is set for `stop` × `level`.
    fn placement(&self, stop: usize, level: usize) -> Placement {
        Placement {
            distance_m: self.distance_m,
            lateral_m: self.stops[stop].lateral_m,
            base_v_m: self.levels[level].base_v_m,
            slider_m: self.levels[level].slider_m,
        }
    }

    /// The base positions in execution order, each with the index of the first piece
    /// planned there (levels at one wall stop share a position).
    fn positions(&self) -> Vec<([f64; 2], usize)> {
        let mut out: Vec<([f64; 2], usize)> = Vec::new();
        for (k, &(stop, level, _)) in self.pieces.iter().enumerate() {
            let at = self.placement(stop, level);
            let p = [at.lateral_m, at.base_v_m];
            if out.last().is_none_or(|l| l.0 != p) {
                out.push((p, k));
            }
        }
        out
    }
}

fn job_err(job: &Job, e: planner::ScenarioError) -> JobError {
    err(&job.path.display().to_string(), &e.field, e.reason)
}

/// Plans the whole job.
pub fn plan_job(job: &Job) -> Result<JobOutcome, JobError> {
    let started = Instant::now();
    let file = job.path.display().to_string();
    // One scenario checks the robot, tool, process and limits fields once.
    let wall = job.wall();
    let probe_region = match job.kind {
        SurfaceKind::Wall => Rect::new([-0.2, 0.2], [0.2, job.height_m.min(0.6)]),
        SurfaceKind::Ceiling => Rect::new([-1.0, -0.6], [-0.2, 0.2]),
        SurfaceKind::Floor => Rect::new([0.6, 1.0], [-0.2, 0.2]),
    };
    let at0 = |d: f64, h: Option<f64>| Placement {
        distance_m: d,
        lateral_m: 0.0,
        base_v_m: 0.0,
        slider_m: h,
    };
    // The robot's files are read once per job; every placement shares them.
    let robot = Model::load(&job.robot).map_err(|e| err(&file, "robot", e.to_string()))?;
    let sc0 = scenario(
        job,
        &robot,
        &at0(job.distance_candidates_m[0], None),
        &probe_region,
        [0.0; 4],
        false,
        &file,
    )
    .map_err(|e| job_err(job, e))?;
    // With the job's disc mounted: the placements' models differ from it in the slider only.
    let robot = sc0.model.as_ref().clone();
    let has_slider = sc0.model.robot.first_prismatic().is_some();
    let sliders: Vec<Option<f64>> = match (&job.slider_candidates_m, has_slider) {
        (Some(s), true) => s.iter().map(|&h| Some(h)).collect(),
        (None, true) => {
            return Err(err(
                &file,
                "candidates.slider_m",
                "is required for a robot with a slider",
            ))
        }
        (Some(_), false) => {
            return Err(err(
                &file,
                "candidates.slider_m",
                "this robot has no slider",
            ))
        }
        (None, false) => vec![None],
    };
    let r = sc0.problem.tool.disc_diameter_m / 2.0;
    let v_tmax = sc0.problem.limits.tool_speed_m_s;

    // Probe every configuration.
    let mut configs = Vec::new();
    for &d in &job.distance_candidates_m {
        for &h in &sliders {
            let sc = scenario(
                job,
                &robot,
                &at0(d, h),
                &probe_region,
                [0.0; 4],
                false,
                &file,
            )
            .map_err(|e| job_err(job, e))?;
            let map = match job.kind {
                SurfaceKind::Wall => ReachMap::probe(&sc, r, job.height_m - r),
                SurfaceKind::Ceiling => ReachMap::probe_grid(
                    &sc,
                    CEILING_PROBE_U_M,
                    CEILING_PROBE_V_M,
                    Sweep::ColumnsFromV0,
                ),
                SurfaceKind::Floor => ReachMap::probe_grid(
                    &sc,
                    FLOOR_PROBE_U_M,
                    FLOOR_PROBE_V_M,
                    Sweep::ColumnsFromV0,
                ),
            };
            let centre = map.centre_rect();
            configs.push(Config {
                distance_m: d,
                slider_m: h,
                map,
                centre,
            });
        }
    }
    let probe_s = started.elapsed().as_secs_f64();
    let holes: Vec<Rect> = job.keep_outs.iter().map(|k| k.rect).collect();
    let layouts: Vec<Layout> = match job.kind {
        SurfaceKind::Wall => job
            .distance_candidates_m
            .iter()
            .map(|&d| lay_out(job, &configs, d, r, &holes))
            .collect(),
        SurfaceKind::Ceiling => (0..configs.len())
            .map(|k| lay_out_ceiling(job, &configs, k, r, &holes, false))
            .collect(),
        // Far stops first: the base backs away from what it has ground.
        SurfaceKind::Floor => (0..configs.len())
            .map(|k| lay_out_ceiling(job, &configs, k, r, &holes, true))
            .collect(),
    };
    let scores: Vec<f64> = layouts.iter().map(|l| score(job, l, v_tmax, r)).collect();
    let layout = layouts
        .into_iter()
        .zip(scores)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(l, _)| l)
        .filter(|l| !l.pieces.is_empty())
        .ok_or_else(|| {
            err(
                &file,
                "candidates",
                "no configuration has a workable region on this wall",
            )
        })?;

    let layout_s = started.elapsed().as_secs_f64() - probe_s;

    // Plan every region, in parallel (each is its own scenario; results keep their order).
    let planned: Vec<Planned> = layout
        .pieces
        .par_iter()
        .enumerate()
        .map(|(index, &(stop, level, region))| {
            let t0 = Instant::now();
            let at = layout.placement(stop, level);
            // Keep-outs the planner cuts out of the region keep the disc off by themselves;
            // the others stop it short of the edges they lie beyond.
            let cut = slab_region(job, &region).cut;
            let beyond: Vec<Rect> = (0..holes.len())
                .filter(|k| !cut.contains(k))
                .map(|k| holes[k])
                .collect();
            let over = overrun(&region, &wall, &beyond, r);
            let name = format!("{file} (placement {index})");
            let sc = region_scenario(job, &robot, &at, &region, over, job.side_walls, &name);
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
            (plan, error, over, t0.elapsed().as_secs_f64(), sc.ok())
        })
        .collect();
    // Each slab's region in the job's coordinates (the planner's own is in the plan's).
    let slabs: Vec<SlabRegion> = layout
        .pieces
        .iter()
        .map(|p| slab_region(job, &p.2))
        .collect();
    let mut placements = Vec::new();
    let mut plans = Vec::new();
    let mut placement_scenarios = Vec::new();
    for (index, ((plan, error, over, compute_s, sc), &(stop, level, region))) in
        planned.into_iter().zip(&layout.pieces).enumerate()
    {
        let mut info = placement_info(
            index,
            stop,
            level,
            layout.placement(stop, level),
            job.kind,
            region,
            over,
            plan.as_ref(),
            error,
        );
        info.compute_s = compute_s;
        let slab = &slabs[index];
        info.region_area_m2 = slab.area_m2;
        info.cut_by = slab
            .cut
            .iter()
            .map(|&k| job.keep_outs[k].name.clone())
            .collect();
        placements.push(info);
        plans.push(plan);
        placement_scenarios.push(sc);
    }

    let plan_s = started.elapsed().as_secs_f64() - probe_s - layout_s;
    // One scenario per base position (the slider free: the arm moves between levels), the
    // stowed pose clear at all of them, the base drives and the arm moves.
    let positions = layout.positions();
    let move_scenarios = positions
        .iter()
        .enumerate()
        .map(|(i, &(_, k))| {
            let (stop, level, region) = layout.pieces[k];
            let at = Placement {
                slider_m: None,
                ..layout.placement(stop, level)
            };
            let name = format!("{file} (arm moves at base position {i})");
            scenario(job, &robot, &at, &region, [0.0; 4], job.side_walls, &name)
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| job_err(job, e))?;
    let position_of: Vec<usize> = (0..layout.pieces.len())
        .map(|k| positions.iter().rposition(|p| p.1 <= k).unwrap_or(0))
        .collect();
    let stow = crate::arm::stowed_pose(&move_scenarios).ok_or_else(|| {
        err(
            &file,
            "robot",
            "no stowed pose is collision-free with the clearance kept at every base position",
        )
    })?;
    let sc_base = &move_scenarios[0];
    let stow_info = stow_info(job, sc_base, &stow);
    let base_moves = base_moves(job, sc_base, &stow.q, &layout);
    let specs = crate::arm::move_specs(&position_of, &plans, &stow.q);
    let (arm_moves, arm_plans) =
        crate::arm::plan_moves(&move_scenarios, &placement_scenarios, &specs, &stow.q);
    let moves_s = started.elapsed().as_secs_f64() - probe_s - layout_s - plan_s;

    // Coverage over the whole wall.
    let keep_out_polygons: Vec<_> = job.keep_outs.iter().map(|k| k.polygon()).collect();
    let mut raster = Raster::new(&wall, &crate::shape::outline(job), &keep_out_polygons);
    for (pl, p) in placements.iter().zip(&plans) {
        if let Some(p) = p {
            raster.add_plan(p, r, pl.uv_offset_m);
        }
    }
    let regions: Vec<RegionOutcome> = placements
        .iter()
        .zip(&plans)
        .zip(&slabs)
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
    let maps: Vec<ReachMap> = configs.iter().map(|c| c.map.clone()).collect();
    let left_out = Context {
        raster: &raster,
        regions: &regions,
        keep_outs: &keep_outs,
        stops: &layout.stops,
        levels: &layout.levels,
        maps: &maps,
        kind: job.kind,
        width_m: job.width_m,
        height_m: job.height_m,
        r,
    }
    .entries();
    let coverage = CoverageInfo {
        cell_m: raster.cell,
        clearable_area_m2: raster.clearable_m2(),
        ground_area_m2: raster.clearable_m2() - raster.missed_m2(),
        left_out_area_m2: raster.missed_m2(),
        coverage_percent: 100.0 * (1.0 - raster.missed_m2() / raster.clearable_m2()),
    };

    let configurations: Vec<ConfigInfo> = configs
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
        .collect();
    let largest = configurations
        .iter()
        .map(|c| c.footprint_area_m2)
        .fold(0.0, f64::max);
    let grinding_s: f64 = placements.iter().map(|p| p.grinding_time_s).sum();
    let vtmax_only: f64 = placements.iter().map(|p| p.grinding_length_m).sum::<f64>() / v_tmax;
    let lower_bounds = LowerBounds {
        largest_placement_area_m2: largest,
        placements: (coverage.clearable_area_m2 / largest).ceil() as usize,
        placements_used: placements.len(),
        vtmax_only_grinding_s: vtmax_only,
        grinding_time_ratio: grinding_s / vtmax_only,
    };
    let plans_s: f64 = placements.iter().map(|p| p.duration_s).sum();
    let base_drive_s: f64 = base_moves.iter().map(|m| m.duration_s).sum();
    let arm_s: f64 = arm_moves.iter().map(|m| m.duration_s).sum();
    let setup_s = positions.len() as f64 * job.base.setup_time_s;
    let total = plans_s + base_drive_s + arm_s + setup_s;
    let summary = JobSummary {
        total_time_s: total,
        grinding_time_s: grinding_s,
        moving_time_s: base_drive_s + arm_s,
        base_drive_s,
        arm_moves_s: arm_s,
        arm_moves_unplanned: arm_moves.iter().filter(|m| !m.planned).count(),
        setup_time_s: setup_s,
        plans_time_s: plans_s,
        coverage_percent: coverage.coverage_percent,
        m2_per_h: coverage.ground_area_m2 / total * 3600.0,
        compute_time_s: started.elapsed().as_secs_f64(),
        probe_time_s: probe_s,
        layout_time_s: layout_s,
        plan_compute_s: plan_s,
        moves_time_s: moves_s,
        coverage_time_s: started.elapsed().as_secs_f64() - probe_s - layout_s - plan_s - moves_s,
    };
    let report = JobReport {
        format: JOB_FORMAT,
        version: JOB_VERSION,
        job: file,
        robot: job.robot.display().to_string(),
        surface: job.kind,
        wall,
        outline_m: job.outline_m.clone(),
        keep_outs: job.keep_outs.clone(),
        base_limits: job.base,
        method: METHOD,
        configurations,
        distance_m: layout.distance_m,
        levels: layout.levels.clone(),
        stops: layout.stops.clone(),
        placements,
        stow: stow_info,
        base_moves,
        arm_moves,
        coverage,
        left_out,
        lower_bounds,
        summary,
    };
    Ok(JobOutcome {
        report,
        plans,
        arm_plans,
        raster,
        maps,
    })
}

/// Levels × stops at distance `d` and the regions to plan, stop by stop (levels snaking up
/// and down so the slider moves least), keep-outs cut out.
fn lay_out(job: &Job, configs: &[Config], d: f64, r: f64, holes: &[Rect]) -> Layout {
    let candidates: Vec<_> = configs
        .iter()
        .enumerate()
        .filter(|(_, c)| c.distance_m == d)
        .filter_map(|(k, c)| c.centre.map(|x| (k, c.slider_m, x)))
        .collect();
    let levels = choose_levels(&candidates, job.height_m, r);
    let common = levels
        .iter()
        .fold([f64::NEG_INFINITY, f64::INFINITY], |a, l| {
            [a[0].max(l.centre.u[0]), a[1].min(l.centre.u[1])]
        });
    let stops = if levels.is_empty() {
        Vec::new()
    } else {
        let snaps: Vec<f64> = holes.iter().flat_map(|h| h.u).collect();
        // Pushed end stops help V1 on the room wall (83.1 % instead of 81.6 %) but not V2,
        // whose plans fail at the far reach the probes call workable (18 % instead of 45 %).
        let push = job.end_stops == EndStops::Pushed;
        choose_stops(job.width_m, common, job.lateral_range_m, r, &snaps, push)
    };
    let pieces = pieces(job, &stops, &levels);
    Layout {
        distance_m: d,
        levels,
        stops,
        pieces,
    }
}

/// A ceiling from configuration `k`: rows of stops along v × stops along u (its workable
/// rectangle relative to S), every stop at the configuration's slider height; the rows
/// snake (up the v rows at one u, down at the next). A floor (`far_first`) is laid out the
/// same way with the stops along u in reverse: the base starts at the far end and backs
/// away, so it stands and drives only on floor still to be ground (its footprint lies behind
/// the region it works, which the next stops grind).
fn lay_out_ceiling(
    job: &Job,
    configs: &[Config],
    k: usize,
    r: f64,
    holes: &[Rect],
    far_first: bool,
) -> Layout {
    let c = &configs[k];
    let (levels, stops) = match c.centre {
        Some(centre) => {
            let snaps_v: Vec<f64> = holes.iter().flat_map(|h| h.v).collect();
            let snaps_u: Vec<f64> = holes.iter().flat_map(|h| h.u).collect();
            (
                ceiling_rows(
                    job.height_m,
                    k,
                    c.slider_m,
                    centre,
                    job.base_v_range_m,
                    r,
                    &snaps_v,
                    job.end_stops == EndStops::Pushed,
                ),
                choose_stops(
                    job.width_m,
                    centre.u,
                    job.lateral_range_m,
                    r,
                    &snaps_u,
                    job.end_stops == EndStops::Pushed,
                ),
            )
        }
        None => (Vec::new(), Vec::new()),
    };
    let mut stops = stops;
    if far_first {
        stops.reverse();
    }
    let pieces = pieces(job, &stops, &levels);
    Layout {
        distance_m: c.distance_m,
        levels,
        stops,
        pieces,
    }
}

/// Every stop × level slab with something to grind (the keep-outs and the outline are cut
/// out by the planner, [`crate::shape`]), stop by stop, the levels snaking.
fn pieces(job: &Job, stops: &[Stop], levels: &[Level]) -> Vec<(usize, usize, Rect)> {
    let mut pieces = Vec::new();
    for (s, stop) in stops.iter().enumerate() {
        let order: Vec<usize> = if s % 2 == 0 {
            (0..levels.len()).collect()
        } else {
            (0..levels.len()).rev().collect()
        };
        for l in order {
            let slab = Rect::new(stop.slab_u, levels[l].slab_v);
            if slab.width() >= crate::geometry::MIN_PIECE_M
                && slab.height() >= crate::geometry::MIN_PIECE_M
                && slab_region(job, &slab).area_m2 >= MIN_REGION_M2
            {
                pieces.push((s, l, slab));
            }
        }
    }
    pieces
}

/// Higher is better: planned area first (to 0.01 m²), then the estimated job time.
fn score(job: &Job, l: &Layout, v_tmax: f64, r: f64) -> f64 {
    let area: f64 = l
        .pieces
        .iter()
        .map(|p| slab_region(job, &p.2).area_m2)
        .sum();
    let grinding = area / (v_tmax * 2.0 * r);
    let moves = l.positions().len() as f64 * job.base.setup_time_s
        + (job.width_m / job.base.drive_speed_m_s);
    (area * 100.0).round() * 1e6 - (grinding + moves)
}

#[allow(clippy::too_many_arguments)]
fn placement_info(
    index: usize,
    stop: usize,
    level: usize,
    placement: Placement,
    kind: SurfaceKind,
    region: Rect,
    overrun_m: [f64; 4],
    plan: Option<&Plan>,
    error: Option<String>,
) -> PlacementInfo {
    let s = plan.map(|p| p.summary.clone()).unwrap_or_default();
    PlacementInfo {
        index,
        stop,
        level,
        placement,
        region,
        uv_offset_m: placement.uv_offset(kind),
        overrun_m,
        plan_file: plan.map(|_| plan_file_name(index)),
        error,
        duration_s: s.duration_s,
        grinding_time_s: s.grinding_time_s,
        grinding_length_m: s.grinding_length_m,
        region_area_m2: region.area(),
        cut_by: Vec::new(),
        plan_left_out_m2: s.uncovered_area_m2,
        min_s_long: s.min_s_long,
        min_s_lat: s.min_s_lat,
        min_stop_s_long: s.min_stop_s_long,
        min_stop_s_lat: s.min_stop_s_lat,
        compute_s: 0.0,
    }
}

/// Where placement `index`'s plan is written, relative to job.json.
pub fn plan_file_name(index: usize) -> String {
    format!("placement-{index:02}.json")
}

fn stow_info(job: &Job, sc: &Scenario, stow: &crate::arm::Stow) -> StowInfo {
    let robot = &sc.model.description.robot;
    let mut ws = KinState::new(robot);
    let q = stow.q;
    let lambda = sc.problem.limits.critical_percent;
    let zmp_limit = max_lateral_accel(sc, robot, &mut ws, &q, 20.0, lambda);
    let drive = job.base.drive_accel_m_s2.min(zmp_limit);
    let dm = lateral_margins(sc, robot, &mut ws, &q, drive);
    let em = lateral_margins(sc, robot, &mut ws, &q, job.base.estop_decel_m_s2);
    StowInfo {
        q: q.as_slice()[..robot.dof()].to_vec(),
        method: crate::arm::STOW_METHOD,
        candidates_checked: stow.evaluated,
        start_static_margin: stow.start_margin,
        static_s_long: stow.margins.s_long,
        static_s_lat: stow.margins.s_lat,
        zmp_accel_limit_m_s2: zmp_limit,
        drive_accel_m_s2: drive,
        drive_s_long: dm.s_long,
        drive_s_lat: dm.s_lat,
        estop_decel_m_s2: job.base.estop_decel_m_s2,
        estop_s_long: em.s_long,
        estop_s_lat: em.s_lat,
        estop_ok: em.min() >= lambda,
    }
}

/// The base's drive direction in S's ground plane for a move of `d` in surface coordinates:
/// a wall's u runs along −y_S; a ceiling's u along −x_S, its v along y_S.
fn drive_direction(kind: SurfaceKind, d: [f64; 2]) -> [f64; 2] {
    let n = d[0].hypot(d[1]).max(1e-12);
    match kind {
        SurfaceKind::Wall => [0.0, -d[0] / n],
        SurfaceKind::Ceiling => [-d[0] / n, d[1] / n],
        SurfaceKind::Floor => [d[0] / n, d[1] / n],
    }
}

/// Straight drives between consecutive base positions, the arm stowed: each one's
/// acceleration the smaller of the base's limit and what keeps the ZMP inside the critical
/// lines along that direction; the e-stop checked along it.
fn base_moves(job: &Job, sc: &Scenario, stow: &JointVector, layout: &Layout) -> Vec<BaseMove> {
    let robot = &sc.model.description.robot;
    let mut ws = KinState::new(robot);
    let lambda = sc.problem.limits.critical_percent;
    layout
        .positions()
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0].0, w[1].0);
            let d = [b[0] - a[0], b[1] - a[1]];
            let dir = drive_direction(job.kind, d);
            let dist = d[0].hypot(d[1]);
            let limit = max_accel_along(sc, robot, &mut ws, stow, dir, 20.0, lambda);
            let accel = job.base.drive_accel_m_s2.min(limit);
            let (t, peak) = trapezoid(dist, job.base.drive_speed_m_s, accel);
            let dm = margins_along(sc, robot, &mut ws, stow, dir, accel);
            let em = margins_along(sc, robot, &mut ws, stow, dir, job.base.estop_decel_m_s2);
            BaseMove {
                after_placement: w[1].1 - 1,
                from_m: a,
                to_m: b,
                distance_m: dist,
                direction_s: dir,
                zmp_accel_limit_m_s2: limit,
                accel_m_s2: accel,
                peak_speed_m_s: peak,
                duration_s: t,
                drive_s_long: dm.s_long,
                drive_s_lat: dm.s_lat,
                estop_s_long: em.s_long,
                estop_s_lat: em.s_lat,
                estop_ok: em.min() >= lambda,
            }
        })
        .collect()
}
