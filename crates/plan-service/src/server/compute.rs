//! A worker's job on one request: the plan or the replan, then the reply, sized before it
//! is made.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use planner::{Plan, PlanError};

use crate::replan_request::Replan;
use crate::request::{reply_samples, request_scenario};
use crate::store::Kept;
use crate::wire::{
    overrides, replan_outcome, transition_kind, PlanRequest, PlanResponseHeader, PlanSample,
    Status, MAX_SAMPLES, PROTOCOL_VERSION,
};

use super::reply::Reply;
use super::work::{Done, Ending, Task, Work};

/// A worker's whole job on one request; panics (planner bugs) become `Internal`.
pub(super) fn compute(root: &Path, work: Box<Work>, worker: usize) -> Done {
    let started = Instant::now();
    let outcome = kinematics::contain::contain_panic(|| match &work.task {
        Task::Plan { request, text } => plan_reply(root, request, text, &work.cancel),
        Task::Replan {
            replan,
            plan_id,
            kept,
        } => replan_reply(replan, *plan_id, kept),
    });
    let mut o = outcome.unwrap_or_else(|panic| {
        let message = format!("internal error while planning (a bug): {panic}");
        Outcome::failed(Status::Internal, Ending::Internal, message)
    });
    o.reply.header.compute_time_s = started.elapsed().as_secs_f64();
    Done {
        worker,
        work,
        reply: o.reply,
        ending: o.ending,
        plan: o.sent,
        own: o.own,
        scenario: o.scenario,
        note: o.note,
    }
}

/// What a worker's computation gives.
pub(super) struct Outcome {
    pub(super) reply: Reply,
    pub(super) ending: Ending,
    /// The plan sent when it differs from `own` (resampled).
    pub(super) sent: Option<Plan>,
    /// The planner's own plan (Ok replies), and its scenario.
    pub(super) own: Option<Plan>,
    pub(super) scenario: Option<Arc<planner::Scenario>>,
    pub(super) note: String,
}

impl Outcome {
    pub(super) fn failed(status: Status, ending: Ending, message: String) -> Outcome {
        Outcome {
            reply: Reply::error(status, &message),
            ending,
            sent: None,
            own: None,
            scenario: None,
            note: message,
        }
    }
}

pub(super) fn refused(status: Status, message: String) -> Outcome {
    Outcome::failed(status, Ending::Refused, message)
}

pub(super) fn cancelled() -> Outcome {
    Outcome::failed(Status::Internal, Ending::Cancelled, "cancelled".into())
}

/// Scenario, plan, then the reply.
pub(super) fn plan_reply(
    root: &Path,
    req: &PlanRequest,
    text: &str,
    cancel: &AtomicBool,
) -> Outcome {
    let sc = match request_scenario(req, text, root) {
        Ok(sc) => sc,
        Err(r) => return refused(r.status, r.message),
    };
    let plan = match planner::solve_cancellable(&sc.model, &sc.problem, cancel) {
        Ok(t) => t.into_plan(),
        Err(PlanError::Cancelled) => return cancelled(),
        Err(e) => return Outcome::failed(Status::NoPlan, Ending::NoPlan, e.to_string()),
    };
    // The scenario's robot, so that resampling reads no file.
    let model = sc.model.checker_model();
    let rate = (req.overrides & overrides::RATE != 0).then_some(req.rate_hz);
    let header = PlanResponseHeader {
        status: Status::Ok as u32,
        ..Default::default()
    };
    Outcome {
        scenario: Some(Arc::new(sc)),
        ..packed(plan, Some(&model), rate, cancel, header)
    }
}

/// A plan kept for replan requests outside a running server, prepared for replanning: what
/// [`answer_replan_bytes`] answers requests about.
pub struct KeptPlan(Kept);

impl KeptPlan {
    /// `plan` (with the scenario it was planned from, for a skip's air moves), prepared.
    pub fn new(plan: Plan, scenario: Option<planner::Scenario>) -> Result<KeptPlan, String> {
        let kept = Kept::new(plan, scenario.map(Arc::new));
        kept.base().map_err(str::to_string)?;
        Ok(KeptPlan(kept))
    }
}

