//! [`PlanLog`]: the MCAP writer.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, ErrorKind, Write};
use std::path::{Path, PathBuf};

use foxglove::schemas::{FrameTransform, SceneUpdate};
use serde_json::Value;

use crate::frames::LinkFrames;
use crate::robot::PlanRobot;
use crate::robot_scene::robot_scene;
use crate::{json, scene, LogError, MARKER_PERIOD_S, PLAN_GAP_NS};

/// Target chunk size before compression.
const CHUNK_SIZE: u64 = 1 << 20;

/// The channels, in registration order (their index into [`PlanLog::channels`]).
#[derive(Clone, Copy)]
enum Topic {
    Plan,
    Samples,
    Scene,
    Zmp,
    Tf,
    Robot,
    RobotDescription,
}

/// Number of [`Topic`]s.
const TOPICS: usize = 7;

struct Channel {
    id: u16,
    sequence: u32,
}

/// An MCAP log of a sequence of plans in one file (see the crate documentation for the
/// topics and the time layout).
///
/// ```no_run
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// use std::path::Path;
/// let sc = planner::Scenario::load(Path::new("examples/wall.yaml"))?;
/// let plan = sc.solve()?.into_plan();
/// let mut log = plan_log::PlanLog::create(Path::new("wall.mcap"))?;
/// log.write_plan(&serde_json::json!({"scenario": "examples/wall.yaml"}), &plan)?;
/// log.finish()?;
/// # Ok(()) }
/// ```
pub struct PlanLog {
    path: PathBuf,
    /// `None` once finished.
    writer: Option<mcap::Writer<BufWriter<File>>>,
    channels: [Channel; TOPICS],
    /// Log time (ns) of the next plan's t = 0.
    offset_ns: u64,
    /// Log time (ns) of the last plan's last sample (0 before the first).
    end_ns: u64,
    plans: usize,
    /// Channels added after creation ([`PlanLog::add_json_channel`] and the like).
    extra: Vec<Channel>,
}

