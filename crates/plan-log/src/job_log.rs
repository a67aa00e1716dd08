//! [`JobLog`]: a whole job (several placements' plans, the arm and base moves between them)
//! in one MCAP file on one clock. The plans are written by [`PlanLog`] as usual (every plan
//! channel, frame `S`); two further channels say where the base is and what happens:
//!
//! | topic | encoding | one message per |
//! |---|---|---|
//! | [`TOPIC_JOB`] `/zmpath/job` | JSON, schema `zmpath.JobStep` | step (plan, arm move, set-up, base drive) |
//!
//! | [`TOPIC_BASE`] `/zmpath/base` | protobuf `foxglove.FrameTransform` `job` → `S` | step start, and every [`BASE_PERIOD_S`] while the base drives |
//! | [`TOPIC_JOB_SUMMARY`] `/zmpath/job_summary` | JSON, schema `zmpath.JobSummary` ([`JobTotals`]) | job, at log time 0 |
//!
//! A planned arm move is written as a plan too (its own `plan_index`), so Foxglove shows the
//! arm moving between plans rather than jumping. Each plan's own removal figures are in its
//! `/zmpath/plan` summary; `/zmpath/job_summary` has the whole surface's, every placement's
//! removal added.
//!
//! The frame `job` is S of a base standing at the surface's origin; the base only
//! translates (heading fixed), so `job` → `S` is a translation. With Foxglove's display
//! frame set to `job`, every plan appears where its base stood.

use foxglove::schemas::{FrameTransform, Quaternion, Vector3};
use serde_json::{json, Value};
use std::path::Path;

use crate::{scene, LogError, PlanLog, FRAME_S};

/// One message per job step: what it is, when it starts and ends (log time, s).
pub(crate) const TOPIC_JOB: &str = "/zmpath/job";
/// The base's pose: `job` → `S`.
pub(crate) const TOPIC_BASE: &str = "/zmpath/base";
/// The job's fixed frame.
pub(crate) const FRAME_JOB: &str = "job";
/// `/zmpath/base` period while the base drives (s).
pub(crate) const BASE_PERIOD_S: f64 = 0.05;
pub(crate) const JOB_STEP_SCHEMA_NAME: &str = "zmpath.JobStep";
/// One message per job: its totals, coverage and removal over the whole surface.
pub(crate) const TOPIC_JOB_SUMMARY: &str = "/zmpath/job_summary";
pub(crate) const JOB_SUMMARY_SCHEMA_NAME: &str = "zmpath.JobSummary";

/// The job's totals as `/zmpath/job_summary` carries them (docs/job-format.md's `summary`
/// and `coverage`, without the pieces' outlines).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct JobTotals {
    /// The job file.
    pub job: String,
    /// Placements planned (with or without a plan).
    pub placements: usize,
    /// Plans, base drives, arm moves and set-ups (s).
    pub total_time_s: f64,
    /// Time grinding (s).
    pub grinding_time_s: f64,
    /// The clearable area (m²).
    pub clearable_m2: f64,
    /// The part of it under the disc's footprint (%).
    pub coverage_percent: f64,
    /// The removal over the clearable area, every placement's added.
    pub removal: JobRemovalTotals,
}

/// The whole surface's removal figures (docs/removal.md): 1.0 is one pass's centre line at
/// V_tmax.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct JobRemovalTotals {
    /// The influence function: `uniform` or `preston`.
    pub influence: String,
    /// Least removal that clears a cell.
    pub min: f64,
    /// Most removal before a cell is over-ground.
    pub max: f64,
    /// Cells with removal ≥ `min`, over-ground ones included (m²).
    pub cleared_m2: f64,
    /// Cells touched with removal < `min` (m²).
    pub under_m2: f64,
    /// Cells never under the disc (m²).
    pub untouched_m2: f64,
    /// Cells with removal > `max` (m²).
    pub over_m2: f64,
    /// `cleared_m2` as a share of the clearable area (%).
    pub cleared_percent: f64,
    /// `over_m2` as a share of the clearable area (%).
    pub over_percent: f64,
    /// The 95th percentile of the removal over the clearable cells.
    pub p95: f64,
    /// The largest removal.
    pub peak: f64,
    /// Under-, un- and over-ground pieces (their outlines are in job.json).
    pub pieces: usize,
}

