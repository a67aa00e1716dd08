//! Two plans into one file, read back with the mcap crate: channels, counts, sample
//! round trip, schemas, time layout and the Foxglove messages.

mod common;

use std::collections::BTreeMap;

use common::*;
use foxglove::schemas::{FrameTransform, SceneUpdate};
use foxglove::Decode;
use serde_json::{json, Value};

/// Plan 0: ceiling. Plan 1: ground, with one sample turned into a lift-off (no ZMP) so that
/// the optional-value path is exercised.
fn two_plans() -> Vec<planner::Plan> {
    let ceiling = plan_of("ceiling.yaml");
    let mut ground = plan_of("ground.yaml");
    let s = &mut ground.samples[5];
    s.zmp = None;
    s.s_long = planner::plan::LIFT_OFF_MARGIN;
    s.s_lat = planner::plan::LIFT_OFF_MARGIN;
    vec![ceiling, ground]
}

fn requests() -> Vec<Value> {
    vec![
        json!({"scenario": "examples/ceiling.yaml", "id": 1}),
        json!({"scenario": "examples/ground.yaml", "mode": null}),
    ]
}

fn write(plans: &[planner::Plan]) -> Vec<u8> {
    let tmp = temp_path("two.mcap");
    let path = tmp.path.clone();
    let mut log = plan_log::PlanLog::create(&path).expect("create");
    for (plan, request) in plans.iter().zip(requests()) {
        log.write_plan(&request, plan).expect("write_plan");
    }
    assert_eq!(log.plans_written(), plans.len());
    log.finish().expect("finish");
    std::fs::read(&path).expect("read back")
}

