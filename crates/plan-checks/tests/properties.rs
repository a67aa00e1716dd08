//! Property test: random but physical scenarios — both robots, wall / ceiling / ground, base
//! distance, slider height, region size and position, F_N, μ, V_tmax, λ_DC, d_stop, Δs — are
//! either refused with a typed error or planned into a plan that the independent `verify`
//! accepts, and never slower than an appendix-a plan that also passes; verify's removal raster
//! agrees with every plan's reported removal (the verify report holds it; the largest
//! disagreements are printed). Fixed seed, bounded case count; a failure prints the scenario
//! YAML to replay it.
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

#[derive(Debug, Clone)]
struct Case {
    v2: bool,
    surface: u8,
    distance: f64,
    slider: f64,
    u0: f64,
    v0: f64,
    width: f64,
    height: f64,
    force: f64,
    mu: f64,
    speed: f64,
    lambda: f64,
    stop: f64,
    ds: f64,
    horizontal: bool,
    split: u8,
}

fn case() -> impl Strategy<Value = Case> {
    (
        (any::<bool>(), 0u8..3, 1.0..1.4f64, 1.0..1.8f64),
        (-0.6..0.3f64, 0.0..1.0f64, 0.1..0.5f64, 0.1..0.5f64),
        (
            0.0..120.0f64,
            0.0..0.8f64,
            0.05..0.6f64,
            0.0..40.0f64,
            0.005..0.05f64,
            prop_oneof![Just(0.001), Just(0.002), Just(0.004)],
        ),
        (any::<bool>(), 0u8..3),
    )
        .prop_map(
            |(
                (v2, surface, distance, slider),
                (u0, v0, width, height),
                (force, mu, speed, lambda, stop, ds),
                (horizontal, split),
            )| Case {
                v2,
                surface,
                distance,
                slider,
                u0,
                v0,
                width,
                height,
                force,
                mu,
                speed,
                lambda,
                stop,
                ds,
                horizontal,
                split,
            },
        )
}

fn yaml(c: &Case) -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let robot = root.join(if c.v2 { "v2.yaml" } else { "v1.yaml" });
    let slider = if c.v2 {
        String::new()
    } else {
        format!("  slider_m: {:.3}\n", c.slider)
    };
    // Regions where each surface is within reach: wall heights 0.9–2.3 m, ceiling and floor in front.
    let (surface, u, v) = match c.surface {
        0 => ("  kind: wall\n".to_string(), c.u0, 0.9 + c.v0 * 1.0),
        1 => (
            "  kind: ceiling\n  height_m: 2.6\n".to_string(),
            -1.2 + c.u0 * 0.5,
            -0.5 + c.v0 * 0.6,
        ),
        _ => (
            "  kind: ground\n".to_string(),
            0.55 + (c.u0 + 0.6) * 0.4,
            -0.5 + c.v0 * 0.6,
        ),
    };
    format!(
        "robot: {}\nplacement:\n  distance_m: {:.3}\n{slider}surface:\n{surface}room:\n  ceiling_height_m: 3.0\nregion:\n  u_m: [{:.3}, {:.3}]\n  v_m: [{:.3}, {:.3}]\ntool:\n  overlap_m: 0.04\nprocess:\n  normal_force_n: {:.1}\n  friction_coefficient: {:.3}\n  torque_nm: 2.0\nlimits:\n  tool_speed_m_s: {:.3}\n  critical_percent: {:.2}\n  static_percent: 25\n  stop_distance_m: {:.3}\n  segment_m: {}\nstroke: {}\nsplit: {}\n",
        robot.display(),
        c.distance,
        u,
        u + c.width,
        v,
        v + c.height,
        c.force,
        c.mu,
        c.speed,
        c.lambda,
        c.stop,
        c.ds,
        if c.horizontal { "horizontal" } else { "vertical" },
        ["auto", "centre-out", "none"][c.split as usize]
    )
}

#[test]
fn every_plan_verifies_or_is_refused() {
    let cases: u32 = std::env::var("ZMPATH_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]));
    let (planned, refused) = (std::cell::Cell::new(0usize), std::cell::Cell::new(0usize));
    // The largest |ΔA| / tolerance over the areas, and the largest area off the plan's map.
    let (area_ratio, off_map) = (std::cell::Cell::new(0.0f64), std::cell::Cell::new(0.0f64));
    // By hand, ZMPATH_PROPTEST_INFLUENCE=preston runs the cases with Preston's influence.
    let influence = std::env::var("ZMPATH_PROPTEST_INFLUENCE")
        .ok()
        .filter(|v| !v.is_empty());
    let result = runner.run(&case(), |c| {
        let mut text = yaml(&c);
        if let Some(name) = &influence {
            text = text.replace("tool:\n", &format!("tool:\n  influence: {name}\n"));
        }
        let path = std::path::Path::new("property.yaml");
        let mut sc = match planner::Scenario::from_str(&text, path) {
            Ok(sc) => sc,
            Err(e) => {
                return Err(TestCaseError::fail(format!(
                    "the generator made an invalid scenario: {e}\n{text}"
                )))
            }
        };
        let plan = match sc.solve().map(planner::Trajectory::into_plan) {
            Ok(p) => p,
            Err(_) => {
                refused.set(refused.get() + 1);
                return Ok(()); // a typed refusal (PlanError) is an acceptable answer
            }
        };
        let rep = verify::verify(&plan).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert!(
            rep.ok(),
            "optimal plan violates {:?}\nscenario:\n{}",
            rep.violation_counts,
            text
        );
        let removal = rep.removal.as_ref().and_then(|r| r.map.map(|m| (r, m)));
        let Some((check, map)) = removal else {
            return Err(TestCaseError::fail(format!("removal not checked\n{text}")));
        };
        for a in &check.areas {
            area_ratio.set(area_ratio.get().max(a.difference_m2() / check.tolerance_m2));
        }
        let m = map.unexplained_m2;
        off_map.set(
            off_map
                .get()
                .max(m.cleared + m.under + m.untouched + m.over),
        );
        sc.problem.mode = planner::Mode::AppendixA;
        if let Ok(baseline) = sc.solve().map(planner::Trajectory::into_plan) {
            if verify::verify(&baseline).map(|r| r.ok()).unwrap_or(false) {
                prop_assert!(
                    plan.summary.duration_s <= baseline.summary.duration_s + 1e-9,
                    "a verified appendix-a plan is faster ({} s < {} s)\nscenario:\n{}",
                    baseline.summary.duration_s,
                    plan.summary.duration_s,
                    text
                );
            }
        }
        planned.set(planned.get() + 1);
        Ok(())
    });
    let (planned, refused) = (planned.get(), refused.get());
    println!("property cases: {planned} planned and verified, {refused} refused");
    println!(
        "removal: largest |ΔA| / tolerance {:.4}, largest area off the plan's map {:.6} m²",
        area_ratio.get(),
        off_map.get()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(planned > cases as usize / 4, "too few cases produced plans ({planned} of {cases}): the generator is not exercising the planner");
}
