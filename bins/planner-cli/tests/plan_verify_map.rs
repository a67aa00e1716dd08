//! `plan`, `verify` and `map` as a user runs them.
mod common;
use assert_cmd::Command;

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn cli() -> Command {
    let mut c = Command::cargo_bin("planner-cli").unwrap();
    c.current_dir(root());
    c
}

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp_in("cli", name)
}

#[test]
fn plan_then_verify_passes_and_outputs_are_complete() {
    let plan = tmp("ceiling.json");
    let csv = tmp("ceiling.csv");
    let out = cli()
        .args(["plan", "examples/ceiling.yaml", "--out"])
        .arg(&plan)
        .arg("--csv")
        .arg(&csv)
        .output()
        .unwrap();
    common::assert_success(&out);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("duration")
            && text.contains("min margins")
            && text.contains("e-stop margins"),
        "{text}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    assert_eq!(v["format"], "zmpath-plan");
    let s0 = &v["samples"][0];
    for field in [
        "t",
        "s",
        "q",
        "qd",
        "qdd",
        "tool_position",
        "tool_velocity",
        "contact",
        "force",
        "torque",
        "contact_point",
        "zmp",
        "s_long",
        "s_lat",
        "stop_s_long",
        "stop_s_lat",
    ] {
        assert!(!s0[field].is_null(), "sample field {field} missing");
    }
    let n = v["samples"].as_array().unwrap().len();
    let lines = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(lines, n + 1, "CSV has a header and one line per sample");
    let ver = cli().arg("verify").arg(&plan).output().unwrap();
    common::assert_success(&ver);
    assert!(String::from_utf8_lossy(&ver.stdout).contains("no violation"));
}

#[test]
fn json_summary_and_rate_resampling() {
    let plan = tmp("ground_100hz.json");
    let out = cli()
        .args([
            "plan",
            "examples/ground.yaml",
            "--json",
            "--rate",
            "100",
            "--out",
        ])
        .arg(&plan)
        .output()
        .unwrap();
    common::assert_success(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let duration = v["summary"]["duration_s"].as_f64().unwrap();
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let samples = p["samples"].as_array().unwrap();
    // Uniform 10 ms steps over the whole duration.
    assert_eq!(
        samples.len(),
        (duration * 100.0).floor() as usize + 2 - usize::from((duration * 100.0).fract() < 1e-9)
    );
    let dt = samples[1]["t"].as_f64().unwrap() - samples[0]["t"].as_f64().unwrap();
    assert!((dt - 0.01).abs() < 1e-12);
    // The planner's samples are kept as knots, each leg says when it rests, and the
    // resampled plan verifies with the between-sample and stop checks run.
    let own = tmp("ground_own.json");
    let out = cli()
        .args(["plan", "examples/ground.yaml", "--out"])
        .arg(&own)
        .output()
        .unwrap();
    common::assert_success(&out);
    let own: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&own).unwrap()).unwrap();
    assert!(own.get("knots").is_none());
    let knots = p["knots"].as_array().unwrap();
    assert_eq!(knots, own["samples"].as_array().unwrap());
    assert_eq!(knots.last().unwrap()["t"], samples.last().unwrap()["t"]);
    for leg in p["legs"].as_array().unwrap() {
        assert!(leg["start_t"].as_f64().unwrap() < leg["end_t"].as_f64().unwrap());
    }
    let ver = cli().arg("verify").arg(&plan).output().unwrap();
    common::assert_success(&ver);
    let text = String::from_utf8_lossy(&ver.stdout);
    assert!(
        text.contains(&format!("samples at 100 Hz from {} knots", knots.len())),
        "{text}"
    );
    let ver = cli()
        .args(["verify", "--json"])
        .arg(&plan)
        .output()
        .unwrap();
    common::assert_success(&ver);
    let rep: serde_json::Value = serde_json::from_slice(&ver.stdout).unwrap();
    assert_eq!(rep["knots"].as_u64(), Some(knots.len() as u64));
    assert!(rep["interpolated_points"].as_u64().unwrap() > 0, "{rep}");
    assert!(rep["stop_points"].as_u64().unwrap() > 0, "{rep}");
    assert!(rep["worst_stop_s_lat"].is_number() && rep["worst_between_s_lat"].is_number());
}

