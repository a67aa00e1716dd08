//! One placement's region as a planner scenario: the job's robot, process and limits, the
//! base at the placement, the region and its overruns. Built as JSON text (valid YAML) and
//! read by `Scenario::from_source`, so every scenario field is validated by the planner.

use std::path::Path;

use planner::{Scenario, ScenarioError};
use serde_json::json;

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
    pub slider_m: Option<f64>,
}

impl Placement {
    /// What to add to a plan's surface coordinates to get the job's: a wall scenario's
    /// frame already sits at the job's origin (`lateral_m` shifts it), a ceiling scenario's
    /// frame is above S.
    pub fn uv_offset(&self, kind: SurfaceKind) -> [f64; 2] {
        match kind {
            SurfaceKind::Wall => [0.0, 0.0],
            SurfaceKind::Ceiling | SurfaceKind::Floor => [self.lateral_m, self.base_v_m],
        }
    }
}

/// The scenario text of `region` planned from `at`, with `overrun` [left, right, bottom, top];
/// `shaped`: the region as the job's slab (clipped to the outline, keep-outs cut out,
/// [`crate::shape`]), else the plain rectangle (probes).
pub fn scenario_text(
    job: &Job,
    at: &Placement,
    region: &Rect,
    overrun: [f64; 4],
    side_walls: bool,
    shaped: bool,
) -> String {
    let offset = at.uv_offset(job.kind);
    let job_region = *region;
    let (surface, room, placement, region) = match job.kind {
        SurfaceKind::Wall => {
            let mut room = json!({ "ceiling_height_m": job.ceiling_height_m });
            if side_walls {
                room["side_walls_u_m"] = json!([0.0, job.width_m]);
            }
            let placement = json!({ "distance_m": at.distance_m, "lateral_m": at.lateral_m });
            (json!({ "kind": "wall" }), room, placement, *region)
        }
        SurfaceKind::Ceiling => {
            // The scenario's ceiling frame sits above S: the region moves by S's position.
            let ([du, dv], rel) = relative_to_s(job, at, region);
            let mut room = json!({});
            if side_walls {
                room["planes"] = json!(ceiling_walls(job, du, dv));
            }
            let surface = json!({ "kind": "ceiling", "height_m": job.ceiling_height_m });
            (surface, room, json!({}), rel)
        }
        SurfaceKind::Floor => {
            // The scenario's ground frame is S's x and y: the region moves by S's position.
            let (_, rel) = relative_to_s(job, at, region);
            let mut room = json!({});
            if job.ceiling_height_m.is_finite() {
                room["ceiling_height_m"] = json!(job.ceiling_height_m);
            }
            (json!({ "kind": "ground" }), room, json!({}), rel)
        }
    };
    let mut placement = placement;
    if let Some(h) = at.slider_m {
        placement["slider_m"] = json!(h);
    }
    let mut region = if shaped {
        crate::shape::region_json(job, &job_region, offset)
    } else {
        json!({ "u_m": region.u, "v_m": region.v })
    };
    region["overrun_m"] = json!(overrun);
    let mut s = json!({
        "robot": job.robot,
        "placement": placement,
        "surface": surface,
        "room": room,
        "region": region,
        "process": yaml_to_json(&job.process),
        "limits": yaml_to_json(&job.limits),
        "stroke": "vertical",
    });
    if let Some(t) = &job.tool {
        s["tool"] = yaml_to_json(t);
    }
    s.to_string()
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
fn ceiling_walls(job: &Job, du: f64, dv: f64) -> serde_json::Value {
    let plane =
        |name: &str, p: [f64; 3], n: [f64; 3]| json!({ "name": name, "point": p, "normal": n });
    json!([
        plane("wall at u = 0", [du, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        plane(
            "wall at u = max",
            [du - job.width_m, 0.0, 0.0],
            [1.0, 0.0, 0.0]
        ),
        plane("wall at v = 0", [0.0, -dv, 0.0], [0.0, 1.0, 0.0]),
        plane(
            "wall at v = max",
            [0.0, job.height_m - dv, 0.0],
            [0.0, -1.0, 0.0]
        ),
    ])
}

fn yaml_to_json(v: &serde_yaml_ng::Value) -> serde_json::Value {
    serde_json::to_value(v).unwrap_or(serde_json::Value::Null)
}

/// The scenario itself; `name` names it in errors.
pub fn scenario(
    job: &Job,
    at: &Placement,
    region: &Rect,
    overrun: [f64; 4],
    side_walls: bool,
    name: &str,
) -> Result<Scenario, ScenarioError> {
    from_text(
        &scenario_text(job, at, region, overrun, side_walls, false),
        name,
    )
}

/// [`scenario`] of a slab planned as the job's region: the outline clipped to it and the
/// keep-outs cutting it as the planner's polygons.
pub fn region_scenario(
    job: &Job,
    at: &Placement,
    region: &Rect,
    overrun: [f64; 4],
    side_walls: bool,
    name: &str,
) -> Result<Scenario, ScenarioError> {
    from_text(
        &scenario_text(job, at, region, overrun, side_walls, true),
        name,
    )
}

fn from_text(text: &str, name: &str) -> Result<Scenario, ScenarioError> {
    // `job.robot` is already resolved against the job file's folder.
    Scenario::from_source(text, Path::new(name), Path::new(""))
}
