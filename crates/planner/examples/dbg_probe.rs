use kinematics::*;
use nalgebra::Vector2;
fn main() {
    let p = std::env::args().nth(1).unwrap();
    let u: f64 = std::env::args().nth(2).unwrap().parse().unwrap();
    let v: f64 = std::env::args().nth(3).unwrap().parse().unwrap();
    let sc = planner::Scenario::load(std::path::Path::new(&p)).unwrap();
    let mut ws = KinState::new(&sc.robot);
    let target = IkTarget {
        position: sc.surface.point(&Vector2::new(u, v)),
        axis: sc.surface.tool_axis(),
    };
    let scene = CollisionScene {
        model: sc.collision(),
        planes: &sc.planes,
        contact_plane: Some(sc.contact_plane),
    };
    let r = solve_ik_with_restarts(
        &sc.robot,
        &mut ws,
        &target,
        &sc.home_q(),
        &IkOptions::default(),
        None,
        Some(&scene),
        500,
    );
    println!(
        "{:?}",
        r.map(|s| (s.restarts, s.q.as_slice()[..7].to_vec()))
    );
    let r = solve_ik(
        &sc.robot,
        &mut ws,
        &target,
        &sc.home_q(),
        &IkOptions::default(),
        None,
        None,
    );
    if let Ok(s) = r {
        forward_kinematics(&sc.robot, &mut ws, &s.q);
        println!(
            "no-scene sol {:?} hit {:?}",
            s.q.as_slice()[..7].to_vec(),
            sc.collision()
                .check(&sc.robot, &ws, &sc.planes, Some(sc.contact_plane))
        );
    }
}
