//! The process wrench of grinding (thesis §4.5): what the surface exerts on the tool.

use nalgebra::Vector3;

use crate::surface::Surface;

/// Grinding parameters of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ProcessParams {
    /// Normal force F_N (N), ≥ 0.
    pub normal_force_n: f64,
    /// Coulomb friction coefficient μ, ≥ 0.
    pub friction_coefficient: f64,
    /// Magnitude of the reaction torque about the disc axis (N·m), ≥ 0.
    pub torque_nm: f64,
    /// +1: the disc turns counter-clockwise about the tool's +z (towards the surface), so
    /// the surface's reaction torque on the tool is −T·z_tool = +T·n. −1: the opposite.
    pub spindle_sign: f64,
}

/// Force `force` applied at `point` plus a pure moment `torque`, all in S.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Force (N).
    pub force: Vector3<f64>,
    /// Pure moment (N·m).
    pub torque: Vector3<f64>,
    /// Where the force acts (m).
    pub point: Vector3<f64>,
}

impl Wrench {
    /// The same wrench as the kinematics crate's inverse dynamics takes it.
    pub fn external(&self) -> kinematics::ExternalWrench {
        kinematics::ExternalWrench {
            force: self.force,
            point: self.point,
            moment: self.torque,
        }
    }

    /// No contact (positioning in the air).
    pub fn zero(point: Vector3<f64>) -> Self {
        Wrench {
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
            point,
        }
    }

    /// The wrench while grinding `surface` at `point` with the tool moving along
    /// `direction` (any vector; only its in-plane part matters, and only its direction:
    /// the wrench does not depend on speed). Friction is μ·F_N opposite the motion; with
    /// no in-plane motion there is no friction.
    pub fn grinding(
        surface: &Surface,
        params: &ProcessParams,
        direction: &Vector3<f64>,
        point: Vector3<f64>,
    ) -> Self {
        let n = surface.normal.into_inner();
        let tangential = direction - n * n.dot(direction);
        let norm = tangential.norm();
        let friction = if norm > 1e-12 {
            -tangential / norm * (params.friction_coefficient * params.normal_force_n)
        } else {
            Vector3::zeros()
        };
        Wrench {
            force: n * params.normal_force_n + friction,
            torque: n * (params.spindle_sign * params.torque_nm),
            point,
        }
    }
}
