//! The zmpath planner: scenario → coverage path → joint path → time scaling → plan.
//!
//! ```text
//! scenario YAML → Scenario → coverage path (legs) → joint path q(s) → rows per point
//!   → time scaling (optimal: TOPP-RA over exact ZMP rows + e-stop caps; appendix-a:
//!     thesis Algorithm 2) → Trajectory (samples + the shared robot) → Plan → JSON / CSV
//! ```

pub mod appendix_a;
pub mod arm_move;
pub mod band;
pub mod branches;
pub mod chains;
pub mod clearance;
pub mod constraints;
pub mod footprint;
pub mod joint_path;
pub mod lp2;
pub mod parallel;
pub mod path;
pub mod pipeline;
pub mod plan_figures;
pub mod plan_figures_dynamic;
pub mod plan_figures_stop;
pub mod planner;
pub mod polygon;
pub mod probe;
pub mod region;
pub mod replan;
pub mod resample;
pub mod row_source;
pub mod scenario;
pub mod toppra;
pub mod trajectory;

// The plan format lives in its own crate (so `verify` can read plans without the planner);
// its modules are re-exported under their old paths.
pub use plan::{Plan, Sample, Summary};
pub use plan_format::{interp, joint_values, plan, JointValues};
pub use planner::{plan, plan_cancellable, solve, solve_cancellable, PlanError};
pub use scenario::{Limits, Mode, Overrides, Scenario, ScenarioError, Split, Stroke};
pub use trajectory::{Trajectory, Workspace};

// The figure modules name the model's items `verify::…` (the names verify re-exports): they
// move to the CLI, which depends on verify. Until then the name points at the model crate,
// so the planner itself does not depend on verify.
extern crate model as verify;
