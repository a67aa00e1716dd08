//! A scenario as read from YAML: every part's fields as the file gives them, with their
//! defaults; nothing is checked here (the `validate`, `site` and `region` modules do).

use std::path::PathBuf;

use serde::Deserialize;

use crate::settings::{Mode, Split, Stroke};

/// A whole scenario as the file gives it (docs/scenario-format.md), or as built in code.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// The robot's sidecar (which names its URDF), relative to the scenario.
    pub robot: PathBuf,
    /// Where the robot stands.
    pub placement: PlacementSpec,
    /// The worked surface.
    pub surface: SurfaceSpec,
    /// The room's other planes.
    #[serde(default)]
    pub room: RoomSpec,
    /// What to grind.
    pub region: RegionSpec,
    /// The disc.
    #[serde(default)]
    pub tool: ToolSpec,
    /// The grinding process: force, friction, torque.
    pub process: ProcessSpec,
    /// The speed, stability and clearance limits.
    pub limits: LimitsSpec,
    /// The time scaling.
    #[serde(default)]
    pub mode: Mode,
    /// How the region is split into sub-paths.
    #[serde(default)]
    pub split: Split,
    /// Which way the strokes run.
    #[serde(default)]
    pub stroke: Stroke,
    /// How the stability maps are drawn.
    #[serde(default)]
    pub map: MapSpec,
}

/// Where the robot stands in front of the surface.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlacementSpec {
    /// Distance from S to the wall / plane along its normal (m); ignored for ceiling/ground.
    #[serde(default)]
    pub distance_m: Option<f64>,
    /// Where the robot's centre line meets the surface, along surface x (m).
    #[serde(default)]
    pub lateral_m: f64,
    /// Height of a prismatic joint (V1's slider): a number, or "free".
    #[serde(default)]
    pub slider_m: Option<SliderSpec>,
}

/// The slider's setting: locked at a height, or free.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(untagged)]
pub enum SliderSpec {
    /// Locked at this height (m).
    Height(f64),
    /// The word `free`: the planner moves it.
    Word(FreeWord),
}

/// The word `free`.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
pub enum FreeWord {
    /// `free`.
    Free,
}

/// Which surface is ground: its `kind` and where it is.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase", tag = "kind")]
pub enum SurfaceSpec {
    /// The wall in front of the robot (at `placement.distance_m`).
    Wall,
    /// The ceiling above it.
    Ceiling {
        /// Its height above the floor (m).
        height_m: f64,
    },
    /// The floor.
    Ground,
    /// Any plane, in S.
    Plane {
        /// A point on it (m).
        point: [f64; 3],
        /// Its normal, into the room.
        normal: [f64; 3],
        /// The direction surface x (u) follows, projected on the plane.
        x_hint: [f64; 3],
    },
}

/// The room's planes besides the worked surface and the ground, all kept clear of.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoomSpec {
    /// Ceiling height for collision checks (m); none if omitted.
    #[serde(default)]
    pub ceiling_height_m: Option<f64>,
    /// Neighbouring walls across the worked wall or plane, at these surface x coordinates
    /// (m): [left, right] corners of the room.
    #[serde(default)]
    pub side_walls_u_m: Option<[f64; 2]>,
    /// Further room planes (a pillar face, a cupboard front), in S.
    #[serde(default)]
    pub planes: Vec<PlaneSpec>,
}

/// A named room plane, in S.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneSpec {
    /// What errors and collisions call it.
    pub name: String,
    /// A point on it (m).
    pub point: [f64; 3],
    /// Into the room (free space).
    pub normal: [f64; 3],
}

/// The region to grind, in surface coordinates: a rectangle or an outline, less keep-outs.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionSpec {
    /// [min, max] along the surface x axis (m): the region, or with `polygon_m` the
    /// rectangle its outline is clipped to.
    #[serde(default)]
    pub u_m: Option<[f64; 2]>,
    /// [min, max] along the surface y axis (m).
    #[serde(default)]
    pub v_m: Option<[f64; 2]>,
    /// The region's outline, [u, v] vertices (m).
    #[serde(default)]
    pub polygon_m: Option<Vec<[f64; 2]>>,
    /// Polygons cut out of the region (a window, a socket, a pipe).
    #[serde(default)]
    pub keep_outs_m: Vec<Vec<[f64; 2]>>,
    /// How far the disc may grind past each edge: one number, or [left, right, bottom, top]
    /// (u min, u max, v min, v max).
    #[serde(default)]
    pub overrun_m: Option<OverrunSpec>,
}

impl RegionSpec {
    /// The rectangle `u_m` × `v_m`, no keep-outs, no overrun.
    pub fn rectangle(u_m: [f64; 2], v_m: [f64; 2]) -> RegionSpec {
        RegionSpec {
            u_m: Some(u_m),
            v_m: Some(v_m),
            ..RegionSpec::default()
        }
    }
}

