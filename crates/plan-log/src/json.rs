//! The JSON channels `/zmpath/plan`, `/zmpath/samples` and `/robot_description`: their
//! hand-written JSON Schemas and the messages that follow them.
//!
//! Foxglove's JSON Schema parser takes exactly one `"type"` string per property (no type
//! arrays such as `["number", "null"]`, no `$ref`, no `anyOf`), needs `"properties"` on every
//! object and a typed `"items"` on every array, and has no arrays of arrays. Hence:
//!
//! - A value the plan file writes as `null` is **left out** of the message, and its property
//!   is optional (not in `"required"`): `zmp` on lift-off, `limits.tool_accel_m_s2` when there
//!   is no cap, `resampled_rate_hz` of a plan that was not resampled. serde reads a missing
//!   `Option` field as `None`, so a sample message parses back into [`planner::Sample`].
//! - In the plan message, `robot.support_polygon` (`[[x, y], …]` in the plan file) is written
//!   as `[{"x": …, "y": …}, …]` and `robot.locked` (`[[name, value], …]`) as
//!   `[{"joint": …, "value": …}, …]`, and `uncovered[].polygon_uv` (`[[u, v], …]`) as
//!   `[{"u": …, "v": …}, …]`; `surface.region_polygon.outline` likewise, its `keep_outs`
//!   (`[[[u, v], …], …]`) and each `summary.removal.pieces[].rings` as
//!   `[{"points": [{"u": …, "v": …}, …]}, …]`.
//! - Unsigned integers have `"minimum": 0`.
//!
//! Any other `null` (serde_json writes a non-finite number as `null`) is an error.

use serde_json::{json, Map, Value};

pub(crate) const SCHEMA_ENCODING: &str = "jsonschema";
pub(crate) const MESSAGE_ENCODING: &str = "json";
pub(crate) const PLAN_SCHEMA_NAME: &str = "zmpath.Plan";
pub(crate) const SAMPLE_SCHEMA_NAME: &str = "zmpath.Sample";
/// Foxglove's URDF layer takes a robot description from a topic whose schema is named
/// `std_msgs/String` (or `std_msgs/msg/String`), and reads its string field `data`.
pub(crate) const ROBOT_DESCRIPTION_SCHEMA_NAME: &str = "std_msgs/String";

/// Keys whose `null` means "none" and is left out of a message.
const OPTIONAL_KEYS: [&str; 6] = [
    "zmp",
    "tool_accel_m_s2",
    "resampled_rate_hz",
    "detail",
    "min_air_clearance_m",
    "min_contact_clearance_m",
];

/// The `/zmpath/samples` message: the sample as in the plan file plus `plan_index`.
pub(crate) fn sample_message(
    plan_index: usize,
    sample_index: usize,
    sample: &planner::Sample,
) -> Result<Vec<u8>, String> {
    let mut value = serde_json::to_value(sample).map_err(|e| e.to_string())?;
    strip_optional_nulls(&mut value, &format!("samples[{sample_index}]"))?;
    let Value::Object(map) = &mut value else {
        return Err(format!("samples[{sample_index}] is not a JSON object"));
    };
    map.insert("plan_index".into(), json!(plan_index));
    serde_json::to_vec(&value).map_err(|e| e.to_string())
}

/// The `/robot_description` message: `{"data": <the URDF text>}`.
pub fn robot_description_message(urdf: &str) -> Result<Vec<u8>, String> {
    serde_json::to_vec(&json!({ "data": urdf })).map_err(|e| e.to_string())
}