/// The server's answer to replan-request `bytes` (laid out as in shared memory) as if they
/// named `kept`: its checks on arrival, then a worker's replan and reply (resampling
/// included), as the header and the samples sent. For the fuzz target of replan requests
/// and its regression test.
pub fn answer_replan_bytes(kept: &KeptPlan, bytes: &[u8]) -> (PlanResponseHeader, Vec<PlanSample>) {
    let req = crate::wire::ReplanRequest::from_wire_bytes(bytes);
    let reply = match crate::replan_request::parse(&req) {
        Ok(r) => replan_reply(&r, 1, &kept.0).reply,
        Err(r) => Reply::error(r.status, &r.message),
    };
    (reply.header, reply.samples.to_vec())
}

/// A replan of a kept plan, then the reply; its header says how the new plan begins.
pub(super) fn replan_reply(r: &Replan, plan_id: u64, kept: &Kept) -> Outcome {
    use planner::replan::{ReplanError, ReplanOutcome, TransitionKind};
    let base = match kept.base() {
        Ok(b) => b,
        Err(e) => {
            let message = format!("plan {plan_id} cannot be replanned: {e}");
            return Outcome::failed(Status::NoPlan, Ending::NoPlan, message);
        }
    };
    let outcome = match (r.changes.skip, &kept.scenario) {
        (Some(_), Some(sc)) => base.replan_skipping(&sc.model, &sc.problem, r.from, &r.changes),
        _ => base.replan_scoped(r.from, &r.changes, r.scope),
    };
    let outcome = match outcome {
        Ok(o) => o,
        Err(e) => {
            let status = match e {
                ReplanError::BadChange { .. }
                | ReplanError::BadState(_)
                | ReplanError::TimeOutside { .. }
                | ReplanError::NothingLeft { .. } => Status::BadRequest,
                _ => Status::NoPlan,
            };
            return refused(status, format!("plan {plan_id}: {e}"));
        }
    };
    let mut header = PlanResponseHeader {
        status: Status::Ok as u32,
        replan_outcome: replan_outcome::SAFE,
        ..Default::default()
    };
    // A slow-down keeps every limit (status Ok); an unsafe continuation says what braking
    // at the e-stop's deceleration would violate instead, in `message`.
    let (replanned, transition, brake) = match outcome {
        ReplanOutcome::Safe(mut r) => {
            let t = r.transition.take();
            (r, t, None)
        }
        ReplanOutcome::UnsafeFromHere {
            replanned,
            transition: t,
        } => {
            header.status = Status::UnsafeFromHere as u32;
            header.replan_outcome = replan_outcome::UNSAFE_FROM_HERE;
            let brake = brake_message(&t.brake, &replanned.plan.robot.joint_names);
            (replanned, Some(t), Some(brake))
        }
    };
    if let Some(t) = &transition {
        header.transition_kind = match t.kind {
            TransitionKind::SlowingDown => transition_kind::SLOWING_DOWN,
            TransitionKind::BelowCritical => transition_kind::BELOW_CRITICAL,
            TransitionKind::StopBraking => transition_kind::STOP_BRAKING,
        };
        header.transition_relaxed_by_percent = t.relaxed_by_percent;
        header.transition_worst_margin_percent = t.worst_margin_percent;
        header.transition_worst_stop_margin_percent = t.worst_stop_margin_percent;
        header.transition_length = t.transition_s;
        header.transition_time_s = t.transition_time_s;
        header.transition_samples = t.samples as u64;
    }
    if let Some(stop) = &replanned.stop {
        header.stop_length = stop.distance;
        header.stop_duration_s = stop.duration_s;
        header.stop_min_margin_percent = stop.margins.min();
    }
    if let Some(info) = &replanned.plan.replan {
        header.first_leg = info.first_leg as u32;
        header.resumed = u32::from(info.resume);
    }
    let never = AtomicBool::new(false);
    let mut out = Outcome {
        scenario: kept.scenario.clone(),
        ..packed(replanned.plan, None, r.rate_hz, &never, header)
    };
    let header = &mut out.reply.header;
    if let (Some(text), true) = (brake, header.status == Status::UnsafeFromHere as u32) {
        header.set_message(&text);
    }
    out
}

