//! The job pipeline: probe the configurations, lay out levels × stops, plan every region,
//! the stowed pose and base moves, coverage and left-out areas, times. Each stage is its
//! own module; this one holds what they share and runs them in turn.

mod layouts;
mod moves;
mod regions;
mod totals;

use std::time::Instant;

use planner::removal::RemovalGrid;
use planner::{Model, Plan};

use crate::coverage::Raster;
use crate::file::{err, Job, JobError, SurfaceKind};
use crate::geometry::Rect;
use crate::reach::{ReachMap, Sweep};
use crate::report::{JobReport, JOB_FORMAT, JOB_VERSION};
use crate::scenario_gen::{scenario, Placement};

use layouts::{choose_layout, Config};
use totals::StageTimes;

pub(crate) const METHOD: &str = "levels: greedy interval cover of the wall height by the probed configurations' workable v-ranges; stops: fewest equal-width stops covering the width with the levels' common workable u-range, slack spread evenly; distance: the candidate covering most, then fastest by estimate";

/// The ceiling probe grid in the scenario's ceiling frame above S (u towards the rear: the
/// arm reaches forward, to negative u), generous around what V1 reaches.
pub(crate) const CEILING_PROBE_U_M: [f64; 2] = [-1.8, 0.4];
pub(crate) const CEILING_PROBE_V_M: [f64; 2] = [-1.0, 1.0];
/// The floor probe grid in the scenario's ground frame (S's x and y): ahead of the base's
/// front face, generous around what V1 reaches.
pub(crate) const FLOOR_PROBE_U_M: [f64; 2] = [0.4, 1.6];
pub(crate) const FLOOR_PROBE_V_M: [f64; 2] = [-1.0, 1.0];

/// The job's report with what it was made of (plans in placement order, the raster, the
/// probe maps by configuration).
pub struct JobOutcome {
    /// The report (`job.json`).
    pub report: JobReport,
    /// Each placement's plan, in placement order (None where the planner returned none).
    pub plans: Vec<Option<Plan>>,
    /// The arm moves' plans, as `report.arm_moves` (none where a move could not be planned).
    pub arm_plans: Vec<Option<Plan>>,
    /// The coverage raster.
    pub raster: Raster,
    /// The removal map, cell (i, j) the raster's (i, j); its figures are
    /// `report.coverage.removal`.
    pub removal: RemovalGrid,
    /// Each probed configuration's probe grid.
    pub maps: Vec<ReachMap>,
}

/// What every stage of a job shares: the job, the robot with the job's disc mounted (read
/// once per job; the placements' models differ from it in the slider only) and what
/// follows from them.
struct Setup<'a> {
    job: &'a Job,
    /// The job file's name, for errors.
    file: String,
    robot: Model,
    /// The slider heights to probe (`[None]` for a robot without a slider).
    sliders: Vec<Option<f64>>,
    /// The disc's radius (m).
    r: f64,
    /// The tool speed limit (m/s).
    v_tmax: f64,
    /// How the disc removes (the removal map's influence function).
    influence: plan_format::removal::Influence,
    /// The removal the job aims at (`process.removal_min` / `removal_max`).
    targets: planner::RemovalTargets,
    wall: Rect,
    /// The keep-outs' bounding boxes.
    holes: Vec<Rect>,
}

impl Setup<'_> {
    /// The robot's files read once, and one scenario that checks the robot, tool, process
    /// and limits fields once.
    fn new(job: &Job) -> Result<Setup<'_>, JobError> {
        let file = job.path.display().to_string();
        let wall = job.wall();
        let robot = Model::load(&job.robot).map_err(|e| err(&file, "robot", e.to_string()))?;
        let sc0 = scenario(
            job,
            &robot,
            &at_origin(job.distance_candidates_m[0], None),
            &probe_region(job),
            [0.0; 4],
            false,
            &file,
        )
        .map_err(|e| job_err(job, e))?;
        let robot = sc0.model.as_ref().clone();
        let has_slider = sc0.model.robot.first_prismatic().is_some();
        let sliders = slider_candidates(job, has_slider, &file)?;
        Ok(Setup {
            job,
            file,
            robot,
            sliders,
            r: sc0.problem.tool.disc_diameter_m / 2.0,
            v_tmax: sc0.problem.limits.tool_speed_m_s,
            influence: sc0.problem.tool.influence,
            targets: sc0.problem.removal,
            wall,
            holes: job.keep_outs.iter().map(|k| k.rect).collect(),
        })
    }
}

fn job_err(job: &Job, e: planner::ScenarioError) -> JobError {
    err(&job.path.display().to_string(), &e.field, e.reason)
}