/// The `/zmpath/plan` message: everything of the plan except its samples, plus
/// `plan_index`, `log_offset_s` (log time of the plan's t = 0) and the `request` (an
/// object).
pub(crate) fn plan_message(
    plan_index: usize,
    log_offset_s: f64,
    request: &Value,
    plan: &planner::Plan,
) -> Result<Vec<u8>, String> {
    fn value<T: serde::Serialize>(v: &T) -> Result<Value, String> {
        serde_json::to_value(v).map_err(|e| e.to_string())
    }
    let mut robot = value(&plan.robot)?;
    robot["support_polygon"] = plan
        .robot
        .support_polygon
        .iter()
        .map(|p| json!({"x": p[0], "y": p[1]}))
        .collect();
    // No type arrays in Foxglove's schemas: a joint without a limit logs 0.
    let zero_for_none =
        |v: &[Option<f64>]| -> Value { v.iter().map(|e| json!(e.unwrap_or(0.0))).collect() };
    robot["effort_limits"] = zero_for_none(&plan.robot.effort_limits);
    robot["accel_limits"] = zero_for_none(&plan.robot.accel_limits);
    robot["locked"] = plan
        .robot
        .locked
        .iter()
        .map(|(joint, v)| json!({"joint": joint, "value": v}))
        .collect();
    let mut map = Map::new();
    for (key, v) in [
        ("plan_index", json!(plan_index)),
        ("log_offset_s", json!(log_offset_s)),
        ("format", json!(plan.format)),
        ("version", json!(plan.version)),
        ("robot", robot),
        ("scenario", json!(plan.scenario)),
        ("mode", value(&plan.mode)?),
        ("limits", value(&plan.limits)?),
        ("process", value(&plan.process)?),
        ("surface", surface_message(&plan.surface)?),
        ("room", value(&plan.room)?),
        ("sub_paths", value(&plan.sub_paths)?),
        ("path", value(&plan.path)?),
        ("legs", value(&plan.legs)?),
        ("uncovered", uncovered_message(&plan.uncovered)?),
        ("summary", summary_message(&plan.summary)?),
        ("resampled_rate_hz", json!(plan.resampled_rate_hz)),
    ] {
        map.insert(key.into(), v);
    }
    let mut message = Value::Object(map);
    strip_optional_nulls(&mut message, "plan")?;
    // The request is the caller's: stored as given, not checked.
    message["request"] = request.clone();
    serde_json::to_vec(&message).map_err(|e| e.to_string())
}

/// The left-out entries with each `polygon_uv` vertex as `{"u": …, "v": …}` (no arrays of
/// arrays in Foxglove's schemas).
fn uncovered_message(uncovered: &[planner::path::Uncovered]) -> Result<Value, String> {
    let mut v = serde_json::to_value(uncovered).map_err(|e| e.to_string())?;
    for (entry, u) in v.as_array_mut().into_iter().flatten().zip(uncovered) {
        if !u.polygon_uv.is_empty() {
            entry["polygon_uv"] = u
                .polygon_uv
                .iter()
                .map(|p| json!({"u": p[0], "v": p[1]}))
                .collect();
        }
    }
    Ok(v)
}

/// Surface coordinates `[u, v]` as `{"u": …, "v": …}`.
fn uv_points(points: &[[f64; 2]]) -> Value {
    points
        .iter()
        .map(|p| json!({"u": p[0], "v": p[1]}))
        .collect()
}

/// Rings of `[u, v]` as `[{"points": [{"u": …, "v": …}, …]}, …]`.
fn uv_rings(rings: &[Vec<[f64; 2]>]) -> Value {
    rings
        .iter()
        .map(|ring| json!({"points": uv_points(ring)}))
        .collect()
}

/// The surface with a polygon region's outline and keep-outs as objects.
fn surface_message(surface: &planner::plan::SurfaceInfo) -> Result<Value, String> {
    let mut v = serde_json::to_value(surface).map_err(|e| e.to_string())?;
    if let (Some(p), Some(entry)) = (&surface.region_polygon, v.get_mut("region_polygon")) {
        entry["outline"] = uv_points(&p.outline);
        entry["keep_outs"] = uv_rings(&p.keep_outs);
    }
    Ok(v)
}

