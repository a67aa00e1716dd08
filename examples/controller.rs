//! A robot controller talking to the plan service: it requests the bundled wall plan resampled
//! at 1 kHz, plays it back in simulated time, triggers an emergency stop at a chosen instant and
//! executes the category-1 stop (constant deceleration over d_stop along the path) from the
//! plan's own data.
//!
//! Start a server first: `planner-cli serve --root examples`, then
//! `cargo run --release -p plan-service --example controller -- [STOP_AT_S] [--prefix P]`.

use std::time::Duration;

use plan_service::client::PlanClient;
use plan_service::wire::{overrides, PlanRequest, PlanSample, Status};

const RATE_HZ: f64 = 1000.0;

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("controller: {e}");
            std::process::ExitCode::from(2)
        }
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let stop_at: f64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(5.0);
    let prefix = args
        .iter()
        .position(|a| a == "--prefix")
        .and_then(|i| args.get(i + 1))
        .cloned();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/wall.yaml");
    let yaml = std::fs::read_to_string(&root).map_err(|e| format!("{}: {e}", root.display()))?;
    let d_stop = yaml
        .lines()
        .find_map(|l| l.trim().strip_prefix("stop_distance_m:"))
        .and_then(|v| v.split('#').next()?.trim().parse::<f64>().ok())
        .ok_or("examples/wall.yaml has no limits.stop_distance_m")?;

    let mut client = PlanClient::connect(prefix.as_deref()).map_err(|e| e.to_string())?;
    let mut req = PlanRequest::new(client.next_request_id(), &yaml)?;
    req.overrides |= overrides::RATE;
    req.rate_hz = RATE_HZ;
    let reply = client
        .request(&req, Duration::from_secs(30))
        .map_err(|e| e.to_string())?;
    if reply.status() != Some(Status::Ok) {
        return Err(format!(
            "plan refused: {:?}: {}",
            reply.status(),
            reply.header.message()
        ));
    }
    let plan = &reply.samples;
    println!(
        "received plan {}: {} samples at {RATE_HZ} Hz, {:.2} s, minimum stop margins {:.1} / {:.1} %",
        reply.header.request_id,
        plan.len(),
        reply.header.duration_s,
        reply.header.min_stop_s_long,
        reply.header.min_stop_s_lat
    );

    // Play back in simulated time at 1 kHz until the emergency stop is pressed.
    let k_stop = ((stop_at * RATE_HZ) as usize).min(plan.len().saturating_sub(1));
    let mut max_speed: f64 = 0.0;
    for s in &plan[..=k_stop] {
        max_speed = max_speed.max(s.sd);
    }
    let at = &plan[k_stop];
    println!(
        "played {:.3} s (peak tool speed {:.3} m/s); EMERGENCY STOP at t = {:.3} s: s = {:.4} m, v = {:.4} m/s, leg {}",
        at.t, max_speed, at.t, at.s, at.sd, at.leg
    );

    // Category-1 stop along the path: v(t) = v0 − a·t with a = v0²/(2 d), d = min(d_stop, rest of the leg).
    let leg_end = plan
        .iter()
        .skip(k_stop)
        .take_while(|s| s.leg == at.leg)
        .last()
        .map_or(at.s, |s| s.s);
    let d = d_stop.min(leg_end - at.s);
    if at.sd <= 0.0 || d <= 0.0 {
        println!(
            "the tool is at rest: nothing to brake; holding {}",
            fmt_q(at, reply.header.joint_count)
        );
        return Ok(());
    }
    let a = at.sd * at.sd / (2.0 * d);
    let (mut t, mut x, mut v) = (0.0, 0.0, at.sd);
    let dt = 1.0 / RATE_HZ;
    let mut steps = 0;
    while v > 0.0 {
        let v_next = (v - a * dt).max(0.0);
        x += 0.5 * (v + v_next) * dt;
        v = v_next;
        t += dt;
        steps += 1;
    }
    let rest = pose_at(plan, k_stop, at.s + x.min(d));
    println!(
        "braked at {:.3} m/s² for {:.3} s ({} control steps) over {:.4} m (planned stop distance {:.4} m)",
        a, t, steps, x, d
    );
    println!(
        "at rest at s = {:.4} m, tool at ({:.4}, {:.4}, {:.4}); joints {}",
        at.s + x,
        rest.tool_position[0],
        rest.tool_position[1],
        rest.tool_position[2],
        fmt_q(&rest, reply.header.joint_count)
    );
    println!(
        "the plan guarantees this stop keeps S_long ≥ {:.2} % and S_lat ≥ {:.2} %",
        at.stop_s_long, at.stop_s_lat
    );
    Ok(())
}

/// The plan's state at path position `s` (linear between the samples around it).
fn pose_at(plan: &[PlanSample], from: usize, s: f64) -> PlanSample {
    let mut k = from;
    while k + 1 < plan.len() && plan[k + 1].s <= s && plan[k + 1].leg == plan[from].leg {
        k += 1;
    }
    let (a, b) = (&plan[k], &plan[(k + 1).min(plan.len() - 1)]);
    let f = if b.s > a.s {
        ((s - a.s) / (b.s - a.s)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut out = *a;
    for i in 0..8 {
        out.q[i] = a.q[i] + (b.q[i] - a.q[i]) * f;
    }
    for i in 0..3 {
        out.tool_position[i] = a.tool_position[i] + (b.tool_position[i] - a.tool_position[i]) * f;
    }
    out
}

fn fmt_q(s: &PlanSample, n: u32) -> String {
    let v: Vec<String> = s.q[..n as usize]
        .iter()
        .map(|x| format!("{x:+.4}"))
        .collect();
    format!("[{}]", v.join(", "))
}
