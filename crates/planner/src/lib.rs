//! The zmpath planner: scenario → coverage path → joint path → time scaling → plan.
//!
//! ```text
//! scenario YAML → Scenario → coverage path (legs) → joint path q(s) → rows per point
//!   → time scaling (optimal: TOPP-RA over exact ZMP rows + e-stop caps; appendix-a:
//!     thesis Algorithm 2) → Trajectory (samples + the shared robot) → Plan → JSON / CSV
//! ```

pub mod appendix_a;
pub mod arm_move;
pub mod assemble;
pub mod band;
pub mod branches;
pub mod chains;
pub mod clearance;
pub mod error;
pub mod estop;
pub mod footprint;
pub mod joint_path;
pub mod leg_constraints;
pub mod leg_work;
pub mod lp2;
pub mod model;
pub mod parallel;
pub mod path;
pub mod path_layout;
pub mod pipeline;
pub mod planner;
pub mod point_rows;
pub mod polygon;
pub mod probe;
pub mod probing;
pub mod problem;
pub mod region;
pub mod replan;
pub mod resample;
pub mod retry;
pub mod row_source;
pub mod scenario;
pub mod settings;
pub mod timing;
pub mod toppra;
pub mod trajectory;

// The plan format lives in its own crate (so `verify` can read plans without the planner);
// its modules are re-exported under their old paths.
pub use model::{Model, ModelError};
pub use plan::{Plan, Sample, Summary};
pub use plan_format::{interp, joint_values, plan, JointValues};
pub use planner::{solve, solve_cancellable, PlanError};
pub use problem::{Problem, Region, Site, Tool};
pub use scenario::{Overrides, Scenario, ScenarioError, ScenarioSpec};
pub use settings::{Limits, Mode, Split, Stroke};
pub use trajectory::{Trajectory, Workspace};
