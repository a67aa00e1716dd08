//! The zmpath planner: scenario → coverage path → joint path → time scaling → plan.
//!
//! ```text
//! scenario YAML → Scenario → coverage path (legs) → joint path q(s) → rows per point
//!   → time scaling (optimal: TOPP-RA over exact ZMP rows + e-stop caps; appendix-a:
//!     thesis Algorithm 2) → Trajectory (samples + the shared robot) → Plan → JSON / CSV
//! ```

// Every public item documented, and every type a public signature shows nameable.
#![warn(missing_docs, unnameable_types)]

mod appendix_a;
pub mod arm_move;
pub mod assemble;
mod band;
pub mod blend;
mod branches;
mod chains;
mod clearance;
mod corners;
mod error;
mod estop;
mod footprint;
pub mod joint_path;
pub mod leg_constraints;
mod leg_work;
pub mod lp2;
mod model;
pub mod parallel;
pub mod path;
pub mod path_layout;
pub mod pipeline;
mod planner;
pub mod point_rows;
pub mod polygon;
pub mod probe;
pub mod probing;
mod problem;
pub mod region;
pub mod removal;
pub mod replan;
pub mod resample;
pub mod retry;
pub mod row_source;
pub mod scenario;
mod settings;
pub mod timing;
pub mod toppra;
mod trajectory;

// The plan format lives in its own crate (so `verify` can read plans without the planner);
// its modules are re-exported under their old paths.
pub use model::{ActuatorLimits, Model, ModelError};
pub use plan::{Plan, Sample};
pub use plan_format::{interp, plan, JointValues};
pub use planner::{solve, solve_cancellable, PlanError};
pub use problem::{Problem, Region, Site, Tool};
pub use scenario::{Overrides, Scenario, ScenarioError, ScenarioSpec};
pub use settings::{ForceBand, Limits, MapSettings, Mode, RemovalTargets, Split, Stroke};
pub use trajectory::{Trajectory, Workspace};
