//! The base-acceleration term against hand-solved cases: a rigid translation with
//! acceleration a shifts the ZMP of a unit at rest by −h·a/g (h the CoM height).
mod common;

use approx::assert_relative_eq;
use common::{hand, rect};
use kinematics::{forward_kinematics, joint_vector, total_com, JointVector, KinState, Robot};
use nalgebra::{Vector2, Vector3};
use zmp::{evaluate_with_base_accel, ArmMotion, Wrench, GRAVITY};

/// One point mass of 10 kg at (0.1, 0.05, 0.8) on the base; the arm link is massless.
const POINT_MASS: &str = r#"<robot name="point">
  <link name="base_link"><inertial><origin xyz="0.1 0.05 0.8"/><mass value="10"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="l1"/>
  <link name="tool"/>
  <joint name="yaw" type="revolute"><origin xyz="0 0 0.2"/><parent link="base_link"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1.5"/></joint>
  <joint name="tool_joint" type="fixed"><origin xyz="0.4 0 0"/><parent link="l1"/><child link="tool"/></joint>
</robot>"#;

/// ZMP of `r` at rest in `q` with the base accelerating at `a`.
fn at_rest(r: &Robot, ws: &mut KinState, q: &JointVector, a: Vector3<f64>) -> zmp::ZmpResult {
    evaluate_with_base_accel(
        r,
        ws,
        &ArmMotion::at_rest(*q),
        &Wrench::zero(Vector3::zeros()),
        &rect(),
        &a,
    )
}

#[test]
fn point_mass_zmp_shifts_by_minus_h_a_over_g() {
    let r = Robot::from_urdf_str(POINT_MASS, "point.urdf", "tool").unwrap();
    let mut ws = KinState::new(&r);
    let a = Vector3::new(0.7, -1.3, 0.0);
    let res = at_rest(&r, &mut ws, &JointVector::zeros(), a);
    // Hand-solved: moments about the ZMP of m·g down and −m·a at height h = 0.8 m.
    let (h, g) = (0.8, 9.81);
    let expected = Vector2::new(0.1 - h * 0.7 / g, 0.05 + h * 1.3 / g);
    assert_relative_eq!(res.zmp.unwrap(), expected, epsilon = 1e-12);
    assert_relative_eq!(res.terms.n, 10.0 * g, epsilon = 1e-9);
}

#[test]
fn many_bodies_at_rest_shift_by_their_total_com_height() {
    let r = hand();
    let mut ws = KinState::new(&r);
    let q = joint_vector(&[0.4, 0.7, -0.3]);
    let a = Vector3::new(-0.9, 0.4, 0.0);
    let res = at_rest(&r, &mut ws, &q, a);
    forward_kinematics(&r, &mut ws, &q);
    let c = total_com(&r, &ws);
    let expected = Vector2::new(c.x - c.z * a.x / GRAVITY, c.y - c.z * a.y / GRAVITY);
    assert_relative_eq!(res.zmp.unwrap(), expected, epsilon = 1e-12);
}

#[test]
fn vertical_base_accel_is_heavier_gravity() {
    let r = hand();
    let mut ws = KinState::new(&r);
    let q = joint_vector(&[0.2, -0.5, 0.6]);
    let res = at_rest(&r, &mut ws, &q, Vector3::new(0.0, 0.0, 2.0));
    forward_kinematics(&r, &mut ws, &q);
    let c = total_com(&r, &ws);
    assert_relative_eq!(res.zmp.unwrap(), Vector2::new(c.x, c.y), epsilon = 1e-12);
    assert_relative_eq!(
        res.terms.n,
        r.total_mass() * (GRAVITY + 2.0),
        epsilon = 1e-9
    );
}
