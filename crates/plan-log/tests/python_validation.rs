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
