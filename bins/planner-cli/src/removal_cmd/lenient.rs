//! Reading a plan of format version 2 or 3 for the removal command alone: the two differ
//! only by fields version 3 added as optional, so a version 2 file reads as a version 3 plan
//! with them absent. Every other command reads only this build's version.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use planner::plan::{PLAN_FORMAT, PLAN_VERSION};
use planner::Plan;

/// Oldest plan format version the removal command reads.
const OLDEST_VERSION: u32 = 2;

/// Just enough of a file to tell what it is.
#[derive(serde::Deserialize)]
struct Head {
    format: String,
}

/// What the command was given.
pub(crate) enum Input {
    /// A plan.
    Plan(Box<Plan>),
    /// A job: its `job.json`.
    Job(PathBuf),
}

/// A job directory, a job's `job.json` (format `zmpath-job`), or a plan file.
pub(crate) fn open(path: &Path) -> Result<Input> {
    if path.is_dir() {
        return Ok(Input::Job(path.join("job.json")));
    }
    let text = read(path)?;
    if serde_json::from_str::<Head>(&text).is_ok_and(|h| h.format == "zmpath-job") {
        return Ok(Input::Job(path.to_path_buf()));
    }
    Ok(Input::Plan(Box::new(plan_of(path, &text)?)))
}

/// Reads a plan file of version 2 or 3.
pub(crate) fn read_plan(path: &Path) -> Result<Plan> {
    plan_of(path, &read(path)?)
}

fn plan_of(path: &Path, text: &str) -> Result<Plan> {
    let plan: Plan = serde_json::from_str(text)
        .with_context(|| format!("{}: not a zmpath plan", path.display()))?;
    if plan.format != PLAN_FORMAT {
        bail!(
            "{}: format is '{}', expected '{PLAN_FORMAT}'",
            path.display(),
            plan.format
        );
    }
    if !(OLDEST_VERSION..=PLAN_VERSION).contains(&plan.version) {
        bail!(
            "{}: plan format version {} (the removal command reads {OLDEST_VERSION} to {PLAN_VERSION})",
            path.display(),
            plan.version
        );
    }
    Ok(plan)
}

pub(crate) fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))
}
