//! `planner-cli`: the zmpath command line.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod inspect;
mod job_cmd;
mod job_mcap;
mod job_plot;
mod map;
mod plan_cmd;
mod plan_plots;
mod plot;
mod plot_cmd;
mod removal_cmd;
mod replan_cmd;
mod service_cmd;
mod still;
mod still_cmd;
mod verify_cmd;

#[derive(Parser)]
#[command(
    name = "planner-cli",
    version,
    about = "Stability-aware tool-path planning for a grinding mobile manipulator"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the tool pose, link CoMs, total CoM, tool Jacobian and kinematic indices at a configuration.
    Inspect(inspect::Args),
    /// Stability maps of a scenario (thesis ch. 5) as CSV and SVG/PNG contour pictures.
    Map(map::Args),
    /// Plan a scenario: coverage path, joint path, time scaling, emergency-stop checks.
    Plan(plan_cmd::Args),
    /// Replan the rest of a plan from its state at an instant (or after an emergency stop) under changed conditions.
    Replan(replan_cmd::Args),
    /// Plan a whole wall as a job: base placements, every region planned, base moves, coverage, m²/h.
    Job(job_cmd::Args),
    /// Re-evaluate a plan independently; exit code 1 on any violation.
    Verify(verify_cmd::Args),
    /// Verify's removal raster of a plan (format 2 or 3) or a job: cleared, under, untouched, over, p95, peak, time per cleared m².
    Removal(removal_cmd::Args),
    /// Pictures of a plan (SVG + PNG): phase plane, ZMP, margins, tool path, joints, dwell.
    Plot(plot_cmd::Args),
    /// A picture of a plan log (MCAP) in the README's Foxglove layout: the 3D scene and plots at one instant.
    Still(still_cmd::Args),
    /// Serve plans over iceoryx2 shared memory (docs/ipc.md) until SIGTERM/SIGINT.
    Serve(service_cmd::ServeArgs),
    /// Ask a running plan service for a plan of a scenario.
    Request(service_cmd::RequestArgs),
}

fn main() -> ExitCode {
    quiet_on_closed_pipe();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Inspect(args) => inspect::run(&args),
        Command::Map(args) => map::run(&args),
        Command::Plan(args) => plan_cmd::run(&args),
        Command::Replan(args) => replan_cmd::run(&args),
        Command::Job(args) => job_cmd::run(&args),
        Command::Verify(args) => verify_cmd::run(&args),
        Command::Removal(args) => removal_cmd::run(&args),
        Command::Plot(args) => plot_cmd::run(&args),
        Command::Still(args) => still_cmd::run(&args),
        Command::Serve(args) => service_cmd::run_serve(&args),
        Command::Request(args) => service_cmd::run_request(&args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

/// A closed pipe (`planner-cli replan … | head`) ends the process quietly, as it does other
/// Unix tools, instead of `println!` panicking on the broken pipe: Rust ignores SIGPIPE.
fn quiet_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: restores the default disposition of one signal, before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
