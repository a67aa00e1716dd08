//! `planner-cli job`: bad input is one line naming the file and field with exit code 2, and
//! an existing job is never overwritten.
mod common;

use common::{cli, tmp_in};

fn stderr_of(args: &[&str]) -> (i32, String) {
    let out = cli().args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_bad_field_names_the_file_and_the_field() {
    let text =
        std::fs::read_to_string(common::root().join("examples/jobs/room-wall.yaml")).unwrap();
    let cases = [
        ("width_m: 4.0", "width_m: -4.0", "surface.width_m"),
        ("u_m: [1.4, 2.6]", "u_m: [2.6, 1.4]", "keep_outs[0].u_m"),
        (
            "normal_force_n: 80",
            "normal_force_n: -5",
            "process.normal_force_n",
        ),
        (
            "estop_decel_m_s2: 1.0",
            "estop_decel_m_s2: 0",
            "base.estop_decel_m_s2",
        ),
    ];
    for (k, (from, to, field)) in cases.iter().enumerate() {
        assert!(text.contains(from), "{from}");
        let path = common::root().join(format!(
            "examples/jobs/.bad-{k}-{}.yaml",
            std::process::id()
        ));
        std::fs::write(&path, text.replace(from, to)).unwrap();
        let out = tmp_in("job-cli", &format!("bad-{k}"));
        let (code, err) = stderr_of(&[
            "job",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        std::fs::remove_file(&path).unwrap();
        assert_eq!(code, 2, "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(
            err.contains(&format!(".bad-{k}-")) && err.contains(field),
            "{err}"
        );
        assert!(!out.join("job.json").exists());
    }
}

#[test]
fn a_bad_ceiling_field_names_the_file_and_the_field() {
    let text =
        std::fs::read_to_string(common::root().join("examples/jobs/room-ceiling.yaml")).unwrap();
    let cases = [
        ("u_m: [0.0, 3.6]", "u_m: [3.6, 0.0]", "corridor.u_m"),
        ("u_m: [0.0, 3.6]", "u_m: [0.0, .nan]", "corridor.u_m"),
        (
            "size_m: [3.0, 2.0]",
            "size_m: [3.0, -2.0]",
            "surface.size_m",
        ),
        (
            "v_m: [0.0, 2.0]",
            "distance_m: [1.0, 1.2]",
            "corridor.distance_m",
        ),
        (
            "side_walls: false",
            "ceiling_height_m: 2.6",
            "room.ceiling_height_m",
        ),
    ];
    for (k, (from, to, field)) in cases.iter().enumerate() {
        assert!(text.contains(from), "{from}");
        let path = common::root().join(format!(
            "examples/jobs/.bad-ceiling-{k}-{}.yaml",
            std::process::id()
        ));
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
        let out = tmp_in("job-cli", &format!("bad-ceiling-{k}"));
        let (code, err) = stderr_of(&[
            "job",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        std::fs::remove_file(&path).unwrap();
        assert_eq!(code, 2, "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(
            err.contains(&format!(".bad-ceiling-{k}-")) && err.contains(field),
            "{field}: {err}"
        );
        assert!(!out.exists() || !out.join("job.json").exists());
    }
}

#[test]
fn an_existing_job_is_not_overwritten() {
    let out = tmp_in("job-cli", "existing");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("job.json"), "keep me").unwrap();
    let (code, err) = stderr_of(&[
        "job",
        "examples/jobs/room-wall.yaml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("already holds a job"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("job.json")).unwrap(),
        "keep me"
    );
}

/// The whole job as one MCAP log: read back with the mcap crate, every placement's plan, every
/// planned arm move's plan and every step of the job on one clock, counted against job.json and the plan files; an
/// existing job.mcap is never overwritten.
#[test]
fn the_job_log_holds_every_plan_and_move_on_one_clock() {
    use std::collections::BTreeMap;
    let out = tmp_in("job-cli", "log");
    let status = cli()
        .args([
            "job",
            "examples/jobs/room-ceiling.yaml",
            "--out",
            out.to_str().unwrap(),
            "--no-pictures",
        ])
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let job: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("job.json")).unwrap()).unwrap();
    let bytes = std::fs::read(out.join("job.mcap")).unwrap();
    let mut count: BTreeMap<String, usize> = BTreeMap::new();
    let mut steps = Vec::new();
    let mut totals = Vec::new();
    let mut last_ns = 0u64;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        *count.entry(m.channel.topic.clone()).or_default() += 1;
        last_ns = last_ns.max(m.log_time);
        if m.channel.topic == "/zmpath/job" {
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            steps.push((m.log_time, v));
        }
        if m.channel.topic == "/zmpath/job_summary" {
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            totals.push((m.log_time, v));
        }
    }
    // One summary, at the start, with the whole surface's removal as job.json has it.
    assert_eq!(totals.len(), 1);
    let (at, t) = &totals[0];
    assert_eq!(*at, 0);
    let removal = &job["coverage"]["removal"];
    for key in [
        "cleared_m2",
        "under_m2",
        "untouched_m2",
        "over_m2",
        "p95",
        "peak",
    ] {
        assert_eq!(t["removal"][key], removal[key], "{key}");
    }
    assert_eq!(
        t["removal"]["pieces"].as_u64(),
        Some(removal["pieces"].as_array().unwrap().len() as u64)
    );
    assert_eq!(t["coverage_percent"], job["coverage"]["coverage_percent"]);
    let placements = job["placements"].as_array().unwrap();
    let plan_files: Vec<&str> = placements
        .iter()
        .filter_map(|p| p["plan_file"].as_str())
        .collect();
    // Planned arm moves are logged as plans too (the arm moves, it does not jump).
    let arm_files: Vec<&str> = job["arm_moves"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|m| m["plan_file"].as_str())
        .collect();
    assert!(!arm_files.is_empty());
    let logged: Vec<&str> = plan_files.iter().chain(&arm_files).copied().collect();
    let samples: usize = logged
        .iter()
        .map(|f| {
            let p: serde_json::Value =
                serde_json::from_slice(&std::fs::read(out.join(f)).unwrap()).unwrap();
            p["samples"].as_array().unwrap().len()
        })
        .sum();
    let n = |k: &str| job[k].as_array().unwrap().len();
    let positions = n("base_moves") + 1;
    assert_eq!(count["/zmpath/plan"], logged.len());
    assert_eq!(count["/zmpath/samples"], samples);
    assert_eq!(count["/zmpath/scene"], logged.len());
    assert_eq!(
        count["/zmpath/job"],
        plan_files.len() + n("arm_moves") + n("base_moves") + positions
    );
    // One base pose per step, and one every 50 ms while the base drives.
    let drive_poses: usize = job["base_moves"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| (m["duration_s"].as_f64().unwrap() / 0.05).ceil() as usize)
        .sum();
    assert_eq!(count["/zmpath/base"], count["/zmpath/job"] + drive_poses);
    // The steps follow each other: each starts where the one before ends, and the last
    // ends at the job's total time.
    let mut t = 0.0;
    for (ns, s) in &steps {
        let start = s["start_s"].as_f64().unwrap();
        assert!(
            (start - t).abs() < 1e-6,
            "{s} starts at {start}, expected {t}"
        );
        assert!((*ns as f64 * 1e-9 - start).abs() < 1e-6);
        t = start + s["duration_s"].as_f64().unwrap();
    }
    let total = job["summary"]["total_time_s"].as_f64().unwrap();
    assert!(
        (t - total).abs() < 1e-3,
        "steps end at {t} s, the job takes {total} s"
    );
    assert!(last_ns as f64 * 1e-9 <= total + 1e-3);
    let kinds = |k: &str| steps.iter().filter(|s| s.1["kind"] == k).count();
    assert_eq!(kinds("base-drive"), n("base_moves"));
    assert_eq!(kinds("set-up"), positions);
    assert_eq!(kinds("arm-move"), n("arm_moves"));
    let arm_logged = steps
        .iter()
        .filter(|s| s.1["kind"] == "arm-move" && s.1["plan_index"].is_u64())
        .count();
    assert_eq!(arm_logged, arm_files.len());

    // Planning into the same directory again is refused before anything is written.
    let again = cli()
        .args([
            "job",
            "examples/jobs/room-ceiling.yaml",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(2));
    assert_eq!(std::fs::read(out.join("job.mcap")).unwrap(), bytes);
}

#[test]
fn an_existing_job_log_is_not_overwritten() {
    let out = tmp_in("job-cli", "existing-log");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("job.mcap"), "keep me").unwrap();
    let (code, err) = stderr_of(&[
        "job",
        "examples/jobs/room-ceiling.yaml",
        "--out",
        out.to_str().unwrap(),
        "--no-pictures",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("already exists"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("job.mcap")).unwrap(),
        "keep me"
    );
    // Refused before planning: nothing else was written.
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 1);
}

/// The job's removal over the whole surface: printed as job.json has it, and drawn
/// (job-removal.svg/png beside job.svg/png).
#[test]
fn the_job_prints_and_draws_its_removal() {
    let out = tmp_in("job-cli", "removal");
    let o = cli()
        .args([
            "job",
            "examples/jobs/room-ceiling.yaml",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let job: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("job.json")).unwrap()).unwrap();
    assert_eq!(job["version"], 3);
    let r = &job["coverage"]["removal"];
    let pct = |k: &str| 100.0 * r[k].as_f64().unwrap() / r["region_m2"].as_f64().unwrap();
    let line = format!(
        "removal         cleared {:.1} % (≥ {}), under {:.1} %, untouched {:.1} %, over {:.1} %",
        pct("cleared_m2"),
        r["min"],
        pct("under_m2"),
        pct("untouched_m2"),
        pct("over_m2")
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains(&line), "{line}\nnot in\n{text}");
    for f in ["job.png", "job-removal.png"] {
        let png = std::fs::read(out.join(f)).unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "{f}");
    }
    let svg = std::fs::read_to_string(out.join("job-removal.svg")).unwrap();
    assert!(svg.contains("removal, every placement"), "the caption");
    assert!(svg.contains(&format!("cleared {:.1} %", pct("cleared_m2"))));
}
