#![allow(dead_code)]
//! Helpers shared by the CLI's integration tests.
use std::process::Command;

pub fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `planner-cli`, run from the repository root.
pub fn cli() -> assert_cmd::Command {
    let mut c = assert_cmd::Command::cargo_bin("planner-cli").unwrap();
    c.current_dir(root());
    c
}

/// `name` in the scratch folder `zmpath-<group>` under cargo's target tmp (not the system
/// temp): the folder is emptied the first time a test process asks for it, so repeated runs
/// replace their files instead of piling up copies (the plot tests write 256 MB a run).
/// Each group belongs to one test binary.
pub fn tmp_in(group: &str, name: &str) -> std::path::PathBuf {
    static EMPTIED: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("zmpath-{group}"));
    let mut emptied = EMPTIED.lock().unwrap_or_else(|e| e.into_inner());
    if !emptied.iter().any(|g| g == group) {
        let _ = std::fs::remove_dir_all(&d);
        emptied.push(group.to_string());
    }
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Runs the official-reader validator on an MCAP file; None (with a note) when the Python
/// packages are missing outside CI.
pub fn validate_mcap(path: &std::path::Path, extra: &[&str]) -> Option<std::process::Output> {
    let script = root().join("crates/plan-log/tests/validate_mcap.py");
    let probe = Command::new("python3")
        .args(["-c", "import mcap, mcap_protobuf"])
        .output();
    if !probe.map(|o| o.status.success()).unwrap_or(false) {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must have the Python mcap packages (see .ci/run)"
        );
        eprintln!(
            "SKIPPED MCAP validation: python3 with mcap and mcap-protobuf-support is not installed"
        );
        return None;
    }
    Some(
        Command::new("python3")
            .arg(script)
            .args(extra)
            .arg(path)
            .output()
            .unwrap(),
    )
}

/// Asserts that a command succeeded, showing what it printed if not.
pub fn assert_success(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
