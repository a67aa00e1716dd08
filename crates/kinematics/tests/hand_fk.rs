//! Forward kinematics of hand-solved poses.
mod common;
use approx::assert_relative_eq;
use common::{hand_robot, q};
use kinematics::{forward_kinematics, motion, total_com, KinState};
use nalgebra::Vector3;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_6};

#[test]
fn hand_chain_tool_position() {
    let r = hand_robot();
    assert_eq!(r.dof(), 3);
    assert_eq!(
        r.joint_names().collect::<Vec<_>>(),
        ["slider", "yaw", "pitch"]
    );
    let mut ws = KinState::new(&r);
    forward_kinematics(&r, &mut ws, &q(&[0.3, FRAC_PI_2, FRAC_PI_6]));
    // pitch joint at (0.1, 0.5, 0.5); tool 0.4 m along the pitched link, towards +y, down 30°.
    let tool = ws.tool_pose(&r).translation.vector;
    assert_relative_eq!(
        tool,
        Vector3::new(0.1, 0.5 + 0.4 * FRAC_PI_6.cos(), 0.5 - 0.2),
        epsilon = 1e-12
    );
    // Tool x axis points along the link: (0, cos30, −sin30).
    let x = ws.tool_pose(&r).rotation * Vector3::x();
    assert_relative_eq!(x, Vector3::new(0.0, FRAC_PI_6.cos(), -0.5), epsilon = 1e-12);
    // l2's CoM: 0.25 m along +y from the yaw axis at height 0.5.
    assert_relative_eq!(ws.com[2], Vector3::new(0.1, 0.25, 0.5), epsilon = 1e-12);
    // Total CoM by hand.
    let c3 = Vector3::new(0.1, 0.5 + 0.2 * FRAC_PI_6.cos(), 0.5 - 0.1);
    let expected = (Vector3::new(0.0, 0.0, 0.2) * 50.0
        + Vector3::new(0.1, 0.0, 0.4) * 2.0
        + Vector3::new(0.1, 0.25, 0.5) * 3.0
        + c3 * 1.0)
        / 56.0;
    assert_relative_eq!(total_com(&r, &ws), expected, epsilon = 1e-12);
}

#[test]
fn hand_chain_spinning_yaw_has_centripetal_acceleration() {
    // Yaw turning at ω with the arm straight: l3's CoM at radius 0.7 accelerates −ω²·r
    // towards the axis, and the slider's acceleration adds straight up.
    let r = hand_robot();
    let mut ws = KinState::new(&r);
    let w = 1.3;
    motion(
        &r,
        &mut ws,
        &q(&[0.3, 0.0, 0.0]),
        &q(&[0.0, w, 0.0]),
        &q(&[2.0, 0.0, 0.0]),
    );
    assert_relative_eq!(
        ws.com_acc[3],
        Vector3::new(-w * w * 0.7, 0.0, 2.0),
        epsilon = 1e-12
    );
    assert_relative_eq!(
        ws.com_vel[3],
        Vector3::new(0.0, w * 0.7, 0.0),
        epsilon = 1e-12
    );
    assert_relative_eq!(ws.omega[3], Vector3::new(0.0, 0.0, w), epsilon = 1e-12);
}
