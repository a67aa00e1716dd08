//! The plan: a documented, versioned format (docs/plan-format.md). All SI, all in frame S.

use crate::joint_values::JointValues;
use serde::{Deserialize, Serialize};

/// Identifies the format; bumped on any incompatible change.
pub const PLAN_FORMAT: &str = "zmpath-plan";
/// The format version this build reads and writes.
pub const PLAN_VERSION: u32 = 4;
/// The oldest version this build reads: version 3 files mean the same under version 4 (a
/// version 3 replan has no slow-down).
pub const OLDEST_PLAN_VERSION: u32 = 3;
/// Margin value written when the wheels lift off (N ≤ 0) and no ZMP exists.
pub const LIFT_OFF_MARGIN: f64 = -1000.0;

/// A timed trajectory and everything it was computed from (docs/plan-format.md).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Plan {
    /// Always [`PLAN_FORMAT`].
    pub format: String,
    /// [`PLAN_VERSION`] of the build that wrote it.
    pub version: u32,
    /// The robot the plan is for.
    pub robot: RobotInfo,
    /// The scenario file, as given to the planner.
    pub scenario: String,
    /// The time scaling used.
    pub mode: crate::Mode,
    /// The limits the plan was computed under.
    pub limits: crate::Limits,
    /// The grinding process.
    pub process: ProcessInfo,
    /// The worked surface.
    pub surface: SurfaceInfo,
    /// The planes the robot must keep clear of (the ground, the worked surface, the room's
    /// ceiling and walls), with the worked surface's index.
    pub room: RoomInfo,
    /// The zigzag's sub-paths, in travel order.
    pub sub_paths: Vec<crate::SubPathInfo>,
    /// How the coverage path was laid out.
    pub path: PathInfo,
    /// The straight legs, travelled rest to rest, with their sample ranges.
    pub legs: Vec<LegInfo>,
    /// Stretches of the region left out, with the reason.
    pub uncovered: Vec<crate::Uncovered>,
    /// Totals and minima.
    pub summary: Summary,
    /// Set when the samples were resampled uniformly in time (`--rate`): then samples do
    /// not fall on leg ends or segment boundaries, and the time law holds between the
    /// planner's own samples, kept in `knots`.
    #[serde(default)]
    pub resampled_rate_hz: Option<f64>,
    /// The trajectory, in time order, grouped by leg.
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
    /// Whether an emergency stop was pressed at `at_t` (the plan starts at rest where it ends).
    pub resume: bool,
    /// The conditions that changed (null: the original's).
    pub changes: Changes,
    /// With a `skip`: for each of this plan's legs, the original plan's leg it is (a part
    /// of), or null for a leg the replan added (the retract, transfer and approach that
    /// skip). Empty when the legs are the original's from `first_leg` on, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub legs_of_original: Vec<Option<usize>>,
    /// Version 4: a lower feed asked for while the state was faster than it allows. The plan's
    /// first samples, before `until_t`, brake towards the new speed limits under the
    /// original's (`tool_speed_m_s`); from `until_t` on, `limits.tool_speed_m_s` holds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slow_down: Option<SlowDown>,
}

/// A slow-down to a lower feed at the start of a replanned remainder.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct SlowDown {
    /// The instant (the plan's clock) of the first sample within the new speed limits.
    pub until_t: f64,
    /// The tool speed limit (m/s) of the samples before it: the original plan's.
    pub tool_speed_m_s: f64,
}

impl Plan {
    /// The tool speed limit (m/s) of a sample at `t`: the original's during a slow-down,
    /// else `limits.tool_speed_m_s`.
    pub fn tool_speed_limit_at(&self, t: f64) -> f64 {
        match self.replan.as_ref().and_then(|r| r.slow_down) {
            Some(sd) if t < sd.until_t => sd.tool_speed_m_s,
            _ => self.limits.tool_speed_m_s,
        }
    }
}

/// What a replan may skip of the plan: from the state, brake to rest on the stroke, lift the
/// disc off, and continue with the next pass, or with the next sub-path (retracting at the
/// end when there is none).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Skip {
    /// Brake to rest and continue with the next pass of the sub-path.
    NextPass,
    /// Brake to rest and continue with the next sub-path.
    NextSubPath,
}

