//! Fixtures shared by the zmp crate's tests.
#![allow(dead_code)]
use kinematics::Robot;
use zmp::SupportPolygon;

/// The hand-solvable three-joint robot of `tests/fixtures/hand.urdf`.
pub fn hand() -> Robot {
    Robot::from_urdf_str(
        include_str!("../../../../tests/fixtures/hand.urdf"),
        "hand.urdf",
        "tool",
    )
    .unwrap()
}

/// A 0.7 × 0.55 m support rectangle centred on S.
pub fn rect() -> SupportPolygon {
    SupportPolygon::rectangle(0.7, 0.55).unwrap()
}
