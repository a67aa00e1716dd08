//! What each fuzz target does with one input, shared by the targets in fuzz_targets/ and by
//! the regression test that replays fuzz/regressions/ in the normal test suite
//! (bins/planner-cli/tests/fuzz_regressions.rs). `root` is the repository's root.
use std::path::Path;

/// Scenario YAML: parsing and validation never panic; a scenario that validates is planned
/// (with Δs of at least 5 mm, to keep each run short), and planning never panics either.
pub fn scenario_yaml(root: &Path, data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Anchored in examples/ so that the bundled `robot: ../robots/v1.yaml` resolves.
    if let Ok(mut sc) = planner::Scenario::from_str(text, &root.join("examples/fuzz.yaml")) {
        sc.problem.limits.segment_m = sc.problem.limits.segment_m.max(0.005);
        let _ = sc.solve().map(planner::Trajectory::into_plan);
    }
}

/// URDF loading: any text gives a robot or a ModelError, never a panic; a robot that loads
/// gets its collision model and forward kinematics at its joint limits.
pub fn urdf(_root: &Path, data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(robot) = kinematics::Robot::from_urdf_str(text, "fuzz.urdf", "tool") else {
        return;
    };
    let _ = kinematics::CollisionModel::new(&robot, &[], None);
    let mut ws = kinematics::KinState::new(&robot);
    for q in [robot.lower, robot.upper] {
        kinematics::forward_kinematics(&robot, &mut ws, &q);
    }
}

/// The plan service's request decoder: any bytes a peer writes into the request's shared
/// memory are checked (version, lengths, flags, UTF-8, scenario, overrides) into a scenario
/// or an error status, never a panic. Planning itself is fuzzed by `scenario_yaml`.
pub fn ipc_request(root: &Path, data: &[u8]) {
    use plan_service::request::{request_scenario, scenario_text};
    let req = plan_service::wire::PlanRequest::from_wire_bytes(data);
    if let Ok(text) = scenario_text(&req) {
        let _ = request_scenario(&req, text, root);
    }
}

/// The plan reader `verify` uses: any text is read into a plan or refused, and a plan that
/// reads is verified; neither panics.
pub fn plan_json(_root: &Path, data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(plan) = planner::Plan::from_json(text) {
        let _ = verify::verify(&plan);
    }
}
