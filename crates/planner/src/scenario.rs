//! Scenario files: what to grind, with which robot standing where, under which limits.
//! Parsed with serde, then validated once; a `Scenario` that exists is valid.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use kinematics::{CollisionModel, Plane, Robot, RobotDescription};
use nalgebra::{Vector2, Vector3};
use serde::Deserialize;
use zmp::{ProcessParams, SupportPolygon, Surface};

pub use plan_format::band::ForceBand;
pub use plan_format::{Limits, Mode, Split, Stroke};

/// A scenario error: the file, the field, and what is wrong with it.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {field}: {reason}")]
pub struct ScenarioError {
    pub file: String,
    pub field: String,
    pub reason: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    robot: PathBuf,
    placement: RawPlacement,
    surface: RawSurface,
    #[serde(default)]
    room: RawRoom,
    region: RawRegion,
    #[serde(default)]
    tool: RawTool,
    process: RawProcess,
    limits: RawLimits,
    #[serde(default)]
    mode: Mode,
    #[serde(default)]
    split: Split,
    #[serde(default)]
    stroke: Stroke,
    #[serde(default)]
    map: RawMap,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlacement {
    /// Distance from S to the wall / plane along its normal (m); ignored for ceiling/ground.
    #[serde(default)]
    distance_m: Option<f64>,
    #[serde(default)]
    lateral_m: f64,
    /// Height of a prismatic joint (V1's slider): a number, or "free".
    #[serde(default)]
    slider_m: Option<SliderSetting>,
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(untagged)]
enum SliderSetting {
    Height(f64),
    Word(FreeWord),
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum FreeWord {
    Free,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase", tag = "kind")]
enum RawSurface {
    Wall,
    Ceiling {
        height_m: f64,
    },
    Ground,
    Plane {
        point: [f64; 3],
        normal: [f64; 3],
        x_hint: [f64; 3],
    },
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRoom {
    /// Ceiling height for collision checks (m); none if omitted.
    #[serde(default)]
    ceiling_height_m: Option<f64>,
    /// Neighbouring walls across the worked wall or plane, at these surface x coordinates
    /// (m): [left, right] corners of the room.
    #[serde(default)]
    side_walls_u_m: Option<[f64; 2]>,
    /// Further room planes (a pillar face, a cupboard front), in S.
    #[serde(default)]
    planes: Vec<RawPlane>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlane {
    name: String,
    point: [f64; 3],
    /// Into the room (free space).
    normal: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRegion {
    /// [min, max] along the surface x axis (m): the region, or with `polygon_m` the
    /// rectangle its outline is clipped to.
    #[serde(default)]
    u_m: Option<[f64; 2]>,
    /// [min, max] along the surface y axis (m).
    #[serde(default)]
    v_m: Option<[f64; 2]>,
    /// The region's outline, [u, v] vertices (m).
    #[serde(default)]
    polygon_m: Option<Vec<[f64; 2]>>,
    /// Polygons cut out of the region (a window, a socket, a pipe).
    #[serde(default)]
    keep_outs_m: Vec<Vec<[f64; 2]>>,
    /// How far the disc may grind past each edge: one number, or [left, right, bottom, top]
    /// (u min, u max, v min, v max).
    #[serde(default)]
    overrun_m: Option<RawOverrun>,
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(untagged)]
enum RawOverrun {
    All(f64),
    Edges([f64; 4]),
    Word(AutoWord),
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum AutoWord {
    Auto,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawTool {
    #[serde(default)]
    disc_diameter_m: Option<f64>,
    #[serde(default)]
    overlap_m: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProcess {
    normal_force_n: RawBand,
    friction_coefficient: RawBand,
    #[serde(default)]
    torque_nm: f64,
}

/// A process value, or a band `[low, high]` the plan must hold for (docs/robust-band.md).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(untagged)]
enum RawBand {
    One(f64),
    Band([f64; 2]),
}

/// A value of `raw` checked like [`in_range`], and for a band both ends so and low ≤ high:
/// the band (a value is the band of zero width) and whether it was given as one.
fn band_in_range(
    file: &str,
    field: &str,
    raw: RawBand,
    lo: f64,
    hi: f64,
) -> Result<([f64; 2], bool), ScenarioError> {
    match raw {
        RawBand::One(v) => in_range(file, field, v, lo, hi).map(|v| ([v, v], false)),
        RawBand::Band([a, b]) => {
            let a = in_range(file, &format!("{field}[0]"), a, lo, hi)?;
            let b = in_range(file, &format!("{field}[1]"), b, lo, hi)?;
            if a > b {
                return Err(err(
                    file,
                    field,
                    format!("[{a}, {b}]: a band is [low, high], and {a} is above {b}"),
                ));
            }
            Ok(([a, b], true))
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLimits {
    tool_speed_m_s: f64,
    #[serde(default)]
    tool_accel_m_s2: Option<f64>,
    critical_percent: f64,
    #[serde(default = "default_static")]
    static_percent: f64,
    stop_distance_m: f64,
    segment_m: f64,
    #[serde(default = "default_clearance")]
    clearance_m: f64,
    #[serde(default = "default_contact_tolerance")]
    contact_tolerance_m: f64,
}

fn default_clearance() -> f64 {
    0.02
}

fn default_contact_tolerance() -> f64 {
    0.001
}

fn default_static() -> f64 {
    25.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMap {
    #[serde(default = "default_map_accel")]
    accel_m_s2: f64,
    #[serde(default)]
    grid: RawGrid,
}

impl Default for RawMap {
    fn default() -> Self {
        RawMap {
            accel_m_s2: default_map_accel(),
            grid: RawGrid::default(),
        }
    }
}

fn default_map_accel() -> f64 {
    1.0
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawGrid {
    /// polar (default) or rect.
    #[serde(default)]
    kind: GridKind,
    #[serde(default)]
    centre_m: Option<[f64; 2]>,
    #[serde(default)]
    radius_m: Option<f64>,
    #[serde(default)]
    rings: Option<usize>,
    #[serde(default)]
    spokes: Option<usize>,
    #[serde(default)]
    nu: Option<usize>,
    #[serde(default)]
    nv: Option<usize>,
}

#[derive(Debug, Deserialize, Default, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum GridKind {
    #[default]
    Polar,
    Rect,
}

/// Map settings of a scenario.
#[derive(Debug, Clone, Copy)]
pub struct MapSettings {
    pub accel_m_s2: f64,
    pub grid: zmp::maps::Grid,
}

/// A validated scenario with its robot loaded.
pub struct Scenario {
    pub path: PathBuf,
    /// Shared with the trajectories planned from it.
    pub robot_desc: Arc<RobotDescription>,
    /// The robot with the slider locked if the scenario fixes it.
    pub robot: Robot,
    /// The robot's effort and acceleration limits as the rows use them (from `robot`).
    pub actuators: crate::constraints::ActuatorLimits,
    pub slider_m: Option<f64>,
    pub polygon: SupportPolygon,
    pub surface: Surface,
    /// Room planes for collision; `planes[contact_plane]` is the worked surface.
    pub planes: Vec<Plane>,
    pub contact_plane: usize,
    /// The region's bounding box: the region itself unless `region_shape` is given.
    pub region_min: Vector2<f64>,
    pub region_max: Vector2<f64>,
    /// A region that is not a plain rectangle (an outline, keep-outs); `None`: the box.
    pub region_shape: Option<crate::region::RegionShape>,
    /// How far the disc's footprint may reach past each region edge, [left, right, bottom,
    /// top] (u min, u max, v min, v max; m, 0 to the disc radius).
    pub overrun_m: [f64; 4],
    pub disc_diameter_m: f64,
    pub overlap_m: f64,
    /// The process; for a band, at the band's centre (what the samples report).
    pub process: ProcessParams,
    /// The normal force and friction band the plan must hold for, if one was given.
    pub band: Option<ForceBand>,
    pub limits: Limits,
    pub mode: Mode,
    pub split: Split,
    pub stroke: Stroke,
    pub map: MapSettings,
}

impl Scenario {
    pub fn collision(&self) -> &CollisionModel {
        &self.robot_desc.collision
    }

    /// Collision environment: the room's planes, the tool allowed to touch the worked surface.
    pub fn collision_scene(&self) -> kinematics::CollisionScene<'_> {
        kinematics::CollisionScene {
            model: self.collision(),
            planes: &self.planes,
            contact_plane: Some(self.contact_plane),
        }
    }

    /// What the clearance checks demand.
    pub fn clearance_rules(&self) -> crate::clearance::ClearanceRules {
        crate::clearance::ClearanceRules {
            clearance_m: self.limits.clearance_m,
            contact_tolerance_m: self.limits.contact_tolerance_m,
        }
    }

    /// IK target with the tool at `point` (S) and the disc flat on the worked surface.
    pub fn tool_target(&self, point: &Vector3<f64>) -> kinematics::IkTarget {
        kinematics::IkTarget {
            position: *point,
            axis: self.surface.tool_axis(),
        }
    }

    /// What verify and the trajectory need of the robot: the one planned with (slider locked),
    /// its support polygon and collision geometry, shared (no file is read again).
    pub fn model(&self) -> model::Model {
        model::Model {
            robot: self.robot.clone(),
            polygon: self.polygon.clone(),
            collision: Some(self.robot_desc.clone()),
        }
    }

    /// The robot's seed posture with the slider at the scenario's height.
    pub fn home_q(&self) -> kinematics::JointVector {
        let mut q = self.robot_desc.home_q;
        if let (Some(h), Some(i)) = (self.slider_m, self.robot.first_prismatic()) {
            q[i] = h;
        }
        q
    }

    /// Where the robot's centre line (S) meets the surface, in surface coordinates.
    pub fn robot_centre_uv(&self) -> Vector2<f64> {
        self.surface.coordinates(&Vector3::zeros())
    }

    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        Self::load_with(path, &Overrides::default())
    }

    /// Parses and validates scenario text; `path` names it and anchors relative paths.
    pub fn from_str(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        Self::from_source(text, path, path.parent().unwrap_or(Path::new(".")))
    }

    /// [`Scenario::from_str`] for text that is not a file (an inline request): `path` only
    /// names it (in errors and as [`Scenario::path`]), relative paths resolve against `dir`.
    pub fn from_source(text: &str, path: &Path, dir: &Path) -> Result<Scenario, ScenarioError> {
        Self::from_source_with(text, path, dir, &Overrides::default())
    }

    /// [`Scenario::from_source`] with `overrides` replacing the text's own values before the
    /// one validation, so an override is range-checked exactly as the file's value would be; an
    /// error about an overridden value says so in its field
    /// ([`ScenarioError::is_about_an_override`]).
    pub fn from_source_with(
        text: &str,
        path: &Path,
        dir: &Path,
        overrides: &Overrides,
    ) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let mut raw: RawScenario = parse_yaml(text, &file)?;
        overrides.apply(&mut raw);
        validate(raw, path, dir, &file).map_err(|mut e| {
            if overrides.covers(&e.field) {
                e.field.push_str(OVERRIDE_MARK);
            }
            e
        })
    }

    /// [`Scenario::load`] with `overrides` (see [`Scenario::from_source_with`]).
    pub fn load_with(path: &Path, overrides: &Overrides) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = kinematics::read_text_file(path, kinematics::MAX_MODEL_FILE_BYTES)
            .map_err(|reason| err(&file, "(file)", reason))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_source_with(&text, path, dir, overrides)
    }
}

/// Values that replace a scenario's own before it is validated: a plan request's or the
/// command line's overrides. `None` keeps the scenario's value.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    pub mode: Option<Mode>,
    pub tool_speed_m_s: Option<f64>,
    pub critical_percent: Option<f64>,
    pub stop_distance_m: Option<f64>,
    pub segment_m: Option<f64>,
}

/// Appended to the field of an error about an overridden value.
const OVERRIDE_MARK: &str = " (override)";

impl Overrides {
    fn apply(&self, raw: &mut RawScenario) {
        let l = &mut raw.limits;
        // `+ 0.0` turns a −0.0 into 0.0, so that equal requests give equal plans.
        let set = |field: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *field = v + 0.0;
            }
        };
        set(&mut l.tool_speed_m_s, self.tool_speed_m_s);
        set(&mut l.critical_percent, self.critical_percent);
        set(&mut l.stop_distance_m, self.stop_distance_m);
        set(&mut l.segment_m, self.segment_m);
        if let Some(m) = self.mode {
            raw.mode = m;
        }
    }

    /// Whether `field` (as a [`ScenarioError`] names it) holds an overridden value.
    fn covers(&self, field: &str) -> bool {
        match field {
            "limits.tool_speed_m_s" => self.tool_speed_m_s.is_some(),
            "limits.critical_percent" => self.critical_percent.is_some(),
            "limits.stop_distance_m" => self.stop_distance_m.is_some(),
            "limits.segment_m" => self.segment_m.is_some(),
            _ => false,
        }
    }
}

impl ScenarioError {
    /// Whether this is about a value an [`Overrides`] gave, not the scenario text's own.
    pub fn is_about_an_override(&self) -> bool {
        self.field.ends_with(OVERRIDE_MARK)
    }
}

/// YAML text as `T`; a syntax or shape error names its line and column (shared with job files).
pub fn parse_yaml<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &str,
) -> Result<T, ScenarioError> {
    serde_yaml_ng::from_str(text).map_err(|e| {
        let field = e
            .location()
            .map(|l| format!("line {}, column {}", l.line(), l.column()))
            .unwrap_or_else(|| "(document)".into());
        err(file, &field, e.to_string())
    })
}

/// An error naming `file` and `field`.
pub fn err(file: &str, field: &str, reason: impl Into<String>) -> ScenarioError {
    ScenarioError {
        file: file.to_string(),
        field: field.to_string(),
        reason: reason.into(),
    }
}

/// Checks `lo ≤ v ≤ hi` and finiteness.
pub fn in_range(file: &str, field: &str, v: f64, lo: f64, hi: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(err(
            file,
            field,
            format!("{v} is out of range (allowed {lo} to {hi})"),
        ))
    }
}

/// Checks `0 < v ≤ hi` and finiteness.
pub fn positive(file: &str, field: &str, v: f64, hi: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 && v <= hi {
        Ok(v)
    } else {
        Err(err(
            file,
            field,
            format!("{v} must be positive and at most {hi}"),
        ))
    }
}

fn finite3(file: &str, field: &str, v: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::new(v[0], v[1], v[2]))
    } else {
        Err(err(file, field, format!("{v:?} has a non-finite value")))
    }
}

fn validate(
    raw: RawScenario,
    path: &Path,
    base_dir: &Path,
    file: &str,
) -> Result<Scenario, ScenarioError> {
    let robot_path = base_dir.join(&raw.robot);
    let mut robot_desc =
        RobotDescription::load(&robot_path).map_err(|e| err(file, "robot", e.to_string()))?;
    let polygon =
        SupportPolygon::new(&robot_desc.support_polygon).map_err(|e| err(file, "robot", e))?;

    // Placement and slider.
    let lateral = in_range(
        file,
        "placement.lateral_m",
        raw.placement.lateral_m,
        -5.0,
        5.0,
    )?;
    let prismatic = robot_desc.robot.first_prismatic();
    let (robot, slider_m) = match (raw.placement.slider_m, prismatic) {
        (Some(SliderSetting::Height(h)), Some(i)) => {
            let (lo, hi) = (robot_desc.robot.lower[i], robot_desc.robot.upper[i]);
            let h = in_range(file, "placement.slider_m", h, lo, hi)?;
            (robot_desc.robot.with_locked_joint(i, h), Some(h))
        }
        (Some(SliderSetting::Height(_)), None) => {
            return Err(err(
                file,
                "placement.slider_m",
                "this robot has no slider (no prismatic joint); remove the field or use \"free\"",
            ));
        }
        (Some(SliderSetting::Word(FreeWord::Free)) | None, _) => (robot_desc.robot.clone(), None),
    };

    // Surface and room planes. The ground is always there.
    let ground_plane = Plane::new("ground", Vector3::zeros(), Vector3::z_axis());
    let mut planes = vec![ground_plane];
    let distance = |field: &str| -> Result<f64, ScenarioError> {
        let d = raw
            .placement
            .distance_m
            .ok_or_else(|| err(file, field, "is required for this surface"))?;
        positive(file, field, d, 5.0)
    };
    let (surface, contact_plane) = match raw.surface {
        RawSurface::Wall => {
            let d = distance("placement.distance_m")?;
            let half_length = polygon
                .vertices()
                .iter()
                .map(|v| v.x)
                .fold(f64::NEG_INFINITY, f64::max);
            if d <= half_length {
                return Err(err(
                    file,
                    "placement.distance_m",
                    format!(
                        "{d} m puts the wall inside the base (its front is at {half_length} m)"
                    ),
                ));
            }
            let s = Surface::wall(d, lateral);
            planes.push(Plane::new("wall", s.origin, s.normal));
            (s, 1)
        }
        RawSurface::Ceiling { height_m } => {
            let h = positive(file, "surface.height_m", height_m, 6.0)?;
            let s = Surface::ceiling(h, 0.0, lateral);
            planes.push(Plane::new("ceiling", s.origin, s.normal));
            (s, 1)
        }
        RawSurface::Ground => (Surface::ground(0.0, lateral), 0),
        RawSurface::Plane {
            point,
            normal,
            x_hint,
        } => {
            let p = finite3(file, "surface.point", point)?;
            let n = finite3(file, "surface.normal", normal)?;
            let x = finite3(file, "surface.x_hint", x_hint)?;
            let s = Surface::plane(p, n, x).map_err(|e| err(file, "surface", e))?;
            if s.distance_of_s() <= 0.0 {
                return Err(err(
                    file,
                    "surface.normal",
                    "the surface is behind the robot: S must be on the side the normal points to",
                ));
            }
            planes.push(Plane::new("work surface", s.origin, s.normal));
            (s, 1)
        }
    };
    if let Some(h) = raw.room.ceiling_height_m {
        let h = positive(file, "room.ceiling_height_m", h, 6.0)?;
        if !matches!(surface.kind, zmp::SurfaceKind::Ceiling) {
            planes.push(Plane::new(
                "ceiling",
                Vector3::new(0.0, 0.0, h),
                -Vector3::z_axis(),
            ));
        }
    }

    if let Some([left, right]) = raw.room.side_walls_u_m {
        if !matches!(
            surface.kind,
            zmp::SurfaceKind::Wall | zmp::SurfaceKind::Plane
        ) {
            return Err(err(
                file,
                "room.side_walls_u_m",
                "side walls stand beside a wall or plane surface; use room.planes for others",
            ));
        }
        let left = in_range(file, "room.side_walls_u_m", left, -10.0, 10.0)?;
        let right = in_range(file, "room.side_walls_u_m", right, -10.0, 10.0)?;
        if right <= left {
            return Err(err(
                file,
                "room.side_walls_u_m",
                format!("[{left}, {right}] needs left < right"),
            ));
        }
        let x = surface.x_axis;
        let at = |u: f64| surface.point(&Vector2::new(u, 0.0));
        planes.push(Plane::new(
            "left wall",
            at(left),
            nalgebra::Unit::new_normalize(x),
        ));
        planes.push(Plane::new(
            "right wall",
            at(right),
            nalgebra::Unit::new_normalize(-x),
        ));
    }
    for (i, p) in raw.room.planes.iter().enumerate() {
        let field = format!("room.planes[{i}]");
        let point = finite3(file, &format!("{field}.point"), p.point)?;
        let n = finite3(file, &format!("{field}.normal"), p.normal)?;
        if n.norm() <= 1e-9 {
            return Err(err(file, &format!("{field}.normal"), "must not be zero"));
        }
        let plane = Plane::new(&p.name, point, nalgebra::Unit::new_normalize(n));
        if plane.signed_distance(&Vector3::new(0.0, 0.0, 0.5)) <= 0.0 {
            return Err(err(
                file,
                &field,
                "the robot's base is behind this plane: its normal must point into the room",
            ));
        }
        planes.push(plane);
    }

    // Region.
    let (shape, [u0, u1], [v0, v1]) = region_of(file, &raw.region)?;
    // Tool and process.
    let disc = positive(
        file,
        "tool.disc_diameter_m",
        raw.tool
            .disc_diameter_m
            .unwrap_or(robot_desc.disc_diameter_m),
        1.0,
    )?;
    if disc != robot_desc.disc_diameter_m {
        // The collision model's disc is the one this scenario grinds with.
        let thickness = robot_desc.disc_thickness_m;
        robot_desc
            .set_disc(kinematics::Disc {
                diameter_m: disc,
                thickness_m: thickness,
            })
            .map_err(|e| err(file, "tool.disc_diameter_m", e.to_string()))?;
    }
    let overlap = in_range(
        file,
        "tool.overlap_m",
        raw.tool.overlap_m.unwrap_or(0.2 * disc),
        0.0,
        disc,
    )?;
    if overlap >= disc {
        return Err(err(
            file,
            "tool.overlap_m",
            format!("{overlap} must be smaller than the disc diameter {disc}"),
        ));
    }
    let checked = |edges: [f64; 4]| -> Result<[f64; 4], ScenarioError> {
        let mut out = [0.0; 4];
        for (o, v) in out.iter_mut().zip(edges) {
            *o = in_range(file, "region.overrun_m", v, 0.0, disc / 2.0)?;
        }
        Ok(out)
    };
    let overrun_m = match raw.region.overrun_m {
        // Not yet `auto` by default: passes reaching the edges of the bundled walls run into
        // stretches the joint path cannot follow, which needs the planner to switch IK branch
        // there first (issue 11).
        None => [0.0; 4],
        Some(RawOverrun::Word(AutoWord::Auto)) => open_edge_overrun(
            &surface,
            &planes,
            contact_plane,
            [u0, u1, v0, v1],
            disc / 2.0,
        ),
        Some(RawOverrun::All(v)) => checked([v; 4])?,
        Some(RawOverrun::Edges(e)) => checked(e)?,
    };
    let (force, force_band) = band_in_range(
        file,
        "process.normal_force_n",
        raw.process.normal_force_n,
        0.0,
        500.0,
    )?;
    let (friction, friction_band) = band_in_range(
        file,
        "process.friction_coefficient",
        raw.process.friction_coefficient,
        0.0,
        2.0,
    )?;
    // A band plans for its corners and reports its centre; one value is itself.
    let band = (force_band || friction_band).then_some(ForceBand {
        normal_force_n: force,
        friction_coefficient: friction,
    });
    let (normal_force_n, friction_coefficient) =
        band.map_or((force[0], friction[0]), |b| b.centre());
    let process = ProcessParams {
        normal_force_n,
        friction_coefficient,
        torque_nm: in_range(file, "process.torque_nm", raw.process.torque_nm, 0.0, 100.0)?,
        spindle_sign: robot_desc.spindle_sign,
    };

    // Limits.
    let l = &raw.limits;
    let static_percent = in_range(file, "limits.static_percent", l.static_percent, 0.0, 99.0)?;
    let limits = Limits {
        tool_speed_m_s: positive(file, "limits.tool_speed_m_s", l.tool_speed_m_s, 5.0)?,
        tool_accel_m_s2: match l.tool_accel_m_s2 {
            Some(a) => Some(positive(file, "limits.tool_accel_m_s2", a, 100.0)?),
            None => None,
        },
        critical_percent: in_range(
            file,
            "limits.critical_percent",
            l.critical_percent,
            0.0,
            99.0,
        )?,
        static_percent,
        stop_distance_m: positive(file, "limits.stop_distance_m", l.stop_distance_m, 1.0)?,
        segment_m: positive(file, "limits.segment_m", l.segment_m, 0.05)?,
        clearance_m: positive(file, "limits.clearance_m", l.clearance_m, 0.5)?,
        contact_tolerance_m: positive(
            file,
            "limits.contact_tolerance_m",
            l.contact_tolerance_m,
            0.01,
        )?,
    };
    if limits.segment_m < 1e-4 {
        return Err(err(
            file,
            "limits.segment_m",
            format!(
                "{} is below 0.1 mm, finer than any controller needs",
                limits.segment_m
            ),
        ));
    }

    // Map grid (defaults: polar over the region's circumscribed circle).
    let g = &raw.map.grid;
    let centre = g
        .centre_m
        .map(|c| Vector2::new(c[0], c[1]))
        .unwrap_or(Vector2::new((u0 + u1) / 2.0, (v0 + v1) / 2.0));
    let grid = match g.kind {
        GridKind::Polar => zmp::maps::Grid::Polar {
            centre,
            radius: g
                .radius_m
                .unwrap_or(0.5 * ((u1 - u0).powi(2) + (v1 - v0).powi(2)).sqrt()),
            rings: g.rings.unwrap_or(25),
            spokes: g.spokes.unwrap_or(72),
        },
        GridKind::Rect => zmp::maps::Grid::Rect {
            min: Vector2::new(u0, v0),
            max: Vector2::new(u1, v1),
            nu: g.nu.unwrap_or(50),
            nv: g.nv.unwrap_or(50),
        },
    };
    grid.validate().map_err(|e| err(file, "map.grid", e))?;
    let map = MapSettings {
        accel_m_s2: positive(file, "map.accel_m_s2", raw.map.accel_m_s2, 50.0)?,
        grid,
    };

    Ok(Scenario {
        path: path.to_path_buf(),
        robot_desc: Arc::new(robot_desc),
        actuators: crate::constraints::ActuatorLimits::of(&robot),
        robot,
        slider_m,
        polygon,
        surface,
        planes,
        contact_plane,
        region_min: Vector2::new(u0, v0),
        region_max: Vector2::new(u1, v1),
        region_shape: shape,
        overrun_m,
        disc_diameter_m: disc,
        overlap_m: overlap,
        process,
        band,
        limits,
        mode: raw.mode,
        split: raw.split,
        stroke: raw.stroke,
        map,
    })
}

/// A region's rectangle `u_m` × `v_m` (min < max in both), checked.
fn rectangle_of(
    file: &str,
    u: [f64; 2],
    v: [f64; 2],
) -> Result<([f64; 2], [f64; 2]), ScenarioError> {
    let [u0, u1] = u;
    let [v0, v1] = v;
    for (f, x) in [
        ("region.u_m", u0),
        ("region.u_m", u1),
        ("region.v_m", v0),
        ("region.v_m", v1),
    ] {
        in_range(file, f, x, -10.0, 10.0)?;
    }
    // Both are finite (checked above).
    if u1 <= u0 {
        return Err(err(
            file,
            "region.u_m",
            format!("[{u0}, {u1}] has zero or negative size (need min < max)"),
        ));
    }
    if v1 <= v0 {
        return Err(err(
            file,
            "region.v_m",
            format!("[{v0}, {v1}] has zero or negative size (need min < max)"),
        ));
    }
    Ok((u, v))
}

/// A polygon field checked: simple, every vertex within ±10 m; faults name the vertex
/// (`field[i]`).
fn polygon_of(
    file: &str,
    field: &str,
    vertices: &[[f64; 2]],
) -> Result<crate::polygon::Polygon, ScenarioError> {
    polygon_field(file, field, vertices, [-10.0, 10.0], [-10.0, 10.0])
}

/// A polygon field checked: simple (faults name the vertex, `field[i]`), every vertex's u in
/// `u_range` and v in `v_range` (shared with job files); counter-clockwise.
pub fn polygon_field(
    file: &str,
    field: &str,
    vertices: &[[f64; 2]],
    u_range: [f64; 2],
    v_range: [f64; 2],
) -> Result<crate::polygon::Polygon, ScenarioError> {
    let poly = crate::polygon::check_simple(vertices).map_err(|f| {
        let at = f
            .vertex
            .map_or(field.to_string(), |i| format!("{field}[{i}]"));
        err(file, &at, f.reason)
    })?;
    for (i, v) in vertices.iter().enumerate() {
        let at = format!("{field}[{i}]");
        in_range(file, &at, v[0], u_range[0], u_range[1])?;
        in_range(file, &at, v[1], v_range[0], v_range[1])?;
    }
    Ok(poly)
}

/// The most keep-outs a region may have.
pub const MAX_KEEP_OUTS: usize = 200;

/// A region's shape (none: a plain rectangle) and its bounding box's u and v ranges.
type RegionOf = (Option<crate::region::RegionShape>, [f64; 2], [f64; 2]);

/// The region: a rectangle (`u_m`, `v_m`; no shape), or an outline (`polygon_m`, clipped to
/// `u_m` × `v_m` if given too) and keep-outs cutting it; with its bounding box.
fn region_of(file: &str, raw: &RawRegion) -> Result<RegionOf, ScenarioError> {
    let rect = match (raw.u_m, raw.v_m) {
        (Some(u), Some(v)) => Some(rectangle_of(file, u, v)?),
        (None, None) => None,
        (Some(_), None) => return Err(err(file, "region.v_m", "is required with region.u_m")),
        (None, Some(_)) => return Err(err(file, "region.u_m", "is required with region.v_m")),
    };
    let outline = match &raw.polygon_m {
        Some(p) => Some(polygon_of(file, "region.polygon_m", p)?),
        None => None,
    };
    // Every keep-out's edges meet every pass: bounded like a polygon's vertices.
    if raw.keep_outs_m.len() > MAX_KEEP_OUTS {
        return Err(err(
            file,
            "region.keep_outs_m",
            format!(
                "has {} keep-outs, at most {MAX_KEEP_OUTS}",
                raw.keep_outs_m.len()
            ),
        ));
    }
    let keep_outs = raw
        .keep_outs_m
        .iter()
        .enumerate()
        .map(|(i, k)| polygon_of(file, &format!("region.keep_outs_m[{i}]"), k))
        .collect::<Result<Vec<_>, _>>()?;
    let corners =
        |([u0, u1], [v0, v1]): ([f64; 2], [f64; 2])| (Vector2::new(u0, v0), Vector2::new(u1, v1));
    let shape = match (outline, rect) {
        (None, None) => {
            return Err(err(
                file,
                "region",
                "needs u_m and v_m (a rectangle) or polygon_m (an outline)",
            ))
        }
        (None, Some(r)) if keep_outs.is_empty() => return Ok((None, r.0, r.1)),
        (None, Some(r)) => {
            let (lo, hi) = corners(r);
            crate::region::RegionShape {
                outline: crate::polygon::Polygon::rectangle(&lo, &hi),
                clip: None,
                keep_outs,
            }
        }
        (Some(outline), clip) => crate::region::RegionShape {
            outline,
            clip: clip.map(corners),
            keep_outs,
        },
    };
    let (lo, hi) = shape.bbox();
    if hi.x <= lo.x || hi.y <= lo.y {
        return Err(err(
            file,
            "region.u_m",
            "the rectangle u_m × v_m does not overlap region.polygon_m",
        ));
    }
    // A keep-out that cuts nothing is a typo, not a no-op.
    let uncut = crate::region::RegionShape {
        keep_outs: Vec::new(),
        ..shape.clone()
    };
    let full = uncut.area();
    for (i, k) in shape.keep_outs.iter().enumerate() {
        let one = crate::region::RegionShape {
            keep_outs: vec![k.clone()],
            ..uncut.clone()
        };
        if one.area() >= full - 1e-12 {
            return Err(err(
                file,
                &format!("region.keep_outs_m[{i}]"),
                "lies outside the region: it cuts nothing out of it",
            ));
        }
    }
    if shape.area() <= 1e-9 {
        return Err(err(
            file,
            "region.keep_outs_m",
            "the keep-outs cut away the whole region",
        ));
    }
    Ok((Some(shape), [lo.x, hi.x], [lo.y, hi.y]))
}

/// Overrun of each region edge ([u min, u max, v min, v max]) a round disc may use: the disc radius `r`
/// where the surface goes on past the edge, less where another room plane (the floor, the
/// ceiling, a side wall) meets the surface closer than that — 0 at a physical corner. The
/// distance is measured along the surface from both ends of the edge.
pub fn open_edge_overrun(
    surface: &Surface,
    planes: &[Plane],
    work: usize,
    [u0, u1, v0, v1]: [f64; 4],
    r: f64,
) -> [f64; 4] {
    let edges = [
        ([(u0, v0), (u0, v1)], Vector2::new(-1.0, 0.0)),
        ([(u1, v0), (u1, v1)], Vector2::new(1.0, 0.0)),
        ([(u0, v0), (u1, v0)], Vector2::new(0.0, -1.0)),
        ([(u0, v1), (u1, v1)], Vector2::new(0.0, 1.0)),
    ];
    edges.map(|(ends, out)| {
        let t = surface.direction(&out);
        let mut room = r;
        for (k, plane) in planes.iter().enumerate() {
            let closing = -plane.normal.dot(&t);
            if k == work || closing <= 1e-12 {
                continue; // the surface itself, or a plane the edge does not move towards
            }
            for (u, v) in ends {
                let d = plane.signed_distance(&surface.point(&Vector2::new(u, v)));
                room = room.min(d / closing);
            }
        }
        room.clamp(0.0, r)
    })
}
