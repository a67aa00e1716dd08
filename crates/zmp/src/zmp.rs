//! Direct evaluation of the ZMP of all bodies with the tool wrench.

use kinematics::{motion, JointVector, KinState, Robot};
use nalgebra::Vector2;

use crate::polygon::{Margins, SupportPolygon};
use crate::wrench::Wrench;
use crate::GRAVITY;

/// The three sums of the ZMP equations: x_zmp = num_x / n, y_zmp = num_y / n.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ZmpTerms {
    /// Vertical ground reaction N (newtons).
    pub n: f64,
    /// Numerator of x_zmp (N·m).
    pub num_x: f64,
    /// Numerator of y_zmp (N·m).
    pub num_y: f64,
}

impl ZmpTerms {
    /// The ZMP, or `None` on lift-off (N ≤ 0: the wheels carry no load).
    pub fn zmp(&self) -> Option<Vector2<f64>> {
        (self.n > 0.0).then(|| Vector2::new(self.num_x / self.n, self.num_y / self.n))
    }

    /// The sums of `self` less those of `o`.
    pub fn sub(&self, o: &ZmpTerms) -> ZmpTerms {
        ZmpTerms {
            n: self.n - o.n,
            num_x: self.num_x - o.num_x,
            num_y: self.num_y - o.num_y,
        }
    }
}

/// ZMP terms from the state in `ws` (after [`kinematics::motion`]) and the tool wrench.
pub fn zmp_terms(robot: &Robot, ws: &KinState, wrench: &Wrench) -> ZmpTerms {
    let mut t = ZmpTerms::default();
    for (k, body) in robot.bodies.iter().enumerate() {
        if body.mass == 0.0 {
            continue;
        }
        let c = ws.com[k];
        let a = ws.com_acc[k];
        let m = body.mass;
        let ldot = ws.angular_momentum_rate(k);
        t.n += m * (a.z + GRAVITY);
        t.num_x += m * ((a.z + GRAVITY) * c.x - a.x * c.z) - ldot.y;
        t.num_y += m * ((a.z + GRAVITY) * c.y - a.y * c.z) + ldot.x;
    }
    let w = wrench_terms(wrench);
    t.n += w.n;
    t.num_x += w.num_x;
    t.num_y += w.num_y;
    t
}

/// ZMP terms of the unit at rest in the pose in `ws` (after forward kinematics), with the
/// wrench: the same sums as [`zmp_terms`] with every acceleration and L̇ zero.
pub fn static_terms(robot: &Robot, ws: &KinState, wrench: &Wrench) -> ZmpTerms {
    let mut t = wrench_terms(wrench);
    for (k, body) in robot.bodies.iter().enumerate() {
        let c = ws.com[k];
        t.n += body.mass * GRAVITY;
        t.num_x += body.mass * GRAVITY * c.x;
        t.num_y += body.mass * GRAVITY * c.y;
    }
    t
}

/// The tool wrench's share of the ZMP sums (the sums are linear in it).
pub fn wrench_terms(wrench: &Wrench) -> ZmpTerms {
    let (f, p, tau) = (&wrench.force, &wrench.point, &wrench.torque);
    ZmpTerms {
        n: -f.z,
        num_x: p.z * f.x - p.x * f.z + tau.y,
        num_y: p.z * f.y - p.y * f.z - tau.x,
    }
}

/// One direct ZMP evaluation.
#[derive(Debug, Clone, Copy)]
pub struct ZmpResult {
    /// The ZMP sums.
    pub terms: ZmpTerms,
    /// `None` on lift-off.
    pub zmp: Option<Vector2<f64>>,
    /// Signed margins; −∞ on lift-off.
    pub margins: Margins,
}

impl ZmpResult {
    /// The ZMP and margins of `terms`.
    pub(crate) fn of(terms: ZmpTerms, polygon: &SupportPolygon) -> Self {
        let zmp = terms.zmp();
        ZmpResult {
            terms,
            zmp,
            margins: zmp.map_or(Margins::LIFT_OFF, |z| polygon.margins(&z)),
        }
    }
}

/// [`evaluate`] for the pose already in `ws` (after [`kinematics::forward_kinematics`] of
/// the same q): the caller that needed the pose first pays for one forward kinematics.
pub fn evaluate_at_current_pose(
    robot: &Robot,
    ws: &mut KinState,
    qd: &JointVector,
    qdd: &JointVector,
    wrench: &Wrench,
    polygon: &SupportPolygon,
) -> ZmpResult {
    kinematics::update_world_inertias(robot, ws);
    kinematics::motion_at_current_pose(robot, ws, qd, qdd);
    ZmpResult::of(zmp_terms(robot, ws, wrench), polygon)
}

/// Kinematics + CoM accelerations + ZMP + margins for (q, q̇, q̈) and a wrench.
pub fn evaluate(
    robot: &Robot,
    ws: &mut KinState,
    q: &JointVector,
    qd: &JointVector,
    qdd: &JointVector,
    wrench: &Wrench,
    polygon: &SupportPolygon,
) -> ZmpResult {
    motion(robot, ws, q, qd, qdd);
    ZmpResult::of(zmp_terms(robot, ws, wrench), polygon)
}
