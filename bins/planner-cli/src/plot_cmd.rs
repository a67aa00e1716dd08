//! `planner-cli plot plan.json --out DIR [--kind K,…]`: pictures of a plan (SVG + PNG); given
//! a job directory (`planner-cli job`), the pictures of every placement's plan.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use planner::Plan;

use crate::plan_plots::{self, Kind};

#[derive(clap::Args)]
pub struct Args {
    /// A plan file, or a job directory (its `job.json` names the placements' plans).
    plan: PathBuf,
    /// Directory the pictures are written to (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Comma-separated figures: phase-plane, zmp, margins, tool-path, joints, dwell, removal
    /// (default: all; removal is skipped for a plan without removal figures unless asked for).
    #[arg(long)]
    kind: Option<String>,
}

/// Dwell map cell size (m): a few mm, fine against a disc of 100–200 mm.
pub const DWELL_CELL_M: f64 = 0.005;

/// The figures asked for, and whether they were named (`--kind`) rather than all by default.
fn kinds(arg: Option<&str>) -> Result<(Vec<Kind>, bool)> {
    let Some(arg) = arg else {
        return Ok((Kind::ALL.to_vec(), false));
    };
    let mut out = Vec::new();
    for name in arg.split(',').map(str::trim) {
        let Some(k) = Kind::ALL.iter().find(|k| k.name() == name) else {
            let known: Vec<&str> = Kind::ALL.iter().map(|k| k.name()).collect();
            bail!(
                "--kind: unknown figure '{name}' (known: {})",
                known.join(", ")
            );
        };
        if !out.contains(k) {
            out.push(*k);
        }
    }
    Ok((out, true))
}

pub fn run(args: &Args) -> Result<ExitCode> {
    let (kinds, named) = kinds(args.kind.as_deref())?;
    if !args.plan.is_dir() {
        plot_plan(&args.plan, &args.out, &kinds, named)?;
        return Ok(ExitCode::SUCCESS);
    }
    let plans = job_plans(&args.plan)?;
    if plans.is_empty() {
        bail!(
            "{}: job.json: placements: no placement has a plan",
            args.plan.display()
        );
    }
    for plan in plans {
        let stem = plan
            .file_stem()
            .map_or("plan".into(), |s| s.to_string_lossy());
        plot_plan(&plan, &args.out.join(stem.as_ref()), &kinds, named)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The plan files a job directory's `job.json` names (`placements[].plan_file`, relative to
/// the directory; placements without a plan are skipped), in execution order.
fn job_plans(dir: &Path) -> Result<Vec<PathBuf>> {
    let job = dir.join("job.json");
    let text = std::fs::read_to_string(&job).with_context(|| {
        format!(
            "{}: neither a plan file nor a job directory (no job.json)",
            dir.display()
        )
    })?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not valid JSON", job.display()))?;
    let Some(placements) = v.get("placements").and_then(|p| p.as_array()) else {
        bail!("{}: placements: missing or not a list", job.display());
    };
    Ok(placements
        .iter()
        .filter_map(|p| p.get("plan_file")?.as_str())
        .map(|f| dir.join(f))
        .collect())
}

/// Draws `kinds` of the plan at `path` into `out`; `named`: the kinds were asked for, so a
/// figure the plan lacks the data for is an error rather than skipped.
fn plot_plan(path: &Path, out: &Path, kinds: &[Kind], named: bool) -> Result<()> {
    let plan = Plan::read(path)?;
    if plan.samples.len() < 2 {
        bail!("{}: samples: a plan needs at least 2", path.display());
    }
    std::fs::create_dir_all(out)
        .with_context(|| format!("{}: cannot create the directory", out.display()))?;
    println!(
        "plot: {} ({}, {} samples{})",
        path.display(),
        plan.scenario,
        plan.samples.len(),
        plan.resampled_rate_hz
            .map_or(String::new(), |r| format!(" at {r} Hz"))
    );
    for &kind in kinds {
        if kind == Kind::Removal && plan.summary.removal.is_none() {
            if named {
                bail!(
                    "{}: summary.removal: absent (a replanned remainder has none), so there is no removal map to draw",
                    path.display()
                );
            }
            println!(
                "  {:<12} skipped: the plan has no summary.removal (a replanned remainder)",
                kind.name()
            );
            continue;
        }
        let note = plan_plots::write(kind, &plan, out)
            .with_context(|| format!("{}: writing {}", out.display(), kind.name()))?;
        println!(
            "  {:<12} {}/{}.{{svg,png}}{}",
            kind.name(),
            out.display(),
            kind.name(),
            note.map_or(String::new(), |n| format!("  {n}"))
        );
    }
    Ok(())
}