/// Changed conditions for a replan: none set means the original's.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
pub struct Changes {
    /// Feed override, % of the tool speed limit (0 < feed ≤ 100); the tool acceleration
    /// limit is scaled with it.
    pub feed_percent: Option<f64>,
    /// Normal force (N).
    pub normal_force_n: Option<f64>,
    /// Friction coefficient.
    pub friction_coefficient: Option<f64>,
    /// Disc reaction torque (N·m).
    pub disc_torque_nm: Option<f64>,
    /// λ_DC (%).
    pub critical_percent: Option<f64>,
    /// Emergency-stop distance (m).
    pub stop_distance_m: Option<f64>,
    /// Skip the rest of the current pass or sub-path (absent: nothing is skipped).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub skip: Option<Skip>,
}

/// The robot a plan is for.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RobotInfo {
    /// Display name from the robot sidecar.
    pub name: String,
    /// URDF and sidecar paths as given to the planner.
    pub urdf: String,
    /// The robot sidecar's path.
    pub sidecar: String,
    /// The joints, in the order of every joint vector of the samples.
    pub joint_names: Vec<String>,
    /// Name of the tool body (its origin the disc centre, its +z into the surface).
    pub tool_frame: String,
    /// Counter-clockwise vertices (x, y) in S (m).
    pub support_polygon: Vec<[f64; 2]>,
    /// Locked joint values (V1's slider height), by joint name.
    pub locked: Vec<(String, f64)>,
    /// Joint speed limits (rad/s or m/s).
    pub velocity_limits: Vec<f64>,
    /// Joint effort limits (N·m, or N for prismatic joints) from the URDF; null where none.
    pub effort_limits: Vec<Option<f64>>,
    /// Joint acceleration limits (rad/s² or m/s²) from the robot sidecar; null where none.
    pub accel_limits: Vec<Option<f64>>,
    /// Joint lower limits of the robot description, without the lock (rad or m).
    pub lower_limits: Vec<f64>,
    /// Joint upper limits, likewise.
    pub upper_limits: Vec<f64>,
}

/// How the coverage path was laid out.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PathInfo {
    /// The direction of the strokes.
    pub stroke: crate::Stroke,
    /// How the direction rules may split the zigzag.
    pub split: crate::Split,
    /// Diameter of the grinding disc (m).
    pub disc_diameter_m: f64,
    /// Thickness of the grinding disc (m).
    pub disc_thickness_m: f64,
    /// Overlap of neighbouring passes (m).
    pub overlap_m: f64,
    /// How far the disc centre's path reaches towards each region edge beyond the disc radius
    /// inset, [left, right, bottom, top] (the scenario's `region.overrun_m`; older files: 0).
    #[serde(default)]
    pub overrun_m: [f64; 4],
    /// Surface axis (u, v) the passes step along; `sub_paths[].step_direction` is its sign.
    pub step_axis: [f64; 2],
}

/// The planes the robot keeps clear of.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RoomInfo {
    /// Every plane: the ground, the worked surface, the room's ceiling and walls.
    pub planes: Vec<PlaneInfo>,
    /// Index of the worked surface in `planes`.
    pub work_plane: usize,
}

/// A plane: points with normal · (x − point) < 0 are behind it (solid).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlaneInfo {
    /// The plane's name.
    pub name: String,
    /// A point on the plane, in S (m).
    pub point: [f64; 3],
    /// Unit normal into the room.
    pub normal: [f64; 3],
}

/// One straight leg of the path, travelled rest to rest.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LegInfo {
    /// What the leg does.
    pub kind: crate::LegKind,
    /// Index into `sub_paths` of the sub-path it belongs to.
    pub sub_path: usize,
    /// Its samples are `samples[first_sample..end_sample]` (end exclusive; empty for a leg
    /// shorter than one period of a resampled plan).
    pub first_sample: usize,
    /// One past its last sample.
    pub end_sample: usize,
    /// The exact instants (s) at which the leg starts and ends at rest: the `t` of its first
    /// and last planner sample (in a resampled plan they fall between samples). Written by
    /// every plan; absent in files written before them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_t: Option<f64>,
    /// The instant it ends at rest (s): the `t` of its last planner sample.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_t: Option<f64>,
    /// A `grind` leg's strokes, steps and blends in order (empty for every other kind).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pieces: Vec<crate::PieceInfo>,
}

