//! Joint inverse dynamics against independent computations: Euler–Lagrange by finite
//! differences of the energies, virtual work of a tool wrench, and hand-solved cases.
mod common;
use approx::assert_relative_eq;
use common::{hand_robot, load, q, random_q, rng, HAND_URDF};
use kinematics::{
    forward_kinematics, inertial_torques, joint_torques, motion, point_jacobian, static_torques,
    tool_jacobian, wrench_torques, ExternalWrench, Jacobian6, JointVector, KinState, Robot,
    GRAVITY,
};
use nalgebra::Vector3;
use rand::Rng;

/// Kinetic energy Σ ½ m|v|² + ½ ωᵀIω from the velocity pass (q̈ plays no part).
fn kinetic(r: &Robot, ws: &mut KinState, q: &JointVector, qd: &JointVector) -> f64 {
    motion(r, ws, q, qd, &JointVector::zeros());
    r.bodies
        .iter()
        .enumerate()
        .map(|(k, b)| {
            let (v, w) = (ws.com_vel[k], ws.omega[k]);
            0.5 * b.mass * v.norm_squared() + 0.5 * w.dot(&(ws.inertia[k] * w))
        })
        .sum()
}

/// Potential energy Σ m g z of the CoMs.
fn potential(r: &Robot, ws: &mut KinState, q: &JointVector) -> f64 {
    forward_kinematics(r, ws, q);
    r.bodies
        .iter()
        .enumerate()
        .map(|(k, b)| b.mass * GRAVITY * ws.com[k].z)
        .sum()
}

fn unit(i: usize) -> JointVector {
    let mut e = JointVector::zeros();
    e[i] = 1.0;
    e
}

/// (d/dt ∂T/∂q̇ − ∂T/∂q, ∂V/∂q) by central differences.
///
/// T is quadratic in q̇, so ∂T/∂q̇ by a central difference is exact for any step: a unit step
/// keeps its rounding at ε·T. The time derivative follows q(t) = q0 + q̇0 t + ½ q̈0 t² with
/// step DT, ∂/∂q uses step DQ. Measured: the DT truncation dominates (error ∝ DT², ~1e-8
/// relative at DT = 3e-5, ~1e-6 at 3e-4); rounding is ~ε·T/DT ≈ 1e-10.
fn euler_lagrange(
    r: &Robot,
    ws: &mut KinState,
    q0: &JointVector,
    qd0: &JointVector,
    qdd0: &JointVector,
) -> (JointVector, JointVector) {
    const DT: f64 = 3e-5;
    const DQ: f64 = 1e-5;
    let mut inertial = JointVector::zeros();
    let mut gravity = JointVector::zeros();
    for i in 0..r.dof() {
        let e = unit(i);
        let momentum = |ws: &mut KinState, t: f64| {
            let q = q0 + qd0 * t + qdd0 * (0.5 * t * t);
            let qd = qd0 + qdd0 * t;
            (kinetic(r, ws, &q, &(qd + e)) - kinetic(r, ws, &q, &(qd - e))) / 2.0
        };
        let dp_dt = (momentum(ws, DT) - momentum(ws, -DT)) / (2.0 * DT);
        let dt_dq = (kinetic(r, ws, &(q0 + e * DQ), qd0) - kinetic(r, ws, &(q0 - e * DQ), qd0))
            / (2.0 * DQ);
        inertial[i] = dp_dt - dt_dq;
        gravity[i] =
            (potential(r, ws, &(q0 + e * DQ)) - potential(r, ws, &(q0 - e * DQ))) / (2.0 * DQ);
    }
    (inertial, gravity)
}

/// Random state: q inside the limits, |q̇| up to the velocity limit (at most 1.5), |q̈| ≤ 3.
fn random_state(r: &Robot, rng: &mut impl Rng) -> (JointVector, JointVector, JointVector) {
    let q = random_q(r, rng);
    let mut qd = JointVector::zeros();
    let mut qdd = JointVector::zeros();
    for i in 0..r.dof() {
        let vmax = r.velocity_limit[i].min(1.5);
        qd[i] = rng.gen_range(-vmax..vmax);
        qdd[i] = rng.gen_range(-3.0..3.0);
    }
    (q, qd, qdd)
}

