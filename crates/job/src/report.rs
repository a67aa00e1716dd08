//! The job's result as written to `job.json` (docs/job-format.md).

use serde::Serialize;

use crate::file::{BaseLimits, KeepOut, SurfaceKind};
use crate::geometry::Rect;
use crate::layout::{Level, Stop};
use crate::scenario_gen::Placement;

pub(crate) const JOB_FORMAT: &str = "zmpath-job";
pub(crate) const JOB_VERSION: u32 = 3;

/// A planned job (`job.json`).
#[derive(Debug, Clone, Serialize)]
pub struct JobReport {
    /// Always `"zmpath-job"`.
    pub format: &'static str,
    /// The format version (3).
    pub version: u32,
    /// The job file.
    pub job: String,
    /// The robot sidecar, resolved.
    pub robot: String,
    /// Which kind of surface.
    pub surface: SurfaceKind,
    /// The surface's rectangle in its coordinates (the name is the first version's).
    pub wall: Rect,
    /// The clearable outline within `wall`, if not all of it.
    pub outline_m: Option<Vec<[f64; 2]>>,
    /// The keep-outs, with their bounding boxes.
    pub keep_outs: Vec<KeepOut>,
    /// The job's base limits.
    pub base_limits: BaseLimits,
    /// The layout method, in words.
    pub method: &'static str,
    /// Every configuration probed, with its workable disc-centre rectangle.
    pub configurations: Vec<ConfigInfo>,
    /// The distance from the surface chosen (m).
    pub distance_m: f64,
    /// The levels (slider heights; a ceiling or floor: rows of stops) chosen.
    pub levels: Vec<Level>,
    /// The base stops chosen.
    pub stops: Vec<Stop>,
    /// In execution order.
    pub placements: Vec<PlacementInfo>,
    /// The stowed pose the base drives in.
    pub stow: StowInfo,
    /// One per change of base position.
    pub base_moves: Vec<BaseMove>,
    /// The arm moves between plans, in execution order.
    pub arm_moves: Vec<ArmMove>,
    /// The coverage raster's totals.
    pub coverage: CoverageInfo,
    /// Every piece left out, by reason and zone.
    pub left_out: Vec<LeftOut>,
    /// Lower bounds on the placements and the grinding time.
    pub lower_bounds: LowerBounds,
    /// The job's totals.
    pub summary: JobSummary,
}

/// One probed configuration (distance, slider height).
#[derive(Debug, Clone, Serialize)]
pub struct ConfigInfo {
    /// Distance from the surface (m).
    pub distance_m: f64,
    /// Slider height (m); None for a robot without a slider.
    pub slider_m: Option<f64>,
    /// Disc-centre rectangle, u relative to the robot's centre line; null if nothing is workable.
    pub centre_rect: Option<Rect>,
    /// Its footprint rectangle's area (the centre rectangle grown by the disc radius), m².
    pub footprint_area_m2: f64,
    /// Probes on the grid.
    pub probes: usize,
    /// Probes that are workable.
    pub workable_probes: usize,
}

/// One placement: a base stop and level, and its region's plan.
#[derive(Debug, Clone, Serialize)]
pub struct PlacementInfo {
    /// Its index, in execution order.
    pub index: usize,
    /// Index into the report's `stops`.
    pub stop: usize,
    /// Index into the report's `levels`.
    pub level: usize,
    /// Where the base stands and the slider height.
    pub placement: Placement,
    /// The region the placement plans, in the job's surface coordinates.
    pub region: Rect,
    /// Added to the plan's surface coordinates gives the job's (0 on a wall).
    pub uv_offset_m: [f64; 2],
    /// [left, right, bottom, top] (m).
    pub overrun_m: [f64; 4],
    /// Relative to job.json; null when the planner returned no plan.
    pub plan_file: Option<String>,
    /// Why the planner returned no plan, if it did not.
    pub error: Option<String>,
    /// The plan's duration (s).
    pub duration_s: f64,
    /// Its grinding time (s).
    pub grinding_time_s: f64,
    /// Its grinding length (m).
    pub grinding_length_m: f64,
    /// The region's area: the slab within the outline, less the keep-outs cutting it.
    pub region_area_m2: f64,
    /// The keep-outs cut out of this region (by name).
    pub cut_by: Vec<String>,
    /// The area the plan leaves out (m²).
    pub plan_left_out_m2: f64,
    /// The plan's smallest longitudinal margin (%).
    pub min_s_long: f64,
    /// The plan's smallest lateral margin (%).
    pub min_s_lat: f64,
    /// The plan's smallest longitudinal stop margin (%).
    pub min_stop_s_long: f64,
    /// The plan's smallest lateral stop margin (%).
    pub min_stop_s_lat: f64,
    /// Wall-clock time planning this region (the regions are planned in parallel).
    pub compute_s: f64,
}

