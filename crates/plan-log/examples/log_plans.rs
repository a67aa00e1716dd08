//! Plans scenarios and logs them into one new MCAP file:
//!
//!     cargo run --release -p plan-log --example log_plans -- OUT.mcap SCENARIO.yaml...

use std::path::Path;

fn main() {
    if let Err(e) = run() {
        eprintln!("log_plans: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [out, scenarios @ ..] = args.as_slice() else {
        return Err("usage: log_plans OUT.mcap SCENARIO.yaml...".into());
    };
    if scenarios.is_empty() {
        return Err("usage: log_plans OUT.mcap SCENARIO.yaml...".into());
    }
    let mut log = plan_log::PlanLog::create(Path::new(out))?;
    for scenario in scenarios {
        let sc = planner::Scenario::load(Path::new(scenario))?;
        let plan = sc.solve()?.into_plan();
        log.write_plan(&serde_json::json!({"scenario": scenario}), &plan)?;
        println!(
            "{scenario}: {} samples, {:.2} s",
            plan.samples.len(),
            plan.summary.duration_s
        );
    }
    log.finish()?;
    println!("{out}: {} bytes", std::fs::metadata(out)?.len());
    Ok(())
}