fn nanos(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

#[test]
fn two_plans_read_back() {
    let plans = two_plans();
    let bytes = write(&plans);
    let msgs = read_all(&bytes);

    // Channels and their encodings.
    let mut channels = BTreeMap::new();
    for m in &msgs {
        channels.insert(
            m.topic.clone(),
            (
                m.schema_name.clone(),
                m.schema_encoding.clone(),
                m.message_encoding.clone(),
            ),
        );
    }
    assert_eq!(channels.len(), 7, "{channels:?}");
    for (topic, schema, encoding, message_encoding) in [
        ("/zmpath/plan", "zmpath.Plan", "jsonschema", "json"),
        ("/zmpath/samples", "zmpath.Sample", "jsonschema", "json"),
        (
            "/zmpath/scene",
            "foxglove.SceneUpdate",
            "protobuf",
            "protobuf",
        ),
        (
            "/zmpath/zmp",
            "foxglove.SceneUpdate",
            "protobuf",
            "protobuf",
        ),
        ("/tf", "foxglove.FrameTransform", "protobuf", "protobuf"),
        (
            "/zmpath/robot",
            "foxglove.SceneUpdate",
            "protobuf",
            "protobuf",
        ),
        (
            "/robot_description",
            "std_msgs/String",
            "jsonschema",
            "json",
        ),
    ] {
        let want = (schema.into(), encoding.into(), message_encoding.into());
        assert_eq!(channels[topic], want, "{topic}");
    }

    // Counts per topic.
    let robot = kinematics::Robot::from_urdf_file(
        std::path::Path::new(&plans[0].robot.urdf),
        &plans[0].robot.tool_frame,
    )
    .expect("robot");
    let links = robot.bodies.iter().filter(|b| b.name != "S").count();
    let markers: Vec<Vec<usize>> = plans.iter().map(marker_samples).collect();
    let total_samples: usize = plans.iter().map(|p| p.samples.len()).sum();
    let total_markers: usize = markers.iter().map(Vec::len).sum();
    assert_eq!(on(&msgs, "/zmpath/plan").len(), 2);
    assert_eq!(on(&msgs, "/zmpath/scene").len(), 2);
    assert_eq!(on(&msgs, "/zmpath/robot").len(), 2);
    assert_eq!(on(&msgs, "/robot_description").len(), 2);
    assert_eq!(on(&msgs, "/zmpath/samples").len(), total_samples);
    assert_eq!(on(&msgs, "/zmpath/zmp").len(), total_markers);
    assert_eq!(on(&msgs, "/tf").len(), total_markers * links);
    assert!(
        total_markers < total_samples / 2,
        "markers are thinned to 10 ms"
    );

    // The summary agrees.
    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("finished file has one");
    let stats = summary.stats.expect("statistics");
    assert_eq!(stats.message_count as usize, msgs.len());

    // Log time == publish time; per topic non-decreasing and sequence counting up.
    for topic in TOPICS {
        let ms = on(&msgs, topic);
        for (i, m) in ms.iter().enumerate() {
            assert_eq!(m.log_time, m.publish_time, "{topic}");
            assert_eq!(m.sequence as usize, i, "{topic} sequence");
        }
        for w in ms.windows(2) {
            assert!(
                w[0].log_time <= w[1].log_time,
                "{topic}: log time decreases"
            );
        }
    }

    // Samples parse back into planner::Sample, equal to the originals, at offset + t.
    let plan_msgs: Vec<Value> = on(&msgs, "/zmpath/plan")
        .iter()
        .map(|m| json_of(m))
        .collect();
    let sample_msgs = on(&msgs, "/zmpath/samples");
    let mut it = sample_msgs.iter();
    for (k, plan) in plans.iter().enumerate() {
        let offset = nanos(plan_msgs[k]["log_offset_s"].as_f64().expect("log_offset_s"));
        assert_eq!(on(&msgs, "/zmpath/plan")[k].log_time, offset);
        assert_eq!(on(&msgs, "/zmpath/scene")[k].log_time, offset);
        assert_eq!(on(&msgs, "/zmpath/robot")[k].log_time, offset);
        assert_eq!(on(&msgs, "/robot_description")[k].log_time, offset);
        for original in &plan.samples {
            let m = it.next().expect("a message per sample");
            assert_eq!(m.data, expected_sample_text(k, original), "exact text");
            let v = json_of(m);
            assert_eq!(v["plan_index"], json!(k));
            let back: planner::Sample = serde_json::from_value(v).expect("parses as Sample");
            assert_same_sample(&back, original);
            assert_eq!(m.log_time, offset + nanos(original.t));
        }
    }
    // The lift-off sample has no "zmp" key at all.
    let lift_off = json_of(sample_msgs[plans[0].samples.len() + 5]);
    assert!(lift_off.get("zmp").is_none(), "{lift_off}");

    // Plans are laid end to end with a 1 s gap.
    let end0 = sample_msgs[plans[0].samples.len() - 1].log_time;
    let start1 = on(&msgs, "/zmpath/plan")[1].log_time;
    assert_eq!(start1, end0 + 1_000_000_000);
    let plan0_last = msgs.iter().filter(|m| m.log_time <= end0).count();
    assert!(
        msgs[plan0_last..].iter().all(|m| m.log_time >= start1),
        "plan 1 starts after plan 0 ends"
    );
    assert_eq!(plan_msgs[0]["log_offset_s"], json!(0.0));
}

#[test]
fn json_messages_follow_their_schemas_and_foxglove_can_parse_them() {
    let plans = two_plans();
    let bytes = write(&plans);
    let msgs = read_all(&bytes);
    for topic in ["/zmpath/plan", "/zmpath/samples", "/robot_description"] {
        let ms = on(&msgs, topic);
        let schema: Value = serde_json::from_slice(&ms[0].schema).expect("schema is JSON");
        let mut problems = Vec::new();
        foxglove_lint(&schema, topic, &mut problems);
        assert!(problems.is_empty(), "{problems:#?}");
        for m in ms {
            let mut errors = Vec::new();
            validate(&schema, &json_of(m), topic, &mut errors);
            assert!(errors.is_empty(), "{errors:#?}");
        }
    }
    // And the schema functions are what is in the file.
    let file_schema: Value = serde_json::from_slice(&on(&msgs, "/zmpath/plan")[0].schema).unwrap();
    assert_eq!(file_schema, plan_log::json::plan_schema());
}

/// A polygon region (its outline and keep-outs) and the removal pieces' rings, logged as
/// objects, follow the schema too.
#[test]
fn a_polygon_region_plan_follows_the_schema() {
    let plan = plan_of("wall-polygon.yaml");
    let polygon = plan
        .surface
        .region_polygon
        .as_ref()
        .expect("a polygon region");
    assert!(!polygon.keep_outs.is_empty(), "keep-outs to convert");
    let tmp = temp_path("polygon.mcap");
    let mut log = plan_log::PlanLog::create(&tmp.path).expect("create");
    log.write_plan(&json!({}), &plan).expect("write_plan");
    log.finish().expect("finish");
    let msgs = read_all(&std::fs::read(&tmp.path).unwrap());
    let m = on(&msgs, "/zmpath/plan")[0];
    let schema: Value = serde_json::from_slice(&m.schema).unwrap();
    let mut errors = Vec::new();
    validate(&schema, &json_of(m), "/zmpath/plan", &mut errors);
    assert!(errors.is_empty(), "{errors:#?}");
    let got = json_of(m);
    let outline = &got["surface"]["region_polygon"]["outline"];
    assert_eq!(
        outline[0],
        json!({"u": polygon.outline[0][0], "v": polygon.outline[0][1]})
    );
    let hole = &got["surface"]["region_polygon"]["keep_outs"][0]["points"][0];
    assert_eq!(
        hole,
        &json!({"u": polygon.keep_outs[0][0][0], "v": polygon.keep_outs[0][0][1]})
    );
}

#[test]
fn plan_message_is_the_plan_without_samples() {
    let plans = two_plans();
    let bytes = write(&plans);
    let msgs = read_all(&bytes);
    for (k, (plan, request)) in plans.iter().zip(requests()).enumerate() {
        let mut got = json_of(on(&msgs, "/zmpath/plan")[k]);
        assert_eq!(got["request"], request);
        assert_eq!(got["plan_index"], json!(k));
        let obj = got.as_object_mut().unwrap();
        for key in ["request", "plan_index", "log_offset_s"] {
            obj.remove(key);
        }
        // The plan file's JSON, minus samples, with the documented changes.
        let mut want = serde_json::to_value(plan).unwrap();
        let w = want.as_object_mut().unwrap();
        w.remove("samples");
        if w["resampled_rate_hz"].is_null() {
            w.remove("resampled_rate_hz");
        }
        if w["limits"]["tool_accel_m_s2"].is_null() {
            w["limits"]
                .as_object_mut()
                .unwrap()
                .remove("tool_accel_m_s2");
        }
        for key in ["min_air_clearance_m", "min_contact_clearance_m"] {
            if w["summary"][key].is_null() {
                w["summary"].as_object_mut().unwrap().remove(key);
            }
        }
        let zero_for_none =
            |v: &[Option<f64>]| -> Value { v.iter().map(|e| json!(e.unwrap_or(0.0))).collect() };
        w["robot"]["effort_limits"] = zero_for_none(&plan.robot.effort_limits);
        w["robot"]["accel_limits"] = zero_for_none(&plan.robot.accel_limits);
        w["robot"]["support_polygon"] = plan
            .robot
            .support_polygon
            .iter()
            .map(|p| json!({"x": p[0], "y": p[1]}))
            .collect();
        w["robot"]["locked"] = plan
            .robot
            .locked
            .iter()
            .map(|(j, v)| json!({"joint": j, "value": v}))
            .collect();
        for (entry, u) in w["uncovered"]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .zip(&plan.uncovered)
        {
            entry["polygon_uv"] = u
                .polygon_uv
                .iter()
                .map(|p| json!({"u": p[0], "v": p[1]}))
                .collect();
        }
        let removal = plan
            .summary
            .removal
            .as_ref()
            .expect("a planned plan's removal");
        assert!(!removal.pieces.is_empty(), "plan {k}: pieces to convert");
        for (entry, piece) in w["summary"]["removal"]["pieces"]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .zip(&removal.pieces)
        {
            entry["rings"] = piece
                .rings
                .iter()
                .map(|ring| {
                    let points: Vec<Value> =
                        ring.iter().map(|p| json!({"u": p[0], "v": p[1]})).collect();
                    json!({ "points": points })
                })
                .collect();
        }
        assert!(values_close(&got, &want), "plan {k}:\n{got}\n{want}");
        // The removal figures are on the summary topic as the plan has them.
        let r = &got["summary"]["removal"];
        for (key, v) in [
            ("cleared_m2", removal.cleared_m2),
            ("under_m2", removal.under_m2),
            ("untouched_m2", removal.untouched_m2),
            ("over_m2", removal.over_m2),
            ("p95", removal.p95),
            ("peak", removal.peak),
        ] {
            assert!(
                values_close(&r[key], &json!(v)),
                "plan {k}: summary.removal.{key} {} ≠ {v}",
                r[key]
            );
        }
    }
}

#[test]
fn foxglove_messages_show_the_plan() {
    let plans = two_plans();
    let bytes = write(&plans);
    let msgs = read_all(&bytes);
    let sample_msgs = on(&msgs, "/zmpath/samples");
    let n0 = plans[0].samples.len();

    // Scene of plan 0.
    let scene = SceneUpdate::decode(&on(&msgs, "/zmpath/scene")[0].data[..]).expect("SceneUpdate");
    let ids: Vec<&str> = scene.entities.iter().map(|e| e.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "support_polygon",
            "critical_lines",
            "work_plane",
            "work_surface",
            "tool_path"
        ]
    );
    assert!(scene.entities.iter().all(|e| e.frame_id == "S"));
    let plan = &plans[0];
    let polygon = zmp::SupportPolygon::new(&plan.robot.support_polygon).unwrap();
    let critical = polygon.critical_polygon(plan.limits.critical_percent);
    let line = &scene.entities[1].lines[0];
    assert_eq!(line.points.len(), critical.len() + 1, "closed");
    for (p, v) in line
        .points
        .iter()
        .zip(critical.iter().chain(critical.first()))
    {
        assert!((p.x - v.x).abs() < 1e-12 && (p.y - v.y).abs() < 1e-12 && p.z == 0.0);
    }
    let normal = plan.surface.normal;
    let height = |p: &foxglove::schemas::Point3| -> f64 {
        (0..3)
            .map(|k| ([p.x, p.y, p.z][k] - plan.surface.origin[k]) * normal[k])
            .sum()
    };
    // The region (fill and outline) on the surface plane, the work plane just behind it.
    let surface = &scene.entities[3];
    assert_eq!(surface.triangles[0].points.len(), 6);
    assert_eq!(surface.lines[0].points.len(), 5, "closed outline");
    let on_surface = surface.triangles[0]
        .points
        .iter()
        .chain(&surface.lines[0].points);
    assert!(on_surface.into_iter().all(|p| height(p).abs() < 1e-9));
    let plane = &scene.entities[2].triangles[0];
    assert_eq!(plane.points.len(), 6);
    assert!(plane
        .points
        .iter()
        .all(|p| (height(p) + 0.002).abs() < 1e-9));
    let path = &scene.entities[4].lines[0];
    assert_eq!(path.points.len(), n0);
    assert_eq!(path.colors.len(), n0);

    // /tf: the URDF's tree (each link in its parent link, the root in S); composed up to
    // S, the tool link's frame is the sample's tool position.
    let robot = kinematics::Robot::from_urdf_file(
        std::path::Path::new(&plan.robot.urdf),
        &plan.robot.tool_frame,
    )
    .unwrap();
    let links = robot.bodies.len();
    let tf: Vec<FrameTransform> = on(&msgs, "/tf")
        .iter()
        .map(|m| FrameTransform::decode(&m.data[..]).expect("FrameTransform"))
        .collect();
    let markers = marker_samples(plan);
    for (frames, &i) in tf.chunks(links).zip(&markers) {
        for (k, t) in frames.iter().enumerate() {
            let parent = k
                .checked_sub(1)
                .map_or("S", |p| robot.bodies[p].name.as_str());
            assert_eq!(
                (t.parent_frame_id.as_str(), t.child_frame_id.as_str()),
                (parent, robot.bodies[k].name.as_str())
            );
            let r = t.rotation.unwrap();
            assert!(((r.x * r.x + r.y * r.y + r.z * r.z + r.w * r.w) - 1.0).abs() < 1e-9);
        }
        let tool = compose_to_s(frames, &plan.robot.tool_frame);
        let want = plan.samples[i].tool_position;
        let p = tool.translation.vector;
        assert!(
            (p.x - want[0]).abs() < 1e-6
                && (p.y - want[1]).abs() < 1e-6
                && (p.z - want[2]).abs() < 1e-6,
            "{p:?} vs {want:?}"
        );
    }
    // Markers at most every 10 ms of plan time.
    for w in markers.windows(2) {
        assert!(plan.samples[w[1]].t - plan.samples[w[0]].t >= 0.01 - 1e-9);
    }

    // /zmpath/zmp: a sphere at the ZMP, green or red by the critical line; the lift-off
    // sample of plan 1 deletes the marker.
    let zmp_msgs = on(&msgs, "/zmpath/zmp");
    for (m, &i) in zmp_msgs.iter().zip(&markers) {
        let u = SceneUpdate::decode(&m.data[..]).unwrap();
        let sphere = &u.entities[0].spheres[0];
        let pos = sphere.pose.unwrap().position.unwrap();
        let s = &plan.samples[i];
        let [x, y] = s.zmp.unwrap();
        assert_eq!((pos.x, pos.y, pos.z), (x, y, 0.0));
        let green = sphere.color.unwrap().g > 0.5;
        assert_eq!(green, s.s_long.min(s.s_lat) >= plan.limits.critical_percent);
        assert_eq!(m.log_time, sample_msgs[i].log_time);
    }
    let ground_markers = marker_samples(&plans[1]);
    if let Some(pos) = ground_markers.iter().position(|&i| i == 5) {
        let u = SceneUpdate::decode(&zmp_msgs[markers.len() + pos].data[..]).unwrap();
        assert!(u.entities.is_empty() && u.deletions[0].id == "zmp");
    }
}

