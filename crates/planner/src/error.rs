//! Why no plan was produced: the planner's one error type, below every stage that returns it.

use crate::joint_path::JointPathError;
use crate::path::PathError;
use crate::toppra::Infeasible;

/// Why no plan was produced. Ruckig-style: an explicit reason, never a plan that violates.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// No coverage path could be laid out over the region.
    #[error(transparent)]
    Path(#[from] PathError),
    /// The coverage path could not be tracked by the arm.
    #[error(transparent)]
    JointPath(#[from] JointPathError),
    /// The time scaling found no motion along one leg that keeps every limit.
    #[error("leg {leg} ({kind:?}, starting at {start:?}): {source}")]
    Infeasible {
        /// The leg's index in the plan.
        leg: usize,
        /// What the leg does (stroke, transfer, …).
        kind: crate::path::LegKind,
        /// The leg's first tool position (m, world frame).
        start: [f64; 3],
        /// Where and why the solver gave up.
        source: Infeasible,
    },
    /// A pose of the path is statically below the scenario's static limit.
    #[error("the arm's pose at {at_m:.3} m along the path has static margin {margin:.1} % below the static limit {limit} %")]
    StaticLimit {
        /// Where along the path (arc length, m).
        at_m: f64,
        /// The pose's static ZMP margin (%).
        margin: f64,
        /// The static limit it falls below (%).
        limit: f64,
    },
    /// The time scaling produced a NaN or infinite value (a bug, not a property of the task).
    #[error("internal error: the time scaling produced a non-finite {what} at sample {sample}; no plan is returned")]
    NonFinite {
        /// Which quantity of the sample.
        what: &'static str,
        /// The sample's index.
        sample: usize,
    },
    /// The caller's cancel flag was set.
    #[error("planning was cancelled")]
    Cancelled,
    /// The assembled plan does not fit its own robot (a bug): why.
    #[error("internal error: the plan does not fit the robot it was planned for: {0}")]
    Inconsistent(String),
    /// A point had more constraint rows than the row buffer holds.
    #[error(transparent)]
    Rows(#[from] zmp::RowCapacity),
    /// A force band was asked for in the appendix-a mode.
    #[error("process: a force band is planned in the optimal mode only (appendix-a plans for one force)")]
    BandNeedsOptimal,
}
