//! The zmpath planner: scenario → coverage path → joint path → time scaling → plan.

pub mod scenario;

pub use scenario::{Limits, Mode, Scenario, ScenarioError, Split, Stroke};
