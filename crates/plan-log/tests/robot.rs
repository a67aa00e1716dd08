//! The robot in the log: one `/zmpath/robot` entity per shape of the planner's collision
//! model, in its link's frame and of its size; `/robot_description` is the URDF file; the
//! wall demo's log reads back with the official Python reader and as a snapshot.

mod common;

use std::path::Path;

use common::*;
use foxglove::schemas::{scene_entity_deletion, Pose, SceneEntity, SceneUpdate};
use foxglove::Decode;
use kinematics::model::Primitive;
use kinematics::{Part, RobotDescription};

/// The collision model the planner and `verify` use: the sidecar's robot with the plan's
/// disc (crates/planner/src/verify.rs does the same).
fn collision_model_of(plan: &planner::Plan) -> RobotDescription {
    let mut d = RobotDescription::load(Path::new(&plan.robot.sidecar)).expect("sidecar");
    d.set_disc(kinematics::Disc {
        diameter_m: plan.path.disc_diameter_m,
        thickness_m: plan.path.disc_thickness_m,
    })
    .expect("disc");
    d
}

/// The wall demo (V1) and the ceiling (V2), both bundled robots, logged into one file: each
/// plan with its one message on `topic`.
fn per_plan(topic: &str) -> Vec<(planner::Plan, Msg)> {
    let plans = [plan_of("wall.yaml"), plan_of("ceiling.yaml")];
    let tmp = temp_path("robot.mcap");
    let mut log = plan_log::PlanLog::create(&tmp.path).unwrap();
    for plan in &plans {
        log.write_plan(&serde_json::Value::Null, plan).unwrap();
    }
    log.finish().unwrap();
    let msgs = read_all(&std::fs::read(&tmp.path).unwrap());
    let on_topic: Vec<Msg> = on(&msgs, topic).into_iter().cloned().collect();
    assert_eq!(on_topic.len(), plans.len(), "{topic}: one message per plan");
    plans.into_iter().zip(on_topic).collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

/// `pose` equals the isometry `want` (translation and rotation, up to the quaternion's sign).
fn assert_pose(pose: &Option<Pose>, want: &nalgebra::Isometry3<f64>, what: &str) {
    let got = pose
        .as_ref()
        .and_then(plan_log::snapshot::isometry)
        .unwrap_or_else(|| panic!("{what}: no usable pose"));
    let dt = (got.translation.vector - want.translation.vector).norm();
    let dr = got.rotation.angle_to(&want.rotation);
    assert!(dt < 1e-12 && dr < 1e-9, "{what}: {got:?} vs {want:?}");
}

fn size(v: &Option<foxglove::schemas::Vector3>) -> [f64; 3] {
    let v = v.as_ref().expect("a size");
    [v.x, v.y, v.z]
}

/// One entity's primitives are exactly the collision primitive's, in its frame and size.
fn assert_shape(e: &SceneEntity, c: &kinematics::model::CollisionPrimitive) {
    let counts = (e.cubes.len(), e.cylinders.len(), e.spheres.len());
    match c.geometry {
        Primitive::Box { size: s } => {
            assert_eq!(counts, (1, 0, 0), "{}", e.id);
            assert_pose(&e.cubes[0].pose, &c.origin, &e.id);
            assert_eq!(size(&e.cubes[0].size), [s.x, s.y, s.z], "{}", e.id);
        }
        Primitive::Cylinder { radius, length } => {
            assert_eq!(counts, (0, 1, 0), "{}", e.id);
            let cyl = &e.cylinders[0];
            assert_pose(&cyl.pose, &c.origin, &e.id);
            assert_eq!(size(&cyl.size), [2.0 * radius, 2.0 * radius, length]);
            assert!(cyl.top_scale == 1.0 && cyl.bottom_scale == 1.0);
        }
        Primitive::Sphere { radius } => {
            assert_eq!(counts, (0, 0, 1), "{}", e.id);
            assert_pose(&e.spheres[0].pose, &c.origin, &e.id);
            assert_eq!(size(&e.spheres[0].size), [2.0 * radius; 3]);
        }
        Primitive::Capsule { .. } => panic!("the bundled robots have no capsule"),
    }
    assert!(e.frame_locked && e.lifetime.is_none(), "{}", e.id);
}

#[test]
fn every_collision_shape_is_one_entity_in_its_link_frame() {
    for (plan, m) in per_plan("/zmpath/robot") {
        let d = collision_model_of(&plan);
        let update = SceneUpdate::decode(&m.data[..]).expect("SceneUpdate");
        // The previous plan's robot goes first.
        assert_eq!(update.deletions.len(), 1);
        assert_eq!(
            update.deletions[0].r#type,
            scene_entity_deletion::Type::All as i32
        );
        assert_eq!(update.entities.len(), d.collision.shape_count());
        let mut discs = 0;
        for (e, (body, part, c)) in update.entities.iter().zip(d.collision.primitives()) {
            let link = &d.robot.bodies[body].name;
            assert_eq!(&e.frame_id, link, "{}", e.id);
            if part == Part::Disc {
                discs += 1;
                assert_eq!(e.id, plan_log::robot_scene::DISC_ENTITY);
                assert_eq!(link, &plan.robot.tool_frame);
            } else {
                assert!(e.id.starts_with(&format!("{link}/collision/")), "{}", e.id);
            }
            let meta = |k: &str| {
                e.metadata
                    .iter()
                    .find(|kv| kv.key == k)
                    .map(|kv| kv.value.clone())
            };
            assert_eq!(meta("link").as_ref(), Some(link));
            assert_shape(e, c);
        }
        assert_eq!(discs, 1, "the disc is drawn once");
        // And it is the plan's disc.
        let disc = update.entities.iter().find(|e| e.id == "disc").unwrap();
        let s = size(&disc.cylinders[0].size);
        assert!(close(s[0], plan.path.disc_diameter_m) && close(s[2], plan.path.disc_thickness_m));
    }
}

#[test]
fn robot_description_is_the_urdf_file() {
    for (plan, m) in per_plan("/robot_description") {
        assert_eq!(
            (
                m.schema_name.as_str(),
                m.schema_encoding.as_str(),
                m.message_encoding.as_str()
            ),
            ("std_msgs/String", "jsonschema", "json")
        );
        let v = json_of(&m);
        let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
        assert_eq!(keys, ["data"]);
        let data = v["data"].as_str().expect("data is a string");
        assert_eq!(data.as_bytes(), std::fs::read(&plan.robot.urdf).unwrap());
    }
}

#[test]
fn a_robot_that_cannot_be_drawn_is_an_error_not_a_panic() {
    let good = plan_of("ground.yaml");
    let tmp = temp_path("bad-robot.mcap");
    let mut log = plan_log::PlanLog::create(&tmp.path).unwrap();
    type Spoil = fn(&mut planner::Plan);
    let cases: [(&str, Spoil); 4] = [
        ("path.disc_diameter_m", |p| {
            p.path.disc_diameter_m = f64::NAN
        }),
        ("path.disc_thickness_m", |p| p.path.disc_thickness_m = -0.01),
        ("robot.joint_names", |p| p.robot.joint_names.reverse()),
        ("not a regular file", |p| p.robot.urdf = "/dev/zero".into()),
    ];
    for (want, spoil) in cases {
        let mut plan = good.clone();
        spoil(&mut plan);
        let e = log.write_plan(&serde_json::Value::Null, &plan).unwrap_err();
        assert!(e.to_string().contains(want), "{want}: {e}");
    }
    assert_eq!(log.plans_written(), 0);
}

#[test]
fn the_wall_demo_log_reads_back_as_the_robot_at_a_sample() {
    let plan = plan_of("wall.yaml");
    let tmp = temp_path("wall.mcap");
    let mut log = plan_log::PlanLog::create(&tmp.path).unwrap();
    log.write_plan(
        &serde_json::json!({"scenario": "examples/wall.yaml"}),
        &plan,
    )
    .unwrap();
    log.finish().unwrap();

    // The official Python reader accepts it, robot and URDF included.
    if let Some(out) = run_python_validator(&tmp.path, &["--expect-plans", "1"]) {
        assert!(out.status.success(), "validate_mcap.py found problems");
        let stdout = String::from_utf8_lossy(&out.stdout);
        for line in ["/zmpath/robot: 1", "/robot_description: 1"] {
            assert!(stdout.contains(line), "{line}: {stdout}");
        }
    }

    // At a marker sample, the snapshot holds the whole robot posed by /tf.
    let i = marker_samples(&plan)[plan.samples.len() / 20];
    let sample = &plan.samples[i];
    let at = (sample.t * 1e9).round() as u64;
    let snap = plan_log::snapshot::Snapshot::read(&tmp.path, Some(at)).unwrap();
    assert!(snap.truncated.is_none());
    let robot: Vec<&SceneEntity> = snap
        .entities
        .iter()
        .filter(|(topic, _)| topic == "/zmpath/robot")
        .map(|(_, e)| e)
        .collect();
    assert_eq!(
        robot.len(),
        collision_model_of(&plan).collision.shape_count()
    );
    let tool = snap
        .pose_in_s(&plan.robot.tool_frame)
        .expect("tool frame reaches S");
    let p = tool.translation.vector;
    let d = (p - nalgebra::Vector3::from(sample.tool_position)).norm();
    assert!(d < 1e-6, "tool at {p:?}, sample {:?}", sample.tool_position);
    assert_eq!(snap.samples.len(), plan.samples.len());
    assert!(snap
        .entities
        .iter()
        .any(|(t, e)| t == "/zmpath/zmp" && e.id == "zmp"));
    // Without a time, the lowest margin's sample.
    let low = plan_log::snapshot::Snapshot::read(&tmp.path, None)
        .unwrap()
        .log_time_ns;
    let want = plan
        .samples
        .iter()
        .map(|s| s.s_long.min(s.s_lat))
        .fold(f64::INFINITY, f64::min);
    // (Legs meet at rest: two samples can share a time.)
    assert!(plan
        .samples
        .iter()
        .any(|s| (s.t * 1e9).round() as u64 == low && s.s_long.min(s.s_lat) == want));
}
