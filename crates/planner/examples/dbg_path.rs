use kinematics::*;
fn main() {
    let p = std::env::args().nth(1).unwrap();
    let sc = planner::Scenario::load(std::path::Path::new(&p)).unwrap();
    let mut ws = KinState::new(&sc.robot);
    let cov = planner::path::coverage_path(&sc, &mut ws).unwrap();
    println!("{}", cov.split_note);
    let mut s = 0.0;
    for l in &cov.legs {
        println!(
            "{:?} sub{} {:.3}..{:.3}  start {:?} end {:?}",
            l.kind,
            l.sub_path,
            s,
            s + l.length(),
            sc.surface.coordinates(&l.start).as_slice(),
            sc.surface.coordinates(&l.end).as_slice()
        );
        s += l.length();
    }
    for u in &cov.uncovered {
        println!(
            "uncovered pass {} {:?}..{:?} {:.3} m2 {:?}",
            u.pass, u.from_uv, u.to_uv, u.area_m2, u.reason
        );
    }
}
