//! `planner-cli serve` (the plan service) and `planner-cli request` (a client).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Result;
use plan_service::client::PlanClient;
use plan_service::server::{root_dir, serve, ServerOptions};
use plan_service::wire::{overrides, PlanRequest, Status};

#[derive(clap::Args)]
pub struct ServeArgs {
    /// iceoryx2 domain prefix (isolates independent setups on one machine).
    #[arg(long)]
    prefix: Option<String>,
    /// Directory relative robot paths of inline scenarios are resolved against.
    #[arg(long, default_value = ".")]
    root: PathBuf,
    /// Log every plan to this MCAP file (must not exist yet).
    #[arg(long)]
    mcap: Option<PathBuf>,
    /// Replies kept for repeated identical requests.
    #[arg(long, default_value_t = 8)]
    cache: usize,
    /// Plans kept for replan requests (the last ones served or replanned, each prepared for
    /// replanning once); 0: none.
    #[arg(long, default_value_t = 8)]
    keep_plans: usize,
    /// Threads that plan (default: one per core); requests beyond them wait in a queue.
    #[arg(long)]
    workers: Option<usize>,
    /// Compute budget of one request (ms): past it the reply is Status::Timeout and the
    /// computation is cancelled.
    #[arg(long, default_value_t = 2000)]
    max_compute_ms: u64,
    /// No line per request on stderr.
    #[arg(long)]
    quiet: bool,
}

pub fn run_serve(args: &ServeArgs) -> Result<ExitCode> {
    if args.workers == Some(0) {
        anyhow::bail!("--workers: must be at least 1");
    }
    if args.max_compute_ms == 0 {
        anyhow::bail!("--max-compute-ms: must be at least 1");
    }
    // This process only serves: glibc is to give memory back after big plans.
    plan_service::server::tune_allocator();
    let mut log = match &args.mcap {
        Some(p) => Some(plan_log::PlanLog::create(p)?),
        None => None,
    };
    let opts = ServerOptions {
        prefix: args.prefix.clone(),
        cache_entries: args.cache,
        keep_plans: args.keep_plans,
        workers: args.workers.unwrap_or(0),
        max_compute: Duration::from_millis(args.max_compute_ms),
        log_requests: !args.quiet,
        ..ServerOptions::new(root_dir(&args.root))
    };
    eprintln!(
        "serving '{}' and '{}' (prefix {:?}, root {}, {} workers, compute budget {} ms, {} plans kept for replans); SIGTERM or SIGINT stops",
        plan_service::SERVICE_NAME,
        plan_service::REPLAN_SERVICE_NAME,
        args.prefix,
        opts.root.display(),
        match opts.workers {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        },
        args.max_compute_ms,
        args.keep_plans
    );
    let mut write = |req: &serde_json::Value, plan: &planner::Plan| match log.as_mut() {
        Some(l) => l.write_plan(req, plan).map_err(|e| e.to_string()),
        None => Ok(()),
    };
    let on_plan: Option<plan_service::server::OnPlan<'_>> = match args.mcap {
        Some(_) => Some(&mut write),
        None => None,
    };
    let stats = serve(&opts, on_plan)?;
    // Signals end `serve` normally, so the log is finished (summary, footer) here.
    if let Some(l) = log {
        l.finish()?;
    }
    eprintln!("stopped: {stats}");
    Ok(ExitCode::SUCCESS)
}

#[derive(clap::Args)]
pub struct RequestArgs {
    scenario: PathBuf,
    #[arg(long)]
    prefix: Option<String>,
    /// Write the reply (header and samples) as JSON.
    #[arg(long)]
    out: Option<PathBuf>,
    #[arg(long, default_value_t = 30_000)]
    timeout_ms: u64,
    /// Ask for a resampled plan at this rate (Hz).
    #[arg(long)]
    rate: Option<f64>,
}

pub fn run_request(args: &RequestArgs) -> Result<ExitCode> {
    let yaml = kinematics::read_text_file(&args.scenario, kinematics::MAX_MODEL_FILE_BYTES)
        .map_err(|reason| anyhow::anyhow!("{}: cannot read: {reason}", args.scenario.display()))?;
    let mut client = PlanClient::connect(args.prefix.as_deref())?;
    let mut req = PlanRequest::new(client.next_request_id(), &yaml).map_err(anyhow::Error::msg)?;
    if let Some(r) = args.rate {
        req.overrides |= overrides::RATE;
        req.rate_hz = r;
    }
    let reply = client.request(&req, Duration::from_millis(args.timeout_ms))?;
    let h = &reply.header;
    let status = reply.status();
    if status != Some(Status::Ok) {
        eprintln!(
            "error: {}: {} (status {}): {}",
            args.scenario.display(),
            Status::name(h.status),
            h.status,
            h.message()
        );
        return Ok(ExitCode::from(3));
    }
    println!(
        "reply {}: {} samples, duration {:.2} s, path {:.3} m, min S_long {:.2} %, S_lat {:.2} %, stop {:.2} / {:.2} %",
        h.request_id, h.sample_count, h.duration_s, h.path_length_m, h.min_s_long, h.min_s_lat, h.min_stop_s_long, h.min_stop_s_lat
    );
    if let Some(out) = &args.out {
        let n = h.joint_count as usize;
        let samples: Vec<serde_json::Value> = reply
            .samples
            .iter()
            .map(|s| {
                serde_json::json!({
                    "t": s.t, "s": s.s, "sd": s.sd, "sdd": s.sdd, "leg": s.leg,
                    "q": &s.q[..n], "qd": &s.qd[..n], "qdd": &s.qdd[..n],
                    "tool_position": s.tool_position, "tool_velocity": s.tool_velocity,
                    "contact": s.contact == 1, "force": s.force, "torque": s.torque, "contact_point": s.contact_point,
                    "normal_force": s.normal_force, "zmp": if s.zmp_valid == 1 { Some(s.zmp) } else { None },
                    "s_long": s.s_long, "s_lat": s.s_lat, "stop_s_long": s.stop_s_long, "stop_s_lat": s.stop_s_lat,
                })
            })
            .collect();
        let v = serde_json::json!({ "request_id": h.request_id, "duration_s": h.duration_s, "samples": samples });
        crate::plan_cmd::write_atomic(out, serde_json::to_string(&v)?.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}