/// A job's log: plans and the moves between them laid end to end in log time.
pub struct JobLog {
    log: PlanLog,
    step: usize,
    base: usize,
    summary: usize,
    /// Log time (ns) where the next step starts.
    cursor_ns: u64,
    steps: usize,
}

fn job_step_schema() -> Value {
    json!({
        "type": "object",
        "properties": {
            "step": {"type": "integer", "description": "index of the step in the job"},
            "kind": {"type": "string", "enum": ["plan", "arm-move", "set-up", "base-drive"]},
            "what": {"type": "string"},
            "start_s": {"type": "number", "description": "log time of the start (s)"},
            "duration_s": {"type": "number"},
            "base_xy_m": {"type": "array", "items": {"type": "number"}, "description": "S in frame job at the start (m)"},
            "to_xy_m": {"type": "array", "items": {"type": "number"}, "description": "base drives: S in frame job at the end (m)"},
            "placement": {"type": "integer", "minimum": 0, "description": "the placement the step belongs to; absent for none (Foxglove's parser takes one type per property)"},
            "plan_index": {"type": "integer", "minimum": 0, "description": "plans and planned arm moves: the plan's plan_index on /zmpath/plan; absent otherwise"}
        },
        "required": ["step", "kind", "what", "start_s", "duration_s", "base_xy_m"]
    })
}

fn job_summary_schema() -> Value {
    let number = |d: &str| json!({"type": "number", "description": d});
    let count = |d: &str| json!({"type": "integer", "minimum": 0, "description": d});
    let removal = json!({
        "type": "object",
        "description": "removal over the clearable area, every placement's added; 1.0 is one pass's centre line at V_tmax",
        "properties": {
            "influence": {"type": "string", "enum": ["uniform", "preston"]},
            "min": number("least removal that clears a cell"),
            "max": number("most removal before a cell is over-ground"),
            "cleared_m2": number("removal ≥ min, over-ground included (m²)"),
            "under_m2": number("touched, removal < min (m²)"),
            "untouched_m2": number("never under the disc (m²)"),
            "over_m2": number("removal > max (m²)"),
            "cleared_percent": number("cleared share of the clearable area (%)"),
            "over_percent": number("over-ground share of the clearable area (%)"),
            "p95": number("95th percentile of the removal"),
            "peak": number("largest removal"),
            "pieces": count("under-, un- and over-ground pieces (outlines in job.json)")
        },
        "required": ["influence", "min", "max", "cleared_m2", "under_m2", "untouched_m2",
                     "over_m2", "cleared_percent", "over_percent", "p95", "peak", "pieces"],
        "additionalProperties": false
    });
    json!({
        "type": "object",
        "description": "the job's totals (docs/job-format.md)",
        "properties": {
            "job": {"type": "string", "description": "the job file"},
            "placements": count("placements"),
            "total_time_s": number("plans, base drives, arm moves and set-ups (s)"),
            "grinding_time_s": number("time grinding (s)"),
            "clearable_m2": number("the clearable area (m²)"),
            "coverage_percent": number("the part of it under the footprint (%)"),
            "removal": removal
        },
        "required": ["job", "placements", "total_time_s", "grinding_time_s", "clearable_m2",
                     "coverage_percent", "removal"],
        "additionalProperties": false
    })
}

fn base_transform(xy: [f64; 2], ns: u64) -> FrameTransform {
    FrameTransform {
        timestamp: Some(scene::timestamp(ns)),
        parent_frame_id: FRAME_JOB.into(),
        child_frame_id: FRAME_S.into(),
        translation: Some(Vector3 {
            x: xy[0],
            y: xy[1],
            z: 0.0,
        }),
        rotation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }),
    }
}

fn seconds_ns(path: &Path, what: &str, s: f64) -> Result<u64, LogError> {
    if !(s.is_finite() && (0.0..1e9).contains(&s)) {
        return Err(LogError::Misuse {
            path: path.display().to_string(),
            reason: format!("{what}: duration {s} s is not finite and ≥ 0"),
        });
    }
    Ok((s * 1e9).round() as u64)
}

/// The path of the first `null` in `v` (serde_json writes a non-finite number as `null`).
fn first_null(v: &Value, path: &str) -> Option<String> {
    match v {
        Value::Null => Some(path.to_string()),
        Value::Object(m) => m
            .iter()
            .find_map(|(k, x)| first_null(x, &format!("{path}.{k}"))),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, x)| first_null(x, &format!("{path}[{i}]"))),
        _ => None,
    }
}