/// What braking at the e-stop's deceleration would violate, for an UnsafeFromHere reply's
/// `message`: `braking at the e-stop's deceleration would violate: ROW by X points|% for T s
/// from L; …` (docs/ipc.md).
fn brake_message(brake: &[planner::replan::BrakeViolation], joints: &[String]) -> String {
    if brake.is_empty() {
        return "braking at the e-stop's deceleration would violate: nothing".into();
    }
    let rows: Vec<String> = brake.iter().map(|b| b.describe(joints)).collect();
    format!(
        "braking at the e-stop's deceleration would violate: {}",
        rows.join("; ")
    )
}

/// The reply carrying `plan` (resampled at `rate` if given, on `model` when the caller has
/// the plan's robot loaded, else on the robot its files name), sized before it is made; the
/// summary goes into `header`, whose status and replan fields are kept.
pub(super) fn packed(
    plan: Plan,
    model: Option<&model::Model>,
    rate: Option<f64>,
    cancel: &AtomicBool,
    header: PlanResponseHeader,
) -> Outcome {
    let first_t = plan.samples.first().map_or(0.0, |s| s.t);
    let last_t = plan.samples.last().map_or(0.0, |s| s.t);
    // The reply's size is known from the duration: refuse before building it.
    let n = reply_samples(plan.samples.len(), first_t, last_t, rate);
    let duration = last_t - first_t;
    if n > MAX_SAMPLES as f64 {
        let (message, note) = match rate {
            Some(r) => (
                format!(
                    "the plan ({duration:.2} s) resampled at {r} Hz would have {n:.0} samples, the service returns at most {MAX_SAMPLES}: ask for a lower rate_hz"
                ),
                format!("{n:.0} samples at {r} Hz > {MAX_SAMPLES}, refused before resampling (not resampled)"),
            ),
            None => (
                format!(
                    "the plan has {n:.0} samples, the service returns at most {MAX_SAMPLES}: use a coarser segment_m or a rate_hz"
                ),
                format!("{n:.0} samples > {MAX_SAMPLES}"),
            ),
        };
        let ending = Ending::TooLarge {
            before_resampling: rate.is_some(),
        };
        return Outcome {
            note,
            ..Outcome::failed(Status::TooLarge, ending, message)
        };
    }
    if cancel.load(Ordering::Relaxed) {
        return cancelled();
    }
    let resampled = match rate {
        Some(r) => match match model {
            Some(m) => planner::resample::resample_on(m, &plan, r),
            None => planner::resample::resample(&plan, r),
        } {
            Ok(p) => Some(p),
            Err(e) => return Outcome::failed(Status::Internal, Ending::Internal, e.to_string()),
        },
        None => None,
    };
    let sent = resampled.as_ref().unwrap_or(&plan);
    if sent.samples.len() > MAX_SAMPLES {
        // reply_samples is exact; this guards against a change of resample's instants.
        let message = format!(
            "the plan has {} samples, the service returns at most {MAX_SAMPLES}",
            sent.samples.len()
        );
        let ending = Ending::TooLarge {
            before_resampling: false,
        };
        return Outcome::failed(Status::TooLarge, ending, message);
    }
    let s = &sent.summary;
    let header = PlanResponseHeader {
        protocol_version: PROTOCOL_VERSION,
        request_id: 0,
        sample_count: sent.samples.len() as u64,
        joint_count: sent.robot.joint_names.len() as u32,
        message_len: 0,
        duration_s: s.duration_s,
        path_length_m: s.path_length_m,
        min_s_long: s.min_s_long,
        min_s_lat: s.min_s_lat,
        min_stop_s_long: s.min_stop_s_long,
        min_stop_s_lat: s.min_stop_s_lat,
        compute_time_s: 0.0,
        max_torque_ratio: s.max_torque_ratio,
        min_air_clearance_m: s.min_air_clearance_m.unwrap_or(-1.0),
        message: [0; crate::wire::MESSAGE_BYTES],
        plan_id: 0,
        ..header
    };
    let samples: Arc<Vec<PlanSample>> =
        Arc::new(sent.samples.iter().map(PlanSample::from).collect());
    let note = match rate {
        Some(r) => format!("{} samples at {r} Hz", samples.len()),
        None => format!("{} samples", samples.len()),
    };
    Outcome {
        reply: Reply { header, samples },
        ending: Ending::Ok {
            resampled: resampled.is_some(),
        },
        sent: resampled,
        own: Some(plan),
        scenario: None,
        note,
    }
}
