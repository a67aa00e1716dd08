//! The controller's script, shared by `examples/controller.rs` and the service test that runs
//! it against a `planner-cli serve` process. It streams the wall plan at a 250 Hz control
//! tick in simulated time (the server resamples every reply on that grid, `rate_hz`) and, at
//! the scripted instants, changes the conditions: a measured force jump and a feed override
//! are each replanned for a switch instant a few ticks ahead, and the controller goes on with
//! the old trajectory until then; a reply that arrives after its switch instant (its round
//! trip counted on the simulated clock) is dropped, the old trajectory goes on, and the replan
//! is asked again further ahead. An emergency stop is followed by a resume from rest where the
//! planned stop ends. It checks what it executed: every tick once, q and q̇ identical at every
//! switch (to 1e-9), and continuous from tick to tick.

use std::time::Duration;

use plan_service::client::PlanClient;
use plan_service::wire::{
    changes, from, overrides, transition_kind, PlanRequest, PlanResponseHeader, PlanSample,
    ReplanRequest, Status,
};

/// The control tick (Hz).
pub const RATE_HZ: f64 = 250.0;

/// Replans asked for one change at most (each further ahead than the last).
const MAX_ATTEMPTS: usize = 6;

/// Joint-space tolerance of a switch: the new trajectory's first sample against the old one's
/// at the same tick.
pub const JOIN_TOL: f64 = 1e-9;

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
    /// How many ticks ahead of the change the first replan asks to switch (1: 4 ms, less
    /// than a replan's round trip, so that reply is late and dropped).
    pub first_lead_ticks: usize,
}

impl Default for Script {
    /// 80 → 120 N at 10 s, 50 % feed at 15 s, e-stop at 20 s; the first replan of each
    /// change asked one tick ahead.
    fn default() -> Script {
        Script {
            force_at_s: 10.0,
            force_n: 120.0,
            feed_at_s: 15.0,
            feed_percent: 50.0,
            stop_at_s: 20.0,
            first_lead_ticks: 1,
        }
    }
}

/// One replan asked for: when, for which switch, when its reply came (ticks of the control
/// clock) and whether it was taken.
#[derive(Debug, Clone, Copy)]
pub struct Attempt {
    pub asked_tick: usize,
    pub switch_tick: usize,
    pub arrived_tick: usize,
    pub round_trip: Duration,
    pub taken: bool,
}

/// One trajectory the controller executed (from its first tick until the next switch or its
/// end), and the replans asked for it.
#[derive(Debug, Clone)]
pub struct Step {
    pub what: String,
    pub header: PlanResponseHeader,
    pub attempts: Vec<Attempt>,
    /// Its first sample (the switch) and the last it executed.
    pub first: PlanSample,
    pub last: PlanSample,
    /// Worst margins (%) over the samples the controller executed of it.
    pub executed_min_margin: f64,
    pub executed_min_stop_margin: f64,
}

/// What the controller did.
#[derive(Debug, Clone)]
pub struct Run {
    pub steps: Vec<Step>,
    /// The sample it sent at every tick, in order; an e-stop is a gap between two of them.
    pub executed: Vec<PlanSample>,
    /// Where the e-stop's gap is: the index in `executed` of the first sample after it.
    pub stop_gap: Option<usize>,
    /// Largest |Δq|, |Δq̇| between the old and the new trajectory at a switch.
    pub max_switch_gap: f64,
}

/// A trajectory on the control grid: its samples and where its first one is on the clock.
struct Trajectory {
    header: PlanResponseHeader,
    samples: Vec<PlanSample>,
    first_tick: usize,
}

impl Trajectory {
    fn new(header: PlanResponseHeader, samples: Vec<PlanSample>) -> Result<Self, String> {
        let first = samples.first().ok_or("a reply without samples")?;
        let first_tick = (first.t * RATE_HZ).round() as usize;
        if (first.t - tick_t(first_tick)).abs() > 1e-9 {
            return Err(format!(
                "the reply starts off the control grid, at t = {} s",
                first.t
            ));
        }
        Ok(Trajectory {
            header,
            samples,
            first_tick,
        })
    }

    /// Its sample at `tick` (None past its end).
    fn at(&self, tick: usize) -> Option<&PlanSample> {
        self.samples.get(tick.checked_sub(self.first_tick)?)
    }

    fn last_tick(&self) -> usize {
        self.first_tick + self.samples.len() - 1
    }
}

/// The instant of a tick, as the server's resampling computes its grid.
fn tick_t(tick: usize) -> f64 {
    tick as f64 * (1.0 / RATE_HZ)
}

/// The controller's state: the clock, what it executed, the trajectory it follows.
struct Controller {
    tick: usize,
    executed: Vec<PlanSample>,
    steps: Vec<Step>,
    max_switch_gap: f64,
}