/// Pose in S of `frame`, composing the `/tf` parents of one sample.
fn compose_to_s(frames: &[FrameTransform], frame: &str) -> nalgebra::Isometry3<f64> {
    let mut pose = nalgebra::Isometry3::identity();
    let mut current = frame.to_string();
    while current != "S" {
        let t = frames
            .iter()
            .find(|t| t.child_frame_id == current)
            .expect("every frame's parent is on /tf, up to S");
        let (v, r) = (t.translation.unwrap(), t.rotation.unwrap());
        let local = nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(v.x, v.y, v.z),
            nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                r.w, r.x, r.y, r.z,
            )),
        );
        pose = local * pose;
        current = t.parent_frame_id.clone();
    }
    pose
}

#[test]
fn a_plan_that_cannot_be_logged_leaves_the_file_as_it_was() {
    let tmp = temp_path("bad.mcap");
    let path = tmp.path.clone();
    let mut log = plan_log::PlanLog::create(&path).unwrap();
    let good = plan_of("ceiling.yaml");
    log.write_plan(&json!({}), &good).unwrap();
    let len = std::fs::metadata(&path).unwrap().len();

    let mut bad_time = good.clone();
    bad_time.samples[10].t = -1.0;
    let e = log.write_plan(&json!({}), &bad_time).unwrap_err();
    assert!(e.to_string().contains("samples[10].t"), "{e}");

    let mut bad_number = good.clone();
    bad_number.samples[3].normal_force = f64::NAN;
    let e = log.write_plan(&json!({}), &bad_number).unwrap_err();
    assert!(e.to_string().contains("samples[3].normal_force"), "{e}");

    let mut bad_robot = good.clone();
    bad_robot.robot.urdf = "/nonexistent/robot.urdf".into();
    let e = log.write_plan(&json!({}), &bad_robot).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/robot.urdf"), "{e}");

    let e = log.write_plan(&json!([1, 2]), &good).unwrap_err();
    assert!(matches!(e, plan_log::LogError::BadRequest(_)), "{e}");

    assert_eq!(std::fs::metadata(&path).unwrap().len(), len);
    assert_eq!(log.plans_written(), 1);
    log.write_plan(&Value::Null, &good).unwrap();
    log.finish().unwrap();
    let msgs = read_all(&std::fs::read(&path).unwrap());
    assert_eq!(on(&msgs, "/zmpath/plan").len(), 2);
    // The second good plan is plan_index 1 with an empty request.
    let second = json_of(on(&msgs, "/zmpath/plan")[1]);
    assert_eq!(
        (second["plan_index"].clone(), second["request"].clone()),
        (json!(1), json!({}))
    );
}
