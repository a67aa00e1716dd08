//! The job's result as written to `job.json` (docs/job-format.md).

use serde::Serialize;

use crate::file::{BaseLimits, KeepOut, SurfaceKind};
use crate::geometry::Rect;
use crate::layout::{Level, Stop};
use crate::scenario_gen::Placement;

pub(crate) const JOB_FORMAT: &str = "zmpath-job";
pub(crate) const JOB_VERSION: u32 = 2;

#[derive(Debug, Clone, Serialize)]
pub struct JobReport {
    pub format: &'static str,
    pub version: u32,
    pub job: String,
    pub robot: String,
    pub surface: SurfaceKind,
    /// The surface's rectangle in its coordinates (the name is the first version's).
    pub wall: Rect,
    /// The clearable outline within `wall`, if not all of it.
    pub outline_m: Option<Vec<[f64; 2]>>,
    pub keep_outs: Vec<KeepOut>,
    pub base_limits: BaseLimits,
    pub method: &'static str,
    /// Every configuration probed, with its workable disc-centre rectangle.
    pub configurations: Vec<ConfigInfo>,
    pub distance_m: f64,
    pub levels: Vec<Level>,
    pub stops: Vec<Stop>,
    /// In execution order.
    pub placements: Vec<PlacementInfo>,
    pub stow: StowInfo,
    pub base_moves: Vec<BaseMove>,
    pub arm_moves: Vec<ArmMove>,
    pub coverage: CoverageInfo,
    pub left_out: Vec<LeftOut>,
    pub lower_bounds: LowerBounds,
    pub summary: JobSummary,
}