/// The grinding process a plan is for.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ProcessInfo {
    /// The normal force and friction the samples' wrenches are made with: the scenario's,
    /// or for a band the band's centre.
    pub normal_force_n: f64,
    /// Friction coefficient μ.
    pub friction_coefficient: f64,
    /// Magnitude of the reaction torque about the disc axis (N·m).
    pub torque_nm: f64,
    /// +1 or −1: the sign of the surface's torque on the tool along the surface normal.
    pub spindle_sign: f64,
    /// The force band the plan holds for (every corner of it); absent for one value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<crate::band::ForceBand>,
}

/// The worked surface and its frame, in S.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SurfaceInfo {
    /// Which kind of surface.
    pub kind: zmp::SurfaceKind,
    /// Origin of the surface frame (m).
    pub origin: [f64; 3],
    /// The surface u axis (unit).
    pub x_axis: [f64; 3],
    /// The surface v axis (unit).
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
    /// Outline, counter-clockwise (m).
    pub outline: Vec<[f64; 2]>,
    /// The rectangle [u_min, v_min, u_max, v_max] the outline is clipped to, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clip: Option<[f64; 4]>,
    /// Polygons cut out of the region.
    #[serde(default)]
    pub keep_outs: Vec<Vec<[f64; 2]>>,
}

/// Totals and minima of a plan.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct Summary {
    /// `t` of the last sample (s).
    pub duration_s: f64,
    /// Tool travel, summed within each leg (m).
    pub path_length_m: f64,
    /// Tool travel on the contact legs (m).
    pub grinding_length_m: f64,
    /// Time on the contact legs (s).
    pub grinding_time_s: f64,
    /// Area of the region (m²).
    pub region_area_m2: f64,
    /// Area left out, Σ of `uncovered` (m²), capped at the region's.
    pub uncovered_area_m2: f64,
    /// Grinding time per m² of region actually covered (s/m²).
    pub grinding_time_per_m2_s: f64,
    /// Smallest longitudinal margin over the samples (%).
    pub min_s_long: f64,
    /// Smallest lateral margin over the samples (%).
    pub min_s_lat: f64,
    /// Smallest longitudinal stop margin over the samples (%).
    pub min_stop_s_long: f64,
    /// Smallest lateral stop margin over the samples (%).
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
    /// Samples whose emergency stop is below the critical line.
    pub stops_below_critical: usize,
    /// Number of legs.
    pub legs: usize,
    /// Number of samples.
    pub sample_count: usize,
    /// Wall-clock time of planning (s).
    pub compute_time_s: f64,
    /// How the zigzag was split, in words.
    pub split: String,
    /// For a band plan, the worst at each corner of the band (in [`crate::band::ForceBand::corners`]
    /// order); absent for one value.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub band_corners: Vec<crate::band::CornerSummary>,
    /// The removal over the region, from the samples' contact motion (docs/removal.md):
    /// written by every plan the planner makes; absent from a replanned remainder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub removal: Option<crate::removal::RemovalSummary>,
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
    /// Time since the start of the plan (s).
    pub t: f64,
    /// Arc length of the tool path from the plan's start (m).
    pub s: f64,
    /// Path speed ṡ (= tool speed, m/s).
    pub sd: f64,
    /// Path acceleration s̈ of the segment that starts here (the last sample of a leg: of
    /// the segment that ends here).
    pub sdd: f64,
    /// Index of the straight leg (rest to rest) this sample belongs to.
    pub leg: usize,
    /// Joint positions (rad or m).
    pub q: JointValues,
    /// Joint speeds q̇ = q′·ṡ.
    pub qd: JointValues,
    /// Joint accelerations q̈ = q′·s̈ + q″·ṡ².
    pub qdd: JointValues,
    /// dq/ds of the joint path (for interpolation between samples).
    pub dq_ds: JointValues,
    /// d²q/ds² of the joint path.
    pub d2q_ds2: JointValues,
    /// Disc centre (the tool frame's origin) in S (m).
    pub tool_position: [f64; 3],
    /// Tool linear velocity in S (m/s).
    pub tool_velocity: [f64; 3],
    /// Whether the disc is on the surface (stroke and step legs).
    pub contact: bool,
    /// What the surface exerts on the tool, applied at `contact_point`.
    pub force: [f64; 3],
    /// Pure moment the surface exerts on the tool (N·m).
    pub torque: [f64; 3],
    /// Where `force` acts (m).
    pub contact_point: [f64; 3],
    /// Vertical ground reaction (N).
    pub normal_force: f64,
    /// ZMP (x, y) on the ground; null on lift-off.
    pub zmp: Option<[f64; 2]>,
    /// Longitudinal margin of the sample's state (%; −1000 on lift-off).
    pub s_long: f64,
    /// Lateral margin of the sample's state (%; −1000 on lift-off).
    pub s_lat: f64,
    /// Worst longitudinal margin during a category-1 stop from this sample (%).
    pub stop_s_long: f64,
    /// Worst lateral margin during that stop (%).
    pub stop_s_lat: f64,
    /// Joint torques (N·m, or N for prismatic joints) the actuators apply: inverse dynamics
    /// with the process wrench, base at rest.
    pub tau: JointValues,
}

