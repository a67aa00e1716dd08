//! The plan: a documented, versioned format (docs/plan-format.md). All SI, all in frame S.

use crate::joint_values::JointValues;
use serde::{Deserialize, Serialize};

/// Identifies the format; bumped on any incompatible change.
pub const PLAN_FORMAT: &str = "zmpath-plan";
pub const PLAN_VERSION: u32 = 2;
/// Margin value written when the wheels lift off (N ≤ 0) and no ZMP exists.
pub const LIFT_OFF_MARGIN: f64 = -1000.0;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Plan {
    pub format: String,
    pub version: u32,
    pub robot: RobotInfo,
    pub scenario: String,
    pub mode: crate::Mode,
    pub limits: crate::Limits,
    pub process: ProcessInfo,
    pub surface: SurfaceInfo,
    /// The planes the robot must keep clear of (the ground, the worked surface, the room's
    /// ceiling and walls), with the worked surface's index.
    pub room: RoomInfo,
    pub sub_paths: Vec<crate::SubPathInfo>,
    /// How the coverage path was laid out.
    pub path: PathInfo,
    /// The straight legs, travelled rest to rest, with their sample ranges.
    pub legs: Vec<LegInfo>,
    pub uncovered: Vec<crate::Uncovered>,
    pub summary: Summary,
    /// Set when the samples were resampled uniformly in time (`--rate`): then samples do
    /// not fall on leg ends or segment boundaries, and the time law holds between the
    /// planner's own samples, kept in `knots`.
    #[serde(default)]
    pub resampled_rate_hz: Option<f64>,
    pub samples: Vec<Sample>,
    /// A resampled plan's source: the planner's own samples, unchanged. Between two
    /// consecutive knots of one leg s̈ is constant and q(s) is their quintic interpolant, so
    /// the state at any instant (a sample's, one between samples, a stop's) can be derived
    /// from them. Empty, and absent from the file, when the plan was not resampled.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub knots: Vec<Sample>,
    /// Set on a replanned remainder (`planner-cli replan`): which part of which motion it
    /// continues. Absent from every plan planned whole.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replan: Option<ReplanInfo>,
}

/// Where a replanned remainder joins the plan it replaces.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ReplanInfo {
    /// The original plan's leg that this plan's leg 0 is (the legs after it follow in order).
    pub first_leg: usize,
    /// The instant replanning was asked for on the original clock: the switch itself, or,
    /// with `resume`, when the emergency stop was pressed (the plan starts where that stop
    /// ends, at rest).
    pub at_t: f64,
    pub resume: bool,
    /// The conditions that changed (null: the original's).
    pub changes: Changes,
    /// With a `skip`: for each of this plan's legs, the original plan's leg it is (a part
    /// of), or null for a leg the replan added (the retract, transfer and approach that
    /// skip). Empty when the legs are the original's from `first_leg` on, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub legs_of_original: Vec<Option<usize>>,
}

/// What a replan may skip of the plan: from the state, brake to rest on the stroke, lift the
/// disc off, and continue with the next pass, or with the next sub-path (retracting at the
/// end when there is none).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Skip {
    NextPass,
    NextSubPath,
}

