//! The zmpath planner: scenario → coverage path → joint path → time scaling → plan.
//!
//! ```text
//! scenario YAML → Scenario → coverage path (legs) → joint path q(s) → rows per point
//!   → time scaling (optimal: TOPP-RA over exact ZMP rows + e-stop caps; appendix-a:
//!     thesis Algorithm 2) → Trajectory (samples + the shared robot) → Plan → JSON / CSV
//! ```

#![warn(unnameable_types)]

pub(crate) mod appendix_a;
pub mod arm_move;
pub mod assemble;
pub(crate) mod band;
pub(crate) mod branches;
pub(crate) mod chains;
pub(crate) mod clearance;
pub(crate) mod error;
pub(crate) mod estop;
pub(crate) mod footprint;
pub mod joint_path;
pub mod leg_constraints;
pub(crate) mod leg_work;
pub mod lp2;
pub(crate) mod model;
pub mod parallel;
pub mod path;
pub mod path_layout;
pub mod pipeline;
pub(crate) mod planner;
pub mod point_rows;
pub mod polygon;
pub mod probe;
pub mod probing;
pub(crate) mod problem;
pub mod region;
pub mod replan;
pub mod resample;
pub mod retry;
pub mod row_source;
pub mod scenario;
pub(crate) mod settings;
pub mod timing;
pub mod toppra;
pub(crate) mod trajectory;

// The plan format lives in its own crate (so `verify` can read plans without the planner);
// its modules are re-exported under their old paths.
pub use model::{ActuatorLimits, Model, ModelError};
pub use plan::{Plan, Sample};
pub use plan_format::{interp, plan, JointValues};
pub use planner::{solve, solve_cancellable, PlanError};
pub use problem::{Problem, Region, Site, Tool};
pub use scenario::{Overrides, Scenario, ScenarioError, ScenarioSpec};
pub use settings::{MapSettings, Mode, Stroke};
pub use trajectory::{Trajectory, Workspace};