/// The summary with each removal piece's rings as objects.
fn summary_message(summary: &planner::plan::Summary) -> Result<Value, String> {
    let mut v = serde_json::to_value(summary).map_err(|e| e.to_string())?;
    let pieces = v
        .get_mut("removal")
        .and_then(|r| r.get_mut("pieces"))
        .and_then(Value::as_array_mut);
    if let (Some(removal), Some(pieces)) = (&summary.removal, pieces) {
        for (entry, piece) in pieces.iter_mut().zip(&removal.pieces) {
            entry["rings"] = uv_rings(&piece.rings);
        }
    }
    Ok(v)
}

/// Removes `null` under the [`OPTIONAL_KEYS`]; any other `null` is an error naming its path.
fn strip_optional_nulls(value: &mut Value, path: &str) -> Result<(), String> {
    match value {
        Value::Null => Err(format!("{path} is null or not a finite number")),
        Value::Object(map) => {
            map.retain(|key, v| !(v.is_null() && OPTIONAL_KEYS.contains(&key.as_str())));
            map.iter_mut()
                .try_for_each(|(key, v)| strip_optional_nulls(v, &format!("{path}.{key}")))
        }
        Value::Array(items) => items
            .iter_mut()
            .enumerate()
            .try_for_each(|(i, v)| strip_optional_nulls(v, &format!("{path}[{i}]"))),
        _ => Ok(()),
    }
}

// ---- schemas -------------------------------------------------------------------------

fn number(description: &str) -> Value {
    json!({"type": "number", "description": description})
}

fn count(description: &str) -> Value {
    json!({"type": "integer", "minimum": 0, "description": description})
}

fn text(description: &str) -> Value {
    json!({"type": "string", "description": description})
}

fn one_of(values: &[&str], description: &str) -> Value {
    json!({"type": "string", "enum": values, "description": description})
}

fn array(items: Value, description: &str) -> Value {
    json!({"type": "array", "items": items, "description": description})
}

fn numbers(description: &str) -> Value {
    array(json!({"type": "number"}), description)
}

fn vector(n: usize, description: &str) -> Value {
    json!({"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n,
           "description": description})
}

/// An object with exactly these properties, all required except `optional`.
fn object(description: &str, properties: Vec<(&str, Value)>, optional: &[&str]) -> Value {
    let required: Vec<&str> = properties
        .iter()
        .map(|(k, _)| *k)
        .filter(|k| !optional.contains(k))
        .collect();
    let properties: Map<String, Value> = properties
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
    json!({"type": "object", "description": description, "properties": properties,
           "required": required, "additionalProperties": false})
}

fn root(name: &str, mut schema: Value) -> Value {
    schema["$schema"] = json!("https://json-schema.org/draft/2020-12/schema");
    schema["title"] = json!(name);
    schema
}

/// JSON Schema of `/robot_description`: ROS's `std_msgs/String` in JSON.
pub fn robot_description_schema() -> Value {
    root(
        ROBOT_DESCRIPTION_SCHEMA_NAME,
        object(
            "The URDF of the plan's robot (robot.urdf), as read by the logger",
            vec![("data", text("the URDF file's text, unchanged"))],
            &[],
        ),
    )
}