#[derive(Debug, Clone, Serialize)]
pub struct ConfigInfo {
    pub distance_m: f64,
    pub slider_m: Option<f64>,
    /// Disc-centre rectangle, u relative to the robot's centre line; null if nothing is workable.
    pub centre_rect: Option<Rect>,
    /// Its footprint rectangle's area (the centre rectangle grown by the disc radius), m².
    pub footprint_area_m2: f64,
    pub probes: usize,
    pub workable_probes: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct PlacementInfo {
    pub index: usize,
    pub stop: usize,
    pub level: usize,
    pub placement: Placement,
    pub region: Rect,
    /// Added to the plan's surface coordinates gives the job's (0 on a wall).
    pub uv_offset_m: [f64; 2],
    /// [left, right, bottom, top] (m).
    pub overrun_m: [f64; 4],
    /// Relative to job.json; null when the planner returned no plan.
    pub plan_file: Option<String>,
    pub error: Option<String>,
    pub duration_s: f64,
    pub grinding_time_s: f64,
    pub grinding_length_m: f64,
    /// The region's area: the slab within the outline, less the keep-outs cutting it.
    pub region_area_m2: f64,
    /// The keep-outs cut out of this region (by name).
    pub cut_by: Vec<String>,
    pub plan_left_out_m2: f64,
    pub min_s_long: f64,
    pub min_s_lat: f64,
    pub min_stop_s_long: f64,
    pub min_stop_s_lat: f64,
    /// Wall-clock time planning this region (the regions are planned in parallel).
    pub compute_s: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct StowInfo {
    pub q: Vec<f64>,
    /// How it was chosen (see `job::arm::stowed_pose`).
    pub method: &'static str,
    /// Postures evaluated by the search.
    pub candidates_checked: usize,
    /// The best start candidate's worst static margin, before the search (%).
    pub start_static_margin: f64,
    pub static_s_long: f64,
    pub static_s_lat: f64,
    /// The largest sideways acceleration keeping the ZMP inside the critical lines.
    pub zmp_accel_limit_m_s2: f64,
    pub drive_accel_m_s2: f64,
    pub drive_s_long: f64,
    pub drive_s_lat: f64,
    pub estop_decel_m_s2: f64,
    pub estop_s_long: f64,
    pub estop_s_lat: f64,
    pub estop_ok: bool,
}

#[derive(Debug, Clone, Serialize)]
pub struct BaseMove {
    /// The placement after which the base drives (the arm stowed).
    pub after_placement: usize,
    /// Where S stands before and after, in surface coordinates (a wall: `[lateral, 0]`).
    pub from_m: [f64; 2],
    pub to_m: [f64; 2],
    pub distance_m: f64,
    /// The drive direction in S's ground plane (x_S forward, y_S left).
    pub direction_s: [f64; 2],
    /// The largest acceleration along it keeping both margins ≥ λ_DC, arm stowed.
    pub zmp_accel_limit_m_s2: f64,
    /// The smaller of that and the base's drive limit.
    pub accel_m_s2: f64,
    pub peak_speed_m_s: f64,
    pub duration_s: f64,
    /// Margins while accelerating or braking at `accel_m_s2` along the move.
    pub drive_s_long: f64,
    pub drive_s_lat: f64,
    /// Margins during the base's emergency stop along the move.
    pub estop_s_long: f64,
    pub estop_s_lat: f64,
    pub estop_ok: bool,
}

/// The arm between plans (to and from the stowed pose, between regions at one stop): a
/// plan of the planner's arm-move machinery (retract, joint-space transfer, approach),
/// written to `plan_file`. One that could not be planned has `planned: false`, its `error`,
/// and an estimated duration (the slowest joint at its speed limit on a straight
/// joint-space line); its other fields are 0.
#[derive(Debug, Clone, Serialize)]
pub struct ArmMove {
    pub index: usize,
    pub after_placement: Option<usize>,
    pub before_placement: Option<usize>,
    pub what: &'static str,
    pub planned: bool,
    /// The via posture the move goes through where the straight one failed (null: straight).
    pub via: Option<&'static str>,
    /// Relative to job.json; null when the move could not be planned.
    pub plan_file: Option<String>,
    pub error: Option<String>,
    pub duration_s: f64,
    /// Tool path length (m; the transfer's is along its joint-space line).
    pub path_length_m: f64,
    pub min_s_long: f64,
    pub min_s_lat: f64,
    pub min_stop_s_long: f64,
    pub min_stop_s_lat: f64,
    pub max_torque_ratio: f64,
    /// Largest |q̇ᵢ| ÷ its speed limit over the samples.
    pub max_joint_speed_ratio: f64,
    /// Smallest distance of any shape to any room plane where the air clearance applies.
    pub min_air_clearance_m: Option<f64>,
    pub samples: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct CoverageInfo {
    pub cell_m: f64,
    pub clearable_area_m2: f64,
    pub ground_area_m2: f64,
    pub left_out_area_m2: f64,
    pub coverage_percent: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct LeftOut {
    pub reason: String,
    pub detail: String,
    pub area_m2: f64,
    /// Bounding box of the missed cells of this entry.
    pub bbox: Rect,
}

#[derive(Debug, Clone, Serialize)]
pub struct LowerBounds {
    pub largest_placement_area_m2: f64,
    /// ⌈clearable area ÷ largest single-placement area⌉.
    pub placements: usize,
    pub placements_used: usize,
    /// Σ grinding length ÷ V_tmax: the grinding time if the tool always ran at V_tmax.
    pub vtmax_only_grinding_s: f64,
    /// Planned grinding time ÷ that.
    pub grinding_time_ratio: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct JobSummary {
    pub total_time_s: f64,
    pub grinding_time_s: f64,
    /// Plans' own air moves and transfers are in their durations; this is the base drives
    /// plus the arm moves between plans.
    pub moving_time_s: f64,
    pub base_drive_s: f64,
    /// Σ arm move durations (planned ones; estimates for any that could not be planned).
    pub arm_moves_s: f64,
    /// Arm moves that could not be planned (their duration is an estimate).
    pub arm_moves_unplanned: usize,
    pub setup_time_s: f64,
    /// Σ plan durations (grinding plus each plan's own air moves).
    pub plans_time_s: f64,
    pub coverage_percent: f64,
    pub m2_per_h: f64,
    pub compute_time_s: f64,
    /// Stages of the compute time: probing the configurations, the layout, planning every
    /// region (in parallel; each region's own time is in its placement), the stowed pose
    /// with the base and arm moves, the coverage raster with the left-out entries.
    pub probe_time_s: f64,
    pub layout_time_s: f64,
    pub plan_compute_s: f64,
    pub moves_time_s: f64,
    pub coverage_time_s: f64,
}