/// Changed conditions for a replan: none set means the original's.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
pub struct Changes {
    /// Feed override, % of the tool speed limit (0 < feed ≤ 100); the tool acceleration
    /// limit is scaled with it.
    pub feed_percent: Option<f64>,
    pub normal_force_n: Option<f64>,
    pub friction_coefficient: Option<f64>,
    pub disc_torque_nm: Option<f64>,
    /// λ_DC (%).
    pub critical_percent: Option<f64>,
    pub stop_distance_m: Option<f64>,
    /// Skip the rest of the current pass or sub-path (absent: nothing is skipped).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub skip: Option<Skip>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RobotInfo {
    pub name: String,
    /// URDF and sidecar paths as given to the planner.
    pub urdf: String,
    pub sidecar: String,
    pub joint_names: Vec<String>,
    pub tool_frame: String,
    /// Counter-clockwise vertices (x, y) in S (m).
    pub support_polygon: Vec<[f64; 2]>,
    /// Locked joint values (V1's slider height), by joint name.
    pub locked: Vec<(String, f64)>,
    pub velocity_limits: Vec<f64>,
    /// Joint effort limits (N·m, or N for prismatic joints) from the URDF; null where none.
    pub effort_limits: Vec<Option<f64>>,
    /// Joint acceleration limits (rad/s² or m/s²) from the robot sidecar; null where none.
    pub accel_limits: Vec<Option<f64>>,
    pub lower_limits: Vec<f64>,
    pub upper_limits: Vec<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PathInfo {
    pub stroke: crate::Stroke,
    pub split: crate::Split,
    pub disc_diameter_m: f64,
    pub disc_thickness_m: f64,
    pub overlap_m: f64,
    /// How far the disc centre's path reaches towards each region edge beyond the disc radius
    /// inset, [left, right, bottom, top] (the scenario's `region.overrun_m`; older files: 0).
    #[serde(default)]
    pub overrun_m: [f64; 4],
    /// Surface axis (u, v) the passes step along; `sub_paths[].step_direction` is its sign.
    pub step_axis: [f64; 2],
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RoomInfo {
    pub planes: Vec<PlaneInfo>,
    /// Index of the worked surface in `planes`.
    pub work_plane: usize,
}

/// A plane: points with normal · (x − point) < 0 are behind it (solid).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlaneInfo {
    pub name: String,
    pub point: [f64; 3],
    /// Unit normal into the room.
    pub normal: [f64; 3],
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LegInfo {
    pub kind: crate::LegKind,
    pub sub_path: usize,
    /// Its samples are `samples[first_sample..end_sample]` (end exclusive; empty for a leg
    /// shorter than one period of a resampled plan).
    pub first_sample: usize,
    pub end_sample: usize,
    /// The exact instants (s) at which the leg starts and ends at rest: the `t` of its first
    /// and last planner sample (in a resampled plan they fall between samples). Written by
    /// every plan; absent in files written before them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_t: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_t: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ProcessInfo {
    /// The normal force and friction the samples' wrenches are made with: the scenario's,
    /// or for a band the band's centre.
    pub normal_force_n: f64,
    pub friction_coefficient: f64,
    pub torque_nm: f64,
    pub spindle_sign: f64,
    /// The force band the plan holds for (every corner of it); absent for one value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<crate::band::ForceBand>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SurfaceInfo {
    pub kind: zmp::SurfaceKind,
    pub origin: [f64; 3],
    pub x_axis: [f64; 3],
    pub y_axis: [f64; 3],
    /// Into the room.
    pub normal: [f64; 3],
    /// Ground-truth region rectangle in surface coordinates: [u_min, v_min, u_max, v_max];
    /// a polygon region's bounding box.
    pub region: [f64; 4],
    /// A region that is not a plain rectangle (absent for one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region_polygon: Option<RegionPolygon>,
}

/// A polygon region in surface coordinates (m): the outline, clipped to `clip` ([u_min,
/// v_min, u_max, v_max]) if given, with the keep-outs cut out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegionPolygon {
    pub outline: Vec<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clip: Option<[f64; 4]>,
    #[serde(default)]
    pub keep_outs: Vec<Vec<[f64; 2]>>,
}

#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct Summary {
    pub duration_s: f64,
    pub path_length_m: f64,
    pub grinding_length_m: f64,
    pub grinding_time_s: f64,
    pub region_area_m2: f64,
    pub uncovered_area_m2: f64,
    /// Grinding time per m² of region actually covered (s/m²).
    pub grinding_time_per_m2_s: f64,
    pub min_s_long: f64,
    pub min_s_lat: f64,
    pub min_stop_s_long: f64,
    pub min_stop_s_lat: f64,
    /// Largest |τ_i| / effort_i over the samples.
    pub max_torque_ratio: f64,
    /// Samples with a joint torque above its effort limit (appendix-a can have them).
    pub samples_over_torque: usize,
    /// Smallest distance of any part to any plane where the air clearance applies (m).
    pub min_air_clearance_m: Option<f64>,
    /// Deepest point of the disc or grinder body relative to the worked surface in contact
    /// (m; negative: behind it, by at most the contact tolerance).
    pub min_contact_clearance_m: Option<f64>,
    /// Samples whose own state or emergency stop is below the critical line (appendix-a
    /// can have them; optimal has none).
    pub samples_below_critical: usize,
    pub stops_below_critical: usize,
    pub legs: usize,
    pub sample_count: usize,
    pub compute_time_s: f64,
    pub split: String,
    /// For a band plan, the worst at each corner of the band (in [`crate::band::ForceBand::corners`]
    /// order); absent for one value.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub band_corners: Vec<crate::band::CornerSummary>,
}

impl Summary {
    /// Counts one sample's joint torques into `max_torque_ratio` and `samples_over_torque`
    /// (over: beyond verify's tolerance, since the rows hold τ at the limit to rounding).
    pub fn add_torques(&mut self, tau: &[f64], effort: &kinematics::JointVector) {
        let mut over = false;
        for (k, t) in tau.iter().enumerate() {
            let ratio = t.abs() / effort[k];
            self.max_torque_ratio = self.max_torque_ratio.max(ratio);
            over |= ratio > 1.0 + crate::REL_TOL;
        }
        self.samples_over_torque += usize::from(over);
    }
}