/// JSON Schema of `/zmpath/samples` (docs/plan-format.md §4; all SI, frame S).
pub(crate) fn sample_schema() -> Value {
    let v3 = |d: &str| vector(3, d);
    root(
        SAMPLE_SCHEMA_NAME,
        object(
            "One sample of a zmpath plan (docs/plan-format.md §4), logged at the plan's \
             log_offset_s + t",
            vec![
                ("plan_index", count("index of the plan in this log (0-based)")),
                ("t", number("time since the start of the plan (s)")),
                ("s", number("path parameter (m; rad on transfer legs)")),
                ("sd", number("path speed ṡ (m/s; rad/s on transfer legs)")),
                ("sdd", number("s̈ of the segment that starts here (of the one that ends here at a leg's last sample)")),
                ("leg", count("index of the leg (plan.legs)")),
                ("q", numbers("joint positions in robot.joint_names order (rad or m)")),
                ("qd", numbers("joint velocities (rad/s or m/s)")),
                ("qdd", numbers("joint accelerations (rad/s² or m/s²)")),
                ("dq_ds", numbers("dq/ds of the joint path")),
                ("d2q_ds2", numbers("d²q/ds² of the joint path")),
                ("tool_position", v3("tool frame origin (disc centre) in S (m)")),
                ("tool_velocity", v3("tool linear velocity in S (m/s)")),
                ("contact", json!({"type": "boolean", "description": "true on grinding legs"})),
                ("force", v3("force of the surface on the tool, at contact_point (N)")),
                ("torque", v3("pure moment of the surface on the tool (N·m)")),
                ("contact_point", v3("where force acts, in S (m)")),
                ("normal_force", number("vertical ground reaction N (N); lift-off when ≤ 0")),
                ("zmp", vector(2, "ZMP (x, y) on the ground in S (m). Absent on lift-off (null in the plan file)")),
                ("s_long", number("longitudinal ZMP margin (%); -1000 on lift-off")),
                ("s_lat", number("lateral ZMP margin (%); -1000 on lift-off")),
                ("stop_s_long", number("worst longitudinal margin during an emergency stop from here (%)")),
                ("stop_s_lat", number("worst lateral margin during an emergency stop from here (%)")),
                ("tau", numbers("joint torques the actuators apply (N·m, or N for prismatic joints)")),
            ],
            &["zmp"],
        ),
    )
}

/// An array of `{"u": …, "v": …}` points.
fn uv_array(description: &str) -> Value {
    array(
        object(
            "a point in surface coordinates (m)",
            vec![("u", number("m")), ("v", number("m"))],
            &[],
        ),
        description,
    )
}

/// An array of rings, each `{"points": [{"u": …, "v": …}, …]}`.
fn rings_array(description: &str) -> Value {
    array(
        object(
            "a closed ring",
            vec![("points", uv_array("its vertices (surface coordinates, m)"))],
            &[],
        ),
        description,
    )
}

/// One corner of a band plan's `summary.band_corners`.
fn band_corner() -> Value {
    object(
        "the margins at one corner of the band (plan-format §3.9)",
        vec![
            ("normal_force_n", number("F_N at the corner (N)")),
            ("friction_coefficient", number("μ at the corner")),
            (
                "contact",
                json!({"type": "boolean", "description": "false: the disc off the surface"}),
            ),
            ("min_s_long", number("%")),
            ("min_s_lat", number("%")),
            ("min_stop_s_long", number("%")),
            ("min_stop_s_lat", number("%")),
            ("max_torque_ratio", number("largest |τ_i| / effort_i")),
            (
                "min_normal_force_n",
                number("smallest vertical ground reaction (N)"),
            ),
        ],
        &[],
    )
}

/// `summary.removal` (plan-format §3.9, docs/removal.md).
fn removal_schema() -> Value {
    let piece = object(
        "a connected piece of under-, un- or over-ground cells",
        vec![
            ("kind", one_of(&["under", "untouched", "over"], "what it got")),
            (
                "rings",
                rings_array("its outline along the cells' edges (counter-clockwise), then its holes' (clockwise); the plan file's [[[u, v], …], …]"),
            ),
            ("area_m2", number("its area (m²)")),
            ("extreme", number("the largest (over) or smallest (under, untouched) removal in it")),
            ("reason", text("why, in words")),
        ],
        &[],
    );
    object(
        "the removal over the region from the samples' contact motion; 1.0 is one pass's centre line at V_tmax; absent from a replanned remainder",
        vec![
            ("influence", one_of(&["uniform", "preston"], "how the rate is spread under the disc")),
            ("min", number("least removal that clears a cell (process.removal_min)")),
            ("max", number("most removal before a cell is over-ground (process.removal_max)")),
            ("cell_m", number("side of the raster's cells (m)")),
            ("region_m2", number("area of the region's cells (m²)")),
            ("cleared_m2", number("cells with removal ≥ min, over-ground ones included (m²)")),
            ("under_m2", number("cells touched with removal < min (m²)")),
            ("untouched_m2", number("cells never under the disc (m²)")),
            ("over_m2", number("cells with removal > max (m²)")),
            ("p95", number("95th percentile of the removal over the region's cells")),
            ("peak", number("the largest removal in the region")),
            ("pieces", array(piece, "the under-, un- and over-ground pieces")),
        ],
        &[],
    )
}

