use kinematics::*;
use std::time::Instant;
fn main() {
    let p = std::env::args().nth(1).unwrap();
    let sc = planner::Scenario::load(std::path::Path::new(&p)).unwrap();
    let mut ws = KinState::new(&sc.robot);
    for _ in 0..3 {
        let t0 = Instant::now();
        let cov = planner::path::coverage_path(&sc, &mut ws).unwrap();
        let t1 = Instant::now();
        let jp = planner::joint_path::track(
            &sc,
            &mut ws,
            &cov.legs,
            &cov.start_q,
            &cov.reference_q,
            sc.limits.segment_m,
        )
        .unwrap();
        let t2 = Instant::now();
        let rows = planner::constraints::build(&sc, &jp, &cov.legs, 10.05);
        let t3 = Instant::now();
        let plan = planner::plan(&sc).unwrap();
        let t4 = Instant::now();
        println!(
            "path {:.1} ms, track {:.1} ms, rows {:.1} ms, full plan {:.1} ms ({} pts)",
            (t1 - t0).as_secs_f64() * 1e3,
            (t2 - t1).as_secs_f64() * 1e3,
            (t3 - t2).as_secs_f64() * 1e3,
            (t4 - t3).as_secs_f64() * 1e3,
            rows.len()
        );
        let _ = plan;
    }
}
