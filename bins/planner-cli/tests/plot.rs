//! `plot` as a user runs it, and the data behind its phase plane and dwell map.
mod common;
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use planner::Plan;
use planner_cli::figures::{self, estop, limit_curves, phase, removal, surface};

fn cli() -> Command {
    let mut c = Command::cargo_bin("planner-cli").unwrap();
    c.current_dir(common::root());
    c
}

fn tmp(name: &str) -> PathBuf {
    common::tmp_in("plot", name)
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
const FIGURES: [(&str, &str); 7] = [
    ("phase-plane", "Phase plane"),
    ("zmp", "ZMP trace"),
    ("margins", "Stability margins"),
    ("tool-path", "Tool path on the surface"),
    ("joints", "joint speed"),
    ("dwell", "Time under the disc"),
    ("removal", "Removal"),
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
        assert!(text.contains("removal over the region: cleared"), "{text}");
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

/// Closest approach of a limit curve to the plan's ṡ on samples `[a, b)`: the smallest
/// cap / ṡ where the plan moves (ṡ ≥ 1 mm/s) and the curve was evaluated.
fn closest(cap: &[f64], plan: &Plan, a: usize, b: usize) -> f64 {
    (a..b)
        .filter(|&i| plan.samples[i].sd >= 1e-3 && !cap[i].is_nan())
        .map(|i| cap[i] / plan.samples[i].sd)
        .fold(f64::INFINITY, f64::min)
}

/// Which samples of a leg the plan's own state marks as at a limit.
type Marks = fn(&phase::PhaseLeg) -> &Vec<bool>;

/// The bundled examples, and the ground demo resampled at 100 Hz.
const PHASE_CASES: [(&str, &[&str]); 6] = [
    ("wall", &[]),
    ("ceiling", &[]),
    ("ground", &[]),
    ("stress", &[]),
    ("wall-v2", &[]),
    ("ground", &["--rate", "100"]),
];

/// A limit "touches" the plan's ṡ when it is within this fraction above it: the plan keeps
/// 0.2 % of margin inside λ_DC (0.5 % for stops) and 99.99 % of the efforts, which leaves
/// ṡ a few tenths of a percent below the curves drawn at the limits themselves.
const TOUCH: f64 = 0.01;

#[test]
fn phase_plane_is_the_plans_samples_and_every_limit_curve_lies_above_it() {
    for (ex, extra) in PHASE_CASES {
        let plan = Plan::read(&plan(ex, extra)).unwrap();
        let legs = phase::phase_plane(&plan);
        let s: Vec<f64> = legs.iter().flat_map(|l| l.s.clone()).collect();
        let sd: Vec<f64> = legs.iter().flat_map(|l| l.sd.clone()).collect();
        assert_eq!(s, plan.samples.iter().map(|p| p.s).collect::<Vec<_>>());
        assert_eq!(sd, plan.samples.iter().map(|p| p.sd).collect::<Vec<_>>());
        // The plan holds every limit to rounding at its samples; between knots a resampled
        // plan holds them to verify's 1e-4.
        let tol = if plan.resampled_rate_hz.is_some() {
            1e-4
        } else {
            1e-6
        };
        let d = limit_curves::dynamic_curves(&plan).unwrap();
        assert_eq!(
            d.estop_not_monotone, 0,
            "{ex}: e-stop speeds not one interval"
        );
        let ranges = figures::leg_ranges(&plan);
        let tool: Vec<f64> = legs.iter().flat_map(|l| l.tool_speed_cap.clone()).collect();
        let mut curves: Vec<(String, &[f64])> = vec![
            ("tool speed".into(), &tool),
            ("ZMP, any s̈".into(), &d.zmp.mvc),
            ("ZMP".into(), &d.zmp.reach),
            ("torque, any s̈".into(), &d.torque.mvc),
            ("torque".into(), &d.torque.reach),
            ("e-stop".into(), &d.estop),
        ];
        let joint: Vec<Vec<f64>> = (0..plan.robot.joint_names.len())
            .map(|k| {
                legs.iter()
                    .flat_map(|l| l.joint_speed_cap[k].clone())
                    .collect()
            })
            .collect();
        for (k, j) in joint.iter().enumerate() {
            curves.push((format!("{} speed", plan.robot.joint_names[k]), j));
        }
        let mut line = format!("{ex}{}:", extra.join(""));
        for (name, cap) in &curves {
            for (i, (&c, p)) in cap.iter().zip(&plan.samples).enumerate() {
                // NaN: a joint that does not move (its cap does not exist), or a sample the
                // e-stop curve skips; the dynamic curves are evaluated everywhere else.
                let skipped = name.ends_with("speed") || (name == "e-stop" && d.estop_stride > 1);
                assert!(!c.is_nan() || skipped, "{ex} {name}: NaN at sample {i}");
                assert!(
                    c.is_nan() || c >= p.sd * (1.0 - tol),
                    "{ex} {name}: cap {c} < ṡ {} at sample {i} (leg {})",
                    p.sd,
                    p.leg
                );
            }
            let near = closest(cap, &plan, 0, plan.samples.len());
            line += &format!(" {name} {:.5}", near);
        }
        println!("{line}");
        // Moving, the tool speed cap is always defined, and it binds somewhere: the plan is
        // time-optimal.
        for (&c, &v) in tool.iter().zip(&sd) {
            assert!(v < 1e-9 || c.is_finite(), "{ex}: tool cap missing");
        }
        assert!(
            closest(&tool, &plan, 0, plan.samples.len()) < 1.0 + TOUCH,
            "{ex}"
        );
        // Each dynamic limit touches ṡ on some leg where the plan's own state says it binds
        // (the markers): the curves are the physics the plan ran into.
        let binds: [(&str, &[f64], Marks); 3] = [
            ("torque", &d.torque.reach, |l| &l.torque_at_limit),
            ("ZMP", &d.zmp.reach, |l| &l.zmp_near_line),
            ("e-stop", &d.estop, |l| &l.stop_near_line),
        ];
        for (name, cap, marks) in binds {
            let per_leg: Vec<(usize, f64)> = legs
                .iter()
                .zip(&ranges)
                .filter(|(l, _)| marks(l).iter().any(|&m| m))
                .map(|(l, &(_, a, b))| (l.leg, closest(cap, &plan, a, b)))
                .collect();
            println!(
                "  {name} binds on legs {:?}",
                per_leg
                    .iter()
                    .map(|(l, r)| format!("{l}: {r:.4}"))
                    .collect::<Vec<_>>()
            );
            // The planner's own samples meet each binding limit on every such leg; a resampled
            // plan's samples may step over the instant it does.
            let worst = per_leg.iter().map(|p| p.1).fold(0.0, f64::max);
            let best = per_leg.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            let off = if plan.resampled_rate_hz.is_some() {
                best
            } else {
                worst
            };
            assert!(
                per_leg.is_empty() || off < 1.0 + TOUCH,
                "{ex}: the {name} curve misses ṡ on legs where it binds: {per_leg:?}"
            );
        }
    }
}

/// The ZMP cap from the LP against a direct Newton–Euler evaluation of the margins
/// (`zmp::evaluate` through verify's context), at the stress demo's sample where that cap
/// is lowest (it is above the picture on the other examples): just below the cap the LP's
/// s̈ keeps both margins ≥ λ_DC; just above it no s̈ does (the worse margin is unimodal in
/// s̈, each edge's margin being monotone in it, so a golden-section search finds its peak).
#[test]
fn zmp_cap_agrees_with_direct_evaluation_of_the_margins() {
    let plan = Plan::read(&plan("stress", &[])).unwrap();
    let d = limit_curves::dynamic_curves(&plan).unwrap();
    let (i, cap) = d
        .zmp
        .mvc
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, c)| c.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("stress has a finite ZMP cap");
    let s = &plan.samples[i];
    let lam = plan.limits.critical_percent;
    let mut c = verify::load(&plan).unwrap();
    let rows = limit_curves::zmp_rows2(&limit_curves::sample_rows(&mut c, s, lam));
    let (q, d1, d2) = (
        kinematics::joint_vector(&s.q),
        kinematics::joint_vector(&s.dq_ds),
        kinematics::joint_vector(&s.d2q_ds2),
    );
    let w = verify::wrench_at(s, nalgebra::Vector3::from(s.contact_point));
    let mut worse = |x: f64, u: f64| {
        let (m, normal) = c.margins(&q, &(d1 * x.sqrt()), &(d1 * u + d2 * x), &w);
        if normal > 0.0 {
            m.min()
        } else {
            f64::NEG_INFINITY
        }
    };
    let x_cap = cap * cap;
    let below = x_cap * (1.0 - 1e-6);
    let (lo, hi) = planner::lp2::u_interval(&rows, below);
    let u_best = 0.5 * (lo + hi);
    let m_below = worse(below, u_best);
    assert!(m_below >= lam, "below the cap: {m_below} < λ_DC {lam}");
    // The s̈ range a little further below bounds where the peak can be.
    let (lo3, hi3) = planner::lp2::u_interval(&rows, x_cap * (1.0 - 1e-3));
    let (mut a, mut b) = (lo3 - (hi3 - lo3), hi3 + (hi3 - lo3));
    let above = x_cap * (1.0 + 1e-6);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let (u1, u2) = (b - g * (b - a), a + g * (b - a));
        if worse(above, u1) < worse(above, u2) {
            a = u1;
        } else {
            b = u2;
        }
    }
    let m_above = worse(above, 0.5 * (a + b));
    println!(
        "sample {i} (leg {}): ZMP cap ṡ {cap:.6}; worse margin {m_below:.7} % just below, at best {m_above:.7} % just above (λ_DC {lam} %)",
        s.leg
    );
    assert!(
        m_above < lam,
        "above the cap some s̈ keeps {m_above} ≥ λ_DC {lam}"
    );
}