/// JSON Schema of `/zmpath/plan` (docs/plan-format.md §1–3, with the changes listed in
/// the module documentation).
pub fn plan_schema() -> Value {
    let robot = object(
        "the robot the plan is for (plan-format §3.1)",
        vec![
            ("name", text("display name")),
            ("urdf", text("absolute path of the URDF")),
            ("sidecar", text("absolute path of the robot sidecar YAML")),
            (
                "joint_names",
                array(
                    json!({"type": "string"}),
                    "the joints, in sample vector order",
                ),
            ),
            ("tool_frame", text("name of the tool body")),
            (
                "support_polygon",
                array(
                    object(
                        "a vertex in S (m)",
                        vec![("x", number("m")), ("y", number("m"))],
                        &[],
                    ),
                    "support polygon vertices, counter-clockwise (the plan file's [[x, y], …])",
                ),
            ),
            (
                "locked",
                array(
                    object(
                        "a joint held fixed",
                        vec![("joint", text("joint name")), ("value", number("m or rad"))],
                        &[],
                    ),
                    "locked joints (the plan file's [[name, value], …])",
                ),
            ),
            (
                "velocity_limits",
                numbers("joint speed limits (rad/s or m/s)"),
            ),
            (
                "effort_limits",
                numbers("joint effort limits (N·m or N); 0 where the URDF gives none (null in the plan file)"),
            ),
            (
                "accel_limits",
                numbers("joint acceleration limits (rad/s² or m/s²); 0 where the sidecar gives none (null in the plan file)"),
            ),
            ("lower_limits", numbers("joint lower limits (rad or m)")),
            ("upper_limits", numbers("joint upper limits (rad or m)")),
        ],
        &[],
    );
    let limits = object(
        "limits the plan was computed under (plan-format §3.2)",
        vec![
            ("tool_speed_m_s", number("V_tmax (m/s)")),
            (
                "tool_accel_m_s2",
                number("cap on |s̈| (m/s²); absent when there is none (null in the plan file)"),
            ),
            ("critical_percent", number("λ_DC, the critical line (%)")),
            ("static_percent", number("static limit (%)")),
            (
                "stop_distance_m",
                number("tool travel of an emergency stop (m)"),
            ),
            (
                "segment_m",
                number("largest Δs between samples on Cartesian legs (m)"),
            ),
            (
                "clearance_m",
                number("distance kept from every surface in the air (m)"),
            ),
            (
                "contact_tolerance_m",
                number("how far the disc and grinder body may reach behind the worked surface (m)"),
            ),
            (
                "corner_tolerance_m",
                number("how far a blend may cut a zigzag corner in contact (m); 0: the disc stops at every corner"),
            ),
        ],
        &["tool_accel_m_s2"],
    );
    let process = object(
        "grinding parameters (plan-format §3.3)",
        vec![
            ("normal_force_n", number("F_N (N)")),
            ("friction_coefficient", number("μ")),
            ("torque_nm", number("reaction torque T (N·m)")),
            ("spindle_sign", number("+1 or -1")),
            (
                "band",
                object(
                    "the force band the plan holds for (plan-format §3.3); absent for one value",
                    vec![
                        ("normal_force_n", vector(2, "F_N low and high (N)")),
                        ("friction_coefficient", vector(2, "μ low and high")),
                    ],
                    &[],
                ),
            ),
        ],
        &["band"],
    );
    let surface = object(
        "the worked surface (plan-format §3.4)",
        vec![
            (
                "kind",
                one_of(&["wall", "ceiling", "ground", "plane"], "surface kind"),
            ),
            ("origin", vector(3, "origin of the surface frame in S (m)")),
            ("x_axis", vector(3, "surface u axis in S")),
            ("y_axis", vector(3, "surface v axis in S")),
            ("normal", vector(3, "x_axis × y_axis, into the room")),
            (
                "region",
                vector(4, "[u_min, v_min, u_max, v_max] in surface coordinates (m)"),
            ),
            (
                "region_polygon",
                object(
                    "a region that is not a plain rectangle (plan-format §3.4); absent for one",
                    vec![
                        ("outline", uv_array("the outline, counter-clockwise (the plan file's [[u, v], …])")),
                        ("clip", vector(4, "the rectangle [u_min, v_min, u_max, v_max] the outline is clipped to; absent if none")),
                        ("keep_outs", rings_array("polygons cut out of the region (the plan file's [[[u, v], …], …])")),
                    ],
                    &["clip"],
                ),
            ),
        ],
        &["region_polygon"],
    );
    let sub_path = object(
        "a sub-path of the zigzag (plan-format §3.5)",
        vec![
            ("name", text("SE, SE1, SE2, …")),
            ("step_direction", number("+1 or -1 along path.step_axis")),
            (
                "passes",
                array(
                    json!({"type": "integer", "minimum": 0}),
                    "pass indices in travel order",
                ),
            ),
        ],
        &[],
    );
    let path = object(
        "how the coverage path was laid out (plan-format §3.6)",
        vec![
            (
                "stroke",
                one_of(&["vertical", "horizontal"], "stroke orientation"),
            ),
            (
                "split",
                one_of(&["auto", "centre-out", "none"], "split rule"),
            ),
            ("disc_diameter_m", number("m")),
            ("disc_thickness_m", number("m")),
            ("overlap_m", number("m")),
            (
                "overrun_m",
                vector(
                    4,
                    "how far the disc may grind past the left, right, bottom and top edges (m)",
                ),
            ),
            (
                "step_axis",
                vector(2, "[u, v] of the axis the passes step along"),
            ),
        ],
        &[],
    );
    let piece = object(
        "a piece of a grind leg (plan-format §3.7)",
        vec![
            ("kind", one_of(&["stroke", "step", "blend"], "piece kind")),
            (
                "pass",
                count("the pass it runs along, leads to or belongs to"),
            ),
            ("s_start", number("path position where it starts (m)")),
            ("s_end", number("path position where it ends (m)")),
        ],
        &["pass"],
    );
    let leg = object(
        "a leg, travelled rest to rest (plan-format §3.7)",
        vec![
            (
                "kind",
                one_of(&["stroke", "step", "air", "transfer", "grind"], "leg kind"),
            ),
            (
                "pieces",
                array(piece, "a grind leg's strokes, steps and blends"),
            ),
            ("sub_path", count("index into sub_paths")),
            ("first_sample", count("index of the leg's first sample")),
            ("end_sample", count("one past its last sample")),
            ("start_t", number("instant the leg starts at rest (s)")),
            ("end_t", number("instant the leg ends at rest (s)")),
        ],
        &["start_t", "end_t", "pieces"],
    );
    let uncovered = object(
        "a stretch of the region left out (plan-format §3.8)",
        vec![
            ("pass", count("pass index")),
            (
                "from_uv",
                vector(2, "surface coordinates of the first excluded probe (m)"),
            ),
            (
                "to_uv",
                vector(2, "surface coordinates of the last excluded probe (m)"),
            ),
            ("area_m2", number("m²")),
            (
                "reason",
                one_of(
                    &[
                        "unreachable",
                        "colliding",
                        "statically-unstable",
                        "unstable-while-grinding",
                        "near-singular",
                        "no-safe-transfer",
                        "torque",
                        "disc-shape",
                        "skipped",
                    ],
                    "why it is left out",
                ),
            ),
            (
                "detail",
                text("what is in the way (absent when the reason says it all)"),
            ),
            (
                "polygon_uv",
                array(
                    object(
                        "a vertex in surface coordinates (m)",
                        vec![("u", number("m")), ("v", number("m"))],
                        &[],
                    ),
                    "the part of the region the entry stands for, counter-clockwise (the plan file's [[u, v], …])",
                ),
            ),
        ],
        &["detail", "polygon_uv"],
    );
    let plane = object(
        "a plane the robot keeps clear of (plan-format §3.4b)",
        vec![
            ("name", text("ground, wall, ceiling, left wall, …")),
            ("point", vector(3, "a point of the plane in S (m)")),
            ("normal", vector(3, "unit normal into the room")),
        ],
        &[],
    );
    let room = object(
        "the planes of the room (plan-format §3.4b)",
        vec![
            ("planes", array(plane, "planes")),
            ("work_plane", count("index of the worked surface in planes")),
        ],
        &[],
    );
    let summary = object(
        "totals and minima (plan-format §3.9)",
        vec![
            ("duration_s", number("t of the last sample (s)")),
            ("path_length_m", number("tool travel (m)")),
            (
                "grinding_length_m",
                number("tool travel on contact legs (m)"),
            ),
            ("grinding_time_s", number("time on contact legs (s)")),
            ("region_area_m2", number("m²")),
            ("uncovered_area_m2", number("m²")),
            ("grinding_time_per_m2_s", number("s/m² of region covered")),
            ("min_s_long", number("%")),
            ("min_s_lat", number("%")),
            ("min_stop_s_long", number("%")),
            ("min_stop_s_lat", number("%")),
            ("max_torque_ratio", number("largest |τ_i| / effort_i over the samples")),
            ("samples_over_torque", count("samples with a torque above its limit")),
            ("min_air_clearance_m", number("smallest distance to a surface in the air (m); absent without air moves")),
            ("min_contact_clearance_m", number("deepest rigid tool point vs the worked surface in contact (m); absent without contact")),
            (
                "samples_below_critical",
                count("samples below the critical line"),
            ),
            (
                "stops_below_critical",
                count("emergency stops below the critical line"),
            ),
            ("legs", count("number of legs")),
            ("sample_count", count("number of samples")),
            ("compute_time_s", number("planning wall-clock time (s)")),
            ("split", text("how the zigzag was split")),
            (
                "band_corners",
                array(band_corner(), "band plans: the margins at each corner of process.band"),
            ),
            ("removal", removal_schema()),
        ],
        &[
            "min_air_clearance_m",
            "min_contact_clearance_m",
            "band_corners",
            "removal",
        ],
    );
    root(
        PLAN_SCHEMA_NAME,
        object(
            "A zmpath plan without its samples (docs/plan-format.md; the samples are on \
             /zmpath/samples), with its index in the log, its log-time offset and the request",
            vec![
                ("plan_index", count("index of the plan in this log (0-based)")),
                ("log_offset_s", number("log time of the plan's t = 0 (s since the log's time 0); a sample at t is logged at log_offset_s + t")),
                ("request", json!({"type": "object", "properties": {}, "description": "the request the plan was made for, as given to the logger ({} if none)"})),
                ("format", one_of(&[planner::plan::PLAN_FORMAT], "format name")),
                ("version", count("plan format version")),
                ("robot", robot),
                ("scenario", text("scenario file path as given")),
                ("mode", one_of(&["optimal", "appendix-a"], "time scaling")),
                ("limits", limits),
                ("process", process),
                ("surface", surface),
                ("room", room),
                ("sub_paths", array(sub_path, "sub-paths in travel order")),
                ("path", path),
                ("legs", array(leg, "legs in travel order")),
                ("uncovered", array(uncovered, "stretches left out")),
                ("summary", summary),
                ("resampled_rate_hz", number("rate of a resampled plan (Hz); absent for the planner's own output (null in the plan file)")),
            ],
            &["resampled_rate_hz"],
        ),
    )
}
