//! `planner-cli plot plan.json --out DIR [--kind K,…]`: pictures of a plan (SVG + PNG).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use planner::Plan;

use crate::plan_plots::{self, Kind};

#[derive(clap::Args)]
pub struct Args {
    plan: PathBuf,
    /// Directory the pictures are written to (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Comma-separated figures: phase-plane, zmp, margins, tool-path, joints, dwell (default: all).
    #[arg(long)]
    kind: Option<String>,
}

/// Dwell map cell size (m): a few mm, fine against a disc of 100–200 mm.
pub const DWELL_CELL_M: f64 = 0.005;

fn kinds(arg: Option<&str>) -> Result<Vec<Kind>> {
    let Some(arg) = arg else {
        return Ok(Kind::ALL.to_vec());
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
    Ok(out)
}

pub fn run(args: &Args) -> Result<ExitCode> {
    let kinds = kinds(args.kind.as_deref())?;
    let plan = Plan::read(&args.plan)?;
    if plan.samples.len() < 2 {
        bail!("{}: samples: a plan needs at least 2", args.plan.display());
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create the directory", args.out.display()))?;
    println!(
        "plot: {} ({}, {} samples{})",
        args.plan.display(),
        plan.scenario,
        plan.samples.len(),
        plan.resampled_rate_hz
            .map_or(String::new(), |r| format!(" at {r} Hz"))
    );
    for kind in kinds {
        let note = plan_plots::write(kind, &plan, &args.out)
            .with_context(|| format!("{}: writing {}", args.out.display(), kind.name()))?;
        println!(
            "  {:<12} {}/{}.{{svg,png}}{}",
            kind.name(),
            args.out.display(),
            kind.name(),
            note.map_or(String::new(), |n| format!("  {n}"))
        );
    }
    Ok(ExitCode::SUCCESS)
}
