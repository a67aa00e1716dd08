//! The physics of tipping: where the Zero Moment Point of the whole unit lies while the arm
//! accelerates and the surface pushes back on the tool, how far it is from the support
//! polygon's edges, and the same condition as linear rows in (s̈, ṡ²) for time scaling.
//!
//! Equations (spec §4, derived from Newton–Euler of all bodies; g = 9.81 m/s²):
//! ```text
//! N     = Σ mᵢ(z̈ᵢ + g) − f_z
//! x_zmp = [Σ mᵢ((z̈ᵢ+g)xᵢ − ẍᵢzᵢ) − Σ L̇ᵢy + (p_z f_x − p_x f_z) + τ_y] / N
//! y_zmp = [Σ mᵢ((z̈ᵢ+g)yᵢ − ÿᵢzᵢ) + Σ L̇ᵢx + (p_z f_y − p_y f_z) − τ_x] / N
//! ```
//! where (f, τ) is the wrench the surface exerts on the tool at the contact point p.

mod base_accel;
pub mod maps;
pub mod polygon;
pub mod rows;
mod surface;
mod wrench;
mod zmp;

pub use base_accel::{evaluate_with_base_accel, ArmMotion};
pub use polygon::{Margins, PolygonError, SupportPolygon};
pub use rows::{guarded_line, LinearRow, RowCapacity, SupportCondition, TorqueTerms, ZmpRows};
pub use surface::{Surface, SurfaceKind};
pub use wrench::{ProcessParams, Wrench};
pub use zmp::{
    evaluate, evaluate_at_current_pose, static_terms, wrench_terms, zmp_terms, ZmpResult, ZmpTerms,
};

/// Standard gravity (m/s²), shared with the joint torques of [`kinematics::joint_torques`].
pub use kinematics::GRAVITY;
