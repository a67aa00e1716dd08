//! The state of a log at one log time, read back from the file as a viewer would: the
//! entities every `foxglove.SceneUpdate` topic holds then, the latest `/tf` of every
//! frame, and the samples of the plan playing. `planner-cli still` draws this, so its
//! picture shows what the log holds, not what the planner meant to write.

use std::collections::BTreeMap;
use std::path::Path;

use foxglove::schemas::{scene_entity_deletion, FrameTransform, Pose, SceneEntity, SceneUpdate};
use foxglove::Decode;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde_json::Value;

use crate::{FRAME_S, TOPIC_PLAN, TOPIC_SAMPLES};

/// Largest log read (bytes): the whole file is held in memory.
pub(crate) const MAX_LOG_BYTES: u64 = 1 << 30;

const SCENE_UPDATE: &str = "foxglove.SceneUpdate";
const FRAME_TRANSFORM: &str = "foxglove.FrameTransform";

/// What a log shows at [`Snapshot::log_time_ns`].
#[derive(Debug, Default)]
pub struct Snapshot {
    /// The log time (ns) the snapshot is taken at.
    pub log_time_ns: u64,
    /// `(topic, entity)` of every `foxglove.SceneUpdate` topic after its updates up to the
    /// log time (each update's deletions first, then its entities), by topic and id.
    pub entities: Vec<(String, SceneEntity)>,
    /// Latest transform of each child frame up to the log time: `(parent, pose in parent)`.
    pub frames: BTreeMap<String, (String, Isometry3<f64>)>,
    /// The `/zmpath/plan` message of the plan playing (the latest at or before the time).
    pub plan: Option<Value>,
    /// Every `/zmpath/samples` message of that plan: `(log time ns, message)`.
    pub samples: Vec<(u64, Value)>,
    /// Why reading stopped before the end of the file (an unfinished log), if it did.
    pub truncated: Option<String>,
}

impl Snapshot {
    /// Reads `path` at log time `at_ns`; `None` picks the sample with the lowest ZMP margin
    /// min(s_long, s_lat) in the log (where the plan comes closest to tipping).
    pub fn read(path: &Path, at_ns: Option<u64>) -> Result<Snapshot, String> {
        let bytes = kinematics::read_file(path, MAX_LOG_BYTES)?;
        if !bytes.starts_with(mcap::MAGIC) {
            return Err("not an MCAP file (no MCAP magic at its start)".into());
        }
        let mut snap = Snapshot::default();
        let at_ns = match at_ns {
            Some(t) => t,
            None => lowest_margin_time(&bytes, &mut snap.truncated)?
                .ok_or("the log has no /zmpath/samples message to pick a time from")?,
        };
        snap.log_time_ns = at_ns;
        let mut scenes: BTreeMap<String, BTreeMap<String, SceneEntity>> = BTreeMap::new();
        let mut plan_index = None;
        for_each(&bytes, &mut snap.truncated, |m| {
            if m.log_time > at_ns {
                return Ok(());
            }
            match (m.channel.topic.as_str(), schema_name(m)) {
                (_, SCENE_UPDATE) => {
                    let update = SceneUpdate::decode(&m.data[..]).map_err(|e| e.to_string())?;
                    apply(scenes.entry(m.channel.topic.clone()).or_default(), update);
                }
                (_, FRAME_TRANSFORM) => {
                    let tf = FrameTransform::decode(&m.data[..]).map_err(|e| e.to_string())?;
                    if let Some(iso) = transform(&tf) {
                        snap.frames
                            .insert(tf.child_frame_id, (tf.parent_frame_id, iso));
                    }
                }
                (TOPIC_PLAN, _) => {
                    let plan: Value = json(&m.data)?;
                    plan_index = plan.get("plan_index").cloned();
                    snap.plan = Some(plan);
                }
                _ => {}
            }
            Ok(())
        })?;
        snap.entities = scenes
            .into_iter()
            .flat_map(|(topic, es)| es.into_values().map(move |e| (topic.clone(), e)))
            .collect();
        if let Some(index) = plan_index {
            let mut samples = Vec::new();
            for_each(&bytes, &mut snap.truncated, |m| {
                if m.channel.topic == TOPIC_SAMPLES {
                    let v: Value = json(&m.data)?;
                    if v.get("plan_index") == Some(&index) {
                        samples.push((m.log_time, v));
                    }
                }
                Ok(())
            })?;
            snap.samples = samples;
        }
        Ok(snap)
    }

