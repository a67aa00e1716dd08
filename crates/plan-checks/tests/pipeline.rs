//! The overlapped track-and-build pass gives exactly what tracking then building gives, and
//! reports the same first collision; a set cancel flag stops planning.
use std::sync::atomic::AtomicBool;

mod common;
use common::scenario;
use kinematics::KinState;
use nalgebra::Vector2;
use planner::joint_path::LegsToTrack;
use planner::joint_path::{track, JointPathError};
use planner::path::{Leg, LegKind};
use planner::pipeline::track_and_build_on;

#[test]
fn overlapped_pass_equals_track_then_build() {
    let sc = scenario("stress.yaml", &[]);
    let mut ws = KinState::new(&sc.model.robot);
    // The transfer to SE2 keeps its clearance only retracted further or through a via
    // posture: the coverage path as the planner lays it out.
    let probed = planner::probing::probe_region(&sc.model, &sc.problem);
    let (cov, _, _) = planner::retry::track_and_time(
        &sc.model,
        &sc.problem,
        &mut ws,
        &probed,
        &AtomicBool::new(false),
    )
    .unwrap();
    let lambda = sc.problem.limits.critical_percent;
    let serial = track(
        &sc.model,
        &sc.problem,
        &mut ws,
        &cov.legs,
        &cov.start_q,
        &cov.reference_q,
        sc.problem.limits.segment_m,
    )
    .unwrap();
    let serial_rows =
        planner::point_rows::build(&sc.model, &sc.problem, &serial, &cov.legs, lambda);
    assert!(cov.legs.len() > 4, "several legs exercise the queue");
    // One thread (each leg's rows as soon as it is tracked), two and three (whatever this
    // machine has: the queue and its workers run).
    for threads in [1, 2, 3] {
        let to_track = LegsToTrack {
            legs: &cov.legs,
            start_q: &cov.start_q,
            reference: &cov.reference_q,
            ds_max: sc.problem.limits.segment_m,
        };
        let t = track_and_build_on(
            &sc.model,
            &sc.problem,
            &mut ws,
            to_track,
            lambda,
            threads,
            &AtomicBool::new(false),
        )
        .unwrap();
        let (jp, rows) = (&t.path, &t.rows);
        assert_eq!(jp.points.len(), serial.points.len());
        assert_eq!(rows.len(), serial_rows.len());
        for (i, (a, b)) in rows.iter().zip(serial_rows.iter()).enumerate() {
            assert_eq!(jp.points[i].q, serial.points[i].q, "q at {i}");
            assert_eq!(a.zmp.as_slice(), b.zmp.as_slice(), "rows at {i}");
            assert_eq!(a.zmp.torque, b.zmp.torque, "torque terms at {i}");
            assert_eq!(a.actuator_slack.to_bits(), b.actuator_slack.to_bits());
            assert_eq!(a.speed_cap.to_bits(), b.speed_cap.to_bits(), "cap at {i}");
            assert_eq!(a.tool_dir, b.tool_dir, "tool direction at {i}");
        }
    }
}

#[test]
fn overlapped_pass_reports_the_first_collision_like_track() {
    // An air stroke along the wall normal that pushes the tool into the wall: the tool may
    // touch the surface it grinds, the wrist behind it may not.
    let sc = scenario("wall.yaml", &[]);
    let mut ws = KinState::new(&sc.model.robot);
    let n = sc.problem.site.surface.normal.into_inner();
    let at = sc.problem.site.surface.point(&Vector2::new(-0.43, 1.5));
    let start = at + n * 0.1;
    let reference = planner::probe::reference_posture(
        &sc.model,
        &sc.problem,
        &mut ws,
        &Vector2::new(-0.43, 1.5),
    )
    .unwrap();
    let start_q =
        planner::probe::air_posture(&sc.model, &sc.problem, &mut ws, &start, &reference).unwrap();
    let legs = [
        // A harmless first leg, so the colliding one is not the first handed to a worker.
        Leg {
            start,
            end: start + sc.problem.site.surface.y_axis * 0.05,
            kind: LegKind::Air,
            sub_path: 0,
            joint_target: None,
            pass: None,
            reference: None,
            pieces: Vec::new(),
        },
        Leg {
            start: start + sc.problem.site.surface.y_axis * 0.05,
            end: at + sc.problem.site.surface.y_axis * 0.05 - n * 0.3,
            kind: LegKind::Air,
            sub_path: 0,
            joint_target: None,
            pass: None,
            reference: None,
            pieces: Vec::new(),
        },
    ];
    let serial = track(
        &sc.model,
        &sc.problem,
        &mut ws,
        &legs,
        &start_q,
        &reference,
        0.001,
    );
    let never = AtomicBool::new(false);
    let to_track = LegsToTrack {
        legs: &legs,
        start_q: &start_q,
        reference: &reference,
        ds_max: sc.problem.limits.segment_m,
    };
    let overlapped = track_and_build_on(&sc.model, &sc.problem, &mut ws, to_track, 10.0, 2, &never);
    let at_m = |r: Result<_, JointPathError>| match r {
        Err(JointPathError::Collision { at_m, what, .. }) => (at_m, what),
        Err(e) => panic!("expected a collision, got: {e}"),
        Ok(_) => panic!("expected a collision, got a path"),
    };
    let (a, what_a) = at_m(serial.map(|_| ()));
    let (b, what_b) = at_m(overlapped.map(|_| ()).map_err(|(_, e)| e));
    assert_eq!(a, b, "same first colliding sample");
    assert_eq!(what_a, what_b);
    assert!(
        a > 0.05 + 0.1,
        "collides only once the tool is inside the wall: {a} m"
    );
}

#[test]
fn a_set_cancel_flag_stops_planning_and_a_clear_one_changes_nothing() {
    let sc = scenario("ground.yaml", &[]);
    let cancelled = planner::solve_cancellable(&sc.model, &sc.problem, &AtomicBool::new(true))
        .map(planner::Trajectory::into_plan);
    assert!(
        matches!(cancelled, Err(planner::PlanError::Cancelled)),
        "{:?}",
        cancelled.map(|p| p.samples.len())
    );
    let a = planner::solve_cancellable(&sc.model, &sc.problem, &AtomicBool::new(false))
        .map(planner::Trajectory::into_plan)
        .unwrap();
    let b = sc.solve().map(planner::Trajectory::into_plan).unwrap();
    assert_eq!(a.samples.len(), b.samples.len());
    assert!(a
        .samples
        .iter()
        .zip(&b.samples)
        .all(|(x, y)| x.t == y.t && x.q == y.q));
}
