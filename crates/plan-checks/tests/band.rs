//! Plans for a force band (docs/robust-band.md): every corner verified, interior points no
//! worse than the corners (by direct evaluation, independent of the corner argument), no
//! faster than any single value, and bad bands refused by name.
mod common;

use common::{scenario, scenario_err};
use kinematics::{joint_vector, KinState};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use zmp::{evaluate, Wrench};

const BAND: [(&str, &str); 2] = [
    ("normal_force_n: 80", "normal_force_n: [0, 110]"),
    (
        "friction_coefficient: 0.3",
        "friction_coefficient: [0.2, 0.4]",
    ),
];

fn band_plan() -> planner::Plan {
    scenario("ceiling.yaml", &BAND)
        .solve()
        .map(planner::Trajectory::into_plan)
        .unwrap()
}

#[test]
fn a_band_plan_passes_verify_at_every_corner() {
    let plan = band_plan();
    let band = plan.process.band.expect("the plan names its band");
    assert_eq!(band.normal_force_n, [0.0, 110.0]);
    assert_eq!(band.friction_coefficient, [0.2, 0.4]);
    // The samples report the centre.
    assert_eq!(plan.process.normal_force_n, 55.0);
    let rep = verify::verify(&plan).unwrap();
    // (0, ·), (110, 0.2), (110, 0.4) and the disc off the surface.
    assert_eq!(rep.band_corners.len(), 4);
    assert_eq!(plan.summary.band_corners.len(), 4);
    assert!(rep.ok(), "{:?}", rep.violation_counts);
    let lambda = plan.limits.critical_percent;
    for (c, s) in rep.band_corners.iter().zip(&plan.summary.band_corners) {
        assert_eq!(c.corner, s.corner);
        assert!(
            c.report.ok(),
            "{:?}: {:?}",
            c.corner,
            c.report.violation_counts
        );
        assert!(c.report.stop_points > 0 && c.report.interpolated_points > 0);
        let worst = c.report.worst_s_long.min(c.report.worst_s_lat);
        assert!(worst >= lambda - 1e-6, "{:?}: {worst}", c.corner);
        // The planner's corner summary agrees with verify's direct evaluation at the samples.
        let planned = s.min_s_long.min(s.min_s_lat);
        assert!((planned - worst).abs() < 1e-6, "{planned} vs {worst}");
    }
    // Some corner holds the line exactly (the band binds), within the guard band.
    let tightest = rep
        .band_corners
        .iter()
        .map(|c| c.report.worst_s_long.min(c.report.worst_s_lat))
        .fold(f64::INFINITY, f64::min);
    assert!(tightest < lambda + 0.5, "{tightest}");
}

/// Margins and normal force at a sample's state under normal force `f` and friction `mu`,
/// evaluated directly: the wrench rebuilt from the sample's own (its normal part along the
/// surface normal, its friction along the rest), with the disc torque `torque` on or off.
fn direct(
    ctx: &mut (kinematics::Robot, KinState, zmp::SupportPolygon),
    s: &planner::Sample,
    normal: &Vector3<f64>,
    f: f64,
    mu: f64,
    contact: bool,
) -> (f64, f64) {
    let (robot, ws, polygon) = ctx;
    let force = Vector3::from(s.force);
    let tangential = force - normal * normal.dot(&force);
    let dir = tangential / tangential.norm();
    let point = Vector3::from(s.contact_point);
    let w = if contact && s.contact {
        Wrench {
            force: normal * f + dir * (mu * f),
            torque: Vector3::from(s.torque),
            point,
        }
    } else {
        Wrench::zero(point)
    };
    let (q, qd, qdd) = (
        joint_vector(&s.q),
        joint_vector(&s.qd),
        joint_vector(&s.qdd),
    );
    let r = evaluate(robot, ws, &q, &qd, &qdd, &w, polygon);
    (r.margins.min(), r.terms.n)
}

#[test]
fn interior_points_are_no_worse_than_the_corners() {
    let plan = band_plan();
    let sc = scenario("ceiling.yaml", &BAND);
    let normal = sc.problem.site.surface.normal.into_inner();
    let mut ctx = (
        sc.model.robot.clone(),
        KinState::new(&sc.model.robot),
        sc.model.polygon.clone(),
    );
    let corners = [(0.0, 0.2), (0.0, 0.4), (110.0, 0.2), (110.0, 0.4)];
    let mut rng = rand::rngs::StdRng::seed_from_u64(13);
    let (mut checked, mut best_gap) = (0, f64::NEG_INFINITY);
    for s in plan.samples.iter().filter(|s| s.contact).step_by(7) {
        let at = |ctx: &mut _, (f, mu): (f64, f64)| direct(ctx, s, &normal, f, mu, true);
        let mut corner_min = (f64::INFINITY, f64::INFINITY);
        for c in corners {
            let (m, n) = at(&mut ctx, c);
            corner_min = (corner_min.0.min(m), corner_min.1.min(n));
        }
        for _ in 0..4 {
            let p = (rng.gen_range(0.0..110.0), rng.gen_range(0.2..0.4));
            let (m, n) = at(&mut ctx, p);
            assert!(
                m >= corner_min.0 - 1e-9,
                "t = {}: margin {m} at {p:?} below the corners' {}",
                s.t,
                corner_min.0
            );
            assert!(n >= corner_min.1 - 1e-9 * n.abs());
            best_gap = best_gap.max(m - corner_min.0);
            checked += 1;
        }
        // The plan keeps the line at every corner, so at every interior point too.
        assert!(corner_min.0 >= plan.limits.critical_percent - 1e-6);
    }
    assert!(checked > 1000, "{checked}");
    // A box that matters: interior points are strictly better than the worst corner somewhere.
    assert!(best_gap > 0.01, "{best_gap}");
}