#[test]
fn joint_torques_match_euler_lagrange() {
    let robots = [
        ("v1", load("v1").robot),
        ("v2", load("v2").robot),
        ("hand", hand_robot()),
    ];
    for (name, r) in &robots {
        let mut ws = KinState::new(r);
        let mut fd_ws = KinState::new(r);
        let mut rng = rng(11);
        let (mut worst_full, mut worst_inertial, mut worst_static) = (0.0f64, 0.0f64, 0.0f64);
        let mut scale_inertial = 0.0f64;
        for _ in 0..40 {
            let (q0, qd0, qdd0) = random_state(r, &mut rng);
            let (el_inertial, el_gravity) = euler_lagrange(r, &mut fd_ws, &q0, &qd0, &qdd0);
            motion(r, &mut ws, &q0, &qd0, &qdd0);
            let full = joint_torques(r, &ws, &ExternalWrench::zero());
            let inertial = inertial_torques(r, &ws);
            let stat = static_torques(r, &ws, &ExternalWrench::zero());
            // Relative to this state's largest torque, with a 1 N·m floor.
            let scale = 1.0 + (el_inertial + el_gravity).amax();
            worst_full = worst_full.max((full - el_inertial - el_gravity).amax() / scale);
            worst_inertial =
                worst_inertial.max((inertial - el_inertial).amax() / (1.0 + el_inertial.amax()));
            worst_static = worst_static.max((stat - el_gravity).amax() / (1.0 + el_gravity.amax()));
            scale_inertial = scale_inertial.max(el_inertial.amax());
            for i in r.dof()..q0.len() {
                assert_eq!(full[i], 0.0, "{name}: entry {i} past dof");
            }
        }
        eprintln!(
            "{name}: relative |τ − Euler–Lagrange|: full {worst_full:.1e}, inertial \
             {worst_inertial:.1e} (largest inertial τ {scale_inertial:.1}), static {worst_static:.1e}"
        );
        // FD error is ~1e-8; dropping ω×Iω gave 8e-4 (full) and 3e-2 (inertial) on v1.
        assert!(
            worst_full < 1e-6,
            "{name}: joint_torques vs EL: {worst_full:e}"
        );
        assert!(
            worst_inertial < 1e-6,
            "{name}: inertial_torques vs EL: {worst_inertial:e}"
        );
        assert!(
            worst_static < 1e-6,
            "{name}: static_torques vs ∂V/∂q: {worst_static:e}"
        );
    }
}

#[test]
fn joint_torques_is_inertial_plus_static_and_ignores_locks() {
    let d = load("v1");
    let r = &d.robot;
    let slider = r.first_prismatic().expect("V1 has a slider");
    let locked = r.with_locked_joint(slider, 1.2);
    let mut ws = KinState::new(r);
    let mut rng = rng(3);
    for _ in 0..20 {
        let (mut q0, qd0, qdd0) = random_state(r, &mut rng);
        q0[slider] = 1.2;
        motion(r, &mut ws, &q0, &qd0, &qdd0);
        let ext = random_wrench(&ws, r, &mut rng);
        let full = joint_torques(r, &ws, &ext);
        let sum = inertial_torques(r, &ws) + static_torques(r, &ws, &ext);
        assert_relative_eq!(full, sum, epsilon = 1e-9, max_relative = 1e-12);
        assert_eq!(joint_torques(&locked, &ws, &ext), full);
        assert!(
            full[slider].abs() > 1.0,
            "the locked slider still carries the arm"
        );
    }
}

fn random_vec(rng: &mut impl Rng, s: f64) -> Vector3<f64> {
    Vector3::new(
        rng.gen_range(-s..s),
        rng.gen_range(-s..s),
        rng.gen_range(-s..s),
    )
}

/// A grinding-sized wrench at a point within 0.1 m of the tool origin.
fn random_wrench(ws: &KinState, r: &Robot, rng: &mut impl Rng) -> ExternalWrench {
    ExternalWrench {
        force: random_vec(rng, 100.0),
        point: ws.tool_pose(r).translation.vector + random_vec(rng, 0.1),
        moment: random_vec(rng, 5.0),
    }
}

