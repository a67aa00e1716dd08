//! `replan` and `verify --splice-of` as a user runs them.
mod common;
use common::{cli, tmp_in};

/// The JSON of a written plan file.
fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// `verify NEW --splice-of OLD`.
fn splice(new: &std::path::Path, old: &std::path::Path) -> std::process::Output {
    cli()
        .arg("verify")
        .arg(new)
        .arg("--splice-of")
        .arg(old)
        .output()
        .unwrap()
}

fn planned(name: &str) -> std::path::PathBuf {
    let out = tmp_in("replan", &format!("{name}.json"));
    let run = cli()
        .args(["plan", &format!("examples/{name}.yaml"), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    common::assert_success(&run);
    out
}

#[test]
fn replan_writes_a_remainder_that_verifies_as_a_splice() {
    let old = planned("ceiling");
    let new = tmp_in("replan", "ceiling-force.json");
    let run = cli()
        .arg("replan")
        .arg(&old)
        .args([
            "--at-time",
            "6.5",
            "--normal-force",
            "90",
            "--disc-torque",
            "2.5",
            "--out",
        ])
        .arg(&new)
        .output()
        .unwrap();
    common::assert_success(&run);
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(
        text.contains("replan:") && text.contains("remainder:") && text.contains("worst margins"),
        "{text}"
    );
    let v = json(&new);
    let first_t = v["samples"][0]["t"].as_f64().unwrap();
    assert!((first_t - 6.5).abs() < 1e-9, "{first_t}");
    assert_eq!(v["process"]["normal_force_n"].as_f64(), Some(90.0));
    assert_eq!(v["replan"]["at_t"].as_f64(), Some(6.5));
    let check = splice(&new, &old);
    common::assert_success(&check);
    let text = String::from_utf8_lossy(&check.stdout);
    assert!(
        text.contains("splice: continues leg") && text.contains("no violation"),
        "{text}"
    );
    // Spliced onto the wrong plan, it does not pass.
    let other = planned("ground");
    let wrong = cli()
        .arg("verify")
        .arg(&new)
        .arg("--splice-of")
        .arg(&other)
        .output()
        .unwrap();
    assert_ne!(wrong.status.code(), Some(0));
}

/// A lower feed at cruise is a plan (exit 0): a slow-down that keeps every limit, the old
/// speed limit recorded for the samples before it is back under the new one; without that
/// record verify sees the tool over the new limit.
#[test]
fn a_lower_feed_at_speed_is_a_slow_down_that_keeps_every_limit() {
    let old = planned("ceiling");
    let new = tmp_in("replan", "ceiling-feed.json");
    let run = cli()
        .arg("replan")
        .arg(&old)
        .args(["--at-time", "6.5", "--feed", "60", "--out"])
        .arg(&new)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&run.stdout);
    assert_eq!(run.status.code(), Some(0), "{text}");
    assert!(
        text.contains("transition within every limit, a slow-down") && text.contains("transition:"),
        "{text}"
    );
    let verify_splice = |plan: &std::path::Path| {
        let check = (cli().arg("verify").arg(plan).arg("--splice-of").arg(&old))
            .arg("--json")
            .output()
            .unwrap();
        let rep: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
        (check.status.code(), rep)
    };
    let (code, rep) = verify_splice(&new);
    assert_eq!(code, Some(0), "{rep}");
    let mut plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&new).unwrap()).unwrap();
    let slow = &plan["replan"]["slow_down"];
    let original: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&old).unwrap()).unwrap();
    assert_eq!(slow["tool_speed_m_s"], original["limits"]["tool_speed_m_s"]);
    let (t0, until) = (
        plan["samples"][0]["t"].as_f64().unwrap(),
        slow["until_t"].as_f64().unwrap(),
    );
    assert!(until > t0 && until < t0 + 0.5, "{slow}");
    // The record is what lets the first samples above the new limit through.
    plan["replan"].as_object_mut().unwrap().remove("slow_down");
    let tampered = tmp_in("replan", "ceiling-feed-no-slow-down.json");
    std::fs::write(&tampered, serde_json::to_string(&plan).unwrap()).unwrap();
    let (code, rep) = verify_splice(&tampered);
    assert_eq!(code, Some(1));
    let kinds: Vec<&String> = rep["report"]["violation_counts"]
        .as_object()
        .unwrap()
        .keys()
        .collect();
    assert_eq!(kinds, ["tool-speed"], "{rep}");
}

#[test]
fn resume_starts_at_rest() {
    let old = planned("wall-v2");
    let new = tmp_in("replan", "wall-v2-resume.json");
    let run = cli()
        .arg("replan")
        .arg(&old)
        .args(["--at-time", "9.0", "--resume", "--out"])
        .arg(&new)
        .output()
        .unwrap();
    common::assert_success(&run);
    let v = json(&new);
    assert_eq!(v["samples"][0]["sd"].as_f64(), Some(0.0));
    assert!(v["samples"][0]["t"].as_f64().unwrap() >= 9.0);
    let check = splice(&new, &old);
    common::assert_success(&check);
}

#[test]
fn bad_flags_name_themselves_with_exit_2() {
    let old = planned("ground");
    for (args, flag) in [
        (vec!["--at-time", "1", "--feed", "150"], "--feed"),
        (vec!["--at-time", "1", "--feed", "0"], "--feed"),
        (
            vec!["--at-time", "1", "--normal-force", "-3"],
            "--normal-force",
        ),
        (vec!["--at-time", "1", "--friction", "nan"], "--friction"),
        (vec!["--at-time", "1e9"], "--at-time"),
        (vec!["--at-time=-1"], "--at-time"),
    ] {
        let run = cli().arg("replan").arg(&old).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(flag) && err.lines().count() == 1 && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
    let missing = cli()
        .args(["replan", "no-such-plan.json", "--at-time", "1"])
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(2));
}

/// `--skip next-pass` on the demo wall: the remainder verifies as a splice, says what it
/// skipped, and names the skip in its `replan` field; an unknown skip value is refused.
#[test]
fn replan_skip_writes_a_remainder_with_the_skipped_stretch() {
    let old = planned("wall");
    let new = tmp_in("replan", "wall-skip.json");
    let run = cli()
        .arg("replan")
        .arg(&old)
        .args(["--at-time", "2.0", "--skip", "next-pass", "--out"])
        .arg(&new)
        .output()
        .unwrap();
    common::assert_success(&run);
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(
        text.contains("skip: ") && text.contains("stretches skipped"),
        "{text}"
    );
    let v = json(&new);
    assert_eq!(v["replan"]["changes"]["skip"].as_str(), Some("next-pass"));
    assert!(v["replan"]["legs_of_original"][1].is_null());
    let skipped = v["uncovered"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|u| u["reason"] == "skipped")
        .count();
    assert_eq!(skipped, 1);
    let check = splice(&new, &old);
    common::assert_success(&check);
    let bad = cli()
        .arg("replan")
        .arg(&old)
        .args(["--at-time", "2.0", "--skip", "sideways"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--skip"));
}
