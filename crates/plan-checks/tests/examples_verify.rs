//! Every bundled example plans in both modes; the optimal plan passes the independent
//! verification and is not slower than any appendix-a plan that also passes.
mod common;
use common::scenario;
use planner::Mode;

#[test]
fn bundled_examples_verify() {
    for name in common::EXAMPLES {
        let mut sc = scenario(name, &[]);
        let optimal = sc
            .solve()
            .map(planner::Trajectory::into_plan)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let rep = verify::verify(&optimal).unwrap();
        assert!(
            rep.ok(),
            "{name}: optimal plan violates: {:?}",
            rep.violation_counts
        );
        assert!(
            rep.samples > 1000 && rep.interpolated_points > 2000 && rep.stop_points > 1000,
            "{name}: too little was checked"
        );
        assert!(
            rep.worst_s_long >= sc.problem.limits.critical_percent
                && rep.worst_stop_s_lat.unwrap() >= sc.problem.limits.critical_percent
        );
        sc.problem.mode = Mode::AppendixA;
        let baseline = sc
            .solve()
            .map(planner::Trajectory::into_plan)
            .unwrap_or_else(|e| panic!("{name} appendix-a: {e}"));
        let rep_a = verify::verify(&baseline).unwrap();
        if rep_a.ok() {
            assert!(
                optimal.summary.duration_s <= baseline.summary.duration_s + 1e-9,
                "{name}: a verified appendix-a plan is faster"
            );
        }
        // What the planner reports below the line, verify finds too.
        assert_eq!(
            baseline.summary.samples_below_critical > 0,
            rep_a
                .violation_counts
                .keys()
                .any(|k| k.starts_with("zmp") && !k.ends_with("between-samples")),
            "{name}"
        );
        // And what it reports over a torque limit (appendix-a knows no torques).
        assert_eq!(
            baseline.summary.samples_over_torque > 0,
            rep_a.violation_counts.contains_key("torque"),
            "{name}"
        );
    }
}

#[test]
fn verify_catches_a_tampered_plan() {
    let sc = scenario("ceiling.yaml", &[]);
    let mut plan = sc.solve().map(planner::Trajectory::into_plan).unwrap();
    // Twice the speed everywhere without changing the times: speeds, time law and ZMP break.
    for s in &mut plan.samples {
        s.sd *= 2.0;
        for v in &mut s.qd {
            *v *= 2.0;
        }
    }
    let rep = verify::verify(&plan).unwrap();
    assert!(!rep.ok());
    assert!(
        rep.violation_counts.contains_key("time-law")
            && rep.violation_counts.contains_key("tool-speed"),
        "{:?}",
        rep.violation_counts
    );
}

#[test]
fn unreachable_and_impossible_requests_are_refused() {
    let sc = scenario("wall.yaml", &[("u_m: [-0.69, 0.69]", "u_m: [4.0, 4.5]")]);
    let e = sc
        .solve()
        .map(planner::Trajectory::into_plan)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no part of the region"), "{e}");
    let sc = scenario(
        "wall.yaml",
        &[("critical_percent: 10 ", "critical_percent: 95 ")],
    );
    assert!(
        sc.solve().map(planner::Trajectory::into_plan).is_err(),
        "λ = 95 % must leave no motion"
    );
    // A region reaching out of the reachable circle is planned where it can be, the rest reported.
    let sc = scenario("wall.yaml", &[("u_m: [-0.69, 0.69]", "u_m: [-0.69, 0.95]")]);
    let plan = sc.solve().map(planner::Trajectory::into_plan).unwrap();
    assert!(
        plan.summary.uncovered_area_m2 > 0.01 && !plan.uncovered.is_empty(),
        "{:?}",
        plan.summary
    );
    assert!(verify::verify(&plan).unwrap().ok());
    // Reaching further, the path would graze a singularity: refused, never a bad plan.
    for u in ["1.1", "1.6"] {
        let sc = scenario(
            "wall.yaml",
            &[("u_m: [-0.69, 0.69]", &format!("u_m: [-0.69, {u}]"))],
        );
        match sc.solve().map(planner::Trajectory::into_plan) {
            Ok(plan) => assert!(
                verify::verify(&plan).unwrap().ok(),
                "u = {u}: a returned plan must verify"
            ),
            Err(e) => assert!(e.to_string().contains("singularity"), "u = {u}: {e}"),
        }
    }
}