#[test]
fn tool_wrench_torques_are_minus_jacobian_transpose() {
    for name in ["v1", "v2"] {
        let d = load(name);
        let r = &d.robot;
        let mut ws = KinState::new(r);
        let mut rng = rng(5);
        let mut worst = 0.0f64;
        for _ in 0..50 {
            let q0 = random_q(r, &mut rng);
            forward_kinematics(r, &mut ws, &q0);
            let w = random_wrench(&ws, r, &mut rng);
            let tau = static_torques(r, &ws, &w) - static_torques(r, &ws, &ExternalWrench::zero());

            // Virtual work at the tool origin: the force moves there, its moment shifts.
            let mut jt = Jacobian6::zeros();
            tool_jacobian(r, &ws, &mut jt);
            let o = ws.tool_pose(r).translation.vector;
            let mut wt = nalgebra::Vector6::zeros();
            wt.fixed_rows_mut::<3>(0).copy_from(&w.force);
            wt.fixed_rows_mut::<3>(3)
                .copy_from(&(w.moment + (w.point - o).cross(&w.force)));
            let by_tool = -(jt.transpose() * wt);

            // The same with the Jacobian of the contact point itself.
            let mut jp = Jacobian6::zeros();
            point_jacobian(r, &ws, r.tool_body, &w.point, &mut jp);
            let mut wp = nalgebra::Vector6::zeros();
            wp.fixed_rows_mut::<3>(0).copy_from(&w.force);
            wp.fixed_rows_mut::<3>(3).copy_from(&w.moment);
            let by_point = -(jp.transpose() * wp);

            let scale = 1.0 + by_tool.amax();
            worst = worst.max((tau - by_tool).amax() / scale);
            worst = worst.max((tau - by_point).amax() / scale);
            // The wrench's share alone, without gravity.
            worst = worst.max((wrench_torques(r, &ws, &w) - by_tool).amax() / scale);
        }
        eprintln!("{name}: relative |τ_ext + Jᵀw|: {worst:.1e}");
        assert!(worst < 1e-12, "{name}: wrench torque vs −Jᵀw: {worst:e}");
    }
}

/// One link along +x on a pitch joint about −y (positive lifts the link), tool at its end.
const ARM_URDF: &str = r#"<robot name="arm">
  <link name="base_link"/>
  <link name="arm"><inertial><origin xyz="0.3 0 0"/><mass value="4"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="tool"/>
  <joint name="shoulder" type="revolute"><origin xyz="0 0 1"/><parent link="base_link"/><child link="arm"/><axis xyz="0 -1 0"/><limit lower="-2" upper="2" effort="50" velocity="1"/></joint>
  <joint name="tool_joint" type="fixed"><origin xyz="0.5 0 0"/><parent link="arm"/><child link="tool"/></joint>
</robot>"#;

#[test]
fn horizontal_link_holds_m_g_l() {
    let r = Robot::from_urdf_str(ARM_URDF, "arm.urdf", "tool").unwrap();
    let mut ws = KinState::new(&r);
    forward_kinematics(&r, &mut ws, &q(&[0.0]));
    let tau = static_torques(&r, &ws, &ExternalWrench::zero());
    assert_relative_eq!(tau[0], 4.0 * GRAVITY * 0.3, epsilon = 1e-12);
    // A 2 kg payload hanging at the tool: the environment pulls down with 2g.
    let payload = ExternalWrench {
        force: Vector3::new(0.0, 0.0, -2.0 * GRAVITY),
        point: ws.tool_pose(&r).translation.vector,
        moment: Vector3::zeros(),
    };
    let tau = static_torques(&r, &ws, &payload);
    assert_relative_eq!(tau[0], (4.0 * 0.3 + 2.0 * 0.5) * GRAVITY, epsilon = 1e-12);
    // Raised 60°: the lever arm shrinks to l·cos 60°.
    forward_kinematics(&r, &mut ws, &q(&[std::f64::consts::FRAC_PI_3]));
    let tau = static_torques(&r, &ws, &ExternalWrench::zero());
    assert_relative_eq!(tau[0], 4.0 * GRAVITY * 0.3 * 0.5, epsilon = 1e-12);
    // Angular acceleration about the joint, arm horizontal: (I_yy + m l²) α on top of m g l.
    let alpha = 2.0;
    motion(&r, &mut ws, &q(&[0.0]), &q(&[0.0]), &q(&[alpha]));
    let tau = joint_torques(&r, &ws, &ExternalWrench::zero());
    assert_relative_eq!(
        tau[0],
        (0.1 + 4.0 * 0.09) * alpha + 4.0 * GRAVITY * 0.3,
        epsilon = 1e-12
    );
}

