//! Crash safety: a writer that is never finished (killed) leaves a file that still holds
//! every plan written before the kill.

mod common;

use common::*;

const MAGIC: &[u8] = b"\x89MCAP0\r\n";

#[test]
fn a_killed_writer_keeps_every_written_plan() {
    let tmp = temp_path("killed.mcap");
    let path = tmp.path.clone();
    let plan = plan_of("ceiling.yaml");
    let mut log = plan_log::PlanLog::create(&path).unwrap();
    let after_create = std::fs::metadata(&path).unwrap().len();
    assert!(
        after_create > MAGIC.len() as u64,
        "schemas and channels are flushed at creation"
    );
    log.write_plan(&serde_json::json!({"id": 7}), &plan)
        .unwrap();
    std::mem::forget(log); // no finish, no Drop: as if the process were killed

    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.starts_with(MAGIC));
    assert!(!bytes.ends_with(MAGIC), "unfinished: no footer");
    assert!(bytes.len() as u64 > after_create);
    assert!(
        mcap::Summary::read(&bytes).is_err()
            || mcap::Summary::read(&bytes).ok().flatten().is_none()
    );

    // The mcap crate's streaming reader reads every message and then stops at the
    // missing data-end record.
    let (msgs, end) = read_tolerant(&bytes);
    println!("tolerant read: {} messages, then: {end:?}", msgs.len());
    assert!(end.is_some(), "an unfinished file ends with an error");
    assert_eq!(on(&msgs, "/zmpath/plan").len(), 1);
    assert_eq!(on(&msgs, "/zmpath/scene").len(), 1);
    assert_eq!(on(&msgs, "/zmpath/samples").len(), plan.samples.len());
    assert_eq!(on(&msgs, "/zmpath/zmp").len(), marker_samples(&plan).len());
    for (m, s) in on(&msgs, "/zmpath/samples").iter().zip(&plan.samples) {
        assert_eq!(m.data, expected_sample_text(0, s));
    }

    if let Some(out) = run_python_validator(&path, &["--allow-unfinished"]) {
        assert!(
            out.status.success(),
            "validate_mcap.py --allow-unfinished failed"
        );
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains("unfinished"), "{stdout}");
        // Without the flag the unfinished file is a problem.
        let strict = run_python_validator(&path, &[]).unwrap();
        assert!(!strict.status.success());
    }
}

#[test]
fn dropping_an_unfinished_log_finishes_it() {
    let tmp = temp_path("dropped.mcap");
    let path = tmp.path.clone();
    {
        let mut log = plan_log::PlanLog::create(&path).unwrap();
        log.write_plan(&serde_json::json!({}), &plan_of("ceiling.yaml"))
            .unwrap();
    }
    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.ends_with(MAGIC));
    assert!(mcap::Summary::read(&bytes).unwrap().is_some());
    assert_eq!(on(&read_all(&bytes), "/zmpath/plan").len(), 1);
}