/// One instant of the plan.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Sample {
    pub t: f64,
    /// Arc length of the tool path from the plan's start (m).
    pub s: f64,
    /// Path speed ṡ (= tool speed, m/s) and path acceleration s̈ of the segment that
    /// starts here (the last sample of a leg: of the segment that ends here).
    pub sd: f64,
    pub sdd: f64,
    /// Index of the straight leg (rest to rest) this sample belongs to.
    pub leg: usize,
    pub q: JointValues,
    pub qd: JointValues,
    pub qdd: JointValues,
    /// dq/ds and d²q/ds² of the joint path (for interpolation between samples).
    pub dq_ds: JointValues,
    pub d2q_ds2: JointValues,
    pub tool_position: [f64; 3],
    pub tool_velocity: [f64; 3],
    pub contact: bool,
    /// What the surface exerts on the tool, applied at `contact_point`.
    pub force: [f64; 3],
    pub torque: [f64; 3],
    pub contact_point: [f64; 3],
    /// Vertical ground reaction (N).
    pub normal_force: f64,
    /// ZMP (x, y) on the ground; null on lift-off.
    pub zmp: Option<[f64; 2]>,
    pub s_long: f64,
    pub s_lat: f64,
    /// Worst margins during a category-1 stop from this sample.
    pub stop_s_long: f64,
    pub stop_s_lat: f64,
    /// Joint torques (N·m, or N for prismatic joints) the actuators apply: inverse dynamics
    /// with the process wrench, base at rest.
    pub tau: JointValues,
}

pub fn finite_margin(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        LIFT_OFF_MARGIN
    }
}

/// Largest plan file read (bytes): about 730 000 samples and knots at 1.47 kB each, a
/// 9.7-minute plan resampled at 1 kHz with its knots (the bundled wall plan is 38.6 s,
/// 13.6 MB; 71 MB at 1 kHz).
pub(crate) const MAX_PLAN_FILE_BYTES: u64 = 1 << 30;

/// Errors reading a plan file.
#[derive(Debug, thiserror::Error)]
pub enum PlanReadError {
    #[error("{file}: cannot read: {reason}")]
    Io { file: String, reason: String },
    #[error("{file}: not a zmpath plan: {reason}")]
    Format { file: String, reason: String },
}

impl Plan {
    /// Reads and checks a plan JSON file (format, version, consistent sample sizes).
    pub fn read(path: &std::path::Path) -> Result<Plan, PlanReadError> {
        let file = path.display().to_string();
        let text = kinematics::read_text_file(path, MAX_PLAN_FILE_BYTES).map_err(|reason| {
            PlanReadError::Io {
                file: file.clone(),
                reason,
            }
        })?;
        Self::from_json(&text).map_err(|reason| PlanReadError::Format { file, reason })
    }

    pub fn from_json(text: &str) -> Result<Plan, String> {
        let plan: Plan = serde_json::from_str(text).map_err(|e| e.to_string())?;
        if plan.format != PLAN_FORMAT {
            return Err(format!(
                "format is '{}', expected '{PLAN_FORMAT}'",
                plan.format
            ));
        }
        if plan.version != PLAN_VERSION {
            return Err(format!(
                "version {} is not supported (this build reads {PLAN_VERSION})",
                plan.version
            ));
        }
        let n = plan.robot.joint_names.len();
        if n == 0 || n > kinematics::MAX_DOF {
            return Err(format!("robot.joint_names has {n} joints"));
        }
        if plan.robot.effort_limits.len() != n || plan.robot.accel_limits.len() != n {
            return Err(format!(
                "robot.effort_limits and robot.accel_limits must have {n} entries"
            ));
        }
        if plan.room.work_plane >= plan.room.planes.len() {
            return Err("room.work_plane is not an index into room.planes".into());
        }
        for (i, p) in plan.room.planes.iter().enumerate() {
            let n = nalgebra::Vector3::from(p.normal);
            if p.point.iter().chain(&p.normal).any(|v| !v.is_finite()) || n.norm() < 1e-9 {
                return Err(format!(
                    "room.planes[{i}]: needs a finite point and a non-zero normal"
                ));
            }
        }
        for (name, samples) in [("samples", &plan.samples), ("knots", &plan.knots)] {
            for (i, s) in samples.iter().enumerate() {
                let vecs = [&s.q, &s.qd, &s.qdd, &s.dq_ds, &s.d2q_ds2, &s.tau];
                if vecs.iter().any(|v| v.len() != n) {
                    return Err(format!("{name}[{i}]: joint vectors must have {n} entries"));
                }
                let scalars = [s.t, s.s, s.sd, s.sdd];
                if scalars
                    .iter()
                    .chain(vecs.iter().flat_map(|v| v.iter()))
                    .any(|v| !v.is_finite())
                {
                    return Err(format!("{name}[{i}]: a value is not finite"));
                }
                if i > 0 && s.t < samples[i - 1].t {
                    return Err(format!("{name}[{i}]: time goes backwards"));
                }
            }
        }
        Ok(plan)
    }
}
