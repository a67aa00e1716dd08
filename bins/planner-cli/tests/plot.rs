//! `plot` as a user runs it, and the data behind its phase plane and dwell map.
mod common;
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use planner::plan_figures;
use planner::Plan;

fn cli() -> Command {
    let mut c = Command::cargo_bin("planner-cli").unwrap();
    c.current_dir(common::root());
    c
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("zmpath-plot-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Plans a bundled example (extra args e.g. `--rate`) into the temp dir, each call into its
/// own file (tests run in parallel and may plan the same example).
fn plan(example: &str, extra: &[&str]) -> PathBuf {
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let out = tmp(&format!("{example}{}-{call}.json", extra.join("")));
    let o = cli()
        .arg("plan")
        .arg(format!("examples/{example}.yaml"))
        .args(extra)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    common::assert_success(&o);
    out
}

/// Each figure's stem and a piece of its title.
const FIGURES: [(&str, &str); 6] = [
    ("phase-plane", "Phase plane"),
    ("zmp", "ZMP trace"),
    ("margins", "Stability margins"),
    ("tool-path", "Tool path on the surface"),
    ("joints", "joint speed"),
    ("dwell", "Time under the disc"),
];

fn check_pictures(dir: &Path, scenario: &str) {
    for (stem, title) in FIGURES {
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        let mut reader = quick_xml::Reader::from_str(&svg);
        let mut elements = 0;
        loop {
            match reader.read_event() {
                Ok(quick_xml::events::Event::Eof) => break,
                Ok(quick_xml::events::Event::Start(_) | quick_xml::events::Event::Empty(_)) => {
                    elements += 1
                }
                Ok(_) => {}
                Err(e) => panic!("{stem}.svg is not XML: {e}"),
            }
        }
        assert!(elements > 50, "{stem}.svg has only {elements} elements");
        assert!(
            svg.contains(title) && svg.contains(scenario),
            "{stem}.svg lacks its title"
        );
        let file = std::fs::File::open(dir.join(format!("{stem}.png"))).unwrap();
        let mut head = [0u8; 8];
        std::io::Read::read_exact(&mut &file, &mut head).unwrap();
        assert_eq!(head, *b"\x89PNG\r\n\x1a\n", "{stem}.png signature");
        let mut reader =
            png::Decoder::new(std::fs::File::open(dir.join(format!("{stem}.png"))).unwrap())
                .read_info()
                .unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        let px = &buf[..info.buffer_size()];
        let mut colours: Vec<&[u8]> = px.chunks(info.color_type.samples()).collect();
        colours.sort();
        colours.dedup();
        assert!(
            colours.len() > 20,
            "{stem}.png looks blank ({} colours)",
            colours.len()
        );
    }
}

#[test]
fn plot_writes_every_figure_for_every_example() {
    let mut examples: Vec<String> = std::fs::read_dir(common::root().join("examples"))
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "yaml").then(|| p.file_stem().unwrap().to_string_lossy().into())
        })
        .collect();
    examples.sort();
    assert!(examples.len() >= 5, "{examples:?}");
    for ex in &examples {
        let plan_file = plan(ex, &[]);
        let dir = tmp(&format!("pictures-{ex}"));
        let o = cli()
            .arg("plot")
            .arg(&plan_file)
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap();
        common::assert_success(&o);
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("dwell over the region: p5"), "{text}");
        let scenario = Plan::read(&plan_file).unwrap().scenario;
        check_pictures(&dir, &scenario);
    }
}

#[test]
fn resampled_plans_and_kind_selection() {
    let plan_file = plan("ground", &["--rate", "100"]);
    let dir = tmp("pictures-ground-100hz");
    let o = cli()
        .arg("plot")
        .arg(&plan_file)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    common::assert_success(&o);
    check_pictures(&dir, &Plan::read(&plan_file).unwrap().scenario);
    let some = tmp("pictures-some");
    let o = cli()
        .arg("plot")
        .arg(&plan_file)
        .args(["--kind", "zmp,margins", "--out"])
        .arg(&some)
        .output()
        .unwrap();
    common::assert_success(&o);
    let mut files: Vec<String> = std::fs::read_dir(&some)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into())
        .collect();
    files.sort();
    assert_eq!(files, ["margins.png", "margins.svg", "zmp.png", "zmp.svg"]);
}

