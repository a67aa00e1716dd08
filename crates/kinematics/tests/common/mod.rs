#![allow(dead_code)]
use kinematics::{joint_vector, JointVector, Robot, RobotDescription};
use rand::{Rng, SeedableRng};

pub fn robots_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

pub fn load(name: &str) -> RobotDescription {
    RobotDescription::load(&robots_dir().join(format!("{name}.yaml"))).expect("bundled robot loads")
}

pub fn rng(seed: u64) -> rand::rngs::StdRng {
    rand::rngs::StdRng::seed_from_u64(seed)
}

/// Uniform random configuration inside the limits (continuous joints in ±π).
pub fn random_q(robot: &Robot, rng: &mut impl Rng) -> JointVector {
    let mut q = JointVector::zeros();
    for i in 0..robot.dof() {
        let lo = robot.lower[i].max(-std::f64::consts::PI);
        let hi = robot.upper[i].min(std::f64::consts::PI);
        q[i] = rng.gen_range(lo..hi);
    }
    q
}

/// A small test chain whose FK is easy by hand: prismatic z, revolute z, revolute y.
pub const HAND_URDF: &str = include_str!("../../../../tests/fixtures/hand.urdf");

pub fn hand_robot() -> Robot {
    Robot::from_urdf_str(HAND_URDF, "hand.urdf", "tool").expect("hand URDF loads")
}

pub fn q(values: &[f64]) -> JointVector {
    joint_vector(values)
}
