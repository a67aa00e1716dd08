//! A robot controller talking to the plan service (issue 13's demo): it requests the bundled
//! wall plan resampled at 1 kHz and plays it back in simulated time; at t = 10 s the measured
//! normal force jumps from 80 to 120 N → it asks for a replan from its moving state and
//! continues on the new trajectory; at t = 15 s the operator turns the feed override to 50 %
//! → replan, continue; at t = 20 s the emergency stop is pressed → the category-1 stop as
//! planned, then a replan that resumes from rest where it ends, to the end of the job. Each
//! transition is printed with its margins (and, when the state is not admissible under the
//! new conditions, the transition the server returned, with how far below λ_DC it goes).
//!
//! Start a server first: `planner-cli serve --root examples`, then
//! `cargo run --release -p plan-service --example controller -- [--prefix P]`.

#[path = "controller_demo.rs"]
mod controller_demo;

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let prefix = args
        .iter()
        .position(|a| a == "--prefix")
        .and_then(|i| args.get(i + 1))
        .cloned();
    let wall = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/wall.yaml");
    let result = std::fs::read_to_string(&wall)
        .map_err(|e| format!("{}: {e}", wall.display()))
        .and_then(|yaml| {
            controller_demo::run(
                prefix.as_deref(),
                &yaml,
                &controller_demo::Script::default(),
            )
        });
    match result {
        Ok(_) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("controller: {e}");
            std::process::ExitCode::from(2)
        }
    }
}
