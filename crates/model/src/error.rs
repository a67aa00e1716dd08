//! Why a plan's model or evaluator could not be made.

/// A plan's robot could not be loaded, or the plan does not fit it.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The robot description the plan names could not be read.
    #[error("cannot load the plan's robot: {0}")]
    Robot(String),
    /// The plan disagrees with its robot (joint names, vector lengths, legs, polygon).
    #[error("the plan is inconsistent with its robot: {0}")]
    Mismatch(String),
}
