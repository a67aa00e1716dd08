//! Regions the joint path cannot follow everywhere are planned in part, never refused whole:
//! a stroke that loses the arm is cut where it failed, a step that does is replaced by an air
//! move to the next pass. And how far the disc may run past each region edge.
mod common;
use common::{scenario, scenario_err};

/// Plans `edit` of the demo wall, verifies it, and returns (area left out, reasons).
fn plan_part(edit: &[(&str, &str)]) -> (f64, Vec<String>, usize) {
    let sc = scenario("wall.yaml", edit);
    let plan = sc
        .solve()
        .map(planner::Trajectory::into_plan)
        .unwrap_or_else(|e| panic!("{edit:?}: {e}"));
    let rep = verify::verify(&plan).unwrap();
    assert!(rep.violations.is_empty(), "{edit:?}: {:?}", rep.violations);
    let reasons = plan
        .uncovered
        .iter()
        .map(|u| format!("{} {:?}", u.reason, u.detail))
        .collect();
    (
        plan.summary.uncovered_area_m2,
        reasons,
        plan.sub_paths.len(),
    )
}

#[test]
fn sub_rectangles_refused_before_plan_with_the_rest_reported() {
    // Refused whole before this work: "leaves the range of joint 'j2' at 1.901 m" (a step
    // across the wrist's singular band) and "cannot follow the path at 1.136 m" (a stroke).
    let (lost, reasons, sub_paths) = plan_part(&[("v_m: [1.0, 2.13]", "v_m: [1.1, 1.7]")]);
    assert!(
        sub_paths >= 2,
        "the failed step became an air move: {sub_paths} sub-paths"
    );
    assert!(
        lost > 0.0 && lost < 0.2 * 1.38 * 0.6,
        "{lost} m² left out: {reasons:?}"
    );
    // The stroke the arm could not follow in the path's branch ("cannot follow the path at
    // 1.136 m") is ground whole from another branch, entered by an air move: only what the
    // round disc cannot reach is left out.
    let (lost, reasons, sub_paths) = plan_part(&[
        ("u_m: [-0.69, 0.69]", "u_m: [-0.5, 0.5]"),
        ("v_m: [1.0, 2.13]", "v_m: [1.1, 1.7]"),
    ]);
    assert!(
        sub_paths >= 2,
        "entered by an air move: {sub_paths} sub-paths"
    );
    assert!(
        reasons.iter().all(|r| r.contains("round disc")),
        "{lost} m² left out: {reasons:?}"
    );
    assert!(lost < 0.05 * 0.6, "{lost} m² left out: {reasons:?}");
}

#[test]
fn overrun_is_checked_and_auto_stops_at_physical_corners() {
    // One number, four numbers, or auto; each 0 to the disc radius.
    let sc = scenario(
        "wall.yaml",
        &[("v_m: [1.0, 2.13]", "v_m: [1.0, 2.13]\n  overrun_m: 0.05")],
    );
    assert_eq!(sc.problem.region.overrun_m, [0.05; 4]);
    let sc = scenario(
        "wall.yaml",
        &[(
            "v_m: [1.0, 2.13]",
            "v_m: [1.0, 2.13]\n  overrun_m: [0, 0.01, 0.02, 0.03]",
        )],
    );
    assert_eq!(sc.problem.region.overrun_m, [0.0, 0.01, 0.02, 0.03]);
    let e = scenario_err(
        "wall.yaml",
        &[("v_m: [1.0, 2.13]", "v_m: [1.0, 2.13]\n  overrun_m: 0.5")],
    );
    assert!(e.contains("region.overrun_m") && e.contains("0.5"), "{e}");
    let e = scenario_err(
        "wall.yaml",
        &[("v_m: [1.0, 2.13]", "v_m: [1.0, 2.13]\n  overrun_m: -0.01")],
    );
    assert!(e.contains("region.overrun_m"), "{e}");
    // auto: the disc radius past open edges; the floor 0.03 m below the region's bottom edge
    // and the 3 m ceiling 0.02 m above its top edge leave only that much.
    let r = scenario("wall.yaml", &[]).problem.tool.disc_diameter_m / 2.0;
    let sc = scenario(
        "wall.yaml",
        &[("v_m: [1.0, 2.13]", "v_m: [0.03, 2.98]\n  overrun_m: auto")],
    );
    let [left, right, bottom, top] = sc.problem.region.overrun_m;
    assert_eq!((left, right), (r, r));
    assert!(
        (bottom - 0.03).abs() < 1e-12 && (top - 0.02).abs() < 1e-12,
        "{:?}",
        sc.problem.region.overrun_m
    );
}

#[test]
fn low_and_overhanging_walls_plan_in_other_branches() {
    // Refused whole before partial coverage; cut-only (no other branch tried) they kept
    // 0.527 of 1.380 m² (down to 0.2 m) and 1.392 of 1.559 m² (30° overhang).
    let (lost, reasons, sub_paths) = plan_part(&[("v_m: [1.0, 2.13]", "v_m: [0.2, 1.2]")]);
    assert!(sub_paths >= 2, "{sub_paths} sub-paths");
    assert!(lost < 0.5 * 1.38, "{lost} m² left out: {reasons:?}");
    assert!(reasons.iter().all(|r| !r.is_empty()));
    let (lost, reasons, sub_paths) = plan_part(&[
        (
            "  kind: wall\n",
            "  kind: plane\n  point: [1.14, 0.0, 1.565]\n  normal: [-0.866025, 0.0, -0.5]\n  x_hint: [0.0, -1.0, 0.0]\n",
        ),
        ("v_m: [1.0, 2.13]", "v_m: [-0.565, 0.565]"),
    ]);
    assert!(sub_paths >= 2, "{sub_paths} sub-paths");
    assert!(lost < 0.1 * 1.559, "{lost} m² left out: {reasons:?}");
}
