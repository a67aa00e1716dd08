//! `planner-cli inspect` as a user runs it.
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

#[test]
fn json_has_joint_names_in_urdf_order_and_consistent_numbers() {
    let out = cli()
        .args([
            "inspect",
            "robots/v1.urdf",
            "--q",
            "1.675,0,0.3,-0.6,0,0.8,0",
            "--json",
        ])
        .output()
        .unwrap();
    common::assert_success(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let names: Vec<&str> = v["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["slider", "j2", "j3", "j4", "j5", "j6", "j7"]);
    let jac = v["tool_jacobian"].as_array().unwrap();
    assert_eq!(jac.len(), 6);
    assert_eq!(jac[0].as_array().unwrap().len(), 7);
    // The slider moves the tool straight up: its column is (0, 0, 1, 0, 0, 0).
    let col0: Vec<f64> = jac.iter().map(|r| r[0].as_f64().unwrap()).collect();
    assert_eq!(col0, [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    // Total CoM is the mass-weighted mean of the link CoMs.
    let links = v["link_coms"].as_array().unwrap();
    let m: f64 = links.iter().map(|l| l["mass"].as_f64().unwrap()).sum();
    let x: f64 = links
        .iter()
        .map(|l| l["mass"].as_f64().unwrap() * l["com"][0].as_f64().unwrap())
        .sum::<f64>()
        / m;
    assert!((x - v["total_com"][0].as_f64().unwrap()).abs() < 1e-12);
    assert!(v["manipulability"].as_f64().unwrap() > 0.0);
}

#[test]
fn text_output_names_everything() {
    let out = cli()
        .args([
            "inspect",
            "robots/v2.yaml",
            "--q",
            "1.221,-0.061,0.567,-1.085,-0.937,0.076,0",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "tool position",
        "total CoM",
        "tool Jacobian",
        "manipulability",
        "inverse condition number",
        "upper_arm",
    ] {
        assert!(s.contains(needle), "missing {needle} in\n{s}");
    }
}

fn one_error_line(args: &[&str]) -> String {
    let out = cli().args(args).output().unwrap();
    assert!(!out.status.success(), "must fail: {args:?}");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line expected, got:\n{err}"
    );
    assert!(out.stdout.is_empty());
    err
}

#[test]
fn bad_q_values_give_one_clear_line() {
    let e = one_error_line(&["inspect", "robots/v1.urdf", "--q", "1.6,0,0"]);
    assert!(e.contains("--q") && e.contains("expected 7 values"), "{e}");
    let e = one_error_line(&["inspect", "robots/v1.urdf", "--q", "1.6,0,x,0,0,0,0"]);
    assert!(e.contains("value 3 ('x') is not a number"), "{e}");
    let e = one_error_line(&["inspect", "robots/v1.urdf", "--q", "1.6,0,NaN,0,0,0,0"]);
    assert!(e.contains("not finite"), "{e}");
    let e = one_error_line(&["inspect", "robots/v1.urdf", "--q", "2.5,0,0,0,0,0,0"]);
    assert!(
        e.contains("'slider'") && e.contains("outside its limits"),
        "{e}"
    );
}

#[test]
fn malformed_urdfs_give_one_line_naming_file_and_element() {
    let dir = common::tmp_in("inspect", "");
    let good = std::fs::read_to_string(root().join("tests/fixtures/hand.urdf")).unwrap();
    let cases = [
        (
            "unknown_parent.urdf",
            good.replace(r#"<parent link="l2"/>"#, r#"<parent link="nowhere"/>"#),
            "joint 'pitch'",
        ),
        (
            "nan.urdf",
            good.replace(r#"<origin xyz="0.5 0 0"/>"#, r#"<origin xyz="nan 0 0"/>"#),
            "joint 'pitch' <origin> xyz",
        ),
        (
            "no_tool.urdf",
            good.replace("tool", "flange"),
            "link 'tool'",
        ),
    ];
    for (file, text, element) in cases {
        let p = dir.join(file);
        std::fs::write(&p, text).unwrap();
        let e = one_error_line(&["inspect", p.to_str().unwrap(), "--q", "0,0,0"]);
        assert!(e.contains(file) && e.contains(element), "{e}");
    }
    let e = one_error_line(&["inspect", "robots/missing.urdf", "--q", "0"]);
    assert!(
        e.contains("missing.urdf") && e.contains("cannot read"),
        "{e}"
    );
}
