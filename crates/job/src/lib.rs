//! A whole wall as one job: base placements chosen from the planner's own probes (reach,
//! collisions, static and dynamic stability), each placement's regions planned by the
//! planner, base moves between stops checked with the ZMP's base-acceleration term, and the
//! job's coverage, left-out areas and times. `docs/job-format.md` documents the output.

mod arm;
mod base;
pub mod coverage;
pub mod file;
pub mod geometry;
pub mod layout;
mod leftout;
pub mod reach;
pub mod removal;
pub mod report;
mod run;
pub mod scenario_gen;
mod shape;

pub use file::{Job, JobError};
pub use report::JobReport;
pub use run::{plan_job, JobOutcome};
