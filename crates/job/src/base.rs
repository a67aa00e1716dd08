//! Base moves between stops: the arm stowed, the holonomic base translating sideways along
//! the wall (heading fixed perpendicular to it) with a trapezoidal speed profile whose
//! acceleration keeps the ZMP inside the critical lines, the inertial force of every link
//! included (zmp's base-acceleration term), and the base's emergency stop checked the same way.

use kinematics::{forward_kinematics, JointVector, KinState, Robot};
use nalgebra::Vector3;
use planner::Scenario;
use zmp::{evaluate_with_base_accel, Margins, Wrench};

/// Worst margins of the unit at rest in pose `q` while the base accelerates or brakes at
/// `a` m/s² sideways (along ±y of S; the wall runs along y_S).
pub fn lateral_margins(
    sc: &Scenario,
    robot: &Robot,
    ws: &mut KinState,
    q: &JointVector,
    a: f64,
) -> Margins {
    margins_along(sc, robot, ws, q, [0.0, 1.0], a)
}

/// Worst margins of the unit at rest in pose `q` while the base accelerates or brakes at
/// `a` m/s² along ±`dir` (a unit vector in S's ground plane).
pub fn margins_along(
    sc: &Scenario,
    robot: &Robot,
    ws: &mut KinState,
    q: &JointVector,
    dir: [f64; 2],
    a: f64,
) -> Margins {
    let zero = JointVector::zeros();
    let w = Wrench::zero(Vector3::zeros());
    let at = |ws: &mut KinState, s: f64| {
        evaluate_with_base_accel(
            robot,
            ws,
            q,
            &zero,
            &zero,
            &w,
            &sc.polygon,
            &Vector3::new(s * a * dir[0], s * a * dir[1], 0.0),
        )
        .margins
    };
    let plus = at(ws, 1.0);
    plus.worst(&at(ws, -1.0))
}

/// The largest sideways acceleration up to `limit` that keeps both margins at or above
/// `lambda`: margins are concave in a and symmetric, so bisection finds it; 0 if even rest
/// is below the line.
pub fn max_lateral_accel(
    sc: &Scenario,
    robot: &Robot,
    ws: &mut KinState,
    q: &JointVector,
    limit: f64,
    lambda: f64,
) -> f64 {
    max_accel_along(sc, robot, ws, q, [0.0, 1.0], limit, lambda)
}

/// [`max_lateral_accel`] along ±`dir` (a unit vector in S's ground plane).
pub fn max_accel_along(
    sc: &Scenario,
    robot: &Robot,
    ws: &mut KinState,
    q: &JointVector,
    dir: [f64; 2],
    limit: f64,
    lambda: f64,
) -> f64 {
    let ok = |ws: &mut KinState, a: f64| margins_along(sc, robot, ws, q, dir, a).min() >= lambda;
    if ok(ws, limit) {
        return limit;
    }
    if !ok(ws, 0.0) {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, limit);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if ok(ws, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Trapezoidal (or triangular) move of `d` m at speed ≤ `v`, acceleration `a`: duration and
/// peak speed.
pub fn trapezoid(d: f64, v: f64, a: f64) -> (f64, f64) {
    if d <= 0.0 {
        return (0.0, 0.0);
    }
    if d >= v * v / a {
        (d / v + v / a, v)
    } else {
        let t = (d / a).sqrt();
        (2.0 * t, a * t)
    }
}

/// A stowed pose: of a few candidates (the sidecar's home posture, its arm joints halved,
/// each with the slider at home and near its bottom), the collision-free one keeping the
/// clearance from every room plane but the floor with the best static margin.
pub fn stowed_pose(
    sc: &Scenario,
    robot: &Robot,
    ws: &mut KinState,
) -> Option<(JointVector, Margins, usize)> {
    let home = sc.robot_desc.home_q;
    let slider = robot.first_prismatic();
    let mut candidates = Vec::new();
    for scale in [1.0, 0.5] {
        for low in [false, true] {
            let mut q = home;
            for i in 0..robot.dof() {
                if Some(i) == slider {
                    if low {
                        q[i] = robot.lower[i] + 0.05;
                    }
                } else {
                    q[i] *= scale;
                }
            }
            candidates.push(q);
        }
    }
    let checked = candidates.len();
    let clear = |ws: &mut KinState, q: &JointVector| {
        forward_kinematics(robot, ws, q);
        let model = sc.collision();
        if model.check(robot, ws, &sc.planes, None).is_some() {
            return false;
        }
        let need = sc.limits.clearance_m;
        (0..model.shape_count()).all(|k| {
            sc.planes
                .iter()
                .filter(|p| p.name != "ground")
                .all(|p| model.plane_distance(ws, k, p, need) >= need)
        })
    };
    let mut best: Option<(JointVector, Margins)> = None;
    for q in candidates {
        if !clear(ws, &q) {
            continue;
        }
        let m = lateral_margins(sc, robot, ws, &q, 0.0);
        if best.is_none_or(|b| m.min() > b.1.min()) {
            best = Some((q, m));
        }
    }
    best.map(|(q, m)| (q, m, checked))
}
