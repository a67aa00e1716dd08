//! `planner-cli replan PLAN.json --at-time T`: the rest of a plan from its state at T (or,
//! with `--resume`, from where an emergency stop pressed at T ends) under changed conditions.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{anyhow, Result};
use planner::replan::Skip;
use planner::replan::{
    Base, Changes, From, ReplanError, ReplanInfo, ReplanOutcome, Replanned, Transition,
    TransitionKind,
};
use planner::{Plan, Sample};

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    plan: PathBuf,
    /// Instant on the plan's clock (s): the state to continue from, or with --resume when
    /// the emergency stop was pressed.
    #[arg(long, value_name = "T")]
    at_time: f64,
    /// An emergency stop was pressed at T: continue at rest from where it ends.
    #[arg(long)]
    resume: bool,
    /// Normal force from now on (N).
    #[arg(long, value_name = "N")]
    normal_force: Option<f64>,
    /// Friction coefficient from now on.
    #[arg(long, value_name = "MU")]
    friction: Option<f64>,
    /// Disc reaction torque from now on (N·m).
    #[arg(long, value_name = "NM")]
    disc_torque: Option<f64>,
    /// Feed override: % of the plan's tool speed limit (the tool acceleration limit too).
    #[arg(long, value_name = "PCT")]
    feed: Option<f64>,
    /// λ_DC from now on (%).
    #[arg(long, value_name = "PCT")]
    critical_percent: Option<f64>,
    /// Emergency-stop distance from now on (m).
    #[arg(long, value_name = "M")]
    stop_distance: Option<f64>,
    /// Skip the rest of the current pass (`next-pass`) or sub-path (`next-sub-path`): brake
    /// to rest on the stroke, lift off, and go on above the next one (needs the scenario).
    #[arg(long, value_enum)]
    skip: Option<SkipArg>,
    /// The plan's scenario, for --skip's air moves (default: the path the plan names).
    #[arg(long, value_name = "YAML")]
    scenario: Option<PathBuf>,
    /// Write the remainder as a plan file (same format; its t continues the original's).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum SkipArg {
    NextPass,
    NextSubPath,
}

impl SkipArg {
    fn skip(self) -> Skip {
        match self {
            SkipArg::NextPass => Skip::NextPass,
            SkipArg::NextSubPath => Skip::NextSubPath,
        }
    }
}

/// Exit code of a remainder that starts outside the new limits (it is written all the same).
const UNSAFE_EXIT: u8 = 1;

pub fn run(args: &Args) -> Result<ExitCode> {
    let plan = Plan::read(&args.plan)?;
    let changes = changes(args);
    if !args.at_time.is_finite() {
        return Err(anyhow!(
            "--at-time: {} is not a number of seconds",
            args.at_time
        ));
    }
    let outcome = replan(args, &plan, &changes)?;
    let r = outcome.replanned();
    let new = &r.plan;
    let (Some(first), Some(info)) = (new.samples.first(), new.replan.as_ref()) else {
        return Err(anyhow!(
            "{}: the replanned remainder is empty",
            args.plan.display()
        ));
    };
    // Written before anything is printed: a reader that closes the pipe early loses nothing.
    if let Some(out) = &args.out {
        crate::plan_cmd::write_atomic(out, serde_json::to_string(new)?.as_bytes())?;
    }
    print_remainder(args, &plan, r, first, info);
    if !info.legs_of_original.is_empty() {
        print_skip(&plan, new, info);
    }
    let code = exit_code(&plan, &outcome);
    if let Some(out) = &args.out {
        println!("  wrote {}", out.display());
    }
    Ok(code)
}

/// The changed conditions the flags ask for.
fn changes(args: &Args) -> Changes {
    Changes {
        feed_percent: args.feed,
        normal_force_n: args.normal_force,
        friction_coefficient: args.friction,
        disc_torque_nm: args.disc_torque,
        critical_percent: args.critical_percent,
        stop_distance_m: args.stop_distance,
        skip: args.skip.map(SkipArg::skip),
    }
}

/// The replan itself; a skip reads the plan's scenario for its air moves. Errors name the
/// flag they come from.
fn replan(args: &Args, plan: &Plan, changes: &Changes) -> Result<ReplanOutcome> {
    let flag_error = |e: ReplanError| match e {
        ReplanError::BadChange { field, why } => anyhow!("--{field}: {why}"),
        ReplanError::TimeOutside { .. } | ReplanError::NothingLeft { .. } => {
            anyhow!("--at-time: {e}")
        }
        e => anyhow!("{}: {e}", args.plan.display()),
    };
    let base = Base::new(plan).map_err(flag_error)?;
    let from = if args.resume {
        From::Resume(args.at_time)
    } else {
        From::At(args.at_time)
    };
    match changes.skip {
        None => base.replan(from, changes),
        Some(_) => {
            let path = args
                .scenario
                .clone()
                .unwrap_or_else(|| PathBuf::from(&plan.scenario));
            let sc = planner::Scenario::load(&path)
                .map_err(|e| anyhow!("--scenario (for --skip): {e}"))?;
            base.replan_skipping(&sc.model, &sc.problem, from, changes)
        }
    }
    .map_err(flag_error)
}