impl PlanLog {
    /// Creates a new log at `path`; an existing file is an error and is left untouched.
    /// Schemas and channels are registered and flushed to the file before this returns.
    pub fn create(path: &Path) -> Result<PlanLog, LogError> {
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|e| match e.kind() {
                ErrorKind::AlreadyExists => LogError::Exists {
                    path: path.display().to_string(),
                },
                _ => io_error(path, e),
            })?;
        let mcap = |e| mcap_error(path, e);
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(CHUNK_SIZE))
            .library(concat!("zmpath plan-log ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(mcap)?;
        let ids = [
            add_json(
                &mut w,
                crate::TOPIC_PLAN,
                json::PLAN_SCHEMA_NAME,
                &json::plan_schema(),
            ),
            add_json(
                &mut w,
                crate::TOPIC_SAMPLES,
                json::SAMPLE_SCHEMA_NAME,
                &json::sample_schema(),
            ),
            add_foxglove::<SceneUpdate>(&mut w, crate::TOPIC_SCENE),
            add_foxglove::<SceneUpdate>(&mut w, crate::TOPIC_ZMP),
            add_foxglove::<FrameTransform>(&mut w, crate::TOPIC_TF),
            add_foxglove::<SceneUpdate>(&mut w, crate::TOPIC_ROBOT),
            add_json(
                &mut w,
                crate::TOPIC_ROBOT_DESCRIPTION,
                json::ROBOT_DESCRIPTION_SCHEMA_NAME,
                &json::robot_description_schema(),
            ),
        ];
        let mut channels: [Channel; TOPICS] =
            std::array::from_fn(|_| Channel { id: 0, sequence: 0 });
        for (channel, id) in channels.iter_mut().zip(ids) {
            channel.id = id.map_err(mcap)?;
        }
        w.flush().map_err(mcap)?;
        Ok(PlanLog {
            path: path.to_path_buf(),
            writer: Some(w),
            channels,
            offset_ns: 0,
            end_ns: 0,
            plans: 0,
            extra: Vec::new(),
        })
    }

    /// The file being written.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// Number of plans written so far (the next plan's `plan_index`).
    pub fn plans_written(&self) -> usize {
        self.plans
    }

    /// Writes one plan after the previous ones and flushes, so that the file holds it even
    /// if the process dies before [`PlanLog::finish`]. `request` (a JSON object, or null for
    /// none) is stored with the plan. Every message is built before the first is written: a
    /// plan that cannot be logged (bad times, unloadable robot, non-finite numbers) leaves
    /// the file as it was.
    pub fn write_plan(&mut self, request: &Value, plan: &planner::Plan) -> Result<(), LogError> {
        let index = self.plans;
        let bad = |reason: String| LogError::BadPlan {
            plan: index,
            scenario: plan.scenario.clone(),
            reason,
        };
        let request = match request {
            Value::Null => Value::Object(Default::default()),
            Value::Object(_) => request.clone(),
            other => return Err(LogError::BadRequest(kind_of(other).into())),
        };
        let duration_ns = plan_duration_ns(&plan.samples).map_err(bad)?;
        let end_ns = self
            .offset_ns
            .checked_add(duration_ns)
            .filter(|&ns| ns / 1_000_000_000 < u64::from(u32::MAX))
            .ok_or_else(|| bad("the log would run past the year 2106".into()))?;
        let messages = plan_messages(index, self.offset_ns, &request, plan).map_err(bad)?;

        let path = &self.path;
        let w = self.writer.as_mut().ok_or_else(|| LogError::Io {
            path: path.display().to_string(),
            source: std::io::Error::other("the log is finished"),
        })?;
        for (topic, log_time, data) in &messages {
            let channel = &mut self.channels[*topic as usize];
            let header = mcap::records::MessageHeader {
                channel_id: channel.id,
                sequence: channel.sequence,
                log_time: *log_time,
                publish_time: *log_time,
            };
            channel.sequence = channel.sequence.wrapping_add(1);
            w.write_to_known_channel(&header, data)
                .map_err(|e| mcap_error(path, e))?;
        }
        w.flush().map_err(|e| mcap_error(path, e))?;
        self.offset_ns = end_ns.saturating_add(PLAN_GAP_NS);
        self.end_ns = end_ns;
        self.plans += 1;
        Ok(())
    }

    /// Log time (ns) of the last plan's end (0 before the first plan).
    pub(crate) fn last_plan_end_ns(&self) -> u64 {
        self.end_ns
    }

    /// Moves the next plan's start to `ns` (instead of [`PLAN_GAP_NS`] after the last one),
    /// e.g. after the base moves of a job; never before the last plan's end.
    pub(crate) fn set_next_offset_ns(&mut self, ns: u64) -> Result<(), LogError> {
        if ns < self.end_ns || ns / 1_000_000_000 >= u64::from(u32::MAX) {
            return Err(LogError::Misuse {
                path: self.path.display().to_string(),
                reason: format!(
                    "the next plan cannot start at {ns} ns (the last plan ends at {} ns)",
                    self.end_ns
                ),
            });
        }
        self.offset_ns = ns;
        Ok(())
    }

    /// A further JSON channel (schema `schema_name`, a JSON Schema); returns its handle.
    pub(crate) fn add_json_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &Value,
    ) -> Result<usize, LogError> {
        let path = &self.path;
        let w = self.writer.as_mut().ok_or_else(|| finished(path))?;
        let id = add_json(w, topic, schema_name, schema).map_err(|e| mcap_error(path, e))?;
        self.extra.push(Channel { id, sequence: 0 });
        Ok(self.extra.len() - 1)
    }

    /// A further channel of a Foxglove well-known type; returns its handle.
    pub(crate) fn add_foxglove_channel<T: foxglove::Encode>(
        &mut self,
        topic: &str,
    ) -> Result<usize, LogError> {
        let path = &self.path;
        let w = self.writer.as_mut().ok_or_else(|| finished(path))?;
        let id = add_foxglove::<T>(w, topic).map_err(|e| mcap_error(path, e))?;
        self.extra.push(Channel { id, sequence: 0 });
        Ok(self.extra.len() - 1)
    }

    /// Writes one message on a channel added with `add_*_channel` (log time = publish time).
    pub(crate) fn write_message(
        &mut self,
        channel: usize,
        log_time_ns: u64,
        data: &[u8],
    ) -> Result<(), LogError> {
        let path = &self.path;
        let w = self.writer.as_mut().ok_or_else(|| finished(path))?;
        let c = self
            .extra
            .get_mut(channel)
            .ok_or_else(|| LogError::Misuse {
                path: path.display().to_string(),
                reason: format!("no added channel {channel}"),
            })?;
        let header = mcap::records::MessageHeader {
            channel_id: c.id,
            sequence: c.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        c.sequence = c.sequence.wrapping_add(1);
        w.write_to_known_channel(&header, data)
            .map_err(|e| mcap_error(path, e))
    }

    /// Writes the summary and footer, flushes and syncs the file. Errors are reported here;
    /// dropping an unfinished log finishes it too but ignores errors.
    pub fn finish(mut self) -> Result<(), LogError> {
        let Some(mut w) = self.writer.take() else {
            return Ok(());
        };
        w.finish().map_err(|e| mcap_error(&self.path, e))?;
        let mut file = w.into_inner();
        file.flush().map_err(|e| io_error(&self.path, e))?;
        file.get_ref()
            .sync_all()
            .map_err(|e| io_error(&self.path, e))
    }
}

