//! MCAP logs of zmpath plans, for Foxglove and for scripts.
//!
//! A [`PlanLog`] writes a sequence of plans into one MCAP file (zstd chunks of about 1 MiB).
//! It never overwrites a file, and it flushes after every plan, so a crash loses at most the
//! plan being written (`mcap recover` restores the rest of an unfinished file).
//!
//! Plans are laid end to end in log time (Foxglove plays back by log time): plan k's sample
//! at plan time t is logged at `offset_k + t`, with `offset_0 = 0` and
//! `offset_{k+1} = offset_k + duration_k + 1 s`. Log time equals publish time.
//!
//! | topic | encoding | one message per |
//! |---|---|---|
//! | `/zmpath/plan` | JSON, schema `zmpath.Plan` (JSON Schema) | plan |
//! | `/zmpath/samples` | JSON, schema `zmpath.Sample` (JSON Schema) | sample |
//! | `/zmpath/scene` | protobuf `foxglove.SceneUpdate` | plan (static geometry) |
//! | `/zmpath/robot` | protobuf `foxglove.SceneUpdate` | plan (collision shapes in the link frames) |
//! | `/robot_description` | JSON, schema `std_msgs/String` (JSON Schema) | plan (the URDF text) |
//! | `/zmpath/zmp` | protobuf `foxglove.SceneUpdate` | sample, at most every [`MARKER_PERIOD_S`] |
//! | `/tf` | protobuf `foxglove.FrameTransform` | link and sample, at most every [`MARKER_PERIOD_S`] |
//!
//! Modules: [`json`] (the JSON channels' schemas and messages), [`scene`] (the plan's
//! Foxglove scene and the ZMP marker), `robot` (the plan's robot, loaded once),
//! [`robot_scene`] (its collision shapes), `frames` (`/tf`), [`snapshot`] (reading the
//! state of a log at one instant back), `writer` ([`PlanLog`]), `job_log` ([`JobLog`]).

mod frames;
mod job_log;
pub mod json;
mod robot;
pub mod robot_scene;
pub mod scene;
pub mod snapshot;
mod writer;

pub use job_log::{JobLog, JobRemovalTotals, JobTotals};
pub use writer::PlanLog;

/// One message per plan: everything of the plan except its samples, plus the request.
pub(crate) const TOPIC_PLAN: &str = "/zmpath/plan";
/// One message per sample: the sample as in the plan file, plus `plan_index`.
pub(crate) const TOPIC_SAMPLES: &str = "/zmpath/samples";
/// Per plan: support polygon, critical lines, work surface and tool path (frame `S`).
pub(crate) const TOPIC_SCENE: &str = "/zmpath/scene";
/// Per plan: the robot's collision shapes, each in its link's frame.
pub(crate) const TOPIC_ROBOT: &str = "/zmpath/robot";
/// Per plan: the URDF text, where Foxglove's URDF layer looks for it.
pub(crate) const TOPIC_ROBOT_DESCRIPTION: &str = "/robot_description";
/// The ZMP as a sphere on the ground: green inside the critical lines, red outside.
pub(crate) const TOPIC_ZMP: &str = "/zmpath/zmp";
/// Pose of every robot link in its URDF parent link, of the root link in `S` (child frame =
/// URDF link name).
pub(crate) const TOPIC_TF: &str = "/tf";
/// The root frame of every pose: the support-polygon frame S of the plan format.
pub(crate) const FRAME_S: &str = "S";
/// `/tf` and `/zmpath/zmp` are written for a sample only if it is at least this much plan
/// time after the last one written for them (the first sample of a plan always is);
/// `/zmpath/samples` has every sample.
pub const MARKER_PERIOD_S: f64 = 0.01;
/// Log-time gap between the end of one plan and the start of the next.
pub(crate) const PLAN_GAP_NS: u64 = 1_000_000_000;

/// Why a log could not be created or written. Each message names the file or the plan.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The log file exists already.
    #[error("{path}: already exists (a plan log never overwrites a file)")]
    Exists {
        /// The file.
        path: String,
    },
    /// Creating, writing or flushing the file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the system reported.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer failed.
    #[error("{path}: MCAP: {source}")]
    Mcap {
        /// The file.
        path: String,
        /// What the writer reported.
        #[source]
        source: mcap::McapError,
    },
    /// A plan that cannot be logged (its robot files, its sizes).
    #[error("plan {plan} ({scenario}): {reason}")]
    BadPlan {
        /// The plan's index in the log.
        plan: usize,
        /// Its scenario.
        scenario: String,
        /// What is wrong.
        reason: String,
    },
    /// The request logged with a plan is neither a JSON object nor null.
    #[error("the request must be a JSON object or null, got {0}")]
    BadRequest(String),
    /// A misuse of the writer (a start before the last plan's end, an unknown channel).
    #[error("{path}: {reason}")]
    Misuse {
        /// The file.
        path: String,
        /// What was wrong.
        reason: String,
    },
}
