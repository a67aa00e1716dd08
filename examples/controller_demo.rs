//! The controller's script, shared by `examples/controller.rs` and the service test that runs
//! it against a `planner-cli serve` process: it plays the wall plan with a 1 kHz control tick
//! in simulated time and, at the scripted instants, asks the server to replan from the moving
//! state — a measured force jump, a feed override, an emergency stop and the resume after it —
//! and continues on each new trajectory. Every step is printed with its margins.
//!
//! It asks for the planner's own samples (no `rate_hz`) and takes the state at each tick from
//! them by the plan's time law (s̈ constant between samples): resampling a whole remainder at
//! 1 kHz would cost the server far more than the replan itself (a stop evaluation per sample).

use std::time::Duration;

use plan_service::client::PlanClient;
use plan_service::wire::{
    changes, from, replan_outcome, transition_kind, PlanRequest, PlanResponseHeader, PlanSample,
    ReplanRequest, Status,
};

/// The control tick (Hz).
pub const RATE_HZ: f64 = 1000.0;

/// What happens, and when (s on the plan's clock).
#[derive(Debug, Clone, Copy)]
pub struct Script {
    /// The measured normal force jumps to `force_n` at `force_at_s`.
    pub force_at_s: f64,
    pub force_n: f64,
    /// The operator turns the feed override to `feed_percent` at `feed_at_s`.
    pub feed_at_s: f64,
    pub feed_percent: f64,
    /// The emergency stop is pressed at `stop_at_s`; the controller resumes once at rest.
    pub stop_at_s: f64,
}

impl Default for Script {
    /// Issue 13's demo: 80 → 120 N at 10 s, 50 % feed at 15 s, e-stop at 20 s.
    fn default() -> Script {
        Script {
            force_at_s: 10.0,
            force_n: 120.0,
            feed_at_s: 15.0,
            feed_percent: 50.0,
            stop_at_s: 20.0,
        }
    }
}

/// One trajectory the controller executed (from `start_t` until the next switch or its end).
#[derive(Debug, Clone)]
pub struct Step {
    pub what: String,
    pub header: PlanResponseHeader,
    /// The controller's state when it asked (t, s, ṡ at the tick, leg), and the new
    /// trajectory's first sample.
    pub asked_at: Option<Tick>,
    pub first: PlanSample,
    /// The new trajectory's last sample.
    pub last: PlanSample,
    /// Worst margins (%) over the samples the controller executed of it.
    pub executed_min_margin: f64,
    pub executed_min_stop_margin: f64,
}

/// The state at a control tick.
#[derive(Debug, Clone, Copy)]
pub struct Tick {
    pub t: f64,
    pub leg: u32,
    pub s: f64,
    pub sd: f64,
}

/// The state at instant `t` on a trajectory: the last sample at or before it advanced by its
/// s̈ (at rest at a leg's last sample); its index.
pub fn state_at(samples: &[PlanSample], t: f64) -> (usize, Tick) {
    let k = samples.partition_point(|s| s.t <= t).saturating_sub(1);
    let a = &samples[k];
    let leg_ends = samples.get(k + 1).is_none_or(|b| b.leg != a.leg);
    let tau = (t - a.t).max(0.0);
    let (ds, sd) = if leg_ends {
        (0.0, 0.0)
    } else {
        (
            a.sd * tau + 0.5 * a.sdd * tau * tau,
            (a.sd + a.sdd * tau).max(0.0),
        )
    };
    let tick = Tick {
        t,
        leg: a.leg,
        s: a.s + ds,
        sd,
    };
    (k, tick)
}