impl Drop for PlanLog {
    fn drop(&mut self) {
        if let Some(mut w) = self.writer.take() {
            let _ = w.finish();
            let mut file = w.into_inner();
            let _ = file.flush();
            let _ = file.get_ref().sync_all();
        }
    }
}

/// Every message of one plan, in log-time order: `(topic, log time ns, bytes)`.
fn plan_messages(
    index: usize,
    offset_ns: u64,
    request: &Value,
    plan: &planner::Plan,
) -> Result<Vec<(Topic, u64, Vec<u8>)>, String> {
    let start_ts = scene::timestamp(offset_ns);
    let robot = PlanRobot::load(&plan.robot, &plan.path)?;
    let mut out = vec![
        (
            Topic::Plan,
            offset_ns,
            json::plan_message(index, offset_ns as f64 * 1e-9, request, plan)?,
        ),
        (
            Topic::Scene,
            offset_ns,
            scene::encode(&scene::plan_scene(index, plan, start_ts)?)?,
        ),
        (
            Topic::Robot,
            offset_ns,
            scene::encode(&robot_scene(index, &robot, start_ts))?,
        ),
        (
            Topic::RobotDescription,
            offset_ns,
            json::robot_description_message(&robot.urdf)?,
        ),
    ];
    let mut frames = LinkFrames::new(&robot.model);
    let lambda = plan.limits.critical_percent;
    let mut last_marker_t: Option<f64> = None;
    for (i, sample) in plan.samples.iter().enumerate() {
        if sample.q.len() != frames.dof() {
            return Err(format!(
                "samples[{i}].q has {} entries, the robot has {} joints",
                sample.q.len(),
                frames.dof()
            ));
        }
        let log_time = offset_ns + nanos(sample.t);
        out.push((
            Topic::Samples,
            log_time,
            json::sample_message(index, i, sample)?,
        ));
        // 1 ns of slack so that samples exactly 10 ms apart all get a marker.
        if last_marker_t.is_none_or(|t| sample.t - t >= MARKER_PERIOD_S - 1e-9) {
            let ts = scene::timestamp(log_time);
            out.push((
                Topic::Zmp,
                log_time,
                scene::encode(&scene::zmp_marker(sample, lambda, ts))?,
            ));
            for tf in frames.transforms(&sample.q, ts) {
                out.push((Topic::Tf, log_time, scene::encode(&tf)?));
            }
            last_marker_t = Some(sample.t);
        }
    }
    Ok(out)
}

/// Duration of a plan in ns (t of its last sample), after checking that every t is finite,
/// ≥ 0 and never decreases.
fn plan_duration_ns(samples: &[planner::Sample]) -> Result<u64, String> {
    let mut last = 0.0;
    for (i, s) in samples.iter().enumerate() {
        if !(s.t.is_finite() && s.t >= last) {
            return Err(format!(
                "samples[{i}].t = {} is not finite or decreases (previous {last})",
                s.t
            ));
        }
        last = s.t;
    }
    Ok(nanos(last))
}

/// A plan time (finite, ≥ 0, checked) in ns.
fn nanos(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

fn add_json(
    w: &mut mcap::Writer<BufWriter<File>>,
    topic: &str,
    schema_name: &str,
    schema: &Value,
) -> Result<u16, mcap::McapError> {
    let id = w.add_schema(
        schema_name,
        json::SCHEMA_ENCODING,
        schema.to_string().as_bytes(),
    )?;
    w.add_channel(id, topic, json::MESSAGE_ENCODING, &BTreeMap::new())
}

fn add_foxglove<T: foxglove::Encode>(
    w: &mut mcap::Writer<BufWriter<File>>,
    topic: &str,
) -> Result<u16, mcap::McapError> {
    // Every foxglove well-known type has a schema; 0 would mean "no schema".
    let id = match T::get_schema() {
        Some(s) => w.add_schema(&s.name, &s.encoding, &s.data)?,
        None => 0,
    };
    w.add_channel(id, topic, &T::get_message_encoding(), &BTreeMap::new())
}

fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn finished(path: &Path) -> LogError {
    LogError::Io {
        path: path.display().to_string(),
        source: std::io::Error::other("the log is finished"),
    }
}

fn io_error(path: &Path, source: std::io::Error) -> LogError {
    LogError::Io {
        path: path.display().to_string(),
        source,
    }
}

fn mcap_error(path: &Path, source: mcap::McapError) -> LogError {
    LogError::Mcap {
        path: path.display().to_string(),
        source,
    }
}
