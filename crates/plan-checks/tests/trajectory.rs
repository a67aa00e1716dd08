//! The in-memory trajectory: the planner's samples with the robot they were planned for,
//! shared. Asking it for a state, a resampled copy or a check must give what the plan file
//! gives when its robot is loaded from disk, bit for bit, without reading a file.
mod common;

use std::sync::Arc;

use common::scenario;
use planner::{Overrides, Plan, Scenario, Trajectory};

/// The first two passes of the demo wall (a short plan keeps the test quick).
fn short_wall() -> Scenario {
    scenario(
        "wall.yaml",
        &[("u_m: [-0.69, 0.69]", "u_m: [-0.69, -0.49]")],
    )
}

fn json(p: &Plan) -> String {
    serde_json::to_string(p).unwrap()
}

#[test]
fn a_solved_trajectory_resamples_and_verifies_as_its_plan_file_does() {
    let sc = short_wall();
    let traj = sc.solve().unwrap();
    // The plan is the one `plan` gives (apart from the time it took).
    let mut direct = sc.solve().map(planner::Trajectory::into_plan).unwrap();
    direct.summary.compute_time_s = traj.plan().summary.compute_time_s;
    assert_eq!(json(&direct), json(traj.plan()));

    // The shared robot is the one verify loads from the plan's files: the same resampled
    // samples and the same verdict.
    for rate in [100.0, 1000.0] {
        let from_memory = traj.resample(rate).unwrap();
        let from_files = planner::resample::resample(traj.plan(), rate).unwrap();
        assert_eq!(json(from_memory.plan()), json(&from_files), "{rate} Hz");
        assert!(Arc::ptr_eq(from_memory.model(), traj.model()));
    }
    let by_model = verify::verify_with(traj.model(), traj.plan()).unwrap();
    let by_files = verify::verify(traj.plan()).unwrap();
    assert!(by_files.ok(), "{:?}", by_files.violations.first());
    assert_eq!(
        serde_json::to_string(&by_model).unwrap(),
        serde_json::to_string(&by_files).unwrap()
    );
}

#[test]
fn the_state_at_any_instant_is_the_resampled_state_there() {
    let traj = short_wall().solve().unwrap();
    let resampled = traj.resample(250.0).unwrap();
    let mut ws = traj.workspace();
    // Every 7th resampled instant, in no particular order (the search does not rely on
    // ascending calls), then the plan's own samples.
    let picks: Vec<&planner::Sample> = resampled.plan().samples.iter().step_by(7).rev().collect();
    assert!(picks.len() > 50);
    for want in picks {
        let got = traj.at_time(&mut ws, want.t).unwrap().unwrap();
        assert_eq!(
            serde_json::to_value(&got).unwrap(),
            serde_json::to_value(want).unwrap(),
            "t = {}",
            want.t
        );
    }
    for (i, want) in traj.plan().samples.iter().enumerate().step_by(11) {
        let got = traj.at_time(&mut ws, want.t).unwrap().unwrap();
        // A sample that ends one leg and starts the next at the same instant belongs to the
        // next leg's start (the resampler's convention); elsewhere the state is the sample's.
        let next_leg_starts = traj
            .plan()
            .samples
            .get(i + 1)
            .is_some_and(|n| n.t == want.t);
        if next_leg_starts {
            continue;
        }
        assert_eq!(
            (got.s, got.sd, got.leg),
            (want.s, want.sd, want.leg),
            "#{i}"
        );
        for (a, b) in got.q.iter().zip(want.q.iter()) {
            assert!((a - b).abs() <= 1e-12, "#{i}: q {a} vs {b}");
        }
        assert!((got.s_long - want.s_long).abs() < 1e-9, "#{i}");
        assert!((got.s_lat - want.s_lat).abs() < 1e-9, "#{i}");
    }
    let (t0, t1) = traj.span().unwrap();
    assert_eq!(t0, 0.0);
    for t in [-1e-9, t1 + 1e-9, f64::NAN, f64::INFINITY] {
        assert!(traj.at_time(&mut ws, t).unwrap().is_none(), "t = {t}");
    }
}

