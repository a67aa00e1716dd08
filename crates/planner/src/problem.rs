//! What to plan, as plain data: the site (the worked surface and the room's planes), the
//! region, the tool, the process (or a force band), the limits and the planner's settings.
//! A `Problem` is built from a scenario file ([`crate::Scenario`]) or in code from a
//! [`crate::ScenarioSpec`]; either way it is validated once, against the [`crate::Model`] it
//! is planned with, and trusted inside.

use kinematics::Plane;
use nalgebra::{Vector2, Vector3};
use zmp::{ProcessParams, Surface};

use crate::region::RegionShape;
use crate::settings::{ForceBand, Limits, MapSettings, Mode, RemovalTargets, Split, Stroke};

/// The worked surface and the room around it.
#[derive(Debug, Clone)]
pub struct Site {
    /// The worked surface: its frame, and the contact's geometry.
    pub surface: Surface,
    /// Room planes for collision; `planes[contact_plane]` is the worked surface.
    pub planes: Vec<Plane>,
    /// Index of the worked surface in `planes`.
    pub contact_plane: usize,
}

impl Site {
    /// Where the robot's centre line (S) meets the surface, in surface coordinates.
    pub(crate) fn robot_centre_uv(&self) -> Vector2<f64> {
        self.surface.coordinates(&Vector3::zeros())
    }
}

/// The region to grind, in surface coordinates.
#[derive(Debug, Clone)]
pub struct Region {
    /// The bounding box's near corner (m): the box is the region itself unless `shape` is
    /// given.
    pub min: Vector2<f64>,
    /// The bounding box's far corner (m).
    pub max: Vector2<f64>,
    /// A region that is not a plain rectangle (an outline, keep-outs); `None`: the box.
    pub shape: Option<RegionShape>,
    /// How far the disc's footprint may reach past each region edge, [left, right, bottom,
    /// top] (u min, u max, v min, v max; m, 0 to the disc radius).
    pub overrun_m: [f64; 4],
}

/// The grinding disc as the coverage path uses it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tool {
    /// The disc's diameter (m).
    pub disc_diameter_m: f64,
    /// How much neighbouring passes overlap (m).
    pub overlap_m: f64,
    /// How the removal rate is spread under the disc.
    pub influence: plan_format::removal::Influence,
}

/// A validated planning task.
#[derive(Debug, Clone)]
pub struct Problem {
    /// What the plan records as its scenario: the file's path, or a request's name.
    pub name: String,
    /// Where: the surface and the room.
    pub site: Site,
    /// What to grind.
    pub region: Region,
    /// The disc.
    pub tool: Tool,
    /// The process; for a band, at the band's centre (what the samples report).
    pub process: ProcessParams,
    /// The normal force and friction band the plan must hold for, if one was given.
    pub band: Option<ForceBand>,
    /// The speed, stability and clearance limits.
    pub limits: Limits,
    /// Which time scaling plans it.
    pub mode: Mode,
    /// How the passes are split into sub-paths.
    pub split: Split,
    /// The direction of the strokes.
    pub stroke: Stroke,
    /// How the stability maps are drawn.
    pub map: MapSettings,
    /// The removal every cell of the region should get.
    pub removal: RemovalTargets,
}

impl Problem {
    /// Whether the zigzag's corners are blended (a corner tolerance, optimal timing): then
    /// the layout is the even-grinding one too (passes spaced equally, side passes only as
    /// far out as the removal target needs, diagonal steps instead of reversals), since a
    /// stop in contact is what it avoids (docs/removal.md).
    pub(crate) fn blended(&self) -> bool {
        self.limits.corner_tolerance_m > 0.0 && self.mode == crate::settings::Mode::Optimal
    }

    /// What the clearance checks demand.
    pub(crate) fn clearance_rules(&self) -> ClearanceRules {
        ClearanceRules {
            clearance_m: self.limits.clearance_m,
            contact_tolerance_m: self.limits.contact_tolerance_m,
        }
    }
}

/// How a leg may approach the planes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ClearanceRules {
    /// Distance everything keeps from every plane in the air (m).
    pub(crate) clearance_m: f64,
    /// How far the disc and grinder body may reach behind the worked surface (m).
    pub(crate) contact_tolerance_m: f64,
}