/// The stowed pose and its stability while the base drives.
#[derive(Debug, Clone, Serialize)]
pub struct StowInfo {
    /// The joints (rad or m).
    pub q: Vec<f64>,
    /// How it was chosen (see `job::arm::stowed_pose`).
    pub method: &'static str,
    /// Postures evaluated by the search.
    pub candidates_checked: usize,
    /// The best start candidate's worst static margin, before the search (%).
    pub start_static_margin: f64,
    /// Longitudinal static margin of the pose (%).
    pub static_s_long: f64,
    /// Lateral static margin of the pose (%).
    pub static_s_lat: f64,
    /// The largest sideways acceleration keeping the ZMP inside the critical lines.
    pub zmp_accel_limit_m_s2: f64,
    /// The sideways acceleration driven at: the smaller of that and the base's limit (m/s²).
    pub drive_accel_m_s2: f64,
    /// Longitudinal margin while driving at it (%).
    pub drive_s_long: f64,
    /// Lateral margin while driving at it (%).
    pub drive_s_lat: f64,
    /// The base's emergency-stop deceleration (m/s²).
    pub estop_decel_m_s2: f64,
    /// Longitudinal margin during an emergency stop (%).
    pub estop_s_long: f64,
    /// Lateral margin during an emergency stop (%).
    pub estop_s_lat: f64,
    /// Both emergency-stop margins ≥ λ_DC.
    pub estop_ok: bool,
}

/// One drive of the base between two stops (the arm stowed).
#[derive(Debug, Clone, Serialize)]
pub struct BaseMove {
    /// The placement after which the base drives (the arm stowed).
    pub after_placement: usize,
    /// Where S stands before, in surface coordinates (a wall: `[lateral, 0]`).
    pub from_m: [f64; 2],
    /// Where it stands after.
    pub to_m: [f64; 2],
    /// Length of the drive (m).
    pub distance_m: f64,
    /// The drive direction in S's ground plane (x_S forward, y_S left).
    pub direction_s: [f64; 2],
    /// The largest acceleration along it keeping both margins ≥ λ_DC, arm stowed.
    pub zmp_accel_limit_m_s2: f64,
    /// The smaller of that and the base's drive limit.
    pub accel_m_s2: f64,
    /// Peak speed of the trapezoidal profile (m/s).
    pub peak_speed_m_s: f64,
    /// Duration of the drive (s).
    pub duration_s: f64,
    /// Longitudinal margin while accelerating or braking at `accel_m_s2` along the move (%).
    pub drive_s_long: f64,
    /// Lateral margin while accelerating or braking (%).
    pub drive_s_lat: f64,
    /// Longitudinal margin during the base's emergency stop along the move (%).
    pub estop_s_long: f64,
    /// Lateral margin during the emergency stop (%).
    pub estop_s_lat: f64,
    /// Both emergency-stop margins ≥ λ_DC.
    pub estop_ok: bool,
}

/// The arm between plans (to and from the stowed pose, between regions at one stop): a
/// plan of the planner's arm-move machinery (retract, joint-space transfer, approach),
/// written to `plan_file`. One that could not be planned has `planned: false`, its `error`,
/// and an estimated duration (the slowest joint at its speed limit on a straight
/// joint-space line); its other fields are 0.
#[derive(Debug, Clone, Serialize)]
pub struct ArmMove {
    /// Its index, in execution order.
    pub index: usize,
    /// The placement it follows, if any.
    pub after_placement: Option<usize>,
    /// The placement it leads to, if any.
    pub before_placement: Option<usize>,
    /// What it does, e.g. "unstow after the base stops".
    pub what: &'static str,
    /// Whether it was planned (false: `duration_s` is an estimate).
    pub planned: bool,
    /// The via posture the move goes through where the straight one failed (null: straight).
    pub via: Option<&'static str>,
    /// Relative to job.json; null when the move could not be planned.
    pub plan_file: Option<String>,
    /// Why it could not be planned (every try's reason).
    pub error: Option<String>,
    /// Its duration (s), planned or estimated.
    pub duration_s: f64,
    /// Tool path length (m; the transfer's is along its joint-space line).
    pub path_length_m: f64,
    /// Smallest longitudinal margin (%).
    pub min_s_long: f64,
    /// Smallest lateral margin (%).
    pub min_s_lat: f64,
    /// Smallest longitudinal margin of its emergency stops (%).
    pub min_stop_s_long: f64,
    /// Smallest lateral margin of its emergency stops (%).
    pub min_stop_s_lat: f64,
    /// Largest |τ_i| / effort_i over the samples.
    pub max_torque_ratio: f64,
    /// Largest |q̇ᵢ| ÷ its speed limit over the samples.
    pub max_joint_speed_ratio: f64,
    /// Smallest distance of any shape to any room plane where the air clearance applies.
    pub min_air_clearance_m: Option<f64>,
    /// Number of samples.
    pub samples: usize,
}