/// Runs the script against the server of `prefix` on `wall_yaml` (its robot path relative
/// to the server's root); prints every step and returns them.
pub fn run(prefix: Option<&str>, wall_yaml: &str, script: &Script) -> Result<Vec<Step>, String> {
    let timeout = Duration::from_secs(60);
    let mut client = PlanClient::connect(prefix).map_err(|e| e.to_string())?;
    let req = PlanRequest::new(client.next_request_id(), wall_yaml)?;
    let reply = client.request(&req, timeout).map_err(|e| e.to_string())?;
    if reply.status() != Some(Status::Ok) {
        return Err(format!(
            "plan refused: {}: {}",
            Status::name(reply.header.status),
            reply.header.message()
        ));
    }
    println!(
        "plan {}: {} samples, {:.2} s; margins ≥ {:.2} / {:.2} %, stop margins ≥ {:.2} / {:.2} %",
        reply.header.plan_id,
        reply.samples.len(),
        reply.header.duration_s,
        reply.header.min_s_long,
        reply.header.min_s_lat,
        reply.header.min_stop_s_long,
        reply.header.min_stop_s_lat
    );
    let mut steps = Vec::new();
    let mut current = (reply.header, reply.samples);
    let mut what = "the plan".to_string();
    let mut asked_at = None;
    // Legs count from 0 in every remainder: the original's leg is this much more.
    let mut leg_offset = 0;
    let events = [
        (script.force_at_s, Event::Force(script.force_n)),
        (script.feed_at_s, Event::Feed(script.feed_percent)),
        (script.stop_at_s, Event::EmergencyStop),
    ];
    for (at_s, event) in events {
        let (header, samples) = &current;
        // Play until the event's control tick.
        let tick = (at_s * RATE_HZ).round() / RATE_HZ;
        let (t0, t1) = (samples[0].t, samples[samples.len() - 1].t);
        if !(tick >= t0 && tick < t1) {
            return Err(format!(
                "the trajectory runs from {t0:.3} s to {t1:.3} s: no tick at {at_s} s"
            ));
        }
        let (k, state) = state_at(samples, tick);
        steps.push(step(&what, header, asked_at, &samples[..=k]));
        let mut r = ReplanRequest::at_time(client.next_request_id(), header.plan_id, state.t);
        match event {
            Event::Force(n) => {
                r.changes |= changes::NORMAL_FORCE;
                r.normal_force_n = n;
                what = format!("normal force {n} N from t = {:.3} s", state.t);
            }
            Event::Feed(f) => {
                r.changes |= changes::FEED;
                r.feed_percent = f;
                what = format!("feed override {f} % from t = {:.3} s", state.t);
            }
            Event::EmergencyStop => {
                r.from = from::RESUME;
                what = format!("resume after the emergency stop at t = {:.3} s", state.t);
            }
        }
        println!(
            "t = {:.3} s, leg {} of the plan, s = {:.4}, ṡ = {:.4}: {} → replan",
            state.t,
            state.leg + leg_offset,
            state.s,
            state.sd,
            event.describe()
        );
        let started = std::time::Instant::now();
        let reply = client.replan(&r, timeout).map_err(|e| e.to_string())?;
        let took = started.elapsed();
        let status = reply.status();
        if !matches!(status, Some(Status::Ok | Status::UnsafeFromHere)) {
            return Err(format!(
                "replan refused: {}: {}",
                Status::name(reply.header.status),
                reply.header.message()
            ));
        }
        report(&reply.header, &reply.samples, took);
        leg_offset += reply.header.first_leg;
        asked_at = Some(state);
        current = (reply.header, reply.samples);
    }
    let (header, samples) = &current;
    steps.push(step(&what, header, asked_at, samples));
    let end = samples[samples.len() - 1];
    println!(
        "done at t = {:.3} s (the original plan ended at {:.3} s); executed:",
        end.t, steps[0].header.duration_s
    );
    for s in &steps {
        let asked = s
            .asked_at
            .map_or(String::new(), |a| format!(", asked at t = {:.3} s", a.t));
        println!(
            "  {} (plan {}, {}{asked}): t = {:.3} → {:.3} s, worst margin {:.2} %, worst stop margin {:.2} %",
            s.what,
            s.header.plan_id,
            Status::name(s.header.status),
            s.first.t,
            s.last.t,
            s.executed_min_margin,
            s.executed_min_stop_margin
        );
    }
    Ok(steps)
}

#[derive(Clone, Copy)]
enum Event {
    Force(f64),
    Feed(f64),
    EmergencyStop,
}

impl Event {
    fn describe(&self) -> String {
        match self {
            Event::Force(n) => format!("measured normal force {n} N"),
            Event::Feed(f) => format!("feed override {f} %"),
            Event::EmergencyStop => "EMERGENCY STOP".into(),
        }
    }
}

fn step(
    what: &str,
    header: &PlanResponseHeader,
    asked_at: Option<Tick>,
    executed: &[PlanSample],
) -> Step {
    let min = |f: fn(&PlanSample) -> f64| executed.iter().map(f).fold(f64::INFINITY, f64::min);
    Step {
        what: what.to_string(),
        header: *header,
        asked_at,
        first: executed[0],
        last: executed[executed.len() - 1],
        executed_min_margin: min(|s| s.s_long.min(s.s_lat)),
        executed_min_stop_margin: min(|s| s.stop_s_long.min(s.stop_s_lat)),
    }
}

/// What the new trajectory is, with its margins.
fn report(h: &PlanResponseHeader, samples: &[PlanSample], took: Duration) {
    let first = &samples[0];
    if h.resumed == 1 {
        println!(
            "  the planned stop: {:.4} m in {:.3} s, worst margin {:.2} %; at rest at s = {:.4}, t = {:.3} s",
            h.stop_length, h.stop_duration_s, h.stop_min_margin_percent, first.s, first.t
        );
    }
    println!(
        "  plan {} ({} in {:.2} ms round trip): {} samples from t = {:.3} s (ṡ = {:.4}), {:.2} s; margins ≥ {:.2} / {:.2} %, stop margins ≥ {:.2} / {:.2} %",
        h.plan_id,
        Status::name(h.status),
        took.as_secs_f64() * 1e3,
        samples.len(),
        first.t,
        first.sd,
        h.duration_s,
        h.min_s_long,
        h.min_s_lat,
        h.min_stop_s_long,
        h.min_stop_s_lat
    );
    if h.replan_outcome == replan_outcome::UNSAFE_FROM_HERE {
        let kind = match h.transition_kind {
            transition_kind::SLOWING_DOWN => "slowing down to the new feed",
            transition_kind::BELOW_CRITICAL => "below the critical line",
            _ => "unknown transition",
        };
        println!(
            "  NOT ADMISSIBLE FROM HERE: {kind} for {:.3} s over {:.4} of path (critical line moved out by {:.3} points): worst margin {:.2} %, worst stop margin {:.2} %",
            h.transition_time_s,
            h.transition_length,
            h.transition_relaxed_by_percent,
            h.transition_worst_margin_percent,
            h.transition_worst_stop_margin_percent
        );
    }
}