#[test]
fn verify_exits_one_on_violations_and_two_on_garbage() {
    let plan = tmp("wall_a.json");
    let out = cli()
        .args([
            "plan",
            "examples/ceiling.yaml",
            "--mode",
            "appendix-a",
            "--out",
        ])
        .arg(&plan)
        .output()
        .unwrap();
    assert!(out.status.success());
    let ver = cli().arg("verify").arg(&plan).output().unwrap();
    assert_eq!(
        ver.status.code(),
        Some(1),
        "appendix-a's start segments break the lines"
    );
    assert!(String::from_utf8_lossy(&ver.stdout).contains("VIOLATION zmp-start-segment"));
    let bad = tmp("garbage.json");
    std::fs::write(&bad, "{\"format\": \"zmpath-plan\", \"version\": 7}").unwrap();
    let ver = cli().arg("verify").arg(&bad).output().unwrap();
    assert_eq!(ver.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&ver.stderr).contains("garbage.json"));
    // A plan naming a device as its robot files is refused, not read forever.
    let mut p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    p["robot"]["urdf"] = "/dev/zero".into();
    p["robot"]["sidecar"] = "/dev/zero".into();
    let dev = tmp("dev_zero_robot.json");
    std::fs::write(&dev, p.to_string()).unwrap();
    let ver = cli().arg("verify").arg(&dev).output().unwrap();
    assert_eq!(ver.status.code(), Some(2));
    let err = String::from_utf8_lossy(&ver.stderr);
    assert!(
        err.contains("/dev/zero") && err.contains("not a regular file"),
        "{err}"
    );
    let ver = cli().args(["verify", "/dev/zero"]).output().unwrap();
    assert_eq!(ver.status.code(), Some(2));
}

#[test]
fn bad_scenarios_fail_with_one_line() {
    let bad = tmp("bad.yaml");
    let text = std::fs::read_to_string(root().join("examples/wall.yaml"))
        .unwrap()
        .replace("../robots/", &format!("{}/robots/", root().display()));
    std::fs::write(
        &bad,
        text.replace("friction_coefficient: 0.3", "friction_coefficient: -1"),
    )
    .unwrap();
    let out = cli().arg("plan").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("bad.yaml")
            && err.contains("process.friction_coefficient")
            && err.contains("-1"),
        "{err}"
    );
    std::fs::write(&bad, "robot: [unclosed").unwrap();
    let out = cli().arg("plan").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("line"),
        "position of the YAML error"
    );
}

#[test]
fn map_writes_csv_and_pictures() {
    let dir = tmp("map");
    let out = cli()
        .args([
            "map",
            "examples/maps/v1-ground.yaml",
            "--kind",
            "static",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    common::assert_success(&out);
    let csv = std::fs::read_to_string(dir.join("map.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 40 * 40);
    assert!(csv.lines().next().unwrap().contains("static_s_long"));
    for f in [
        "static_s_long.svg",
        "static_s_long.png",
        "static_s_lat.svg",
        "static_s_lat.png",
    ] {
        let m = std::fs::metadata(dir.join(f)).unwrap();
        assert!(m.len() > 5000, "{f} is too small to be a picture");
    }
    let svg = std::fs::read_to_string(dir.join("static_s_long.svg")).unwrap();
    assert!(
        svg.contains("static S_long") && svg.contains("x_G [m]"),
        "title and axis labels"
    );
}

#[test]
fn plan_writes_an_mcap_log_and_never_overwrites_it() {
    let log = tmp("ground.mcap");
    let _ = std::fs::remove_file(&log);
    let out = cli()
        .args(["plan", "examples/ground.yaml", "--mcap"])
        .arg(&log)
        .output()
        .unwrap();
    common::assert_success(&out);
    let bytes = std::fs::read(&log).unwrap();
    assert!(
        bytes.len() > 10_000 && bytes.starts_with(b"\x89MCAP0\r\n"),
        "an MCAP file"
    );
    let again = cli()
        .args(["plan", "examples/ground.yaml", "--mcap"])
        .arg(&log)
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("already exists"));
    assert_eq!(
        std::fs::read(&log).unwrap(),
        bytes,
        "the existing log is untouched"
    );
}