/// The disc's footprint along every contact segment, rasterised over the surface, and the
/// removal on the same cells.
#[derive(Debug, Clone, Serialize)]
pub struct CoverageInfo {
    /// Raster cell size (m).
    pub cell_m: f64,
    /// The outline minus the keep-outs (m²), cells counted by their centres.
    pub clearable_area_m2: f64,
    /// The part of it the footprint covers (m²).
    pub ground_area_m2: f64,
    /// The part it does not (m²).
    pub left_out_area_m2: f64,
    /// `ground_area_m2` as a percentage of `clearable_area_m2`.
    pub coverage_percent: f64,
    /// The removal over the clearable area, every placement's added (docs/removal.md): the
    /// cleared, under-, un- and over-ground areas and their pieces, in the job's
    /// coordinates, as a plan's `summary.removal`.
    pub removal: plan_format::removal::RemovalSummary,
}

/// Area left out for one reason in one zone.
#[derive(Debug, Clone, Serialize)]
pub struct LeftOut {
    /// The reason: a plan's exclusion, or why the area lies outside every region.
    pub reason: String,
    /// Where, in words.
    pub detail: String,
    /// Its area (m²).
    pub area_m2: f64,
    /// Bounding box of the missed cells of this entry.
    pub bbox: Rect,
}

/// Lower bounds to compare the job with.
#[derive(Debug, Clone, Serialize)]
pub struct LowerBounds {
    /// The largest area one placement can grind (m²).
    pub largest_placement_area_m2: f64,
    /// ⌈clearable area ÷ largest single-placement area⌉.
    pub placements: usize,
    /// Placements the job uses.
    pub placements_used: usize,
    /// Σ grinding length ÷ V_tmax: the grinding time if the tool always ran at V_tmax.
    pub vtmax_only_grinding_s: f64,
    /// Planned grinding time ÷ that.
    pub grinding_time_ratio: f64,
}

/// The job's totals.
#[derive(Debug, Clone, Serialize)]
pub struct JobSummary {
    /// Plans, base drives, arm moves and set-ups (s).
    pub total_time_s: f64,
    /// Time grinding (s).
    pub grinding_time_s: f64,
    /// Plans' own air moves and transfers are in their durations; this is the base drives
    /// plus the arm moves between plans.
    pub moving_time_s: f64,
    /// Σ base drive durations (s).
    pub base_drive_s: f64,
    /// Σ arm move durations (planned ones; estimates for any that could not be planned).
    pub arm_moves_s: f64,
    /// Arm moves that could not be planned (their duration is an estimate).
    pub arm_moves_unplanned: usize,
    /// One set-up per base position (s).
    pub setup_time_s: f64,
    /// Σ plan durations (grinding plus each plan's own air moves).
    pub plans_time_s: f64,
    /// Coverage of the clearable area (%).
    pub coverage_percent: f64,
    /// Cleared share of the clearable area: removal ≥ `process.removal_min` (%).
    pub cleared_percent: f64,
    /// Over-ground share of the clearable area: removal > `process.removal_max` (%).
    pub over_percent: f64,
    /// Ground area per hour of `total_time_s` (m²/h).
    pub m2_per_h: f64,
    /// Cleared area per hour of `total_time_s` (m²/h).
    pub cleared_m2_per_h: f64,
    /// Wall-clock time of the whole computation (s).
    pub compute_time_s: f64,
    /// The stages of `compute_time_s`: probing the configurations (s).
    pub probe_time_s: f64,
    /// Computing the layout (s).
    pub layout_time_s: f64,
    /// Planning every region, in parallel (s; each region's own time is its `compute_s`).
    pub plan_compute_s: f64,
    /// The stowed pose with the base and arm moves (s).
    pub moves_time_s: f64,
    /// The coverage raster with the left-out entries (s).
    pub coverage_time_s: f64,
}