impl Controller {
    /// Sends the current trajectory's samples up to `until` (exclusive).
    fn play(&mut self, traj: &Trajectory, until: usize) -> Result<(), String> {
        while self.tick < until {
            let s = traj.at(self.tick).ok_or_else(|| {
                format!(
                    "the trajectory ends at t = {:.3} s, before tick {until}",
                    traj.samples[traj.samples.len() - 1].t
                )
            })?;
            self.executed.push(*s);
            self.tick += 1;
        }
        Ok(())
    }

    /// Closes the step of `traj` (its samples from `from` in `executed`) with `what` it was.
    fn close(&mut self, what: &str, traj: &Trajectory, from: usize, attempts: Vec<Attempt>) {
        let run = &self.executed[from..];
        let min = |f: fn(&PlanSample) -> f64| run.iter().map(f).fold(f64::INFINITY, f64::min);
        self.steps.push(Step {
            what: what.to_string(),
            header: traj.header,
            attempts,
            first: traj.samples[0],
            last: run[run.len() - 1],
            executed_min_margin: min(|s| s.s_long.min(s.s_lat)),
            executed_min_stop_margin: min(|s| s.stop_s_long.min(s.stop_s_lat)),
        });
    }
}

/// Runs the script against the server of `prefix` on `wall_yaml` (its robot path relative
/// to the server's root); prints every step and returns what it did.
pub fn run(prefix: Option<&str>, wall_yaml: &str, script: &Script) -> Result<Run, String> {
    let timeout = Duration::from_secs(60);
    let mut client = PlanClient::connect(prefix).map_err(|e| e.to_string())?;
    let mut req = PlanRequest::new(client.next_request_id(), wall_yaml)?;
    req.overrides |= overrides::RATE;
    req.rate_hz = RATE_HZ;
    let reply = client.request(&req, timeout).map_err(|e| e.to_string())?;
    if reply.status() != Some(Status::Ok) {
        return Err(format!(
            "plan refused: {}: {}",
            Status::name(reply.header.status),
            reply.header.message()
        ));
    }
    report("the plan", &reply.header, &reply.samples, None);
    let mut traj = Trajectory::new(reply.header, reply.samples)?;
    let mut c = Controller {
        tick: traj.first_tick,
        executed: Vec::new(),
        steps: Vec::new(),
        max_switch_gap: 0.0,
    };
    let (mut what, mut step_from, mut stop_gap) = ("the plan".to_string(), 0, None);
    let mut attempts = Vec::new();
    let events = [
        (script.force_at_s, Event::Force(script.force_n)),
        (script.feed_at_s, Event::Feed(script.feed_percent)),
        (script.stop_at_s, Event::EmergencyStop),
    ];
    for (at_s, event) in events {
        let event_tick = (at_s * RATE_HZ).round() as usize;
        c.play(&traj, event_tick)?;
        let s = traj.at(c.tick).ok_or("no sample at the event's tick")?;
        println!(
            "t = {:.3} s, s = {:.4}, ṡ = {:.4}: {} → replan",
            s.t,
            s.s,
            s.sd,
            event.describe()
        );
        let (new, tried) = match event {
            Event::EmergencyStop => {
                // The drives brake as planned; at rest, the rest of the job from there.
                let mut r =
                    ReplanRequest::at_time(client.next_request_id(), traj.header.plan_id, s.t);
                event.apply(&mut r);
                with_rate(&mut r);
                let started = std::time::Instant::now();
                let reply = client.replan(&r, timeout).map_err(|e| e.to_string())?;
                accepted(&reply.header)?;
                report(
                    "resume",
                    &reply.header,
                    &reply.samples,
                    Some(started.elapsed()),
                );
                let new = Trajectory::new(reply.header, reply.samples)?;
                // From rest where the stop ends: the reply's first tick is the next from there.
                let stop_end = s.t + reply.header.stop_duration_s;
                let first = new.samples[0].t;
                if reply.header.resumed != 1
                    || !(first >= stop_end - 1e-9 && first < stop_end + 1.0 / RATE_HZ + 1e-9)
                {
                    return Err(format!(
                        "the resume starts at t = {first} s, the stop ends at {stop_end} s"
                    ));
                }
                c.close(&what, &traj, step_from, std::mem::take(&mut attempts));
                stop_gap = Some(c.executed.len());
                c.tick = new.first_tick;
                (new, Vec::new())
            }
            Event::Force(_) | Event::Feed(_) => {
                let change = |r: &mut ReplanRequest| event.apply(r);
                let (new, tried) = switch_ahead(&mut client, &mut c, &traj, change, script)?;
                c.close(&what, &traj, step_from, std::mem::take(&mut attempts));
                (new, tried)
            }
        };
        what = event.what(tick_t(new.first_tick));
        step_from = c.executed.len();
        attempts = tried;
        traj = new;
    }
    c.play(&traj, traj.last_tick() + 1)?;
    c.close(&what, &traj, step_from, attempts);
    let run = Run {
        steps: c.steps,
        executed: c.executed,
        stop_gap,
        max_switch_gap: c.max_switch_gap,
    };
    summary(&run);
    check_continuity(&run)?;
    Ok(run)
}

