//! URDF loading: any text gives a robot or a ModelError, never a panic; a robot that loads
//! gets its collision model and forward kinematics at its joint limits.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(robot) = kinematics::Robot::from_urdf_str(text, "fuzz.urdf", "tool") else {
        return;
    };
    let _ = kinematics::CollisionModel::new(&robot, &[]);
    let mut ws = kinematics::KinState::new(&robot);
    for q in [robot.lower, robot.upper] {
        kinematics::forward_kinematics(&robot, &mut ws, &q);
    }
});
