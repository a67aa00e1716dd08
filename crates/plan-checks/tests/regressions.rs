//! Scenarios that once produced a plan `verify` rejected, planned and verified again.

use std::path::Path;

fn plan_and_verify(fixture: &str) -> (planner::Scenario, planner::Plan, verify::VerifyReport) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(fixture);
    let sc = planner::Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let plan = sc
        .solve()
        .map(planner::Trajectory::into_plan)
        .unwrap_or_else(|e| panic!("{fixture}: {e}"));
    let rep = verify::verify(&plan).unwrap_or_else(|e| panic!("{fixture}: {e}"));
    (sc, plan, rep)
}

/// Quintic interpolation of second-order q′ differences made q″ swing between samples where
/// the path curves fast; the ZMP dipped 0.1 points below the line there (0.3 below the
/// planned guard band), at a fifth and four fifths of the segments, not at their midpoints.
#[test]
fn fast_curving_v2_ceiling_step_stays_inside_the_line_between_samples() {
    let (_, _, rep) = plan_and_verify("v2_ceiling_fast_curvature.yaml");
    assert!(rep.ok(), "violations: {:?}", rep.violations);
    let between = rep
        .worst_between_s_long
        .unwrap()
        .min(rep.worst_between_s_lat.unwrap());
    // Between samples the margins stay within the guard band of the samples' worst.
    assert!(
        between >= rep.worst_s_long.min(rep.worst_s_lat) - 0.05,
        "worst between samples {between} %, at samples {} %",
        rep.worst_s_long.min(rep.worst_s_lat)
    );
}

/// Near a singularity V2 whips through a posture change within a few millimetres; at
/// Δs = 1 mm the samples did not resolve it and the stops' margins reported at them were 2–3
/// points more optimistic than verify's finer stop (verify: `reported-stop-margin`). The leg
/// is now sampled finer there, and only there.
#[test]
fn singular_whip_on_v2_wall_is_sampled_finely_enough_to_verify() {
    let (sc, plan, rep) = plan_and_verify("v2_wall_singular_whip.yaml");
    assert!(rep.ok(), "violations: {:?}", rep.violations);
    let spacing: Vec<f64> = plan
        .legs
        .iter()
        .map(|l| plan.samples[l.first_sample + 1].s - plan.samples[l.first_sample].s)
        .collect();
    let refined = spacing
        .iter()
        .filter(|&&d| d < 0.9 * sc.problem.limits.segment_m)
        .count();
    assert_eq!(
        refined, 1,
        "only the whipping stroke is refined: {spacing:?}"
    );
}
