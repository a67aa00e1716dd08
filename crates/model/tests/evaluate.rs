//! The model's evaluation against a planner's own samples (the start of the bundled wall's
//! first stroke): it reproduces their stored margins, normal forces and torques; its stop
//! simulation follows the plan format's stop, and a hook changes only what it says.

use kinematics::{joint_vector, JointVector};
use model::{
    load, stop_query, stop_worst, vec3, wrench_at, Ctx, Model, ModelError, Stop, StopHook,
    STOP_POINTS,
};
use plan_format::plan::{finite_margin, Plan, Sample};
use zmp::Wrench;

fn plan() -> Plan {
    serde_json::from_str(include_str!("fixtures/wall-first-samples.json")).unwrap()
}

#[test]
fn the_evaluator_reproduces_the_planners_margins_normal_forces_and_torques() {
    let plan = plan();
    let mut c = load(&plan).unwrap();
    for (i, s) in plan.samples.iter().enumerate() {
        let (q, qd, qdd) = (
            joint_vector(&s.q),
            joint_vector(&s.qd),
            joint_vector(&s.qdd),
        );
        let w = wrench_at(s, vec3(&s.contact_point));
        let (m, normal) = c.margins(&q, &qd, &qdd, &w);
        let tau = c.torques(&w);
        // verify's tolerances for the stored values.
        assert!(
            (finite_margin(m.s_long) - s.s_long).abs() < 1e-4,
            "sample {i}"
        );
        assert!(
            (finite_margin(m.s_lat) - s.s_lat).abs() < 1e-4,
            "sample {i}"
        );
        assert!((normal - s.normal_force).abs() < 1e-6 * normal.abs().max(1.0));
        let stored = joint_vector(&s.tau);
        assert!(
            (stored - tau).amax() < 1e-6 * (1.0 + tau.amax()),
            "sample {i}"
        );
    }
}

#[test]
fn the_stop_at_rest_is_the_pose_standing_still() {
    let plan = plan();
    let mut c = load(&plan).unwrap();
    let s = &plan.samples[0];
    assert_eq!(s.sd, 0.0);
    let stop = stop_query(&mut c, &plan, 0, s.s, 0.0).unwrap();
    assert_eq!(
        (stop.distance, stop.duration_s, stop.end_s),
        (0.0, 0.0, s.s)
    );
    // The plan stores the same: the margins of the pose with no motion at all.
    assert!((finite_margin(stop.margins.s_long) - s.stop_s_long).abs() < 1e-4);
    assert!((finite_margin(stop.margins.s_lat) - s.stop_s_lat).abs() < 1e-4);
    // Standing still is not the sample's own state (it accelerates from rest there).
    assert!((s.s_long - s.stop_s_long).abs() > 1.0);
}

#[test]
fn a_moving_stop_brakes_at_constant_deceleration_along_the_samples() {
    let plan = plan();
    let mut c = load(&plan).unwrap();
    let (i, end) = (5, plan.samples.len() - 1);
    let s = &plan.samples[i];
    assert!(s.sd > 0.0);
    let stop = stop_query(&mut c, &plan, 0, s.s, s.sd).unwrap();
    assert!(stop.distance > 0.0 && stop.distance <= plan.samples[end].s - s.s);
    assert!((stop.duration_s - 2.0 * stop.distance / s.sd).abs() < 1e-12);
    assert_eq!(stop.end_s, s.s + stop.distance);
    // From a sample the query is the simulation from that sample, point for point.
    let mut points = 0;
    let from_sample = Stop {
        from: i,
        end,
        s0: s.s,
        v2: s.sd * s.sd,
        d: stop.distance,
    };
    let along = stop_worst(&mut c, &plan.samples, &from_sample, s, &mut points, None).margins;
    assert_eq!(points, STOP_POINTS + 1);
    assert_eq!(along.s_long, stop.margins.s_long);
    assert_eq!(along.s_lat, stop.margins.s_lat);
    // Off the leg, or on a leg the plan has not: refused with the reason.
    let e = stop_query(&mut c, &plan, 0, plan.samples[end].s + 1.0, s.sd).unwrap_err();
    assert!(e.contains("is not on leg 0"), "{e}");
    let e = stop_query(&mut c, &plan, 3, s.s, s.sd).unwrap_err();
    assert!(e.contains("leg 3 is not in the plan"), "{e}");
}