#[test]
fn hand_chain_torques() {
    // Arm straight along +x: slider frame (0.1, 0, s), yaw axis at x = 0.1, pitch axis at
    // (0.6, 0, s + 0.2), tool at (1.0, 0, s + 0.2). Masses l1 2 kg, l2 3 kg, l3 1 kg.
    let r = hand_robot();
    let mut ws = KinState::new(&r);
    let (a_slider, alpha_yaw) = (0.5, 1.5);
    motion(
        &r,
        &mut ws,
        &q(&[0.3, 0.0, 0.0]),
        &q(&[0.0, 0.0, 0.0]),
        &q(&[a_slider, alpha_yaw, 0.0]),
    );
    let push = ExternalWrench {
        force: Vector3::new(0.0, 7.0, 20.0),
        point: Vector3::new(1.0, 0.0, 0.5),
        moment: Vector3::new(0.0, 0.0, 0.5),
    };
    let tau = joint_torques(&r, &ws, &push);
    // Slider lifts all 6 kg at g + a, less the surface's 20 N upward push.
    assert_relative_eq!(tau[0], 6.0 * (GRAVITY + a_slider) - 20.0, epsilon = 1e-12);
    // Yaw: I_zz about the axis = (0.07 + 3·0.25²) + (0.02 + 1·0.7²); the 7 N side force acts
    // 0.9 m out, the 0.5 N·m moment about z directly.
    let izz = 0.07 + 3.0 * 0.25 * 0.25 + 0.02 + 0.7 * 0.7;
    assert_relative_eq!(tau[1], izz * alpha_yaw - 0.9 * 7.0 - 0.5, epsilon = 1e-12);
    // Pitch about +y: gravity and the slider's lift on l3 (0.2 m out) rotate it positively,
    // so the motor holds with −m (g + a) l; the 20 N push 0.4 m out rotates it negatively.
    // Yaw's α moves l3 sideways and spins it about z: nothing about y.
    assert_relative_eq!(
        tau[2],
        -(GRAVITY + a_slider) * 0.2 + 0.4 * 20.0,
        epsilon = 1e-12
    );
}

#[test]
fn effort_limits_are_read_from_urdf() {
    let v1 = load("v1").robot;
    assert_eq!(
        v1.effort_limit.as_slice(),
        &[1000.0, 330.0, 330.0, 330.0, 56.0, 56.0, 56.0, 0.0]
    );
    let hand = hand_robot();
    assert_eq!(&hand.effort_limit.as_slice()[..3], &[1.0, 1.0, 1.0]);
    assert!(hand.effort_limit.as_slice()[3..].iter().all(|&e| e == 0.0));

    // Missing effort (urdf-rs reads it as 0) or an explicit 0: no limit known.
    let slider_limit = r#"<limit lower="0" upper="1" effort="1" velocity="0.3"/>"#;
    let missing = HAND_URDF.replace(
        slider_limit,
        r#"<limit lower="0" upper="1" velocity="0.3"/>"#,
    );
    assert_ne!(missing, HAND_URDF);
    let r = Robot::from_urdf_str(&missing, "m.urdf", "tool").unwrap();
    assert_eq!(r.effort_limit[0], f64::INFINITY);
    assert_eq!(r.effort_limit[1], 1.0);
    let zero = HAND_URDF.replace(
        slider_limit,
        &slider_limit.replace(r#"effort="1""#, r#"effort="0""#),
    );
    let r = Robot::from_urdf_str(&zero, "z.urdf", "tool").unwrap();
    assert_eq!(r.effort_limit[0], f64::INFINITY);

    for bad in ["-5", "NaN", "inf"] {
        let text = HAND_URDF.replace(
            slider_limit,
            &slider_limit.replace(r#"effort="1""#, &format!(r#"effort="{bad}""#)),
        );
        let e = Robot::from_urdf_str(&text, "bad.urdf", "tool")
            .expect_err("must be refused")
            .to_string();
        assert!(
            e.starts_with("bad.urdf: joint 'slider' <limit effort>"),
            "{bad}: {e}"
        );
        assert!(e.contains(bad), "{bad}: {e}");
    }
}
