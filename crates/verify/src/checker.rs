//! One check pass's evaluator: the model's state evaluator ([`Ctx`]) and what the pass
//! changes in it (a band corner's wrench, a moving first sample), with the torque check that
//! every evaluation of the pass shares, the stops' included.

use kinematics::{JointVector, Robot};
use model::{vec3, wrench_at, Ctx, StopHook};
use nalgebra::Vector3;
use plan_format::plan::Sample;
use zmp::Wrench;

use crate::{VerifyReport, REL_TOL};

/// The evaluator of one pass over a plan.
pub(crate) struct Checker {
    pub(crate) ctx: Ctx,
    /// The plan's first sample may be moving: it continues a motion (a replan's remainder,
    /// checked as part of a splice), so its leg does not start at rest there.
    pub(crate) moving_start: bool,
    /// For a band plan's corner pass: the corner whose wrench replaces the samples'.
    pub(crate) corner: Option<CornerWrench>,
}

impl Checker {
    /// A pass at the samples' own wrenches, from rest.
    pub(crate) fn new(ctx: Ctx) -> Checker {
        Checker {
            ctx,
            moving_start: false,
            corner: None,
        }
    }

    /// The wrench that sample `s` is checked under, applied at `point`: its own, or on a band
    /// corner's pass that corner's.
    pub(crate) fn wrench(&self, s: &Sample, point: Vector3<f64>) -> Wrench {
        wrench_under(self.corner.as_ref(), s, point)
    }
}

fn wrench_under(corner: Option<&CornerWrench>, s: &Sample, point: Vector3<f64>) -> Wrench {
    match corner {
        None => wrench_at(s, point),
        Some(c) => c.of(s, point),
    }
}

/// Flags every joint whose torque exceeds its effort limit.
pub(crate) fn check_torques(
    robot: &Robot,
    rep: &mut VerifyReport,
    tau: &JointVector,
    kind: &'static str,
    i: usize,
    t: f64,
) {
    for k in 0..robot.dof() {
        let limit = robot.effort_limit[k];
        let ratio = tau[k].abs() / limit;
        if kind == "torque" {
            rep.max_torque_ratio = rep.max_torque_ratio.max(ratio);
        }
        if ratio > 1.0 + REL_TOL {
            rep.flag(kind, i, t, tau[k].abs(), limit);
        }
    }
}

/// Verify's part of the stop from sample `i` (at instant `t`): the pass's wrench, and the
/// torques at every point of the stop, flagged at the stopping sample.
pub(crate) struct StopChecks<'a> {
    pub(crate) corner: Option<&'a CornerWrench>,
    pub(crate) rep: &'a mut VerifyReport,
    pub(crate) i: usize,
    pub(crate) t: f64,
}

impl StopHook for StopChecks<'_> {
    fn wrench(&self, of: &Sample, point: Vector3<f64>) -> Wrench {
        wrench_under(self.corner, of, point)
    }

    fn at_point(&mut self, c: &Ctx, w: &Wrench) {
        let tau = c.torques(w);
        check_torques(&c.robot, self.rep, &tau, "stop-torque", self.i, self.t);
    }
}

/// The wrench of a band's corner, made from a sample's own (the band's centre): its normal
/// force is the force's component along the surface normal, its friction the rest (opposite
/// the motion), so the corner's is n·F + d·μF with d that direction, and the disc torque
/// stays (all three vanish for the disc off the surface). Verify's own statement of the
/// band (docs/robust-band.md), independent of the planner's rows.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CornerWrench {
    pub(crate) corner: plan_format::band::Corner,
    pub(crate) normal: Vector3<f64>,
}

impl CornerWrench {
    fn of(&self, s: &Sample, point: Vector3<f64>) -> Wrench {
        let c = &self.corner;
        if !s.contact || !c.contact {
            return Wrench::zero(point);
        }
        let f = vec3(&s.force);
        let along = self.normal * self.normal.dot(&f);
        let tangential = f - along;
        let t = tangential.norm();
        let dir = if t > 1e-12 * f.norm() {
            tangential / t
        } else {
            Vector3::zeros()
        };
        Wrench {
            force: self.normal * c.normal_force_n
                + dir * (c.friction_coefficient * c.normal_force_n),
            torque: vec3(&s.torque),
            point,
        }
    }
}