#[test]
fn a_plan_that_does_not_fit_the_model_is_refused() {
    let v1 = short_wall().solve().unwrap();
    let v2 = scenario("wall-v2.yaml", &[]);
    // V2's robot has other joints than the V1 plan's samples.
    let err = Trajectory::new(Arc::new(v2.model.checker_model()), v1.plan().clone())
        .err()
        .expect("a V1 plan on V2's model must be refused");
    assert!(err.to_string().contains("joint names"), "{err}");
    // A plan read back from its file gets its robot loaded from the files it names.
    let back: Plan = serde_json::from_str(&json(v1.plan())).unwrap();
    let loaded = Trajectory::from_plan(back).unwrap();
    assert_eq!(
        json(loaded.resample(100.0).unwrap().plan()),
        json(v1.resample(100.0).unwrap().plan())
    );
}

#[test]
fn overrides_are_validated_with_the_scenario_and_named_as_overrides() {
    let text = common::example_text("wall.yaml", &[]);
    let path = std::path::Path::new("wall.yaml");
    let dir = std::path::Path::new(".");
    let with = |o: Overrides| Scenario::from_source_with(&text, path, dir, &o);

    let sc = with(Overrides {
        tool_speed_m_s: Some(0.1),
        critical_percent: Some(-0.0),
        mode: Some(planner::Mode::AppendixA),
        ..Default::default()
    })
    .unwrap();
    assert_eq!(sc.problem.limits.tool_speed_m_s, 0.1);
    assert_eq!(sc.problem.mode, planner::Mode::AppendixA);
    // −0 becomes +0: equal requests give equal plans (and cache keys).
    assert!(
        sc.problem.limits.critical_percent == 0.0
            && sc.problem.limits.critical_percent.is_sign_positive()
    );

    // Each range is the scenario file's own: the same value fails the same way in the file
    // and as an override, and only the override is marked as one.
    let cases: [(&str, &str, Overrides); 4] = [
        (
            "tool_speed_m_s: 0.25",
            "tool_speed_m_s: .nan",
            Overrides {
                tool_speed_m_s: Some(f64::NAN),
                ..Default::default()
            },
        ),
        (
            "critical_percent: 10",
            "critical_percent: 99.5",
            Overrides {
                critical_percent: Some(99.5),
                ..Default::default()
            },
        ),
        (
            "stop_distance_m: 0.03",
            "stop_distance_m: 0",
            Overrides {
                stop_distance_m: Some(0.0),
                ..Default::default()
            },
        ),
        (
            "segment_m: 0.001",
            "segment_m: 0.00009",
            Overrides {
                segment_m: Some(0.9e-4),
                ..Default::default()
            },
        ),
    ];
    for (from, to, o) in cases {
        let in_file = Scenario::from_source(&text.replace(from, to), path, dir)
            .err()
            .unwrap_or_else(|| panic!("{to} must be refused"));
        let as_override = with(o)
            .err()
            .unwrap_or_else(|| panic!("{o:?} must be refused"));
        assert!(!in_file.is_about_an_override(), "{in_file}");
        assert!(as_override.is_about_an_override(), "{as_override}");
        assert_eq!(as_override.field, format!("{} (override)", in_file.field));
        assert_eq!(as_override.reason, in_file.reason);
    }
    // A bad value elsewhere is the scenario's, even with overrides given.
    let bad = text.replace("static_percent: 25", "static_percent: 120");
    let e = Scenario::from_source_with(
        &bad,
        path,
        dir,
        &Overrides {
            tool_speed_m_s: Some(0.1),
            ..Default::default()
        },
    )
    .err()
    .unwrap();
    assert_eq!(e.field, "limits.static_percent");
    assert!(!e.is_about_an_override());
}

#[test]
fn a_replan_from_the_trajectory_is_the_replan_from_its_file() {
    use planner::replan::{Base, Changes, From};
    let traj = short_wall().solve().unwrap();
    let t = traj.span().unwrap().1 * 0.4;
    let changes = Changes {
        normal_force_n: Some(100.0),
        ..Default::default()
    };
    let from_memory = traj.replan_base().unwrap().replan(From::At(t), &changes);
    let from_files = Base::new(traj.plan())
        .unwrap()
        .replan(From::At(t), &changes);
    let (mut a, b) = (
        from_memory.unwrap().into_plan(),
        from_files.unwrap().into_plan(),
    );
    assert!(a.samples.len() > 100);
    // Equal apart from the time each took.
    a.summary.compute_time_s = b.summary.compute_time_s;
    assert!(json(&a) == json(&b), "the replans differ");
}
