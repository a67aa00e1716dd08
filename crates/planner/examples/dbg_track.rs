use kinematics::*;
fn main() {
    let p = std::env::args().nth(1).unwrap();
    let sc = planner::Scenario::load(std::path::Path::new(&p)).unwrap();
    let mut ws = KinState::new(&sc.robot);
    let cov = planner::path::coverage_path(&sc, &mut ws).unwrap();
    println!(
        "start {:?}\nref {:?}",
        &cov.start_q.as_slice()[..7],
        &cov.reference_q.as_slice()[..7]
    );
    let legs = &cov.legs[..1];
    match planner::joint_path::track(&sc, &mut ws, legs, &cov.start_q, &cov.reference_q, 0.001) {
        Ok(jp) => println!("ok {}", jp.points.len()),
        Err(e) => println!("{e}"),
    }
    // print manipulability along first leg using probes
    let l = legs[0];
    for k in 0..=20 {
        let f = k as f64 / 20.0;
        let pt = l.start + (l.end - l.start) * f;
        let t = IkTarget {
            position: pt,
            axis: sc.surface.tool_axis(),
        };
        let r = solve_ik(
            &sc.robot,
            &mut ws,
            &t,
            &cov.start_q,
            &IkOptions::default(),
            None,
            None,
        );
        if let Ok(s) = r {
            forward_kinematics(&sc.robot, &mut ws, &s.q);
            let m = manipulability_5dof(&sc.robot, &ws);
            println!(
                "{f:.2} q {:?} w {:.4} k {:.4}",
                s.q.as_slice()[..7]
                    .iter()
                    .map(|x| (x * 100.0).round() / 100.0)
                    .collect::<Vec<_>>(),
                m.manipulability,
                m.inverse_condition
            );
        }
    }
}