#[test]
fn a_band_plan_is_no_faster_than_any_single_value() {
    let band = band_plan();
    let singles: [&[(&str, &str)]; 4] = [
        &[("normal_force_n: 80", "normal_force_n: 0")],
        &[
            ("normal_force_n: 80", "normal_force_n: 110"),
            ("friction_coefficient: 0.3", "friction_coefficient: 0.2"),
        ],
        &[
            ("normal_force_n: 80", "normal_force_n: 110"),
            ("friction_coefficient: 0.3", "friction_coefficient: 0.4"),
        ],
        // The disc off the surface: no force, no disc torque.
        &[
            ("normal_force_n: 80", "normal_force_n: 0"),
            ("torque_nm: 2.0", "torque_nm: 0"),
        ],
    ];
    for edit in singles {
        let one = scenario("ceiling.yaml", edit)
            .solve()
            .map(planner::Trajectory::into_plan)
            .unwrap();
        // The same path, so the durations compare time scalings alone.
        assert_eq!(one.samples.len(), band.samples.len(), "{edit:?}");
        assert!(
            band.summary.duration_s >= one.summary.duration_s - 1e-9,
            "{edit:?}: band {} s, single value {} s",
            band.summary.duration_s,
            one.summary.duration_s
        );
    }
}

#[test]
fn a_band_of_zero_width_plans_the_single_value() {
    let one = scenario("ground.yaml", &[])
        .solve()
        .map(planner::Trajectory::into_plan)
        .unwrap();
    let band = (scenario(
        "ground.yaml",
        &[
            ("normal_force_n: 80", "normal_force_n: [80, 80]"),
            (
                "friction_coefficient: 0.3",
                "friction_coefficient: [0.3, 0.3]",
            ),
        ],
    ))
    .solve()
    .map(planner::Trajectory::into_plan)
    .unwrap();
    assert_eq!(band.summary.band_corners.len(), 1);
    assert_eq!(one.samples.len(), band.samples.len());
    for (a, b) in one.samples.iter().zip(&band.samples) {
        assert_eq!((a.t, a.s, a.sd, a.sdd), (b.t, b.s, b.sd, b.sdd));
        assert_eq!((a.s_long, a.s_lat), (b.s_long, b.s_lat));
    }
}

#[test]
fn appendix_a_refuses_a_band() {
    let mut sc = scenario("ground.yaml", &BAND);
    sc.problem.mode = planner::Mode::AppendixA;
    match sc.solve().map(planner::Trajectory::into_plan) {
        Err(e @ planner::PlanError::BandNeedsOptimal) => {
            assert!(e.to_string().contains("optimal"), "{e}")
        }
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("appendix-a must refuse a band"),
    }
}

#[test]
fn bad_bands_name_file_and_field() {
    let cases: &[(&str, &str, &str, &str)] = &[
        (
            "normal_force_n: 80",
            "normal_force_n: [110, 70]",
            "process.normal_force_n",
            "above",
        ),
        (
            "normal_force_n: 80",
            "normal_force_n: [.nan, 70]",
            "process.normal_force_n[0]",
            "out of range",
        ),
        (
            "normal_force_n: 80",
            "normal_force_n: [-5, 70]",
            "process.normal_force_n[0]",
            "out of range",
        ),
        (
            "normal_force_n: 80",
            "normal_force_n: [70, 900]",
            "process.normal_force_n[1]",
            "out of range",
        ),
        (
            "friction_coefficient: 0.3",
            "friction_coefficient: [0.4, 0.2]",
            "process.friction_coefficient",
            "above",
        ),
        (
            "friction_coefficient: 0.3",
            "friction_coefficient: [0.2, .nan]",
            "process.friction_coefficient[1]",
            "out of range",
        ),
    ];
    for (from, to, field, why) in cases {
        let e = scenario_err("ground.yaml", &[(from, to)]);
        assert!(
            e.starts_with(&format!("bad.yaml: {field}: ")) && e.contains(why),
            "{to}: {e}"
        );
    }
    // The value sets its own band only when it is given as one.
    let sc = scenario("ground.yaml", &[]);
    assert!(sc.problem.band.is_none());
}
