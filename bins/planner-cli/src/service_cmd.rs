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
    /// Plans kept for repeated identical requests.
    #[arg(long, default_value_t = 8)]
    cache: usize,
}

pub fn run_serve(args: &ServeArgs) -> Result<ExitCode> {
    let mut log = match &args.mcap {
        Some(p) => Some(plan_log::PlanLog::create(p)?),
        None => None,
    };
    let opts = ServerOptions {
        prefix: args.prefix.clone(),
        root: root_dir(&args.root),
        cache_entries: args.cache,
        stop: None,
    };
    eprintln!(
        "serving '{}' (prefix {:?}, root {}); SIGTERM or SIGINT stops",
        plan_service::SERVICE_NAME,
        args.prefix,
        opts.root.display()
    );
    let stats = serve(&opts, |req, plan| match log.as_mut() {
        Some(l) => l.write_plan(req, plan).map_err(|e| e.to_string()),
        None => Ok(()),
    })?;
    // Signals end `serve` normally, so the log is finished (summary, footer) here.
    if let Some(l) = log {
        l.finish()?;
    }
    eprintln!(
        "stopped after {} requests ({} errors)",
        stats.requests, stats.errors
    );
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
            "error: {}: {:?}: {}",
            args.scenario.display(),
            status,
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
