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
