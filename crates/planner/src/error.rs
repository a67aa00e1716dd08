//! Why no plan was produced: the planner's one error type, below every stage that returns it.

use crate::joint_path::JointPathError;
use crate::path::PathError;
use crate::toppra::Infeasible;

/// Why no plan was produced. Ruckig-style: an explicit reason, never a plan that violates.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error(transparent)]
    Path(#[from] PathError),
    #[error(transparent)]
    JointPath(#[from] JointPathError),
    #[error("leg {leg} ({kind:?}, starting at {start:?}): {source}")]
    Infeasible {
        leg: usize,
        kind: crate::path::LegKind,
        start: [f64; 3],
        source: Infeasible,
    },
    #[error("the arm's pose at {at_m:.3} m along the path has static margin {margin:.1} % below the static limit {limit} %")]
    StaticLimit { at_m: f64, margin: f64, limit: f64 },
    #[error("internal error: the time scaling produced a non-finite {what} at sample {sample}; no plan is returned")]
    NonFinite { what: &'static str, sample: usize },
    #[error("planning was cancelled")]
    Cancelled,
    #[error("internal error: the plan does not fit the robot it was planned for: {0}")]
    Inconsistent(String),
    #[error(transparent)]
    Rows(#[from] zmp::RowCapacity),
    #[error("process: a force band is planned in the optimal mode only (appendix-a plans for one force)")]
    BandNeedsOptimal,
}
