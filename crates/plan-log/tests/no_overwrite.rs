//! `PlanLog::create` never overwrites.

mod common;

#[test]
fn create_on_an_existing_file_fails_and_leaves_it_untouched() {
    let tmp = common::temp_path("existing.mcap");
    let path = tmp.path.clone();
    let before = b"precious bytes, not a log".to_vec();
    std::fs::write(&path, &before).unwrap();

    let err = plan_log::PlanLog::create(&path)
        .err()
        .expect("create must fail");
    assert!(matches!(err, plan_log::LogError::Exists { .. }), "{err}");
    let text = err.to_string();
    assert!(
        text.contains(&path.display().to_string()),
        "names the path: {text}"
    );
    assert!(text.contains("already exists"), "{text}");
    assert_eq!(std::fs::read(&path).unwrap(), before);
}

#[test]
fn create_on_an_existing_log_fails_too() {
    let tmp = common::temp_path("log.mcap");
    let path = tmp.path.clone();
    let mut log = plan_log::PlanLog::create(&path).unwrap();
    log.write_plan(&serde_json::json!({}), &common::plan_of("ceiling.yaml"))
        .unwrap();
    log.finish().unwrap();
    let before = std::fs::read(&path).unwrap();
    assert!(plan_log::PlanLog::create(&path).is_err());
    assert_eq!(std::fs::read(&path).unwrap(), before);
}

#[test]
fn create_in_a_missing_directory_is_an_io_error_naming_the_path() {
    let tmp = common::temp_path("x");
    let path = tmp.path.join("no/such/dir/log.mcap");
    let err = plan_log::PlanLog::create(&path).err().expect("fails");
    assert!(matches!(err, plan_log::LogError::Io { .. }), "{err}");
    assert!(err.to_string().contains("no/such/dir/log.mcap"), "{err}");
}