/// Position along a trapezoidal (or triangular) profile of length `d`, peak speed `v`,
/// acceleration `a`, at time `t`.
fn trapezoid_at(d: f64, v: f64, a: f64, t: f64) -> f64 {
    if d <= 0.0 || v <= 0.0 || a <= 0.0 {
        return 0.0;
    }
    let ta = v / a;
    let total = if d >= v * ta {
        d / v + ta
    } else {
        2.0 * (d / a).sqrt()
    };
    let t = t.clamp(0.0, total);
    let vp = v.min((d * a).sqrt());
    let ta = vp / a;
    let x = if t < ta {
        0.5 * a * t * t
    } else if t <= total - ta {
        0.5 * a * ta * ta + vp * (t - ta)
    } else {
        let r = total - t;
        d - 0.5 * a * r * r
    };
    x.clamp(0.0, d)
}

impl JobLog {
    /// Creates a new log at `path`; an existing file is an error and is left untouched.
    pub fn create(path: &Path) -> Result<JobLog, LogError> {
        let mut log = PlanLog::create(path)?;
        let step = log.add_json_channel(TOPIC_JOB, JOB_STEP_SCHEMA_NAME, &job_step_schema())?;
        let base = log.add_foxglove_channel::<FrameTransform>(TOPIC_BASE)?;
        let summary = log.add_json_channel(
            TOPIC_JOB_SUMMARY,
            JOB_SUMMARY_SCHEMA_NAME,
            &job_summary_schema(),
        )?;
        Ok(JobLog {
            log,
            step,
            base,
            summary,
            cursor_ns: 0,
            steps: 0,
        })
    }

    pub(crate) fn path(&self) -> &Path {
        self.log.path()
    }

    fn write_step(&mut self, mut step: Value, base_xy: [f64; 2]) -> Result<(), LogError> {
        // "none" is left out, not null: one type per property.
        if let Value::Object(m) = &mut step {
            m.retain(|_, v| !v.is_null());
        }
        step["step"] = json!(self.steps);
        step["start_s"] = json!(self.cursor_ns as f64 * 1e-9);
        step["base_xy_m"] = json!(base_xy);
        let bytes = serde_json::to_vec(&step).map_err(|e| LogError::Misuse {
            path: self.path().display().to_string(),
            reason: e.to_string(),
        })?;
        self.log.write_message(self.step, self.cursor_ns, &bytes)?;
        let tf = scene::encode(&base_transform(base_xy, self.cursor_ns)).map_err(|reason| {
            LogError::Misuse {
                path: self.path().display().to_string(),
                reason,
            }
        })?;
        self.log.write_message(self.base, self.cursor_ns, &tf)?;
        self.steps += 1;
        Ok(())
    }

    /// The job's totals on `/zmpath/job_summary`, at the current log time (write them
    /// first: at 0, a Raw Messages panel shows them throughout the job). Non-finite
    /// figures are an error.
    pub fn totals(&mut self, totals: &JobTotals) -> Result<(), LogError> {
        let value = serde_json::to_value(totals).map_err(|e| LogError::Misuse {
            path: self.path().display().to_string(),
            reason: e.to_string(),
        })?;
        if let Some(key) = first_null(&value, "totals") {
            return Err(LogError::Misuse {
                path: self.path().display().to_string(),
                reason: format!("{key} is not a finite number"),
            });
        }
        let bytes = serde_json::to_vec(&value).map_err(|e| LogError::Misuse {
            path: self.path().display().to_string(),
            reason: e.to_string(),
        })?;
        self.log.write_message(self.summary, self.cursor_ns, &bytes)
    }

    /// A placement's plan, its base at `base_xy` (S in frame `job`), starting now.
    pub fn plan(
        &mut self,
        placement: usize,
        request: &Value,
        plan: &planner::Plan,
        base_xy: [f64; 2],
    ) -> Result<(), LogError> {
        let what = plan.scenario.clone();
        self.plan_step("plan", &what, Some(placement), request, plan, base_xy)
    }