#[test]
fn dwell_adds_up_to_the_contact_time_under_the_disc() {
    let plan = Plan::read(&plan("wall", &[])).unwrap();
    let cell = 0.005;
    let m = surface::dwell(&plan, cell);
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

/// The removal picture of the wall demo: its map, recomputed from the samples, has the
/// summary's class areas exactly (the same raster and tool); the PNG is written, the SVG
/// outlines the over-ground pieces and names the figures; a plan without `summary.removal`
/// (a replanned remainder) fails `--kind removal` with one line naming the file and the
/// field, and is skipped with a note when every figure is drawn.
#[test]
fn removal_picture_is_the_plans_summary_and_needs_it() {
    let plan_file = plan("wall", &[]);
    let plan = Plan::read(&plan_file).unwrap();
    let s = plan
        .summary
        .removal
        .clone()
        .expect("the wall demo's removal");
    let map = removal::plan_removal(&plan).unwrap();
    let a = map.class_areas();
    for (name, got, want) in [
        ("cleared", a.cleared_m2, s.cleared_m2),
        ("under", a.under_m2, s.under_m2),
        ("untouched", a.untouched_m2, s.untouched_m2),
        ("over", a.over_m2, s.over_m2),
    ] {
        assert!(
            (got - want).abs() < 1e-9,
            "{name}: map {got} vs summary {want}"
        );
    }
    let peak = map
        .values
        .iter()
        .zip(&map.in_region)
        .filter(|(_, r)| **r)
        .map(|(v, _)| *v)
        .fold(0.0, f64::max);
    assert!((peak - s.peak).abs() < 1e-12, "peak {peak} vs {}", s.peak);

    let dir = tmp("pictures-removal");
    let o = cli()
        .arg("plot")
        .arg(&plan_file)
        .args(["--kind", "removal", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    common::assert_success(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    let line = format!("cleared {:.1} %", s.cleared_percent());
    assert!(text.contains(&line), "{text}");
    let png = std::fs::read(dir.join("removal.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
    let svg = std::fs::read_to_string(dir.join("removal.svg")).unwrap();
    assert!(s
        .pieces
        .iter()
        .any(|p| p.kind == plan_format::removal::PieceKind::Over));
    assert!(
        svg.contains("#C800AA"),
        "the over-ground pieces' outline colour"
    );
    for needle in [format!("over (&gt; {})", s.max), format!("min {}", s.min)] {
        assert!(svg.contains(&needle), "{needle} not in the SVG");
    }

    // The same plan without its removal figures.
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan_file).unwrap()).unwrap();
    v["summary"].as_object_mut().unwrap().remove("removal");
    let bare = tmp("wall-no-removal.json");
    std::fs::write(&bare, v.to_string()).unwrap();
    let o = cli()
        .arg("plot")
        .arg(&bare)
        .args(["--kind", "removal", "--out"])
        .arg(tmp("err-removal"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("wall-no-removal.json") && err.contains("summary.removal"),
        "{err}"
    );
    let o = cli()
        .arg("plot")
        .arg(&bare)
        .args(["--kind", "dwell,removal,zmp"])
        .arg("--out")
        .arg(tmp("err-removal-named"))
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "named among others it is still an error"
    );
    let all = tmp("pictures-no-removal");
    let o = cli()
        .arg("plot")
        .arg(&bare)
        .arg("--out")
        .arg(&all)
        .output()
        .unwrap();
    common::assert_success(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("removal      skipped"));
    assert!(all.join("dwell.png").exists() && !all.join("removal.png").exists());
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

/// The phase plane of the ceiling demo's plan, edited by `edit` (saved as `name`), plotted
/// with the joints figure (which reads the same limits): its SVG text.
fn edited_phase_plane(name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(plan("ceiling", &[])).unwrap()).unwrap();
    edit(&mut v);
    let edited = tmp(&format!("ceiling-{name}.json"));
    std::fs::write(&edited, v.to_string()).unwrap();
    let dir = tmp(&format!("pictures-{name}"));
    let o = cli()
        .arg("plot")
        .arg(&edited)
        .args(["--kind", "phase-plane,joints", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    common::assert_success(&o);
    std::fs::read_to_string(dir.join("phase-plane.svg")).unwrap()
}

#[test]
fn without_the_robot_files_the_phase_plane_says_what_it_leaves_out() {
    let svg = edited_phase_plane("no-robot", |v| {
        v["robot"]["urdf"] = "nowhere/robot.urdf".into();
        v["robot"]["sidecar"] = "nowhere/robot.yaml".into();
    });
    assert!(svg.contains("did not load"), "no note in the phase plane");
    assert!(!svg.contains("joint torque (") && svg.contains("tool speed cap"));
}

#[test]
fn without_effort_limits_the_phase_plane_draws_no_torque_curve() {
    let svg = edited_phase_plane("no-effort", |v| {
        let n = v["robot"]["effort_limits"]
            .as_array()
            .map_or(0, |a| a.len());
        v["robot"]["effort_limits"] = vec![serde_json::Value::Null; n].into();
    });
    assert!(svg.contains("no joint has an effort limit"), "no note");
    assert!(!svg.contains("joint torque (") && svg.contains("e-stop cap"));
}

/// The ZMP figure's e-stop points are verify's stops: every one inside the critical lines,
/// and the lowest margin among them is verify's worst stop margin (the same stops from the
/// same moving samples, so the same number).
#[test]
fn estop_points_of_the_zmp_figure_are_the_worst_of_verifys_stops() {
    for ex in ["wall", "stress"] {
        let plan = Plan::read(&plan(ex, &[])).unwrap();
        let points = estop::estop_zmp_points(&plan).unwrap();
        let moving = plan.samples.iter().filter(|s| s.sd > 0.0).count();
        assert!(
            points.len() * 10 >= moving * 9,
            "{ex}: {} points for {moving} moving samples",
            points.len()
        );
        let poly = zmp::SupportPolygon::new(&plan.robot.support_polygon).unwrap();
        let lam = plan.limits.critical_percent;
        let lowest = points
            .iter()
            .map(|&(_, x, y)| poly.margins(&nalgebra::Vector2::new(x, y)).min())
            .fold(f64::INFINITY, f64::min);
        let rep = verify::verify(&plan).unwrap();
        let worst = rep
            .worst_stop_s_long
            .unwrap()
            .min(rep.worst_stop_s_lat.unwrap());
        println!(
            "{ex}: {} e-stop points, lowest margin {lowest:.6} %, verify's {worst:.6} %",
            points.len()
        );
        assert!(
            lowest >= lam - 1e-9,
            "{ex}: a stop's ZMP past λ_DC: {lowest}"
        );
        assert!(
            (lowest - worst).abs() < 1e-9,
            "{ex}: {lowest} vs verify's {worst}"
        );
    }
}

/// `plot` on a job directory draws every placement's plan named in its `job.json` (one
/// sub-directory each; a placement without a plan is skipped); a directory without
/// `job.json` is an error.
#[test]
fn plot_of_a_job_directory_draws_every_placements_plan() {
    let job = tmp("job-dir");
    let _ = std::fs::remove_dir_all(&job);
    std::fs::create_dir_all(&job).unwrap();
    std::fs::copy(plan("ground", &[]), job.join("placement-00.json")).unwrap();
    std::fs::copy(plan("ceiling", &[]), job.join("placement-02.json")).unwrap();
    let placements = serde_json::json!({"placements": [
        {"plan_file": "placement-00.json"},
        {"plan_file": null, "error": "no plan"},
        {"plan_file": "placement-02.json"},
    ]});
    std::fs::write(job.join("job.json"), placements.to_string()).unwrap();
    let out = tmp("job-pictures");
    let o = cli()
        .arg("plot")
        .arg(&job)
        .args(["--kind", "margins", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    common::assert_success(&o);
    for stem in ["placement-00", "placement-02"] {
        assert!(out.join(stem).join("margins.svg").is_file(), "{stem}");
    }
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 2);
    let empty = tmp("no-job-here");
    std::fs::create_dir_all(&empty).unwrap();
    let o = cli()
        .arg("plot")
        .arg(&empty)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no job.json"));
}
