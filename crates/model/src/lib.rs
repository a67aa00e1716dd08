//! What the robot is, and how a state on a plan is evaluated: the layer below both the
//! planner and `verify`.
//!
//! - [`Model`]: the robot (with the plan's locked joints), its support polygon and, when its
//!   sidecar loads, its collision geometry. Loaded once, from a plan's files or handed over
//!   by the planner, and shared (the model/data split: the model is immutable, each
//!   evaluation owns its scratch space).
//! - [`Ctx`]: the state evaluator of one plan: the model's parts and a kinematic workspace;
//!   the direct ZMP evaluation ([`Ctx::evaluate`]) and the joint torques of a state.
//! - The category-1 emergency stop from a state on a plan: [`stop_worst`] along the plan's
//!   samples, [`stop_query`] from any (s, ṡ).
//!
//! The planner resamples plans and answers stop queries with these; `verify` checks plans
//! with the same evaluation, so a resampled plan reports exactly what verify recomputes.

#![warn(missing_docs)]

mod ctx;
mod error;
mod robot_model;
mod stop;
mod stop_query;

pub use ctx::{load, vec3, wrench_at, Ctx};
pub use error::ModelError;
pub use robot_model::Model;
pub use stop::{stop_distance, stop_worst, Stop, StopHook, StopWorst, STOP_POINTS};
pub use stop_query::{state_on_leg, stop_query, OnLeg, StopFrom};