/// How far the disc may grind past the region's edges (m, each 0 to the disc radius).
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(untagged)]
pub enum OverrunSpec {
    /// The same past every edge.
    All(f64),
    /// [left, right, bottom, top] (u min, u max, v min, v max).
    Edges([f64; 4]),
    /// The word `auto`: the radius where the surface goes on past an edge, 0 where it ends.
    Word(AutoWord),
}

/// The word `auto`.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
pub enum AutoWord {
    /// `auto`.
    Auto,
}

/// The disc: its diameter and the passes' overlap (the robot's own where omitted).
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ToolSpec {
    /// Disc diameter (m).
    #[serde(default)]
    pub disc_diameter_m: Option<f64>,
    /// How much neighbouring passes overlap (m).
    #[serde(default)]
    pub overlap_m: Option<f64>,
    /// How the removal rate is spread under the disc (docs/removal.md): `uniform` (the
    /// default) or `preston`.
    #[serde(default)]
    pub influence: Option<plan_format::removal::Influence>,
}

/// The grinding process: normal force and friction (each a value or a band) and torque.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessSpec {
    /// Normal force the disc presses with (N).
    pub normal_force_n: BandSpec,
    /// Coulomb friction coefficient between disc and surface.
    pub friction_coefficient: BandSpec,
    /// Spindle reaction torque (N·m).
    #[serde(default)]
    pub torque_nm: f64,
    /// Least removal that clears the coating (nominal passes, docs/removal.md; default 0.75).
    #[serde(default)]
    pub removal_min: Option<f64>,
    /// Most removal before the substrate is gouged (default 1.5).
    #[serde(default)]
    pub removal_max: Option<f64>,
}

/// A process value, or a band `[low, high]` the plan must hold for (docs/robust-band.md).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(untagged)]
pub enum BandSpec {
    /// One value.
    One(f64),
    /// Every value from the first to the second.
    Band([f64; 2]),
}

/// The limits as the file gives them: tool speed (and acceleration), λ_DC, the static limit,
/// the stop distance, Δs, the clearances.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Tool speed limit (m/s).
    pub tool_speed_m_s: f64,
    /// Tool acceleration limit (m/s²), if any.
    #[serde(default)]
    pub tool_accel_m_s2: Option<f64>,
    /// The critical lines λ_DC (% of the support polygon).
    pub critical_percent: f64,
    /// Static limit (%): the least margin any pose may have at rest.
    #[serde(default = "default_static")]
    pub static_percent: f64,
    /// Tool travel of an emergency stop (m).
    pub stop_distance_m: f64,
    /// Longest path segment Δs (m).
    pub segment_m: f64,
    /// Clearance kept from every plane in the air (m).
    #[serde(default = "default_clearance")]
    pub clearance_m: f64,
    /// How far disc and grinder may reach behind the worked surface (m).
    #[serde(default = "default_contact_tolerance")]
    pub contact_tolerance_m: f64,
    /// How far a blend may cut a zigzag corner in contact (m, 0 to 0.05; 0: stop there).
    #[serde(default)]
    pub corner_tolerance_m: Option<f64>,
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

/// The stability maps' settings: the tool acceleration they apply and their grid.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    /// Tool acceleration the maps apply (m/s²).
    #[serde(default = "default_map_accel")]
    pub accel_m_s2: f64,
    /// The maps' grid.
    #[serde(default)]
    pub grid: GridSpec,
}

impl Default for MapSpec {
    fn default() -> Self {
        MapSpec {
            accel_m_s2: default_map_accel(),
            grid: GridSpec::default(),
        }
    }
}

fn default_map_accel() -> f64 {
    1.0
}

/// The stability maps' grid of tool positions.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// polar (default) or rect.
    #[serde(default)]
    pub kind: GridKind,
    /// Centre of a polar grid in surface coordinates (m).
    #[serde(default)]
    pub centre_m: Option<[f64; 2]>,
    /// Radius of a polar grid (m).
    #[serde(default)]
    pub radius_m: Option<f64>,
    /// Rings of a polar grid.
    #[serde(default)]
    pub rings: Option<usize>,
    /// Spokes of a polar grid.
    #[serde(default)]
    pub spokes: Option<usize>,
    /// Columns of a rectangular grid.
    #[serde(default)]
    pub nu: Option<usize>,
    /// Rows of a rectangular grid.
    #[serde(default)]
    pub nv: Option<usize>,
}

/// The shape of the maps' grid.
#[derive(Debug, Deserialize, Default, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum GridKind {
    /// Rings and spokes around a centre.
    #[default]
    Polar,
    /// Rows and columns over the region.
    Rect,
}