/// A force or feed change (`change` sets it in a request): replans for a switch `lead` ticks ahead while the old trajectory
/// goes on; a reply later than its switch is dropped and asked for again further ahead. The
/// new trajectory from its switch tick (the controller's clock is there), and every attempt.
fn switch_ahead(
    client: &mut PlanClient,
    c: &mut Controller,
    traj: &Trajectory,
    change: impl Fn(&mut ReplanRequest),
    script: &Script,
) -> Result<(Trajectory, Vec<Attempt>), String> {
    let mut lead = script.first_lead_ticks.max(1);
    let mut tried = Vec::new();
    for _ in 0..MAX_ATTEMPTS {
        let switch_tick = c.tick + lead;
        let mut r = ReplanRequest::at_time(
            client.next_request_id(),
            traj.header.plan_id,
            tick_t(switch_tick),
        );
        change(&mut r);
        with_rate(&mut r);
        let started = std::time::Instant::now();
        let reply = client
            .replan(&r, Duration::from_secs(60))
            .map_err(|e| e.to_string())?;
        let round_trip = started.elapsed();
        accepted(&reply.header)?;
        // The simulated clock went on while the reply was on its way.
        let ticks = (round_trip.as_secs_f64() * RATE_HZ).ceil() as usize;
        let arrived_tick = c.tick + ticks.max(1);
        let taken = arrived_tick <= switch_tick;
        tried.push(Attempt {
            asked_tick: c.tick,
            switch_tick,
            arrived_tick,
            round_trip,
            taken,
        });
        if !taken {
            println!(
                "  replan for t = {:.3} s arrived at t = {:.3} s ({:.2} ms round trip): late, dropped; the old trajectory goes on",
                tick_t(switch_tick),
                tick_t(arrived_tick),
                round_trip.as_secs_f64() * 1e3
            );
            c.play(traj, arrived_tick)?;
            lead = 2 * ticks + 1;
            continue;
        }
        report("replan", &reply.header, &reply.samples, Some(round_trip));
        c.play(traj, switch_tick)?;
        let new = Trajectory::new(reply.header, reply.samples)?;
        let (old, first) = (
            traj.at(switch_tick).ok_or("the old trajectory ended")?,
            &new.samples[0],
        );
        if new.first_tick != switch_tick || old.t != first.t {
            return Err(format!(
                "the replan for t = {} s starts at t = {} s",
                old.t, first.t
            ));
        }
        let gap = (0..8)
            .map(|k| {
                (old.q[k] - first.q[k])
                    .abs()
                    .max((old.qd[k] - first.qd[k]).abs())
            })
            .fold(0.0, f64::max);
        c.max_switch_gap = c.max_switch_gap.max(gap);
        if gap > JOIN_TOL {
            return Err(format!(
                "the switch at t = {} s jumps by {gap:e} in q or q̇",
                old.t
            ));
        }
        return Ok((new, tried));
    }
    Err(format!(
        "no replan arrived before its switch in {MAX_ATTEMPTS} attempts"
    ))
}

/// Every reply at the control rate.
fn with_rate(r: &mut ReplanRequest) {
    r.changes |= changes::RATE;
    r.rate_hz = RATE_HZ;
}

/// Ok (every limit kept) or UnsafeFromHere (a transition the controller is told about, here
/// executed as a demo); anything else stops the run.
fn accepted(h: &PlanResponseHeader) -> Result<(), String> {
    match Status::from_code(h.status) {
        Some(Status::Ok | Status::UnsafeFromHere) => Ok(()),
        _ => Err(format!(
            "replan refused: {}: {}",
            Status::name(h.status),
            h.message()
        )),
    }
}