    /// A planned arm move (stow, unstow, between regions) at base `base_xy`, starting now:
    /// its plan is written like a placement's (the robot moves on every plan channel).
    pub fn arm_move(
        &mut self,
        what: &str,
        placement: Option<usize>,
        request: &Value,
        plan: &planner::Plan,
        base_xy: [f64; 2],
    ) -> Result<(), LogError> {
        self.plan_step("arm-move", what, placement, request, plan, base_xy)
    }

    /// A step of `kind` whose motion is `plan`, written with every plan channel from now.
    fn plan_step(
        &mut self,
        kind: &str,
        what: &str,
        placement: Option<usize>,
        request: &Value,
        plan: &planner::Plan,
        base_xy: [f64; 2],
    ) -> Result<(), LogError> {
        self.log.set_next_offset_ns(self.cursor_ns)?;
        let index = self.log.plans_written();
        let duration = plan.samples.last().map_or(0.0, |s| s.t);
        self.write_step(
            json!({"kind": kind, "what": what, "duration_s": duration,
                   "placement": placement, "plan_index": index}),
            base_xy,
        )?;
        self.log.write_plan(request, plan)?;
        self.cursor_ns = self.log.last_plan_end_ns();
        Ok(())
    }

    /// A step during which the base stands still (an arm move, a set-up), `duration_s` long.
    pub fn pause(
        &mut self,
        kind: &str,
        what: &str,
        placement: Option<usize>,
        duration_s: f64,
        base_xy: [f64; 2],
    ) -> Result<(), LogError> {
        let ns = seconds_ns(self.path(), what, duration_s)?;
        self.write_step(
            json!({"kind": kind, "what": what, "duration_s": duration_s, "placement": placement}),
            base_xy,
        )?;
        self.cursor_ns += ns;
        Ok(())
    }

    /// The base drives straight from `from` to `to` (frame `job`) on a trapezoid of peak
    /// speed `speed`, acceleration `accel`, taking `duration_s`.
    pub fn drive(
        &mut self,
        from: [f64; 2],
        to: [f64; 2],
        speed: f64,
        accel: f64,
        duration_s: f64,
    ) -> Result<(), LogError> {
        let ns = seconds_ns(self.path(), "base drive", duration_s)?;
        let start = self.cursor_ns;
        self.write_step(
            json!({"kind": "base-drive", "what": "the base drives, arm stowed",
                   "duration_s": duration_s, "to_xy_m": to, "placement": null}),
            from,
        )?;
        let d = (to[0] - from[0]).hypot(to[1] - from[1]);
        let n = (duration_s / BASE_PERIOD_S).ceil() as usize;
        for k in 1..=n {
            let t = (k as f64 * BASE_PERIOD_S).min(duration_s);
            let f = if d > 0.0 {
                trapezoid_at(d, speed, accel, t) / d
            } else {
                1.0
            };
            let xy = [
                from[0] + f * (to[0] - from[0]),
                from[1] + f * (to[1] - from[1]),
            ];
            let at = start + (t * 1e9).round() as u64;
            let tf = scene::encode(&base_transform(xy, at)).map_err(|reason| LogError::Misuse {
                path: self.path().display().to_string(),
                reason,
            })?;
            self.log.write_message(self.base, at, &tf)?;
        }
        self.cursor_ns = start + ns;
        Ok(())
    }

    /// Writes the summary and footer (see [`PlanLog::finish`]).
    pub fn finish(self) -> Result<(), LogError> {
        self.log.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::trapezoid_at;

    #[test]
    fn the_trapezoid_starts_at_zero_ends_at_the_distance_and_is_monotone() {
        for (d, v, a) in [(1.25f64, 0.3f64, 0.5f64), (0.05, 0.3, 0.5), (3.0, 1.0, 0.2)] {
            let ta = v / a;
            let total = if d >= v * ta {
                d / v + ta
            } else {
                2.0 * (d / a).sqrt()
            };
            let mut last = 0.0;
            for k in 0..=100 {
                let x = trapezoid_at(d, v, a, total * k as f64 / 100.0);
                assert!(x >= last - 1e-12);
                last = x;
            }
            assert!(trapezoid_at(d, v, a, 0.0).abs() < 1e-12);
            assert!((trapezoid_at(d, v, a, total) - d).abs() < 1e-9);
            // Half-way in time is half-way in distance (the profile is symmetric).
            assert!((trapezoid_at(d, v, a, total / 2.0) - d / 2.0).abs() < 1e-9);
        }
    }
}
