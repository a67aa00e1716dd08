//! Base moves between stops: the arm stowed, the holonomic base translating sideways along
//! the wall (heading fixed perpendicular to it) with a trapezoidal speed profile whose
//! acceleration keeps the ZMP inside the critical lines, the inertial force of every link
//! included (zmp's base-acceleration term), and the base's emergency stop checked the same way.

use kinematics::{JointVector, KinState, Robot};
use nalgebra::Vector3;
use planner::Scenario;
use zmp::{evaluate_with_base_accel, ArmMotion, Margins, Wrench};

/// Worst margins of the unit at rest in pose `q` while the base accelerates or brakes at
/// `a` m/s² sideways (along ±y of S; the wall runs along y_S).
pub(crate) fn lateral_margins(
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
pub(crate) fn margins_along(
    sc: &Scenario,
    robot: &Robot,
    ws: &mut KinState,
    q: &JointVector,
    dir: [f64; 2],
    a: f64,
) -> Margins {
    let arm = ArmMotion::at_rest(*q);
    let w = Wrench::zero(Vector3::zeros());
    let at = |ws: &mut KinState, s: f64| {
        evaluate_with_base_accel(
            robot,
            ws,
            &arm,
            &w,
            &sc.model.polygon,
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
pub(crate) fn max_lateral_accel(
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
pub(crate) fn max_accel_along(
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
pub(crate) fn trapezoid(d: f64, v: f64, a: f64) -> (f64, f64) {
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
