//! The zmpath plan format: what `planner-cli plan` writes and `verify` reads. Plain data and
//! the time law between samples, nothing of how a plan is made.

pub mod band;
pub mod interp;
pub mod joint_values;
mod kinds;
pub mod plan;
pub mod removal;

pub use joint_values::JointValues;
pub use kinds::*;

/// Relative tolerance of a bound that a plan holds at the limit up to rounding (joint
/// torques and speeds): `verify` refuses beyond it, and the summary counts samples past it.
pub const REL_TOL: f64 = 1e-6;
