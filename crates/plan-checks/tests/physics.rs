//! Planner-level physics: the analytic trapezoid, monotonicity in λ, the direction in which
//! the process force moves the ZMP.
mod common;
use common::scenario;
use kinematics::{JointVector, KinState};
use nalgebra::Vector2;
use planner::path::{Leg, LegKind};
use zmp::{evaluate, Wrench};

#[test]
fn straight_air_stroke_without_binding_stability_is_the_analytic_trapezoid() {
    // Slow tool, gentle acceleration limit, generous stop distance, λ = 0: only V and a bind.
    let sc = scenario(
        "wall.yaml",
        &[
            (
                "tool_speed_m_s: 0.25",
                "tool_speed_m_s: 0.1\n  tool_accel_m_s2: 0.2",
            ),
            ("critical_percent: 10 ", "critical_percent: 0 "),
            ("stop_distance_m: 0.03", "stop_distance_m: 0.3"),
        ],
    );
    let mut ws = KinState::new(&sc.model.robot);
    let lift = sc.problem.site.surface.normal.into_inner() * 0.03;
    let a = sc.problem.site.surface.point(&Vector2::new(-0.43, 1.3)) + lift;
    let b = sc.problem.site.surface.point(&Vector2::new(-0.43, 1.7)) + lift;
    let leg = Leg {
        start: a,
        end: b,
        kind: LegKind::Air,
        sub_path: 0,
        joint_target: None,
        pass: None,
        reference: None,
        pieces: Vec::new(),
    };
    let reference = planner::probe::reference_posture(
        &sc.model,
        &sc.problem,
        &mut ws,
        &Vector2::new(-0.43, 1.5),
    )
    .unwrap();
    let start =
        planner::probe::air_posture(&sc.model, &sc.problem, &mut ws, &a, &reference).unwrap();
    let jp = planner::joint_path::track(
        &sc.model,
        &sc.problem,
        &mut ws,
        std::slice::from_ref(&leg),
        &start,
        &reference,
        0.001,
    )
    .unwrap();
    let rows = planner::point_rows::build(&sc.model, &sc.problem, &jp, &[leg], 0.0);
    let caps: Vec<f64> = rows.iter().map(|r| r.speed_cap).collect();
    let limits = planner::leg_constraints::LegConstraints::new(
        rows.leg(0),
        &caps,
        Some(0.2),
        &sc.model.actuators,
    );
    let p = planner::toppra::solve(
        &limits.set().unwrap(),
        jp.leg_ds[0],
        planner::toppra::Start::rest(jp.leg_ds[0]),
    )
    .unwrap();
    let t: f64 = (1..p.x.len())
        .map(|i| planner::interp::segment_time(jp.leg_ds[0], p.x[i - 1].sqrt(), p.x[i].sqrt()))
        .sum();
    let (l, v, acc) = (0.4, 0.1, 0.2);
    let analytic = l / v + v / acc;
    assert!(
        (t - analytic).abs() < 2e-3,
        "duration {t} vs analytic trapezoid {analytic}"
    );
    // Cruise at V (ṡ·|J q′|, where the differenced q′ gives |J q′| = 1 to ~1e-6).
    let vmax =
        p.x.iter()
            .zip(rows.iter())
            .fold(0.0f64, |m, (x, r)| m.max(x.sqrt() * r.tool_dir.norm()));
    assert!((vmax - v).abs() < 1e-9, "cruise speed {vmax}");
    // Accelerate at exactly a_max from rest, cruise, brake at a_max.
    assert!((p.u[0] - acc).abs() < 1e-9 && (p.u[p.u.len() - 1] + acc).abs() < 1e-9);
}

#[test]
fn tightening_the_critical_line_never_shortens_a_plan() {
    let mut last = 0.0;
    for lam in ["0 ", "10 ", "20 ", "30 "] {
        let sc = scenario(
            "wall.yaml",
            &[
                ("critical_percent: 10 ", &format!("critical_percent: {lam}")),
                ("u_m: [-0.69, 0.69]", "u_m: [-0.3, 0.3]"),
                ("tool_speed_m_s: 0.25", "tool_speed_m_s: 0.6"),
            ],
        );
        let plan = sc.solve().map(planner::Trajectory::into_plan).unwrap();
        let d = plan.summary.duration_s;
        assert!(
            d >= last - 1e-9,
            "λ = {lam}: {d} s is shorter than {last} s at the looser line"
        );
        assert!(
            plan.summary.min_s_long.min(plan.summary.min_s_lat)
                >= lam.trim().parse::<f64>().unwrap()
        );
        last = d;
    }
}

#[test]
fn process_force_moves_the_zmp_the_way_physics_says() {
    for (example, expect) in [
        ("wall.yaml", "back"),
        ("ceiling.yaml", "heavier"),
        ("ground.yaml", "lighter"),
    ] {
        let mut values = Vec::new();
        for f in ["0", "40", "80"] {
            let sc = scenario(
                example,
                &[("normal_force_n: 80", &format!("normal_force_n: {f}"))],
            );
            let mut ws = KinState::new(&sc.model.robot);
            let centre = (sc.problem.region.min + sc.problem.region.max) / 2.0;
            let q = planner::probe::reference_posture(&sc.model, &sc.problem, &mut ws, &centre)
                .unwrap();
            let tool = sc.problem.site.surface.point(&centre);
            let dir = sc.problem.site.surface.direction(&Vector2::new(0.0, 1.0));
            let w = Wrench::grinding(&sc.problem.site.surface, &sc.problem.process, &dir, tool);
            let z = JointVector::zeros();
            let r = evaluate(&sc.model.robot, &mut ws, &q, &z, &z, &w, &sc.model.polygon);
            values.push((r.zmp.unwrap().x, r.terms.n));
        }
        match expect {
            // The wall pushes the tool towards the robot, high above the ground: the ZMP moves back.
            "back" => assert!(
                values[0].0 > values[1].0 && values[1].0 > values[2].0,
                "{example}: {values:?}"
            ),
            // The ceiling pushes the tool down: the wheels carry F_N more.
            "heavier" => assert!(
                (values[2].1 - values[0].1 - 80.0).abs() < 1e-6,
                "{example}: {values:?}"
            ),
            // The floor pushes the tool up: the wheels carry F_N less.
            _ => assert!(
                (values[0].1 - values[2].1 - 80.0).abs() < 1e-6,
                "{example}: {values:?}"
            ),
        }
    }
}
