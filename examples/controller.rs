//! A robot controller talking to the plan service (issues 13 and 23): it streams the bundled
//! wall plan at a 250 Hz control tick in simulated time; at t = 10 s the measured normal force
//! jumps from 80 to 120 N and at t = 15 s the operator turns the feed override to 50 % — each
//! replanned for a switch a few ticks ahead while the old trajectory goes on, a reply later
//! than its switch dropped and asked again further ahead — and at t = 20 s the emergency stop
//! is pressed → the category-1 stop as planned, then a replan that resumes from rest where it
//! ends, to the end of the job. Every step is printed with its margins, and the run fails
//! unless what it executed is continuous in t, q and q̇ (see `controller_demo.rs`).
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
