//! `planner-cli still LOG.mcap --out DIR [--at SECONDS] [--name STEM]`: a picture of a plan
//! log in the README's Foxglove layout (SVG + PNG), drawn from the log's own messages.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use plan_log::snapshot::Snapshot;

use crate::still::{pieces, Still, SIZE};

#[derive(clap::Args)]
pub struct Args {
    log: PathBuf,
    /// Directory the picture is written to (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Log time (s, as Foxglove's timeline shows it); default: the sample with the lowest
    /// ZMP margin.
    #[arg(long)]
    at: Option<f64>,
    /// File stem of the picture.
    #[arg(long, default_value = "still")]
    name: String,
}

/// Log times past this are not in any log (the writer stops at the year 2106).
const MAX_AT_S: f64 = u32::MAX as f64;

pub fn run(args: &Args) -> Result<ExitCode> {
    let at_ns = match args.at {
        Some(s) if s.is_finite() && (0.0..MAX_AT_S).contains(&s) => Some((s * 1e9).round() as u64),
        Some(s) => bail!("--at: {s} is not a log time in seconds (0 to {MAX_AT_S})"),
        None => None,
    };
    if args.name.is_empty() || args.name.contains(['/', '\\']) {
        bail!("--name: '{}' must be a plain file stem", args.name);
    }
    let snap = Snapshot::read(&args.log, at_ns)
        .map_err(anyhow::Error::msg)
        .with_context(|| format!("{}: cannot read the log", args.log.display()))?;
    let pieces = pieces::pieces(&snap);
    if pieces.pieces.is_empty() {
        bail!(
            "{}: nothing to draw at log time {:.3} s (no scene entity placed by /tf)",
            args.log.display(),
            snap.log_time_ns as f64 * 1e-9
        );
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create the directory", args.out.display()))?;
    let still = Still {
        snap: &snap,
        pieces: &pieces,
    };
    crate::plot::write_figure(&args.out, &args.name, SIZE, &still)?;
    let mut topics: Vec<String> = Vec::new();
    for (topic, _) in &snap.entities {
        if !topics.contains(topic) {
            topics.push(topic.clone());
        }
    }
    println!(
        "still: {} at log time {:.3} s: {} entities ({}), {} primitives, {} samples plotted",
        args.log.display(),
        snap.log_time_ns as f64 * 1e-9,
        snap.entities.len(),
        topics.join(", "),
        pieces.primitives,
        snap.samples.len()
    );
    if !pieces.unplaced.is_empty() {
        println!(
            "  not drawn: {} entities whose frame has no /tf path to S: {}",
            pieces.unplaced.len(),
            pieces.unplaced.join(", ")
        );
    }
    if pieces.skipped > 0 {
        println!("  not drawn: {} arrows, texts or models", pieces.skipped);
    }
    if let Some(why) = &snap.truncated {
        println!("  the log ends early ({why}); drawn from what it holds");
    }
    println!("  {}/{}.{{svg,png}}", args.out.display(), args.name);
    Ok(ExitCode::SUCCESS)
}
