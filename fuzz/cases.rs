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

/// The plan the replan-request target replans: the ground example on a 0.5 × 0.3 m region at
/// Δs = 4 mm (a few hundred samples, so that a replan takes well under a millisecond),
/// planned and prepared once per process.
fn kept_for_replans(root: &Path) -> &'static plan_service::server::KeptPlan {
    static KEPT: std::sync::OnceLock<plan_service::server::KeptPlan> = std::sync::OnceLock::new();
    KEPT.get_or_init(|| {
        let path = root.join("examples/ground.yaml");
        let text = std::fs::read_to_string(&path)
            .expect("examples/ground.yaml")
            .replace("v_m: [-0.4, 0.4]", "v_m: [-0.15, 0.15]")
            .replace("segment_m: 0.001", "segment_m: 0.004");
        let sc = planner::Scenario::from_str(&text, &path).expect("the edited ground scenario");
        let plan = sc.solve().expect("the edited ground plan").into_plan();
        plan_service::server::KeptPlan::new(plan, Some(sc)).expect("replannable")
    })
}

/// The plan service's replan requests: any bytes a peer writes into a replan request's
/// shared memory go through the server's checks and, if they pass, the worker's replan of a
/// kept plan and its reply (resampling included) — an answer with a status, never a panic,
/// and an Ok or UnsafeFromHere reply carries samples.
pub fn replan_request(root: &Path, data: &[u8]) {
    use plan_service::wire::Status;
    let (header, samples) = plan_service::server::answer_replan_bytes(kept_for_replans(root), data);
    let status = Status::from_code(header.status).expect("a status code");
    if matches!(status, Status::Ok | Status::UnsafeFromHere) {
        assert!(
            !samples.is_empty() && samples.len() as u64 == header.sample_count,
            "{status:?} with {} samples, sample_count {}",
            samples.len(),
            header.sample_count
        );
    } else {
        assert!(
            samples.is_empty() && header.message_len > 0,
            "{status:?} without a message"
        );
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
