//! The base's own acceleration: a rigid translation of the whole unit with acceleration `a`
//! (in S) adds −mᵢ·a to every body's inertial balance, exactly as if gravity were tilted to
//! g − a. Angular momentum rates are unchanged by a translation, so only the CoM sums move.

use kinematics::{JointVector, KinState, Robot};
use nalgebra::Vector3;

use crate::polygon::SupportPolygon;
use crate::wrench::Wrench;
use crate::zmp::{evaluate, ZmpResult, ZmpTerms};

/// The share of one point mass `m` at `c` in the ZMP sums when every CoM acceleration gains
/// `a` (the same terms as [`crate::zmp_terms`] with a → a + base, linear in the base part).
pub(crate) fn point_mass_base_terms(m: f64, c: &Vector3<f64>, a: &Vector3<f64>) -> ZmpTerms {
    ZmpTerms {
        n: m * a.z,
        num_x: m * (a.z * c.x - a.x * c.z),
        num_y: m * (a.z * c.y - a.y * c.z),
    }
}

/// The base-acceleration share of the ZMP sums over every body, for the CoMs in `ws`
/// (after forward kinematics).
pub(crate) fn base_accel_terms(robot: &Robot, ws: &KinState, a: &Vector3<f64>) -> ZmpTerms {
    let mut t = ZmpTerms::default();
    for (k, body) in robot.bodies.iter().enumerate() {
        let p = point_mass_base_terms(body.mass, &ws.com[k], a);
        t.n += p.n;
        t.num_x += p.num_x;
        t.num_y += p.num_y;
    }
    t
}

/// The arm's own motion relative to the base: joint positions, speeds, accelerations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmMotion {
    /// Joint positions.
    pub q: JointVector,
    /// Joint speeds.
    pub qd: JointVector,
    /// Joint accelerations.
    pub qdd: JointVector,
}

impl ArmMotion {
    /// The arm held still in pose `q`.
    pub fn at_rest(q: JointVector) -> ArmMotion {
        ArmMotion {
            q,
            qd: JointVector::zeros(),
            qdd: JointVector::zeros(),
        }
    }
}

/// [`evaluate`] with the base accelerating at `base_accel` (S, m/s²): the arm's own motion
/// relative to the base plus the rigid translation of the whole unit.
pub fn evaluate_with_base_accel(
    robot: &Robot,
    ws: &mut KinState,
    arm: &ArmMotion,
    wrench: &Wrench,
    polygon: &SupportPolygon,
    base_accel: &Vector3<f64>,
) -> ZmpResult {
    let arm = evaluate(robot, ws, &arm.q, &arm.qd, &arm.qdd, wrench, polygon);
    let b = base_accel_terms(robot, ws, base_accel);
    let terms = ZmpTerms {
        n: arm.terms.n + b.n,
        num_x: arm.terms.num_x + b.num_x,
        num_y: arm.terms.num_y + b.num_y,
    };
    ZmpResult::of(terms, polygon)
}
