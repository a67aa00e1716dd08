//! `planner-cli job JOB.yaml --out DIR`: a whole wall as base placements, base moves,
//! coverage and m²/h (docs/job-format.md).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};

use crate::plan_cmd::write_atomic;

#[derive(clap::Args)]
pub struct Args {
    job: PathBuf,
    /// The job directory: job.json, one plan per placement, job.mcap, job.svg/png. Must not
    /// hold a job yet.
    #[arg(long)]
    out: PathBuf,
    /// Do not draw job.svg / job.png.
    #[arg(long)]
    no_pictures: bool,
}

pub fn run(args: &Args) -> Result<ExitCode> {
    let out = &args.out;
    if out.join("job.json").exists() {
        anyhow::bail!(
            "{}: already holds a job (job.json); choose another --out or remove it",
            out.display()
        );
    }
    if out.join("job.mcap").exists() {
        anyhow::bail!(
            "{}: already exists (a job log is never overwritten); choose another --out or remove it",
            out.join("job.mcap").display()
        );
    }
    let job = job::Job::load(&args.job)?;
    let outcome = job::plan_job(&job)?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    for (p, plan) in outcome.report.placements.iter().zip(&outcome.plans) {
        if let (Some(name), Some(plan)) = (&p.plan_file, plan) {
            write_atomic(&out.join(name), serde_json::to_string(plan)?.as_bytes())?;
        }
    }
    for (m, plan) in outcome.report.arm_moves.iter().zip(&outcome.arm_plans) {
        if let (Some(name), Some(plan)) = (&m.plan_file, plan) {
            write_atomic(&out.join(name), serde_json::to_string(plan)?.as_bytes())?;
        }
    }
    crate::job_mcap::write(&outcome, &out.join("job.mcap"))?;
    if !args.no_pictures {
        crate::job_plot::draw(&outcome, &out.join("job"))?;
    }
    write_atomic(
        &out.join("job.json"),
        serde_json::to_string_pretty(&outcome.report)?.as_bytes(),
    )?;
    print!("{}", summary_text(&outcome.report, args));
    Ok(ExitCode::SUCCESS)
}

fn summary_text(r: &job::JobReport, args: &Args) -> String {
    let mut o = String::new();
    write_layout(&mut o, r);
    write_coverage_and_time(&mut o, r);
    write_removal(&mut o, r);
    write_arm_moves(&mut o, r);
    write_base(&mut o, r);
    write_failures(&mut o, r);
    write_compute(&mut o, r, args);
    o
}

/// The surface, the placements (stops × levels or rows) and where they stand.
fn write_layout(o: &mut String, r: &job::JobReport) {
    let b = &r.lower_bounds;
    let c = &r.coverage;
    let _ = writeln!(
        o,
        "job: {} ({} × {} m {}, {} keep-outs)",
        r.job,
        r.wall.width(),
        r.wall.height(),
        match r.surface {
            job::file::SurfaceKind::Wall => "wall",
            job::file::SurfaceKind::Ceiling => "ceiling",
            job::file::SurfaceKind::Floor => "floor",
        },
        r.keep_outs.len()
    );
    let _ = writeln!(
        o,
        "  placements      {} ({} base stops × {} {}, {} regions around keep-outs); lower bound {} (clearable {:.3} m² ÷ largest placement {:.3} m²)",
        r.stops.len() * r.levels.len(),
        r.stops.len(),
        r.levels.len(),
        match r.surface {
            job::file::SurfaceKind::Wall => "slider levels",
            job::file::SurfaceKind::Ceiling | job::file::SurfaceKind::Floor => "rows",
        },
        r.placements.len(),
        b.placements,
        c.clearable_area_m2,
        b.largest_placement_area_m2
    );
    let levels: Vec<String> = r
        .levels
        .iter()
        .map(|l| {
            let row = match r.surface {
                job::file::SurfaceKind::Wall => String::new(),
                job::file::SurfaceKind::Ceiling | job::file::SurfaceKind::Floor => {
                    format!("S at v = {:.3}, ", l.base_v_m)
                }
            };
            match l.slider_m {
                Some(h) => format!("{row}h = {h} m → v {:.2}–{:.2}", l.slab_v[0], l.slab_v[1]),
                None => format!("{row}v {:.2}–{:.2}", l.slab_v[0], l.slab_v[1]),
            }
        })
        .collect();
    let stops: Vec<String> = r
        .stops
        .iter()
        .map(|s| format!("{:.3}", s.lateral_m))
        .collect();
    let _ = writeln!(
        o,
        "  distance        {} m; stops at u = [{}] m; levels {}",
        r.distance_m,
        stops.join(", "),
        levels.join("; ")
    );
}

