//! `planner-cli removal` as a user runs it: a plan of this build and the same plan written as
//! plan format 2 give the same figures, which agree with the plan's own summary; a job gives
//! its placements and its whole surface; bad input is an error, never a panic.
mod common;
use common::{assert_success, cli, tmp_in};

fn tmp(name: &str) -> std::path::PathBuf {
    tmp_in("removal", name)
}

fn json(args: &[&str], path: &std::path::Path) -> serde_json::Value {
    let out = cli()
        .arg("removal")
        .arg(path)
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert_success(&out);
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn a_plan_of_either_format_is_measured_and_agrees_with_its_summary() {
    let plan = tmp("ground.json");
    let out = cli()
        .args(["plan", "examples/ground.yaml", "--out"])
        .arg(&plan)
        .output()
        .unwrap();
    assert_success(&out);
    let out = cli().arg("removal").arg(&plan).output().unwrap();
    assert_success(&out);
    let text = String::from_utf8_lossy(&out.stdout);
    for line in [
        "plan format 4",
        "cleared ",
        "under ",
        "untouched ",
        "over ",
        "p95 / peak",
        "per cleared m²",
    ] {
        assert!(text.contains(line), "{line}: {text}");
    }
    let v3 = json(&[], &plan);
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let summary = &written["summary"]["removal"];
    let boundary: f64 = summary["pieces"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|p| p["rings"].as_array().unwrap())
        .map(|ring| {
            let pts: Vec<[f64; 2]> = serde_json::from_value(ring.clone()).unwrap();
            (0..pts.len())
                .map(|k| {
                    let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
                    (b[0] - a[0]).hypot(b[1] - a[1])
                })
                .sum::<f64>()
        })
        .sum();
    for area in [
        "region_m2",
        "cleared_m2",
        "under_m2",
        "untouched_m2",
        "over_m2",
    ] {
        let (ours, theirs) = (
            v3["figures"][area].as_f64().unwrap(),
            summary[area].as_f64().unwrap(),
        );
        assert!(
            (ours - theirs).abs() <= boundary * 0.005 + 1e-9,
            "{area}: {ours} vs {theirs}"
        );
    }
    let duration = v3["duration_s"].as_f64().unwrap();
    let cleared = v3["figures"]["cleared_m2"].as_f64().unwrap();
    assert!((v3["s_per_cleared_m2"].as_f64().unwrap() - duration / cleared).abs() < 1e-9);
    // The same plan as an older build wrote it: version 2, without format 3's fields.
    let mut old = written.clone();
    old["version"] = 2.into();
    old["summary"].as_object_mut().unwrap().remove("removal");
    old["limits"]
        .as_object_mut()
        .unwrap()
        .remove("corner_tolerance_m");
    let v2_file = tmp("ground-v2.json");
    std::fs::write(&v2_file, serde_json::to_string(&old).unwrap()).unwrap();
    let v2 = json(&[], &v2_file);
    assert_eq!(v2["version"], 2);
    assert_eq!(v2["figures"], v3["figures"]);
    // Only this command reads it: verify refuses the version.
    let out = cli().arg("verify").arg(&v2_file).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    // Other targets and Preston's influence are other figures.
    let strict = json(&["--min", "0.9"], &plan);
    assert!(strict["figures"]["cleared_m2"].as_f64().unwrap() < cleared);
    let preston = json(&["--influence", "preston"], &plan);
    assert_eq!(preston["figures"]["influence"], "preston");
    assert_ne!(
        preston["figures"]["cleared_m2"],
        v3["figures"]["cleared_m2"]
    );
    // Bad input: a clear error, exit code 2.
    old["version"] = 1.into();
    let v1_file = tmp("ground-v1.json");
    std::fs::write(&v1_file, serde_json::to_string(&old).unwrap()).unwrap();
    for (args, file, says) in [
        (vec![], &v1_file, "plan format version 1"),
        (vec!["--min", "0.9", "--max", "0.8"], &plan, "--min/--max"),
        (vec![], &tmp("missing.json"), "cannot read"),
    ] {
        let out = cli().arg("removal").arg(file).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(says), "{says}: {err}");
    }
}

#[test]
fn a_job_is_measured_per_placement_and_over_its_whole_surface() {
    let dir = tmp("job-wall-v2");
    let _ = std::fs::remove_dir_all(&dir);
    let out = cli()
        .args([
            "job",
            "examples/jobs/wall-v2.yaml",
            "--no-pictures",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert_success(&out);
    let out = cli().arg("removal").arg(&dir).output().unwrap();
    assert_success(&out);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("whole surface") && text.contains("per cleared m²"),
        "{text}"
    );
    let r = json(&[], &dir);
    let job: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("job.json")).unwrap()).unwrap();
    let planned = job["placements"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| !p["plan_file"].is_null())
        .count();
    assert_eq!(r["placements"].as_array().unwrap().len(), planned);
    let whole = &r["whole_surface"];
    let coverage = &job["coverage"];
    let region = whole["region_m2"].as_f64().unwrap();
    // The whole surface is the job's clearable area, and what the disc never touched is what
    // the job's own footprint raster leaves out (to 1 % of the surface).
    assert!((region - coverage["clearable_area_m2"].as_f64().unwrap()).abs() < 1e-9);
    let untouched = whole["untouched_m2"].as_f64().unwrap();
    assert!((untouched - coverage["left_out_area_m2"].as_f64().unwrap()).abs() < 0.01 * region);
    // The placements' removals add: the surface's cleared area is at least what the largest
    // placement clears alone.
    let most = r["placements"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["figures"]["cleared_m2"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(whole["cleared_m2"].as_f64().unwrap() >= most);
    let plans: f64 = r["placements"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["duration_s"].as_f64().unwrap())
        .sum();
    assert!((r["plans_time_s"].as_f64().unwrap() - plans).abs() < 1e-9);
}
