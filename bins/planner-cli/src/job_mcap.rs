//! `job.mcap`: the whole job on one clock (plan-log's [`JobLog`]): set-up at every base
//! position, the arm's moves to and from the stowed pose, every placement's plan, and the
//! base drives between positions, in execution order.

use std::path::Path;

use anyhow::{Context, Result};
use job::file::SurfaceKind;
use job::JobOutcome;
use plan_log::{JobLog, JobRemovalTotals, JobTotals};

/// S of a base standing at `(lateral, base_v)` in frame `job` (S of a base at the surface's
/// origin): a wall's u runs along −y_S; a ceiling's u along −x_S, its v along y_S.
fn base_xy(kind: SurfaceKind, at: [f64; 2]) -> [f64; 2] {
    match kind {
        SurfaceKind::Wall => [0.0, -at[0]],
        SurfaceKind::Ceiling => [-at[0], at[1]],
        SurfaceKind::Floor => [at[0], at[1]],
    }
}

/// The job's totals for `/zmpath/job_summary`.
fn totals(r: &job::JobReport) -> JobTotals {
    let m = &r.coverage.removal;
    JobTotals {
        job: r.job.clone(),
        placements: r.placements.len(),
        total_time_s: r.summary.total_time_s,
        grinding_time_s: r.summary.grinding_time_s,
        clearable_m2: r.coverage.clearable_area_m2,
        coverage_percent: r.coverage.coverage_percent,
        removal: JobRemovalTotals {
            influence: m.influence.name().to_string(),
            min: m.min,
            max: m.max,
            cleared_m2: m.cleared_m2,
            under_m2: m.under_m2,
            untouched_m2: m.untouched_m2,
            over_m2: m.over_m2,
            cleared_percent: m.cleared_percent(),
            over_percent: m.over_percent(),
            p95: m.p95,
            peak: m.peak,
            pieces: m.pieces.len(),
        },
    }
}

/// One step of the job's timeline, ordered by (placement, phase).
enum Step<'a> {
    Arm(&'a job::report::ArmMove),
    Drive(&'a job::report::BaseMove),
    SetUp([f64; 2]),
    Plan(usize),
}

/// Writes `path` (never over an existing file).
pub fn write(outcome: &JobOutcome, path: &Path) -> Result<()> {
    let r = &outcome.report;
    let kind = r.surface;
    let n = r.placements.len();
    let at = |k: usize| {
        let p = &r.placements[k].placement;
        [p.lateral_m, p.base_v_m]
    };
    let mut steps: Vec<((usize, u8), Step)> = Vec::new();
    if n > 0 {
        steps.push(((0, 2), Step::SetUp(at(0))));
    }
    for m in &r.arm_moves {
        let key = match (m.after_placement, m.before_placement) {
            (_, Some(k)) => (k, 3),
            (Some(j), None) => {
                // A stow: before the next base drive, or at the end.
                let next = r
                    .base_moves
                    .iter()
                    .map(|b| b.after_placement)
                    .find(|&a| a >= j);
                (next.map_or(n, |a| a + 1), 0)
            }
            (None, None) => (n, 0),
        };
        steps.push((key, Step::Arm(m)));
    }
    for b in &r.base_moves {
        steps.push(((b.after_placement + 1, 1), Step::Drive(b)));
        steps.push(((b.after_placement + 1, 2), Step::SetUp(b.to_m)));
    }
    for (k, plan) in outcome.plans.iter().enumerate() {
        if plan.is_some() {
            steps.push(((k, 4), Step::Plan(k)));
        }
    }
    steps.sort_by_key(|s| s.0);

    let mut log = JobLog::create(path)?;
    log.totals(&totals(r))?;
    let mut here = if n > 0 { at(0) } else { [0.0, 0.0] };
    for (_, step) in &steps {
        match step {
            Step::SetUp(p) => {
                here = *p;
                log.pause(
                    "set-up",
                    "stabilisers down and up",
                    None,
                    r.base_limits.setup_time_s,
                    base_xy(kind, here),
                )?
            }
            Step::Arm(m) => match outcome.arm_plans.get(m.index).and_then(|p| p.as_ref()) {
                Some(plan) => {
                    let request = serde_json::json!({
                        "job": r.job,
                        "arm_move": m.index,
                        "plan_file": m.plan_file,
                    });
                    log.arm_move(
                        m.what,
                        m.before_placement.or(m.after_placement),
                        &request,
                        plan,
                        base_xy(kind, here),
                    )?
                }
                // Not planned: a pause of its estimated duration (the arm jumps).
                None => log.pause(
                    "arm-move",
                    m.what,
                    m.before_placement.or(m.after_placement),
                    m.duration_s,
                    base_xy(kind, here),
                )?,
            },
            Step::Drive(b) => {
                log.drive(
                    base_xy(kind, b.from_m),
                    base_xy(kind, b.to_m),
                    r.base_limits.drive_speed_m_s,
                    b.accel_m_s2,
                    b.duration_s,
                )?;
                here = b.to_m;
            }
            Step::Plan(k) => {
                let plan = outcome.plans[*k].as_ref().context("a planned placement")?;
                let request = serde_json::json!({
                    "job": r.job,
                    "placement": k,
                    "plan_file": r.placements[*k].plan_file,
                });
                log.plan(*k, &request, plan, base_xy(kind, at(*k)))?;
            }
        }
    }
    log.finish()?;
    Ok(())
}
