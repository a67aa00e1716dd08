//! Forward kinematics of the bundled robots at poses solved by hand from their tables
//! (robots/README.md).
mod common;
use approx::assert_relative_eq;
use common::{load, q};
use kinematics::{forward_kinematics, KinState};
use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;

#[test]
fn v1_hand_poses() {
    let d = load("v1");
    let mut ws = KinState::new(&d.robot);
    // All angles zero, slider at h: frame 1 at (0.15, 0, h); shoulder offset d3 = 0.1 along x,
    // upper arm d4 = 0.6, forearm d5 = 0.6, wrist d6 = 0.13 along x and r6 = 0.13 along +y
    // (α6 = −π/2), then 0.25 m along z7 = +z: tool at (0.15 + 0.1 + 0.6 + 0.6 + 0.13, 0.13, h + 0.1 + 0.25).
    for h in [0.6, 1.0, 1.675] {
        forward_kinematics(&d.robot, &mut ws, &q(&[h, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
        let tool = ws.tool_pose(&d.robot);
        assert_relative_eq!(
            tool.translation.vector,
            Vector3::new(1.58, 0.13, h + 0.35),
            epsilon = 1e-12
        );
        assert_relative_eq!(tool.rotation * Vector3::z(), Vector3::z(), epsilon = 1e-12);
    }
    // q2 = π/2 turns the whole arm about the slider axis x = 0.15.
    forward_kinematics(
        &d.robot,
        &mut ws,
        &q(&[1.0, FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0]),
    );
    assert_relative_eq!(
        ws.tool_pose(&d.robot).translation.vector,
        Vector3::new(0.15 - 0.13, 1.43, 1.35),
        epsilon = 1e-9
    );
    // q3 = π/2 pitches the arm straight up (z3 = −y, so +q3 lifts x towards +z).
    forward_kinematics(
        &d.robot,
        &mut ws,
        &q(&[1.0, 0.0, FRAC_PI_2, 0.0, 0.0, 0.0, 0.0]),
    );
    let p = ws.tool_pose(&d.robot).translation.vector;
    // Shoulder at (0.25, 0, 1.1); arm and wrist offset 1.33 m up, r6 = 0.13 along +y, and
    // the tool's 0.25 m now points back along −x.
    assert_relative_eq!(
        p,
        Vector3::new(0.25 - 0.25, 0.13, 1.1 + 1.33),
        epsilon = 1e-9
    );
}

#[test]
fn v2_hand_pose() {
    let d = load("v2");
    let mut ws = KinState::new(&d.robot);
    // Zero pose: shoulder at (0.15, 0, 1.2), upper arm 0.75 along x, forearm 0.65 up, wrist
    // 0.1 up and 0.1 along x, tool 0.25 along x with its axis along +x.
    forward_kinematics(&d.robot, &mut ws, &q(&[0.0; 7]));
    let tool = ws.tool_pose(&d.robot);
    assert_relative_eq!(
        tool.translation.vector,
        Vector3::new(1.25, 0.0, 1.95),
        epsilon = 1e-12
    );
    assert_relative_eq!(tool.rotation * Vector3::z(), Vector3::x(), epsilon = 1e-9);
    // Yaw j1 = π/2 swings it to +y about the column axis.
    forward_kinematics(
        &d.robot,
        &mut ws,
        &q(&[FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
    );
    assert_relative_eq!(
        ws.tool_pose(&d.robot).translation.vector,
        Vector3::new(0.15, 1.1, 1.95),
        epsilon = 1e-9
    );
}