impl Sample {
    /// A sample of the tool's motion alone: at time `t`, path speed `sd`, the disc centre at
    /// `tool_position` (in contact or not), every joint value, wrench and margin zero. For
    /// building a motion by hand (tests of what only the tool's motion decides, such as the
    /// removal map).
    pub fn tool_motion(t: f64, tool_position: [f64; 3], sd: f64, contact: bool) -> Sample {
        let z = JointValues::default();
        Sample {
            t,
            s: 0.0,
            sd,
            sdd: 0.0,
            leg: 0,
            q: z,
            qd: z,
            qdd: z,
            dq_ds: z,
            d2q_ds2: z,
            tool_position,
            tool_velocity: [0.0; 3],
            contact,
            force: [0.0; 3],
            torque: [0.0; 3],
            contact_point: [0.0; 3],
            normal_force: 0.0,
            zmp: None,
            s_long: 0.0,
            s_lat: 0.0,
            stop_s_long: 0.0,
            stop_s_lat: 0.0,
            tau: z,
        }
    }
}

/// `v`, or [`LIFT_OFF_MARGIN`] where it is not finite.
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
    /// The file could not be read.
    #[error("{file}: cannot read: {reason}")]
    Io {
        /// The file.
        file: String,
        /// What reading it reported.
        reason: String,
    },
    /// The file is not a plan this build reads.
    #[error("{file}: not a zmpath plan: {reason}")]
    Format {
        /// The file.
        file: String,
        /// What is wrong with it.
        reason: String,
    },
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

    /// Parses and checks a plan from JSON text (format, version, consistent sample sizes).
    pub fn from_json(text: &str) -> Result<Plan, String> {
        let plan: Plan = serde_json::from_str(text).map_err(|e| e.to_string())?;
        if plan.format != PLAN_FORMAT {
            return Err(format!(
                "format is '{}', expected '{PLAN_FORMAT}'",
                plan.format
            ));
        }
        if !(OLDEST_PLAN_VERSION..=PLAN_VERSION).contains(&plan.version) {
            return Err(format!(
                "version {} is not supported (this build reads {OLDEST_PLAN_VERSION} to {PLAN_VERSION})",
                plan.version
            ));
        }
        if let Some(sd) = plan.replan.as_ref().and_then(|r| r.slow_down) {
            let v = plan.limits.tool_speed_m_s;
            if !(sd.until_t.is_finite() && sd.tool_speed_m_s.is_finite() && sd.tool_speed_m_s >= v)
            {
                return Err(format!(
                    "replan.slow_down: until_t must be finite and tool_speed_m_s finite and at least limits.tool_speed_m_s ({v})"
                ));
            }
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