#[test]
fn phase_plane_is_the_plans_samples_and_under_every_cap() {
    for (ex, extra) in [("wall", &[][..]), ("ground", &["--rate", "100"][..])] {
        let plan = Plan::read(&plan(ex, extra)).unwrap();
        let legs = plan_figures::phase_plane(&plan);
        let s: Vec<f64> = legs.iter().flat_map(|l| l.s.clone()).collect();
        let sd: Vec<f64> = legs.iter().flat_map(|l| l.sd.clone()).collect();
        assert_eq!(s, plan.samples.iter().map(|p| p.s).collect::<Vec<_>>());
        assert_eq!(sd, plan.samples.iter().map(|p| p.sd).collect::<Vec<_>>());
        // Between knots a resampled plan holds the limits to verify's 1e-4.
        let tol = if plan.resampled_rate_hz.is_some() {
            1e-4
        } else {
            1e-6
        };
        let mut tightest = f64::INFINITY;
        for l in &legs {
            let caps = std::iter::once(&l.tool_speed_cap).chain(&l.joint_speed_cap);
            for cap in caps {
                for (i, (&c, &v)) in cap.iter().zip(&l.sd).enumerate() {
                    if c.is_nan() {
                        continue;
                    }
                    assert!(
                        c >= v * (1.0 - tol),
                        "{ex} leg {} sample {i}: cap {c} < ṡ {v}",
                        l.leg
                    );
                    if v > 1e-3 {
                        tightest = tightest.min(c / v);
                    }
                }
            }
            // Moving, the tool speed cap is always defined.
            for (&c, &v) in l.tool_speed_cap.iter().zip(&l.sd) {
                assert!(
                    v < 1e-9 || c.is_finite(),
                    "{ex} leg {}: tool cap missing",
                    l.leg
                );
            }
        }
        // The plan is time-optimal: somewhere a speed cap is what holds it back.
        assert!(
            tightest < 1.01,
            "{ex}: no speed cap binds (tightest {tightest})"
        );
        // The torque and ZMP caps from the robot's dynamics: never below ṡ; NaN (the
        // sample's own state past the limit) only at rest, where a torque at its limit by
        // rounding leaves no speed at all. (They need not bind: a torque held at its limit by
        // s̈ can fall as ṡ grows.)
        let dynamic = planner::plan_figures_dynamic::dynamic_caps(&plan).unwrap();
        for (name, caps) in [("torque", &dynamic.torque), ("zmp", &dynamic.zmp)] {
            for (i, (&c, p)) in caps.iter().zip(&plan.samples).enumerate() {
                if c.is_nan() {
                    assert!(p.sd < 1e-9, "{ex} {name} cap NaN at moving sample {i}");
                    continue;
                }
                assert!(
                    c >= p.sd * (1.0 - tol),
                    "{ex} sample {i}: {name} cap {c} < ṡ {}",
                    p.sd
                );
            }
        }
    }
}

#[test]
fn dwell_adds_up_to_the_contact_time_under_the_disc() {
    let plan = Plan::read(&plan("wall", &[])).unwrap();
    let cell = 0.005;
    let m = plan_figures::dwell(&plan, cell);
    let contact: f64 = plan
        .samples
        .windows(2)
        .filter(|w| w[0].contact && w[0].leg == w[1].leg)
        .map(|w| w[1].t - w[0].t)
        .sum();
    let r = plan.path.disc_diameter_m / 2.0;
    // ∫ dwell dA is the contact time times the disc area, less what falls outside the region.
    let integral: f64 = m.seconds.iter().sum::<f64>() * cell * cell;
    let full = contact * std::f64::consts::PI * r * r;
    assert!(integral <= full * 1.02, "{integral} > {full}");
    assert!(integral >= full * 0.5, "{integral} ≪ {full}");
    let (p5, p95, max) = (m.percentile(0.05), m.percentile(0.95), m.max());
    assert!(0.0 <= p5 && p5 <= p95 && p95 <= max && max > 0.0);
}

#[test]
fn bad_input_fails_with_one_line_and_code_two() {
    let good = plan("ceiling", &[]);
    let garbage = tmp("garbage.json");
    std::fs::write(&garbage, "{\"format\": \"zmpath-plan\"}").unwrap();
    let blocker = tmp("a-file");
    std::fs::write(&blocker, "x").unwrap();
    let cases: [(PathBuf, Vec<String>, &str); 4] = [
        (tmp("missing.json"), vec![], "missing.json"),
        (garbage.clone(), vec![], "garbage.json"),
        (
            good.clone(),
            vec!["--kind".into(), "zmp,bogus".into()],
            "bogus",
        ),
        (good.clone(), vec![], "a-file"),
    ];
    for (n, (file, extra, needle)) in cases.into_iter().enumerate() {
        let out_dir = if n == 3 {
            blocker.join("sub")
        } else {
            tmp("err-out")
        };
        let o = cli()
            .arg("plot")
            .arg(&file)
            .args(&extra)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "case {n}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "case {n}: {err}");
        assert!(err.contains(needle), "case {n}: {err}");
    }
}

#[test]
fn without_the_robot_files_the_phase_plane_says_what_it_leaves_out() {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(plan("ceiling", &[])).unwrap()).unwrap();
    v["robot"]["urdf"] = "nowhere/robot.urdf".into();
    v["robot"]["sidecar"] = "nowhere/robot.yaml".into();
    let moved = tmp("ceiling-no-robot.json");
    std::fs::write(&moved, v.to_string()).unwrap();
    let dir = tmp("pictures-no-robot");
    let o = cli()
        .arg("plot")
        .arg(&moved)
        .args(["--kind", "phase-plane", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    common::assert_success(&o);
    let svg = std::fs::read_to_string(dir.join("phase-plane.svg")).unwrap();
    assert!(svg.contains("did not load"), "no note in the phase plane");
    assert!(!svg.contains("joint torque cap") && svg.contains("tool speed cap"));
}
