//! Hand-solved ZMP cases.
mod common;

use approx::assert_relative_eq;
use common::{hand, rect};
use kinematics::{forward_kinematics, joint_vector, total_com, JointVector, KinState};
use nalgebra::{Vector2, Vector3};
use zmp::{evaluate, ProcessParams, SupportPolygon, Surface, Wrench, GRAVITY};

#[test]
fn static_zmp_is_the_com_ground_projection() {
    let r = hand();
    let mut ws = KinState::new(&r);
    let q = joint_vector(&[0.4, 0.7, -0.3]);
    let zero = JointVector::zeros();
    let res = evaluate(
        &r,
        &mut ws,
        &q,
        &zero,
        &zero,
        &Wrench::zero(Vector3::zeros()),
        &rect(),
    );
    forward_kinematics(&r, &mut ws, &q);
    let com = total_com(&r, &ws);
    assert_relative_eq!(
        res.zmp.unwrap(),
        Vector2::new(com.x, com.y),
        epsilon = 1e-12
    );
    assert_relative_eq!(res.terms.n, r.total_mass() * GRAVITY, epsilon = 1e-9);
    // Margins by eq. 4.3 with signed distances.
    assert_relative_eq!(
        res.margins.s_long,
        (0.35 - com.x.abs()) / 0.35 * 100.0,
        epsilon = 1e-9
    );
    assert_relative_eq!(
        res.margins.s_lat,
        (0.275 - com.y.abs()) / 0.275 * 100.0,
        epsilon = 1e-9
    );
}

#[test]
fn horizontal_tool_force_shifts_zmp_by_f_h_over_mg() {
    let r = hand();
    let mut ws = KinState::new(&r);
    let q = joint_vector(&[0.4, 0.2, 0.5]);
    let zero = JointVector::zeros();
    let p = Vector3::new(0.9, -0.2, 1.3);
    let base = evaluate(&r, &mut ws, &q, &zero, &zero, &Wrench::zero(p), &rect())
        .zmp
        .unwrap();
    let f = -80.0; // the wall pushes the tool back towards the robot
    let w = Wrench {
        force: Vector3::new(f, 0.0, 0.0),
        torque: Vector3::zeros(),
        point: p,
    };
    let pushed = evaluate(&r, &mut ws, &q, &zero, &zero, &w, &rect())
        .zmp
        .unwrap();
    let mg = r.total_mass() * GRAVITY;
    assert_relative_eq!(pushed.x - base.x, f * p.z / mg, epsilon = 1e-12);
    assert_relative_eq!(pushed.y, base.y, epsilon = 1e-12);
}

#[test]
fn ceiling_push_raises_the_normal_force_by_f_n() {
    let r = hand();
    let mut ws = KinState::new(&r);
    let q = joint_vector(&[0.8, 0.0, -0.5]);
    let zero = JointVector::zeros();
    let ceiling = Surface::ceiling(2.6, 0.0, 0.0);
    let params = ProcessParams {
        normal_force_n: 80.0,
        friction_coefficient: 0.3,
        torque_nm: 2.0,
        spindle_sign: 1.0,
    };
    let p = Vector3::new(0.6, 0.1, 2.6);
    let w = Wrench::grinding(&ceiling, &params, &Vector3::new(0.0, 1.0, 0.0), p);
    let free = evaluate(&r, &mut ws, &q, &zero, &zero, &Wrench::zero(p), &rect());
    let pushed = evaluate(&r, &mut ws, &q, &zero, &zero, &w, &rect());
    assert_relative_eq!(pushed.terms.n - free.terms.n, 80.0, epsilon = 1e-9);
    // Friction opposes the +y motion: 0.3 · 80 N along −y; torque about the normal (−z).
    assert_relative_eq!(w.force, Vector3::new(0.0, -24.0, -80.0), epsilon = 1e-12);
    assert_relative_eq!(w.torque, Vector3::new(0.0, 0.0, -2.0), epsilon = 1e-12);
}

#[test]
fn mirrored_poses_give_mirrored_lateral_margins() {
    let r = hand();
    let mut ws = KinState::new(&r);
    let w = Wrench::zero(Vector3::zeros());
    for (yaw, pitch) in [(0.3, 0.2), (1.1, -0.4), (2.0, 0.9)] {
        let qd = joint_vector(&[0.05, 0.4, -0.3]);
        let qdd = joint_vector(&[0.1, 1.5, 0.7]);
        let a = evaluate(
            &r,
            &mut ws,
            &joint_vector(&[0.5, yaw, pitch]),
            &qd,
            &qdd,
            &w,
            &rect(),
        );
        // Mirror about the x–z plane: yaw and its rates change sign, the rest does not.
        let qdm = joint_vector(&[0.05, -0.4, -0.3]);
        let qddm = joint_vector(&[0.1, -1.5, 0.7]);
        let b = evaluate(
            &r,
            &mut ws,
            &joint_vector(&[0.5, -yaw, pitch]),
            &qdm,
            &qddm,
            &w,
            &rect(),
        );
        let (za, zb) = (a.zmp.unwrap(), b.zmp.unwrap());
        assert_relative_eq!(za.x, zb.x, epsilon = 1e-12);
        assert_relative_eq!(za.y, -zb.y, epsilon = 1e-12);
        assert_relative_eq!(a.margins.s_lat, b.margins.s_lat, epsilon = 1e-9);
        assert!(
            za.y.abs() > 1e-3,
            "the test pose must be off-centre laterally"
        );
    }
}

#[test]
fn lift_off_is_reported_not_divided_by() {
    let r = hand();
    let mut ws = KinState::new(&r);
    let zero = JointVector::zeros();
    // Pull the tool up with more than the unit's weight.
    let w = Wrench {
        force: Vector3::new(0.0, 0.0, 1000.0),
        torque: Vector3::zeros(),
        point: Vector3::new(0.5, 0.0, 1.0),
    };
    let res = evaluate(
        &r,
        &mut ws,
        &joint_vector(&[0.5, 0.0, 0.0]),
        &zero,
        &zero,
        &w,
        &rect(),
    );
    assert!(res.terms.n < 0.0);
    assert!(res.zmp.is_none());
    assert_eq!(res.margins.s_long, f64::NEG_INFINITY);
}

#[test]
fn signed_margins_go_negative_outside() {
    let p = rect();
    let m = p.margins(&Vector2::new(0.42, -0.3));
    assert_relative_eq!(m.s_long, (0.35 - 0.42) / 0.35 * 100.0, epsilon = 1e-12);
    assert_relative_eq!(m.s_lat, (0.275 - 0.3) / 0.275 * 100.0, epsilon = 1e-12);
    assert!(m.s_long < 0.0 && m.s_lat < 0.0);
    assert_relative_eq!(
        p.signed_distance(&Vector2::new(0.3, 0.0)),
        0.05,
        epsilon = 1e-12
    );
    // The 25 % critical rectangle has corners at 75 % of the polygon's.
    let crit = p.critical_polygon(25.0);
    assert_relative_eq!(crit[0], Vector2::new(0.2625, -0.20625), epsilon = 1e-12);
    assert!(
        SupportPolygon::new(&[[1.0, 0.1], [2.0, 0.1], [1.5, 1.0]]).is_err(),
        "S outside must be refused"
    );
}