/// The coverage and the job's time by what it is spent on.
fn write_coverage_and_time(o: &mut String, r: &job::JobReport) {
    let s = &r.summary;
    let c = &r.coverage;
    let _ = writeln!(
        o,
        "  coverage        {:.3} of {:.3} m² ({:.2} %, {:.3} m² left out)",
        c.ground_area_m2, c.clearable_area_m2, c.coverage_percent, c.left_out_area_m2
    );
    let _ = writeln!(
        o,
        "  total time      {:.1} s: grinding {:.1} s (plans {:.1} s with their air moves), base drives {:.1} s, arm moves {:.1} s{}, set-up {:.1} s",
        s.total_time_s, s.grinding_time_s, s.plans_time_s, s.base_drive_s, s.arm_moves_s,
        match s.arm_moves_unplanned {
            0 => " (planned)".to_string(),
            n => format!(" ({n} NOT PLANNED, estimated)"),
        },
        s.setup_time_s
    );
}

/// The removal over the whole surface (every placement's added): cleared, under, untouched,
/// over, and the job's time per cleared m².
fn write_removal(o: &mut String, r: &job::JobReport) {
    let m = &r.coverage.removal;
    let _ = writeln!(
        o,
        "  removal         {} ({} model, {} pieces)",
        m.figures_line(),
        m.influence.name(),
        m.pieces.len()
    );
    if m.cleared_m2 > 0.0 {
        let _ = writeln!(
            o,
            "                  {:.1} s of the job per cleared m² ({:.3} m² cleared, {:.2} m²/h)",
            r.summary.total_time_s / m.cleared_m2,
            m.cleared_m2,
            r.summary.cleared_m2_per_h
        );
    }
}

/// The stowed pose, the arm moves between plans and any that could not be planned.
fn write_arm_moves(o: &mut String, r: &job::JobReport) {
    let st = &r.stow;
    let _ = writeln!(
        o,
        "  stowed pose     static S_long {:.1} %, S_lat {:.1} % (best start candidate {:.1} %; {} postures evaluated)",
        st.static_s_long, st.static_s_lat, st.start_static_margin, st.candidates_checked
    );
    let planned: Vec<&job::report::ArmMove> = r.arm_moves.iter().filter(|m| m.planned).collect();
    let worst = |f: fn(&job::report::ArmMove) -> f64| {
        planned.iter().map(|m| f(m)).fold(f64::INFINITY, f64::min)
    };
    let _ = writeln!(
        o,
        "  arm moves       {} planned of {}: {:.1}–{:.1} s each; worst S_long {:.2} %, S_lat {:.2} %, e-stop S_long {:.2} %, S_lat {:.2} %; min clearance {:.1} mm; max torque {:.1} %, joint speed {:.1} % of the limits",
        planned.len(),
        r.arm_moves.len(),
        worst(|m| m.duration_s),
        planned.iter().map(|m| m.duration_s).fold(0.0, f64::max),
        worst(|m| m.min_s_long),
        worst(|m| m.min_s_lat),
        worst(|m| m.min_stop_s_long),
        worst(|m| m.min_stop_s_lat),
        worst(|m| m.min_air_clearance_m.unwrap_or(f64::INFINITY)) * 1e3,
        planned.iter().map(|m| m.max_torque_ratio).fold(0.0, f64::max) * 100.0,
        planned.iter().map(|m| m.max_joint_speed_ratio).fold(0.0, f64::max) * 100.0,
    );
    for m in r.arm_moves.iter().filter(|m| !m.planned) {
        let _ = writeln!(
            o,
            "  ARM MOVE NOT PLANNED  {} ({}, after {:?}, before {:?}): {}",
            m.index,
            m.what,
            m.after_placement,
            m.before_placement,
            m.error.as_deref().unwrap_or("")
        );
    }
}

