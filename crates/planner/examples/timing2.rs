use kinematics::*;
use std::time::Instant;
fn main() {
    let p = std::env::args().nth(1).unwrap();
    let sc = planner::Scenario::load(std::path::Path::new(&p)).unwrap();
    let mut ws = KinState::new(&sc.robot);
    let centre = (sc.region_min + sc.region_max) / 2.0;
    for _ in 0..3 {
        let t0 = Instant::now();
        let _ = planner::probe::reference_posture(&sc, &mut ws, &centre);
        let t1 = Instant::now();
        let cov = planner::path::coverage_path(&sc, &mut ws).unwrap();
        let t2 = Instant::now();
        let jp = planner::joint_path::track(
            &sc,
            &mut ws,
            &cov.legs,
            &cov.start_q,
            &cov.reference_q,
            sc.limits.segment_m,
        )
        .unwrap();
        let t3 = Instant::now();
        let rows = planner::constraints::build(&sc, &jp, &cov.legs, 10.05);
        let t4 = Instant::now();
        let _plan = planner::plan(&sc).unwrap();
        let t5 = Instant::now();
        let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
        println!(
            "reference {:.1} coverage {:.1} track {:.1} rows {:.1} | full plan {:.1} ms ({} rows)",
            ms(t0, t1),
            ms(t1, t2),
            ms(t2, t3),
            ms(t3, t4),
            ms(t4, t5),
            rows.len()
        );
    }
}