/// Counts the points, keeps their torques; optionally evaluates off the surface.
struct Probe {
    points: usize,
    tau: Vec<JointVector>,
    no_contact: bool,
}

impl StopHook for Probe {
    fn wrench(&self, of: &Sample, point: nalgebra::Vector3<f64>) -> Wrench {
        if self.no_contact {
            Wrench::zero(point)
        } else {
            wrench_at(of, point)
        }
    }

    fn at_point(&mut self, c: &Ctx, w: &Wrench) {
        self.points += 1;
        self.tau.push(c.torques(w));
    }
}

fn stop_with(c: &mut Ctx, plan: &Plan, hook: Option<&mut dyn StopHook>) -> zmp::Margins {
    let (i, end) = (5, plan.samples.len() - 1);
    let s = &plan.samples[i];
    let mut points = 0;
    let stop = Stop {
        from: i,
        end,
        s0: s.s,
        v2: s.sd * s.sd,
        d: 0.004,
    };
    stop_worst(c, &plan.samples, &stop, s, &mut points, hook).margins
}

#[test]
fn a_stop_hook_sees_every_point_and_changes_only_the_wrench_it_gives() {
    let plan = plan();
    let mut c = load(&plan).unwrap();
    let bare = stop_with(&mut c, &plan, None);
    let mut probe = Probe {
        points: 0,
        tau: Vec::new(),
        no_contact: false,
    };
    let seen = stop_with(&mut c, &plan, Some(&mut probe));
    assert_eq!((seen.s_long, seen.s_lat), (bare.s_long, bare.s_lat));
    assert_eq!(probe.points, STOP_POINTS + 1);
    assert!(probe.tau.iter().all(|t| t.iter().all(|x| x.is_finite())));
    // The disc off the surface: without the 80 N push and its friction the margins move.
    let mut lifted = Probe {
        points: 0,
        tau: Vec::new(),
        no_contact: true,
    };
    let off = stop_with(&mut c, &plan, Some(&mut lifted));
    assert!((off.s_long - bare.s_long).abs() > 1.0, "{off:?} {bare:?}");
    assert!(lifted.tau[0] != probe.tau[0]);
}

#[test]
fn a_plan_that_does_not_fit_its_robot_is_refused_with_the_reason() {
    let plan = plan();
    let model = Model::load(&plan).unwrap();
    assert_eq!(
        model.robot.joint_names().count(),
        plan.robot.joint_names.len()
    );
    assert!(model.collision.is_some(), "the V1 sidecar loads");

    let mut renamed = plan.clone();
    renamed.robot.joint_names[1] = "elbow".into();
    let e = Model::load(&renamed).err().unwrap();
    assert!(matches!(e, ModelError::Mismatch(_)));
    let e = e.to_string();
    assert!(e.starts_with("the plan is inconsistent with its robot: joint names"));
    assert!(e.contains("elbow") && e.contains("\"j2\""), "{e}");

    let mut off_leg = plan.clone();
    off_leg.samples[3].leg = 1;
    let e = Ctx::new(&model, &off_leg).err().unwrap().to_string();
    assert!(e.contains("samples: a sample (#3 counting samples, then knots) is on leg 1 of 1"));

    let mut missing = plan.clone();
    missing.robot.urdf = "no-such-robot.urdf".into();
    missing.robot.sidecar = "no-such-robot.yaml".into();
    let e = Model::load(&missing).err().unwrap();
    assert!(matches!(e, ModelError::Robot(_)), "{e}");
}