/// Where the remainder starts (after the planned stop, if resuming), how long it runs and
/// its worst margins.
fn print_remainder(args: &Args, plan: &Plan, r: &Replanned, first: &Sample, info: &ReplanInfo) {
    let new = &r.plan;
    println!(
        "replan: {} from t = {:.6} s{}: leg {} of {} ({:?}) at s = {:.4} m, ṡ = {:.4} m/s",
        args.plan.display(),
        args.at_time,
        if args.resume {
            " (resume after the emergency stop)"
        } else {
            ""
        },
        info.first_leg,
        plan.legs.len(),
        plan.legs[info.first_leg].kind,
        first.s,
        first.sd,
    );
    if let Some(stop) = &r.stop {
        println!(
            "  the planned stop: {:.4} m in {:.3} s, worst margin {:.3} %; resuming at rest at t = {:.6} s",
            stop.distance,
            stop.duration_s,
            stop.margins.min(),
            first.t
        );
    }
    let sm = &new.summary;
    println!(
        "  remainder: {} samples, {} legs, {:.3} s (ends at t = {:.3} s; the original at {:.3} s), {:.3} m of path",
        sm.sample_count,
        sm.legs,
        sm.duration_s,
        new.samples.last().map_or(first.t, |s| s.t),
        plan.samples.last().map_or(0.0, |s| s.t),
        sm.path_length_m
    );
    println!(
        "  worst margins S_long {:.3} %, S_lat {:.3} %; worst stop S_long {:.3} %, S_lat {:.3} % (λ_DC {} %); computed in {:.3} ms",
        sm.min_s_long,
        sm.min_s_lat,
        sm.min_stop_s_long,
        sm.min_stop_s_lat,
        new.limits.critical_percent,
        sm.compute_time_s * 1e3
    );
}

/// What a skip added and where the remainder goes on with the original.
fn print_skip(plan: &Plan, new: &Plan, info: &ReplanInfo) {
    let skipped: Vec<_> = new
        .uncovered
        .iter()
        .filter(|u| u.reason == planner::probe::Exclusion::Skipped)
        .collect();
    let added = info.legs_of_original.iter().filter(|l| l.is_none()).count();
    let goes_on = info.legs_of_original.iter().flatten().nth(1);
    println!(
        "  skip: {} air legs added, then {}; {} stretches skipped, {:.4} m² (in uncovered, reason skipped)",
        added,
        goes_on.map_or("nothing (the plan ends retracted)".to_string(), |l| format!(
            "the original from its leg {l} ({:?})",
            plan.legs[*l].kind
        )),
        skipped.len(),
        skipped.iter().map(|u| u.area_m2).sum::<f64>()
    );
}

/// Success for a remainder that keeps every limit (a slow-down to a lower feed included,
/// described); for one that starts outside the new limits, why, the transition, what braking
/// at the e-stop's deceleration would violate instead, and [`UNSAFE_EXIT`].
fn exit_code(plan: &Plan, outcome: &ReplanOutcome) -> ExitCode {
    let new = &outcome.replanned().plan;
    let tr = match outcome {
        ReplanOutcome::Safe(r) => {
            if let Some(tr) = &r.transition {
                let how = match tr.kind {
                    TransitionKind::SlowingDown => {
                        "a slow-down: braking as hard as the plan's rows allow"
                    }
                    TransitionKind::BelowCritical => {
                        "outside the new rows by less than the limits allow"
                    }
                    TransitionKind::StopBraking => {
                        "braking at the e-stop's deceleration until back inside the new rows"
                    }
                };
                println!("  transition within every limit, {how}");
                if let Some(v) = new.replan.as_ref().and_then(|i| i.slow_down) {
                    println!(
                        "  the tool speed limit {:.4} m/s until t = {:.6} s (the one in force at the state), then {:.4} m/s",
                        v.tool_speed_m_s, v.until_t, new.limits.tool_speed_m_s
                    );
                }
                print_transition(new, tr);
            }
            return ExitCode::SUCCESS;
        }
        ReplanOutcome::UnsafeFromHere { transition, .. } => transition,
    };
    let why = match tr.kind {
        TransitionKind::SlowingDown | TransitionKind::StopBraking => "faster than the speed limits allow even while braking as hard as the plan's rows allow, every stability row kept".to_string(),
        TransitionKind::BelowCritical => format!(
            "not admissible under the new conditions: the least relaxation that continues moves the critical line out by {:.3} percentage points and raises the actuator limits by {:.3} %",
            tr.relaxed_by_percent, tr.relaxed_by_percent
        ),
    };
    println!("  NOT ADMISSIBLE FROM HERE: {why}");
    print_transition(new, tr);
    if tr.brake.is_empty() {
        println!("  braking at the e-stop's deceleration from here would violate no limit");
    }
    for b in &tr.brake {
        let b = b.describe(&plan.robot.joint_names);
        println!("  braking at the e-stop's deceleration would violate {b}");
    }
    ExitCode::from(UNSAFE_EXIT)
}

/// A transition's length, duration and worst figures.
fn print_transition(new: &Plan, tr: &Transition) {
    println!(
        "  transition: {} samples, {:.4} m, {:.3} s; worst margin {:.3} %, worst stop margin {:.3} % (λ_DC {} %); actuators at up to {:.2} % of their limits (stops included)",
        tr.samples,
        tr.transition_s,
        tr.transition_time_s,
        tr.worst_margin_percent,
        tr.worst_stop_margin_percent,
        new.limits.critical_percent,
        tr.worst_actuator_use_percent
    );
}
