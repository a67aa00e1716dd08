//! The wall demo's MCAP log as the README writes it: the robot and its URDF are in it, the
//! official Python reader accepts it, and `still` draws it.
mod common;
use common::cli;

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp_in("still", name)
}

#[test]
fn the_wall_demo_log_has_the_robot_and_draws_as_a_still() {
    let log = tmp("wall.mcap");
    let _ = std::fs::remove_file(&log);
    let out = cli()
        .args(["plan", "examples/wall.yaml", "--mcap"])
        .arg(&log)
        .output()
        .unwrap();
    common::assert_success(&out);
    if let Some(v) = common::validate_mcap(&log, &["--expect-plans", "1"]) {
        let stdout = String::from_utf8_lossy(&v.stdout);
        assert!(v.status.success(), "{stdout}");
        for line in [
            "/zmpath/robot: 1",
            "/robot_description: 1",
            "OK: 0 problems",
        ] {
            assert!(stdout.contains(line), "{line}:\n{stdout}");
        }
    }

    let dir = tmp("still");
    let out = cli()
        .arg("still")
        .arg(&log)
        .args(["--at", "10", "--name", "wall", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    common::assert_success(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("at log time 10.000 s"), "{stdout}");
    assert!(stdout.contains("/zmpath/robot"), "{stdout}");
    assert!(!stdout.contains("not drawn"), "{stdout}");
    let png = std::fs::File::open(dir.join("wall.png")).unwrap();
    let info = png::Decoder::new(png).read_info().unwrap();
    assert_eq!((info.info().width, info.info().height), (1500, 860));
    assert!(std::fs::metadata(dir.join("wall.svg")).unwrap().len() > 10_000);
}

#[test]
fn still_refuses_what_is_not_a_log_or_a_time() {
    let dir = tmp("refused");
    for (args, want) in [
        (vec!["examples/wall.yaml"], "not an MCAP file"),
        (vec!["/nonexistent.mcap"], "cannot read the log"),
        (vec!["/dev/zero"], "not a regular file"),
        (vec!["examples/wall.yaml", "--at=-1"], "--at: -1"),
        (
            vec!["examples/wall.yaml", "--at", "1e20"],
            "--at: 100000000000000000000",
        ),
        (vec!["examples/wall.yaml", "--name", "a/b"], "--name"),
    ] {
        let out = cli()
            .arg("still")
            .args(&args)
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(want), "{args:?}: {stderr}");
    }
}