    /// Pose of `frame` in S, through the `/tf` parents; `None` when the chain does not reach
    /// S (a missing frame, or a loop).
    pub fn pose_in_s(&self, frame: &str) -> Option<Isometry3<f64>> {
        let mut pose = Isometry3::identity();
        let mut current = frame;
        // A chain longer than the number of frames has a loop.
        for _ in 0..=self.frames.len() {
            if current == FRAME_S {
                return Some(pose);
            }
            let (parent, local) = self.frames.get(current)?;
            pose = local * pose;
            current = parent;
        }
        None
    }
}

/// A Foxglove pose as an isometry; `None` when a part is missing or not finite, or the
/// quaternion is zero.
pub fn isometry(pose: &Pose) -> Option<Isometry3<f64>> {
    let (p, q) = (pose.position.as_ref()?, pose.orientation.as_ref()?);
    iso([p.x, p.y, p.z], [q.x, q.y, q.z, q.w])
}

fn transform(tf: &FrameTransform) -> Option<Isometry3<f64>> {
    let (t, r) = (tf.translation.as_ref()?, tf.rotation.as_ref()?);
    iso([t.x, t.y, t.z], [r.x, r.y, r.z, r.w])
}

fn iso(t: [f64; 3], [x, y, z, w]: [f64; 4]) -> Option<Isometry3<f64>> {
    let q = Quaternion::new(w, x, y, z);
    if !(t.iter().all(|v| v.is_finite()) && q.norm().is_finite() && q.norm() > 1e-9) {
        return None;
    }
    Some(Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_quaternion(q),
    ))
}

fn apply(entities: &mut BTreeMap<String, SceneEntity>, update: SceneUpdate) {
    for d in update.deletions {
        if d.r#type == scene_entity_deletion::Type::All as i32 {
            entities.clear();
        } else {
            entities.remove(&d.id);
        }
    }
    for e in update.entities {
        entities.insert(e.id.clone(), e);
    }
}

fn schema_name<'a>(m: &'a mcap::Message) -> &'a str {
    m.channel.schema.as_ref().map_or("", |s| s.name.as_str())
}

fn json(data: &[u8]) -> Result<Value, String> {
    serde_json::from_slice(data).map_err(|e| format!("a JSON message does not parse: {e}"))
}

/// Log time of the sample with the lowest min(s_long, s_lat).
fn lowest_margin_time(bytes: &[u8], truncated: &mut Option<String>) -> Result<Option<u64>, String> {
    let mut best: Option<(f64, u64)> = None;
    for_each(bytes, truncated, |m| {
        if m.channel.topic == TOPIC_SAMPLES {
            let v = json(&m.data)?;
            let margin = |k: &str| v.get(k).and_then(Value::as_f64).unwrap_or(f64::INFINITY);
            let low = margin("s_long").min(margin("s_lat"));
            if best.is_none_or(|(b, _)| low < b) {
                best = Some((low, m.log_time));
            }
        }
        Ok(())
    })?;
    Ok(best.map(|(_, t)| t))
}

/// Calls `f` on every message in file order. A file that ends early (no footer, a cut
/// chunk) is read up to there and the reason kept in `truncated`; a message `f` cannot
/// use is an error.
fn for_each(
    bytes: &[u8],
    truncated: &mut Option<String>,
    mut f: impl FnMut(&mcap::Message) -> Result<(), String>,
) -> Result<(), String> {
    let stream = mcap::MessageStream::new(bytes).map_err(|e| format!("not an MCAP file: {e}"))?;
    for m in stream {
        match m {
            Ok(m) => f(&m).map_err(|e| format!("{} at {} ns: {e}", m.channel.topic, m.log_time))?,
            Err(e) => {
                *truncated = Some(e.to_string());
                break;
            }
        }
    }
    Ok(())
}