/// What was executed is one motion: every tick once (an e-stop aside), the same instant only
/// at the trajectory's final one, and q continuous from tick to tick — each step within the
/// trapezoid of the two q̇ by the q̈ they carry.
pub fn check_continuity(run: &Run) -> Result<(), String> {
    let dt = 1.0 / RATE_HZ;
    for (i, w) in run.executed.windows(2).enumerate() {
        if run.stop_gap == Some(i + 1) {
            continue;
        }
        let (a, b) = (&w[0], &w[1]);
        let step = b.t - a.t;
        let last = i + 2 == run.executed.len();
        if !((step - dt).abs() <= 1e-9 || (last && step > 0.0 && step <= dt)) {
            return Err(format!("ticks at t = {} s and {} s", a.t, b.t));
        }
        for k in 0..8 {
            let trapezoid = 0.5 * step * (a.qd[k] + b.qd[k]);
            let bound = step * step * a.qdd[k].abs().max(b.qdd[k].abs()) + 1e-9;
            if (b.q[k] - a.q[k] - trapezoid).abs() > bound {
                return Err(format!(
                    "joint {k} jumps between t = {} s and {} s: Δq {} against q̇ {} → {}",
                    a.t,
                    b.t,
                    b.q[k] - a.q[k],
                    a.qd[k],
                    b.qd[k]
                ));
            }
        }
    }
    Ok(())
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

    /// Sets the event's change in a replan request (an e-stop's: resume where it ends).
    fn apply(&self, r: &mut ReplanRequest) {
        match *self {
            Event::Force(n) => {
                r.changes |= changes::NORMAL_FORCE;
                r.normal_force_n = n;
            }
            Event::Feed(f) => {
                r.changes |= changes::FEED;
                r.feed_percent = f;
            }
            Event::EmergencyStop => r.from = from::RESUME,
        }
    }

    /// The trajectory this event leads to, from `t`.
    fn what(&self, t: f64) -> String {
        match self {
            Event::Force(n) => format!("normal force {n} N from t = {t:.3} s"),
            Event::Feed(f) => format!("feed override {f} % from t = {t:.3} s"),
            Event::EmergencyStop => format!("resume at rest from t = {t:.3} s"),
        }
    }
}

/// A reply: how it starts and its margins (and a transition it begins with).
fn report(what: &str, h: &PlanResponseHeader, samples: &[PlanSample], took: Option<Duration>) {
    let first = &samples[0];
    if h.resumed == 1 {
        println!(
            "  the planned stop: {:.4} m in {:.3} s, worst margin {:.2} %; at rest at s = {:.4}, t = {:.3} s",
            h.stop_length, h.stop_duration_s, h.stop_min_margin_percent, first.s, first.t
        );
    }
    let took = took.map_or(String::new(), |d| {
        format!(" in {:.2} ms round trip", d.as_secs_f64() * 1e3)
    });
    println!(
        "  {what} {} ({}{took}): {} samples at {RATE_HZ} Hz from t = {:.3} s (ṡ = {:.4}), {:.2} s; margins ≥ {:.2} / {:.2} %, stop margins ≥ {:.2} / {:.2} %",
        h.plan_id,
        Status::name(h.status),
        samples.len(),
        first.t,
        first.sd,
        h.duration_s,
        h.min_s_long,
        h.min_s_lat,
        h.min_stop_s_long,
        h.min_stop_s_lat
    );
    if h.transition_kind != transition_kind::NONE {
        let kind = match h.transition_kind {
            transition_kind::SLOWING_DOWN => "slowing down to the new feed",
            transition_kind::BELOW_CRITICAL => "every row relaxed",
            transition_kind::STOP_BRAKING => "braking at the e-stop's rate",
            _ => "an unknown transition",
        };
        let limits = if h.status == Status::Ok as u32 {
            "every limit kept".to_string()
        } else {
            format!("NOT every limit kept: {}", h.message())
        };
        println!(
            "  it begins {kind} for {:.3} s over {:.4} of path ({limits}): worst margin {:.2} %, worst stop margin {:.2} %",
            h.transition_time_s,
            h.transition_length,
            h.transition_worst_margin_percent,
            h.transition_worst_stop_margin_percent
        );
    }
}

/// What was executed, trajectory by trajectory.
fn summary(run: &Run) {
    let end = run.executed[run.executed.len() - 1];
    let dropped = run
        .steps
        .iter()
        .flat_map(|s| &s.attempts)
        .filter(|a| !a.taken)
        .count();
    println!(
        "done at t = {:.3} s (the original plan ended at {:.3} s); {} ticks sent, {dropped} late replies dropped, switches within {:.1e} in q and q̇; executed:",
        end.t,
        run.steps[0].header.duration_s,
        run.executed.len(),
        run.max_switch_gap
    );
    for s in &run.steps {
        println!(
            "  {} (plan {}, {}): t = {:.3} → {:.3} s, worst margin {:.2} %, worst stop margin {:.2} %",
            s.what,
            s.header.plan_id,
            Status::name(s.header.status),
            s.first.t,
            s.last.t,
            s.executed_min_margin,
            s.executed_min_stop_margin
        );
        for a in &s.attempts {
            println!(
                "    asked at t = {:.3} s to switch at {:.3} s: the reply came at {:.3} s ({:.2} ms), {}",
                tick_t(a.asked_tick),
                tick_t(a.switch_tick),
                tick_t(a.arrived_tick),
                a.round_trip.as_secs_f64() * 1e3,
                if a.taken { "taken" } else { "late, dropped" }
            );
        }
    }
}