/// The small region the probe scenarios carry (the probes themselves cover the grid).
fn probe_region(job: &Job) -> Rect {
    match job.kind {
        SurfaceKind::Wall => Rect::new([-0.2, 0.2], [0.2, job.height_m.min(0.6)]),
        SurfaceKind::Ceiling => Rect::new([-1.0, -0.6], [-0.2, 0.2]),
        SurfaceKind::Floor => Rect::new([0.6, 1.0], [-0.2, 0.2]),
    }
}

/// The base at distance `d` on the surface's origin line, the slider at `h`.
fn at_origin(d: f64, h: Option<f64>) -> Placement {
    Placement {
        distance_m: d,
        lateral_m: 0.0,
        base_v_m: 0.0,
        slider_m: h,
    }
}

/// The slider heights to probe: the job's candidates for a robot with a slider, none for
/// one without.
fn slider_candidates(
    job: &Job,
    has_slider: bool,
    file: &str,
) -> Result<Vec<Option<f64>>, JobError> {
    match (&job.slider_candidates_m, has_slider) {
        (Some(s), true) => Ok(s.iter().map(|&h| Some(h)).collect()),
        (None, true) => Err(err(
            file,
            "candidates.slider_m",
            "is required for a robot with a slider",
        )),
        (Some(_), false) => Err(err(file, "candidates.slider_m", "this robot has no slider")),
        (None, false) => Ok(vec![None]),
    }
}

/// Every configuration (distance × slider height) probed for what it reaches.
fn probe_configurations(setup: &Setup) -> Result<Vec<Config>, JobError> {
    let job = setup.job;
    let mut configs = Vec::new();
    for &d in &job.distance_candidates_m {
        for &h in &setup.sliders {
            let sc = scenario(
                job,
                &setup.robot,
                &at_origin(d, h),
                &probe_region(job),
                [0.0; 4],
                false,
                &setup.file,
            )
            .map_err(|e| job_err(job, e))?;
            let map = probe_map(job, &sc, setup.r);
            let centre = map.centre_rect();
            configs.push(Config {
                distance_m: d,
                slider_m: h,
                map,
                centre,
            });
        }
    }
    Ok(configs)
}

/// What one configuration's scenario reaches: a wall's column from the floor up, a
/// ceiling's or floor's grid.
fn probe_map(job: &Job, sc: &planner::Scenario, r: f64) -> ReachMap {
    match job.kind {
        SurfaceKind::Wall => ReachMap::probe(sc, r, job.height_m - r),
        SurfaceKind::Ceiling => ReachMap::probe_grid(
            sc,
            CEILING_PROBE_U_M,
            CEILING_PROBE_V_M,
            Sweep::ColumnsFromV0,
        ),
        SurfaceKind::Floor => {
            ReachMap::probe_grid(sc, FLOOR_PROBE_U_M, FLOOR_PROBE_V_M, Sweep::ColumnsFromV0)
        }
    }
}

/// Plans the whole job.
pub fn plan_job(job: &Job) -> Result<JobOutcome, JobError> {
    let started = Instant::now();
    let setup = Setup::new(job)?;
    let configs = probe_configurations(&setup)?;
    let probe_s = started.elapsed().as_secs_f64();
    let layout = choose_layout(&setup, &configs)?;
    let layout_s = started.elapsed().as_secs_f64() - probe_s;
    let planned = regions::plan_regions(&setup, &layout);
    let plan_s = started.elapsed().as_secs_f64() - probe_s - layout_s;
    let moves = moves::plan_moves(&setup, &layout, &planned)?;
    let moves_s = started.elapsed().as_secs_f64() - probe_s - layout_s - plan_s;
    let maps: Vec<ReachMap> = configs.iter().map(|c| c.map.clone()).collect();
    let coverage = totals::cover(&setup, &layout, &planned, &maps);
    let configurations = totals::config_infos(&configs, setup.r);
    let lower_bounds = totals::lower_bounds(&setup, &configurations, &coverage.info, &planned);
    let times = StageTimes {
        started,
        probe_s,
        layout_s,
        plan_s,
        moves_s,
    };
    let summary = totals::summary(&setup, &planned, &moves, &coverage.info, &times);
    let report = JobReport {
        format: JOB_FORMAT,
        version: JOB_VERSION,
        job: setup.file,
        robot: job.robot.display().to_string(),
        surface: job.kind,
        wall: setup.wall,
        outline_m: job.outline_m.clone(),
        keep_outs: job.keep_outs.clone(),
        base_limits: job.base,
        method: METHOD,
        configurations,
        distance_m: layout.distance_m,
        levels: layout.levels,
        stops: layout.stops,
        placements: planned.placements,
        stow: moves.stow,
        base_moves: moves.base_moves,
        arm_moves: moves.arm_moves,
        coverage: coverage.info,
        left_out: coverage.left_out,
        lower_bounds,
        summary,
    };
    Ok(JobOutcome {
        report,
        plans: planned.plans,
        arm_plans: moves.arm_plans,
        raster: coverage.raster,
        removal: coverage.removal,
        maps,
    })
}
