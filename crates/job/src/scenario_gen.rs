//! One placement's region as a planner scenario: the job's robot, process and limits, the
//! base at the placement, the region and its overruns. Built in code as a
//! [`ScenarioSpec`] and validated by [`Scenario::from_spec`] against the job's robot (loaded
//! once per job), so every scenario field is checked by the planner and no text is parsed.

use std::path::Path;

use planner::scenario::{
    OverrunSpec, PlacementSpec, PlaneSpec, RegionSpec, RoomSpec, SliderSpec, SurfaceSpec,
};
use planner::{Model, Scenario, ScenarioError, ScenarioSpec, Stroke};

use crate::file::{Job, SurfaceKind};
use crate::geometry::Rect;

/// Where the base stands and how V1's slider is set.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Placement {
    /// S to the surface along its normal (m): a wall's distance, a ceiling's height.
    pub distance_m: f64,
    /// Wall: where the robot's centre line meets the wall, in wall u; ceiling: S's u (m).
    pub lateral_m: f64,
    /// Ceiling: S's v (m); 0 for a wall (the base stays on its corridor line).
    pub base_v_m: f64,
    /// The slider height (m); None for a robot without a slider.
    pub slider_m: Option<f64>,
}

impl Placement {
    /// What to add to a plan's surface coordinates to get the job's: a wall scenario's
    /// frame already sits at the job's origin (`lateral_m` shifts it), a ceiling scenario's
    /// frame is above S.
    pub(crate) fn uv_offset(&self, kind: SurfaceKind) -> [f64; 2] {
        match kind {
            SurfaceKind::Wall => [0.0, 0.0],
            SurfaceKind::Ceiling | SurfaceKind::Floor => [self.lateral_m, self.base_v_m],
        }
    }
}

/// The scenario of `region` planned from `at`, with `overrun` [left, right, bottom, top];
/// `shaped`: the region as the job's slab (clipped to the outline, keep-outs cut out,
/// [`crate::shape`]), else the plain rectangle (probes).
pub(crate) fn scenario_spec(
    job: &Job,
    at: &Placement,
    region: &Rect,
    overrun: [f64; 4],
    side_walls: bool,
    shaped: bool,
) -> ScenarioSpec {
    let offset = at.uv_offset(job.kind);
    let job_region = *region;
    let ceiling = job
        .ceiling_height_m
        .is_finite()
        .then_some(job.ceiling_height_m);
    let no_room = RoomSpec::default();
    let (surface, room, mut placement, region) = match job.kind {
        SurfaceKind::Wall => {
            let room = RoomSpec {
                ceiling_height_m: ceiling,
                side_walls_u_m: side_walls.then_some([0.0, job.width_m]),
                ..no_room
            };
            let placement = PlacementSpec {
                distance_m: Some(at.distance_m),
                lateral_m: at.lateral_m,
                slider_m: None,
            };
            (SurfaceSpec::Wall, room, placement, *region)
        }
        SurfaceKind::Ceiling => {
            // The scenario's ceiling frame sits above S: the region moves by S's position.
            let ([du, dv], rel) = relative_to_s(job, at, region);
            let room = RoomSpec {
                planes: if side_walls {
                    ceiling_walls(job, du, dv)
                } else {
                    Vec::new()
                },
                ..no_room
            };
            let surface = SurfaceSpec::Ceiling {
                height_m: job.ceiling_height_m,
            };
            (surface, room, PlacementSpec::default(), rel)
        }
        SurfaceKind::Floor => {
            // The scenario's ground frame is S's x and y: the region moves by S's position.
            let (_, rel) = relative_to_s(job, at, region);
            let room = RoomSpec {
                ceiling_height_m: ceiling,
                ..no_room
            };
            (SurfaceSpec::Ground, room, PlacementSpec::default(), rel)
        }
    };
    placement.slider_m = at.slider_m.map(SliderSpec::Height);
    let mut region = if shaped {
        crate::shape::region_spec(job, &job_region, offset)
    } else {
        RegionSpec::rectangle(region.u, region.v)
    };
    region.overrun_m = Some(OverrunSpec::Edges(overrun));
    ScenarioSpec {
        robot: job.robot.clone(),
        placement,
        surface,
        room,
        region,
        tool: job.tool.clone(),
        process: job.process.clone(),
        limits: job.limits.clone(),
        mode: Default::default(),
        split: Default::default(),
        stroke: Stroke::Vertical,
        map: Default::default(),
    }
}

/// S's position in the job's surface coordinates, and `region` relative to it (a ceiling's
/// or floor's scenario frame moves with S).
fn relative_to_s(job: &Job, at: &Placement, region: &Rect) -> ([f64; 2], Rect) {
    let [du, dv] = at.uv_offset(job.kind);
    let rel = Rect::new(
        [region.u[0] - du, region.u[1] - du],
        [region.v[0] - dv, region.v[1] - dv],
    );
    ([du, dv], rel)
}

/// The four walls along a ceiling's edges as room planes in S, for S at ceiling (u, v) =
/// (`du`, `dv`): ceiling u = du − x_S, v = dv + y_S; normals into the room.
fn ceiling_walls(job: &Job, du: f64, dv: f64) -> Vec<PlaneSpec> {
    let plane = |name: &str, point: [f64; 3], normal: [f64; 3]| PlaneSpec {
        name: name.to_string(),
        point,
        normal,
    };
    vec![
        plane("wall at u = 0", [du, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        plane(
            "wall at u = max",
            [du - job.width_m, 0.0, 0.0],
            [1.0, 0.0, 0.0],
        ),
        plane("wall at v = 0", [0.0, -dv, 0.0], [0.0, 1.0, 0.0]),
        plane(
            "wall at v = max",
            [0.0, job.height_m - dv, 0.0],
            [0.0, -1.0, 0.0],
        ),
    ]
}

/// The scenario itself; `name` names it in errors.
pub(crate) fn scenario(
    job: &Job,
    robot: &Model,
    at: &Placement,
    region: &Rect,
    overrun: [f64; 4],
    side_walls: bool,
    name: &str,
) -> Result<Scenario, ScenarioError> {
    let spec = scenario_spec(job, at, region, overrun, side_walls, false);
    Scenario::from_spec(&spec, robot, Path::new(name))
}

/// [`scenario`] of a slab planned as the job's region: the outline clipped to it and the
/// keep-outs cutting it as the planner's polygons.
pub(crate) fn region_scenario(
    job: &Job,
    robot: &Model,
    at: &Placement,
    region: &Rect,
    overrun: [f64; 4],
    side_walls: bool,
    name: &str,
) -> Result<Scenario, ScenarioError> {
    let spec = scenario_spec(job, at, region, overrun, side_walls, true);
    Scenario::from_spec(&spec, robot, Path::new(name))
}
