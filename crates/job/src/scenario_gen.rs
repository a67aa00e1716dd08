//! One placement's region as a planner scenario: the job's robot, process and limits, the
//! base at the placement, the region and its overruns. Built as JSON text (valid YAML) and
//! read by `Scenario::from_source`, so every scenario field is validated by the planner.

use std::path::Path;

use planner::{Scenario, ScenarioError};
use serde_json::json;

use crate::file::Job;
use crate::geometry::Rect;

/// Where the base stands and how V1's slider is set.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Placement {
    /// S to the wall along its normal (m).
    pub distance_m: f64,
    /// Where the robot's centre line meets the wall, in wall u (m).
    pub lateral_m: f64,
    pub slider_m: Option<f64>,
}

/// The scenario text of `region` planned from `at`, with `overrun` [left, right, bottom, top].
pub fn scenario_text(
    job: &Job,
    at: &Placement,
    region: &Rect,
    overrun: [f64; 4],
    side_walls: bool,
) -> String {
    let mut room = json!({ "ceiling_height_m": job.ceiling_height_m });
    if side_walls {
        room["side_walls_u_m"] = json!([0.0, job.width_m]);
    }
    let mut placement = json!({ "distance_m": at.distance_m, "lateral_m": at.lateral_m });
    if let Some(h) = at.slider_m {
        placement["slider_m"] = json!(h);
    }
    let mut s = json!({
        "robot": job.robot,
        "placement": placement,
        "surface": { "kind": "wall" },
        "room": room,
        "region": { "u_m": region.u, "v_m": region.v, "overrun_m": overrun },
        "process": yaml_to_json(&job.process),
        "limits": yaml_to_json(&job.limits),
        "stroke": "vertical",
    });
    if let Some(t) = &job.tool {
        s["tool"] = yaml_to_json(t);
    }
    s.to_string()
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
    let text = scenario_text(job, at, region, overrun, side_walls);
    // `job.robot` is already resolved against the job file's folder.
    Scenario::from_source(&text, Path::new(name), Path::new(""))
}
