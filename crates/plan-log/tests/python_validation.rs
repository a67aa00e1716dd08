//! The official Python `mcap` reader (with `mcap-protobuf-support` and `jsonschema`)
//! accepts our logs, through tests/validate_mcap.py. Skipped with a printed note when the
//! packages are missing, except in CI (env CI set), where that fails.

mod common;

use std::collections::BTreeMap;
use std::io::BufWriter;

use common::*;

#[test]
fn python_mcap_validates_a_two_plan_log() {
    let tmp = temp_path("py.mcap");
    let path = tmp.path.clone();
    let mut log = plan_log::PlanLog::create(&path).unwrap();
    let ceiling = plan_of("ceiling.yaml");
    let mut ground = plan_of("ground.yaml");
    ground.samples[3].zmp = None; // a lift-off sample: zmp left out of the message
    log.write_plan(
        &serde_json::json!({"scenario": "examples/ceiling.yaml"}),
        &ceiling,
    )
    .unwrap();
    log.write_plan(
        &serde_json::json!({"scenario": "examples/ground.yaml"}),
        &ground,
    )
    .unwrap();
    log.finish().unwrap();

    let Some(out) = run_python_validator(&path, &["--expect-plans", "2"]) else {
        return;
    };
    assert!(out.status.success(), "validate_mcap.py found problems");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let samples = ceiling.samples.len() + ground.samples.len();
    assert!(
        stdout.contains(&format!("/zmpath/samples: {samples}")),
        "{stdout}"
    );
}

#[test]
fn python_validator_rejects_a_message_that_breaks_its_schema() {
    // A hand-made file: a JSON channel whose message does not follow its schema.
    let tmp = temp_path("broken.mcap");
    let path = tmp.path.clone();
    let file = std::fs::File::create_new(&path).unwrap();
    let mut w = mcap::Writer::new(BufWriter::new(file)).unwrap();
    let schema = serde_json::json!({"type": "object", "properties": {"t": {"type": "number"}},
                                    "required": ["t"]});
    let sid = w
        .add_schema("Broken", "jsonschema", schema.to_string().as_bytes())
        .unwrap();
    let cid = w
        .add_channel(sid, "/zmpath/samples", "json", &BTreeMap::new())
        .unwrap();
    let header = mcap::records::MessageHeader {
        channel_id: cid,
        sequence: 0,
        log_time: 1,
        publish_time: 1,
    };
    w.write_to_known_channel(&header, br#"{"t": "not a number"}"#)
        .unwrap();
    w.finish().unwrap();
    drop(w);

    let Some(out) = run_python_validator(&path, &[]) else {
        return;
    };
    assert!(
        !out.status.success(),
        "a schema violation must fail the validator"
    );
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("not a number")
            || String::from_utf8_lossy(&out.stderr).contains("not a number")
    );
}

#[test]
fn python_validator_rejects_a_tf_tree_that_is_not_the_urdf() {
    use foxglove::schemas::{FrameTransform, Quaternion, SceneEntity, SceneUpdate};
    use foxglove::Encode;

    // A hand-made log: the URDF says a → b, /tf hangs b from S, and a robot entity sits in
    // frame c, which /tf never names.
    let tmp = temp_path("bad-tree.mcap");
    let file = std::fs::File::create_new(&tmp.path).unwrap();
    let mut w = mcap::Writer::new(BufWriter::new(file)).unwrap();
    let mut time = 0;
    let mut write = |w: &mut mcap::Writer<_>, channel_id: u16, data: &[u8]| {
        time += 1;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: 0,
            log_time: time,
            publish_time: time,
        };
        w.write_to_known_channel(&header, data).unwrap();
    };
    let json_channel = |w: &mut mcap::Writer<_>, topic: &str, name: &str, schema: &str| {
        let sid = w.add_schema(name, "jsonschema", schema.as_bytes()).unwrap();
        w.add_channel(sid, topic, "json", &BTreeMap::new()).unwrap()
    };
    let plan = json_channel(
        &mut w,
        "/zmpath/plan",
        "zmpath.Plan",
        r#"{"type":"object","properties":{"plan_index":{"type":"integer","minimum":0}}}"#,
    );
    let description = json_channel(
        &mut w,
        "/robot_description",
        "std_msgs/String",
        &plan_log::json::robot_description_schema().to_string(),
    );
    let proto_channel = |w: &mut mcap::Writer<_>, topic: &str, s: foxglove::Schema| {
        let sid = w.add_schema(&s.name, &s.encoding, &s.data).unwrap();
        w.add_channel(sid, topic, "protobuf", &BTreeMap::new())
            .unwrap()
    };
    let tf = proto_channel(&mut w, "/tf", FrameTransform::get_schema().unwrap());
    let robot = proto_channel(&mut w, "/zmpath/robot", SceneUpdate::get_schema().unwrap());

    write(&mut w, plan, br#"{"plan_index": 0}"#);
    let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#;
    let message = plan_log::json::robot_description_message(urdf).unwrap();
    write(&mut w, description, &message);
    for child in ["a", "b"] {
        let t = FrameTransform {
            parent_frame_id: "S".into(),
            child_frame_id: child.into(),
            rotation: Some(Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            }),
            ..Default::default()
        };
        write(&mut w, tf, &plan_log::scene::encode(&t).unwrap());
    }
    let update = SceneUpdate {
        deletions: Vec::new(),
        entities: vec![SceneEntity {
            frame_id: "c".into(),
            id: "c/collision/0".into(),
            ..Default::default()
        }],
    };
    write(&mut w, robot, &plan_log::scene::encode(&update).unwrap());
    w.finish().unwrap();
    drop(w);

    let Some(out) = run_python_validator(&tmp.path, &[]) else {
        return;
    };
    assert!(!out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    for want in [
        "/tf 'S' -> 'b', the URDF's parent is 'a'",
        "/zmpath/robot entity in frame 'c', not a /tf frame",
    ] {
        assert!(stdout.contains(want), "{want}:\n{stdout}");
    }
    assert!(
        !stdout.contains("'S' -> 'a'"),
        "a is the URDF's root: {stdout}"
    );
}
