//! `planner-cli plan SCENARIO.yaml`: the main job.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use planner::{Mode, Plan, Scenario};

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum ModeArg {
    Optimal,
    AppendixA,
}

#[derive(clap::Args)]
pub struct Args {
    scenario: PathBuf,
    /// Write the plan as JSON (docs/plan-format.md).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the samples as CSV.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Resample uniformly in time at this rate (Hz) before writing.
    #[arg(long)]
    rate: Option<f64>,
    /// Override the scenario's time-scaling mode.
    #[arg(long, value_enum)]
    mode: Option<ModeArg>,
    /// Print the summary as JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Log the plan to this MCAP file for Foxglove (must not exist yet).
    #[arg(long)]
    mcap: Option<PathBuf>,
}

/// Writes via a temporary file and a rename, so a reader never sees half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = path.with_extension(format!(
        "{}.partial",
        path.extension().and_then(|e| e.to_str()).unwrap_or("out")
    ));
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

pub fn run(args: &Args) -> Result<ExitCode> {
    // Refuse an existing log before spending time on planning.
    let log = match &args.mcap {
        Some(p) => Some(plan_log::PlanLog::create(p)?),
        None => None,
    };
    let overrides = planner::Overrides {
        mode: args.mode.map(|m| match m {
            ModeArg::Optimal => Mode::Optimal,
            ModeArg::AppendixA => Mode::AppendixA,
        }),
        ..Default::default()
    };
    let sc = Scenario::load_with(&args.scenario, &overrides)?;
    if let Some(r) = args.rate {
        anyhow::ensure!(
            r.is_finite() && r > 0.0 && r <= 100_000.0,
            "--rate: {r} must be a positive rate up to 100000 Hz"
        );
    }
    let planned = kinematics::contain::contain_panic(|| sc.solve()).map_err(|panic| {
        anyhow::anyhow!(
            "{}: internal error while planning (a bug; please report it with this scenario): {panic}",
            args.scenario.display()
        )
    })?;
    let mut trajectory =
        planned.with_context(|| format!("{}: no plan", args.scenario.display()))?;
    if let Some(r) = args.rate {
        trajectory = trajectory.resample(r)?;
    }
    let plan = trajectory.into_plan();
    if let Some(out) = &args.out {
        write_atomic(out, serde_json::to_string(&plan)?.as_bytes())?;
    }
    if let Some(csv) = &args.csv {
        write_atomic(csv, plan_csv(&plan).as_bytes())?;
    }
    if let Some(mut log) = log {
        let request = serde_json::json!({ "scenario": args.scenario, "mode": plan.mode, "rate_hz": args.rate });
        log.write_plan(&request, &plan)?;
        log.finish()?;
    }
    if args.json {
        let v = serde_json::json!({
            "scenario": plan.scenario,
            "mode": plan.mode,
            "summary": plan.summary,
            "sub_paths": plan.sub_paths,
            "uncovered": plan.uncovered,
            "out": args.out,
            "csv": args.csv,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print!("{}", summary_text(&plan, args));
    }
    Ok(ExitCode::SUCCESS)
}

fn summary_text(p: &Plan, args: &Args) -> String {
    let mut o = String::new();
    write_totals(&mut o, p);
    write_band(&mut o, p);
    write_sub_paths(&mut o, p);
    write_left_out(&mut o, p);
    write_outputs(&mut o, p, args);
    o
}

/// The plan's name, then its duration, coverage, margins, torques and clearances.
fn write_totals(o: &mut String, p: &Plan) {
    let s = &p.summary;
    let mode = match p.mode {
        Mode::Optimal => "optimal",
        Mode::AppendixA => "appendix-a",
    };
    let _ = writeln!(o, "plan: {} ({}, {mode})", p.scenario, p.robot.name);
    let _ = writeln!(
        o,
        "  duration        {:.2} s over {:.3} m of path ({:.3} m grinding, {} legs)",
        s.duration_s, s.path_length_m, s.grinding_length_m, s.legs
    );
    let covered = s.region_area_m2 - s.uncovered_area_m2;
    let _ = writeln!(
        o,
        "  coverage        {:.3} of {:.3} m² ({:.3} m² left out)",
        covered, s.region_area_m2, s.uncovered_area_m2
    );
    write_removal(o, p);
    let _ = writeln!(
        o,
        "  grinding time   {:.2} s, {:.1} s per m²",
        s.grinding_time_s, s.grinding_time_per_m2_s
    );
    let _ = writeln!(
        o,
        "  min margins     S_long {:.2} %, S_lat {:.2} % (critical line {} %)",
        s.min_s_long, s.min_s_lat, p.limits.critical_percent
    );
    let _ = writeln!(
        o,
        "  e-stop margins  S_long {:.2} %, S_lat {:.2} % (stop over {} m)",
        s.min_stop_s_long, s.min_stop_s_lat, p.limits.stop_distance_m
    );
    let _ = writeln!(
        o,
        "  joint torques   max {:.1} % of the effort limit{}",
        s.max_torque_ratio * 100.0,
        if s.samples_over_torque > 0 {
            format!(" — OVER THE LIMIT at {} samples", s.samples_over_torque)
        } else {
            String::new()
        }
    );
    let mm = |v: Option<f64>, none: &str| v.map_or(none.to_string(), millimetres);
    let _ = writeln!(
        o,
        "  clearance       in the air {} (needs {:.1} mm); rigid tool vs surface in contact {} (tolerance {:.1} mm)",
        mm(s.min_air_clearance_m, "– (no air move)"),
        p.limits.clearance_m * 1e3,
        mm(s.min_contact_clearance_m, "– (no contact)"),
        p.limits.contact_tolerance_m * 1e3
    );
}

/// The removal figures: cleared, under, untouched, over, and the duration per cleared m².
fn write_removal(o: &mut String, p: &Plan) {
    let Some(r) = &p.summary.removal else {
        return;
    };
    let _ = writeln!(
        o,
        "  removal         {} ({} model)",
        r.figures_line(),
        r.influence.name()
    );
    if r.cleared_m2 > 0.0 {
        let _ = writeln!(
            o,
            "                  {:.1} s per cleared m² ({:.3} m² cleared)",
            p.summary.duration_s / r.cleared_m2,
            r.cleared_m2
        );
    }
}

/// A band plan's force band and the margins at each of its corners.
fn write_band(o: &mut String, p: &Plan) {
    let Some(b) = &p.process.band else {
        return;
    };
    let [f0, f1] = b.normal_force_n;
    let [m0, m1] = b.friction_coefficient;
    let _ = writeln!(
        o,
        "  force band      F_N {f0} to {f1} N, μ {m0} to {m1}: held at every corner (samples report the centre, F_N {:.1} N, μ {:.3})",
        p.process.normal_force_n, p.process.friction_coefficient
    );
    for c in &p.summary.band_corners {
        let k = &c.corner;
        let state = if k.contact {
            format!("F_N {} N, μ {}", k.normal_force_n, k.friction_coefficient)
        } else {
            "disc off the surface".to_string()
        };
        let _ = writeln!(
            o,
            "    {state:<22} margins {:.2} / {:.2} %, e-stop {:.2} / {:.2} %, torque {:.1} %, N ≥ {:.0} N",
            c.min_s_long,
            c.min_s_lat,
            c.min_stop_s_long,
            c.min_stop_s_lat,
            c.max_torque_ratio * 100.0,
            c.min_normal_force_n
        );
    }
}

/// Samples below the critical line (if any), the split and each sub-path's passes.
fn write_sub_paths(o: &mut String, p: &Plan) {
    let s = &p.summary;
    if s.samples_below_critical + s.stops_below_critical > 0 {
        let _ = writeln!(
            o,
            "  BELOW CRITICAL  {} samples, {} stops (see planner-cli verify)",
            s.samples_below_critical, s.stops_below_critical
        );
    }
    let _ = writeln!(o, "  {}", s.split);
    for sp in &p.sub_paths {
        let _ = writeln!(
            o,
            "  {}: passes {:?}, steps along {}",
            sp.name,
            sp.passes,
            if sp.step_direction > 0.0 { "+" } else { "-" }
        );
    }
}

/// What the plan leaves out: the disc-shape patches (corners, scallops) are many and small,
/// one line for all; then every stretch left out.
fn write_left_out(o: &mut String, p: &Plan) {
    let (shape, stretches): (Vec<_>, Vec<_>) = p
        .uncovered
        .iter()
        .partition(|u| u.reason == planner::probe::Exclusion::DiscShape);
    if !shape.is_empty() {
        let _ = writeln!(
            o,
            "  left out: {} patches at the region's corners and stroke ends: {:.3} m², {}",
            shape.len(),
            shape.iter().map(|u| u.area_m2).sum::<f64>(),
            planner::probe::Exclusion::DiscShape
        );
    }
    for u in stretches {
        let _ = writeln!(
            o,
            "  left out: pass {} from [{:.3}, {:.3}] to [{:.3}, {:.3}]: {:.3} m², {}{}",
            u.pass,
            u.from_uv[0],
            u.from_uv[1],
            u.to_uv[0],
            u.to_uv[1],
            u.area_m2,
            u.reason,
            u.detail
                .as_ref()
                .map_or(String::new(), |d| format!(" ({d})"))
        );
    }
}

/// The sample count and compute time, and the files written.
fn write_outputs(o: &mut String, p: &Plan, args: &Args) {
    let s = &p.summary;
    let _ = writeln!(
        o,
        "  {} samples, computed in {:.1} ms",
        s.sample_count,
        s.compute_time_s * 1e3
    );
    for (what, path) in [
        ("plan", &args.out),
        ("csv", &args.csv),
        ("mcap log", &args.mcap),
    ] {
        if let Some(path) = path {
            let _ = writeln!(o, "  {what} written to {}", path.display());
        }
    }
}

fn plan_csv(p: &Plan) -> String {
    let mut o = String::from("t,s,sd,sdd,leg");
    for prefix in ["q", "qd", "qdd"] {
        for n in &p.robot.joint_names {
            let _ = write!(o, ",{prefix}_{n}");
        }
    }
    o.push_str(",tool_x,tool_y,tool_z,tool_vx,tool_vy,tool_vz,contact,force_x,force_y,force_z,torque_x,torque_y,torque_z,contact_x,contact_y,contact_z,normal_force,zmp_x,zmp_y,s_long,s_lat,stop_s_long,stop_s_lat\n");
    for s in &p.samples {
        let _ = write!(o, "{},{},{},{},{}", s.t, s.s, s.sd, s.sdd, s.leg);
        for v in s.q.iter().chain(&s.qd).chain(&s.qdd) {
            let _ = write!(o, ",{v}");
        }
        for v in s.tool_position.iter().chain(&s.tool_velocity) {
            let _ = write!(o, ",{v}");
        }
        let _ = write!(o, ",{}", u8::from(s.contact));
        for v in s.force.iter().chain(&s.torque).chain(&s.contact_point) {
            let _ = write!(o, ",{v}");
        }
        let (zx, zy) = s.zmp.map_or((String::new(), String::new()), |z| {
            (z[0].to_string(), z[1].to_string())
        });
        let _ = writeln!(
            o,
            ",{},{zx},{zy},{},{},{},{}",
            s.normal_force, s.s_long, s.s_lat, s.stop_s_long, s.stop_s_lat
        );
    }
    o
}

/// A distance in millimetres with one decimal; rounding noise prints as 0.0, not −0.0.
pub fn millimetres(m: f64) -> String {
    let mm = m * 1e3;
    format!("{:.1} mm", if mm.abs() < 0.05 { 0.0 } else { mm })
}