/// The rate, the base's drive and e-stop with the arm stowed, and the base moves.
fn write_base(o: &mut String, r: &job::JobReport) {
    let s = &r.summary;
    let b = &r.lower_bounds;
    let _ = writeln!(
        o,
        "  rate            {:.2} m²/h; grinding time {:.1} s vs {:.1} s at V_tmax throughout (× {:.2})",
        s.m2_per_h, s.grinding_time_s, b.vtmax_only_grinding_s, b.grinding_time_ratio
    );
    let st = &r.stow;
    let _ = writeln!(
        o,
        "  base            drive at {:.3} m/s² (ZMP allows {:.3}): S_long {:.1} %, S_lat {:.1} %; e-stop at {} m/s²: S_long {:.1} %, S_lat {:.1} %{}",
        st.drive_accel_m_s2, st.zmp_accel_limit_m_s2, st.drive_s_long, st.drive_s_lat, st.estop_decel_m_s2, st.estop_s_long, st.estop_s_lat,
        if st.estop_ok { "" } else { " — BELOW THE CRITICAL LINE" }
    );
    if let Some(worst) = r.base_moves.iter().min_by(|a, b| {
        a.estop_s_long
            .min(a.estop_s_lat)
            .total_cmp(&b.estop_s_long.min(b.estop_s_lat))
    }) {
        let _ = writeln!(
            o,
            "  base moves      {}: {:.2} m in {:.1} s; worst e-stop (along [{:.0}, {:.0}] in S) S_long {:.1} %, S_lat {:.1} %{}",
            r.base_moves.len(),
            r.base_moves.iter().map(|m| m.distance_m).sum::<f64>(),
            r.base_moves.iter().map(|m| m.duration_s).sum::<f64>(),
            worst.direction_s[0],
            worst.direction_s[1],
            worst.estop_s_long,
            worst.estop_s_lat,
            if r.base_moves.iter().all(|m| m.estop_ok) { "" } else { " — A MOVE'S E-STOP IS BELOW THE CRITICAL LINE" }
        );
    }
}

/// Placements without a plan and what is left out.
fn write_failures(o: &mut String, r: &job::JobReport) {
    for p in r.placements.iter().filter(|p| p.error.is_some()) {
        let _ = writeln!(
            o,
            "  NO PLAN         placement {} ({:?}): {}",
            p.index,
            p.region,
            p.error.as_deref().unwrap_or("")
        );
    }
    for l in &r.left_out {
        let _ = writeln!(
            o,
            "  left out: {:.4} m², {}: {} (u {:.2}–{:.2}, v {:.2}–{:.2})",
            l.area_m2, l.reason, l.detail, l.bbox.u[0], l.bbox.u[1], l.bbox.v[0], l.bbox.v[1]
        );
    }
}

/// The compute time by stage and where the job was written.
fn write_compute(o: &mut String, r: &job::JobReport, args: &Args) {
    let s = &r.summary;
    let _ = writeln!(
        o,
        "  computed in {:.0} ms (probing {:.0} ms, layout {:.1} ms, planning the regions {:.0} ms in parallel — slowest region {:.0} ms —, moves {:.1} ms, coverage {:.0} ms); written to {} (job.json, job.mcap, one plan per placement)",
        s.compute_time_s * 1e3,
        s.probe_time_s * 1e3,
        s.layout_time_s * 1e3,
        s.plan_compute_s * 1e3,
        r.placements.iter().map(|p| p.compute_s).fold(0.0, f64::max) * 1e3,
        s.moves_time_s * 1e3,
        s.coverage_time_s * 1e3,
        args.out.display()
    );
}
