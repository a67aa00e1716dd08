//! The base of a plan's replans, made once per plan: its robot and, at every sample, the
//! path point, the rows at the plan's own conditions and the wrench's share of the torques;
//! and from these the rows of a sample, or of a state between two, under new conditions.

use std::ops::Range;
use std::sync::{Arc, Mutex};

use rayon::prelude::*;

use kinematics::{forward_kinematics, wrench_torques, JointVector, KinState, Robot};
use nalgebra::Vector3;
use zmp::rows::rows_from_terms;
use zmp::{wrench_terms, Wrench, ZmpTerms};

use super::parts::Loc;
use super::request::{Conditions, ReplanError};
use crate::joint_path::PathPoint;
use crate::model::ActuatorLimits;
use crate::point_rows::{
    actuator_slack, speed_cap, PointRows, RowContext, GUARD_BAND_PERCENT, MIN_NORMAL_FORCE_N,
};
use crate::trajectory::Trajectory;
use plan_format::plan::{Plan, Sample};
use plan_format::LegKind;

/// Everything a plan's replans share.
pub struct Base {
    /// The plan, shared with whoever keeps it (a service's store).
    pub(crate) plan: Arc<Plan>,
    pub(super) ctx: model::Ctx,
    /// The evaluator of the stop queries (they move its workspace).
    pub(super) stop_ctx: Mutex<model::Ctx>,
    pub(super) actuators: ActuatorLimits,
    /// One per sample: its path point and rows at the plan's own conditions.
    pub(super) points: Vec<PathPoint>,
    pub(super) rows: Vec<PointRows>,
    /// Torques per unit of normal force, of friction force (μ·F_N) and of disc torque (s·T)
    /// at each contact sample (zero in the air): the wrench's share of the constant torques.
    unit_tau: Vec<[JointVector; 3]>,
    /// Each leg's sample range, segment length and (contact legs) friction direction.
    pub(super) legs: Vec<Range<usize>>,
    pub(super) leg_ds: Vec<f64>,
    friction_dir: Vec<Vector3<f64>>,
    normal: Vector3<f64>,
}

/// The path points, rows and unit-wrench torques of every sample (see [`Base`]).
struct SampleRows {
    points: Vec<PathPoint>,
    rows: Vec<PointRows>,
    unit_tau: Vec<[JointVector; 3]>,
}

impl Trajectory {
    /// Prepared for replanning from a moving state ([`crate::replan`]) on the shared robot.
    pub fn replan_base(&self) -> Result<Base, ReplanError> {
        Base::with_model(self.model(), Arc::new(self.plan().clone()))
    }
}

impl Base {
    /// Prepares `plan` for replanning: loads its robot from the files it names (as verify
    /// does) and makes the rows of every sample (on a copy of the plan: [`Base::shared`]
    /// keeps the caller's).
    pub fn new(plan: &Plan) -> Result<Base, ReplanError> {
        Base::shared(Arc::new(plan.clone()))
    }

    /// [`Base::new`] on a plan the caller keeps too (a service's store): not copied.
    pub fn shared(plan: Arc<Plan>) -> Result<Base, ReplanError> {
        Base::with_model(&model::Model::load(&plan)?, plan)
    }

    /// [`Base::new`] on a robot already loaded (a [`crate::Trajectory`]'s): no file is read.
    fn with_model(model: &model::Model, plan: Arc<Plan>) -> Result<Base, ReplanError> {
        if plan.mode != crate::settings::Mode::Optimal {
            return Err(ReplanError::Mode);
        }
        if plan.resampled_rate_hz.is_some() {
            // Replanned from its knots: the planner's own samples it was resampled from.
            return Base::with_model(model, Arc::new(knots_plan(&plan)?));
        }
        let ctx = model::Ctx::new(model, &plan)?;
        let actuators = ActuatorLimits::of(&ctx.robot);
        let (legs, leg_ds) = leg_ranges(&plan)?;
        let normal = Vector3::from(plan.surface.normal).normalize();
        let friction_dir = friction_dirs(&plan, &legs, normal);
        let at_plan = SampleRows::of(
            &ctx,
            &actuators,
            &plan,
            (&legs, &leg_ds),
            &friction_dir,
            normal,
        );
        let stop_ctx = Mutex::new(model::Ctx::new(model, &plan)?);
        Ok(Base {
            plan,
            ctx,
            stop_ctx,
            actuators,
            points: at_plan.points,
            rows: at_plan.rows,
            unit_tau: at_plan.unit_tau,
            legs,
            leg_ds,
            friction_dir,
            normal,
        })
    }

    /// The grinding wrench under `c` at `point` at (or just after) contact sample `i`.
    fn wrench(&self, c: &Conditions, i: usize, point: Vector3<f64>) -> Wrench {
        let d = self.friction_dir[i];
        Wrench {
            force: self.normal * c.normal_force + d * (c.friction * c.normal_force),
            torque: self.normal * c.disc_torque,
            point,
        }
    }

    /// The rows of sample `i` under `c`, from its rows at the plan's conditions: the
    /// wrench's share of the constant terms swapped, the rows recombined for the line.
    pub(super) fn rows_under(&self, c: &Conditions, i: usize) -> PointRows {
        let mut r = self.rows[i];
        let contact = self.plan.samples[i].contact;
        if c.wrench_changed && contact {
            let old = r.wrench;
            let new = self.wrench(c, i, old.point);
            let p = &self.plan.process;
            let t0 = add(
                &r.zmp.terms_const.sub(&wrench_terms(&old)),
                &wrench_terms(&new),
            );
            let u = &self.unit_tau[i];
            let mut torque = r.zmp.torque;
            torque.constant += u[0] * (c.normal_force - p.normal_force_n)
                + u[1] * (c.friction * c.normal_force - p.friction_coefficient * p.normal_force_n)
                + u[2] * (c.disc_torque - p.spindle_sign * p.torque_nm);
            if !c.lambda_changed {
                // The same line: only the rows' constants change.
                let polygon = &self.ctx.polygon;
                r.zmp
                    .set_constant(t0, polygon, c.lambda_rows(), MIN_NORMAL_FORCE_N);
            }
            r.zmp.terms_const = t0;
            r.zmp.torque = torque;
            r.wrench = new;
        }
        if c.lambda_changed {
            r.zmp = relined(&r, &self.ctx.polygon, c.lambda_rows());
        }
        if (c.wrench_changed && contact) || c.lambda_changed {
            r.actuator_slack = actuator_slack(
                &self.actuators,
                &r.zmp.torque,
                (&r.dq, &r.ddq),
                r.stop_torque_use(),
            );
        }
        if c.speed_changed {
            r.speed_cap = speed_cap(&self.ctx.robot, c.tool_speed, &r.tool_dir, &r.dq);
        }
        r
    }

    /// Whether path position `s` of leg `leg` is on a blend or within one segment of one
    /// (as the planner marked its points).
    fn near_blend(&self, leg: usize, s: f64) -> bool {
        near_blend_of(&self.plan, leg, s, self.leg_ds[leg])
    }

    /// The path point at the state between two samples and its rows under `c`.
    pub(super) fn point_between(&self, c: &Conditions, loc: &Loc) -> (PathPoint, PointRows) {
        let samples = &self.plan.samples;
        let (a, b) = (&samples[loc.k], &samples[loc.k + 1]);
        let (q, dq, ddq) = plan_format::interp::between_samples(a, b, loc.off);
        let robot = &self.ctx.robot;
        let mut ws = KinState::new(robot);
        forward_kinematics(robot, &mut ws, &q);
        let tool = ws.tool_pose(robot).translation.vector;
        let p = PathPoint {
            s: a.s + loc.off,
            leg: loc.leg,
            q,
            dq,
            ddq,
            tool,
            dir: Vector3::from(a.tool_velocity),
            near_blend: self.near_blend(loc.leg, a.s + loc.off),
        };
        let w = if a.contact {
            self.wrench(c, loc.k, tool)
        } else {
            Wrench::zero(tool)
        };
        let row = self.row_context(c).point_rows(&mut ws, &p, w);
        (p, row)
    }

    /// How rows are made under `c` (a state's, an added air leg's).
    pub(super) fn row_context(&self, c: &Conditions) -> RowContext<'_> {
        RowContext {
            robot: &self.ctx.robot,
            polygon: &self.ctx.polygon,
            actuators: &self.actuators,
            tool_speed_m_s: c.tool_speed,
            lambda: c.lambda_rows(),
        }
    }
}

/// A resampled plan as the planner made it: its knots as the samples, each leg's range over
/// them.
fn knots_plan(plan: &Plan) -> Result<Plan, ReplanError> {
    if plan.knots.is_empty() {
        return Err(ReplanError::Resampled);
    }
    let mut legs = plan.legs.clone();
    let mut k = 0;
    for (i, leg) in legs.iter_mut().enumerate() {
        let first = k;
        while k < plan.knots.len() && plan.knots[k].leg == i {
            k += 1;
        }
        (leg.first_sample, leg.end_sample) = (first, k);
    }
    if k != plan.knots.len() {
        return Err(ReplanError::Inconsistent(format!(
            "knot {k} is on leg {} out of order",
            plan.knots[k].leg
        )));
    }
    let mut own = plan.clone();
    own.samples = std::mem::take(&mut own.knots);
    own.resampled_rate_hz = None;
    own.legs = legs;
    Ok(own)
}

/// Each leg's sample range and segment length, checked to tile the samples.
fn leg_ranges(plan: &Plan) -> Result<(Vec<Range<usize>>, Vec<f64>), ReplanError> {
    let mut legs = Vec::with_capacity(plan.legs.len());
    let mut leg_ds = Vec::with_capacity(plan.legs.len());
    let mut next = 0;
    for (k, l) in plan.legs.iter().enumerate() {
        let r = l.first_sample..l.end_sample;
        if r.start != next || r.len() < 2 || r.end > plan.samples.len() {
            return Err(ReplanError::Inconsistent(format!(
                "leg {k}'s samples {r:?}"
            )));
        }
        next = r.end;
        let (a, b) = (&plan.samples[r.start], &plan.samples[r.end - 1]);
        leg_ds.push((b.s - a.s) / (r.len() - 1) as f64);
        legs.push(r);
    }
    if next != plan.samples.len() {
        return Err(ReplanError::Inconsistent(
            "samples after the last leg".into(),
        ));
    }
    Ok((legs, leg_ds))
}

/// Each sample's friction direction: the friction force the plan applied, or (none)
/// opposite the motion — a straight leg's one for all its samples, a grind leg's (whose
/// direction turns at the blends) each sample's own.
fn friction_dirs(plan: &Plan, legs: &[Range<usize>], normal: Vector3<f64>) -> Vec<Vector3<f64>> {
    let p = &plan.process;
    let along = |v: Vector3<f64>| {
        let t = v - normal * normal.dot(&v);
        (t.norm() > 1e-12).then(|| t.normalize())
    };
    let at = |i: usize| Vector3::from(plan.samples[i].tool_position);
    let dir = |i: usize, motion: Vector3<f64>| {
        let f = Vector3::from(plan.samples[i].force);
        match along(f) {
            Some(d) if p.friction_coefficient * p.normal_force_n > 0.0 => d,
            _ => along(motion).map_or(Vector3::zeros(), |t| -t),
        }
    };
    let mut out = vec![Vector3::zeros(); plan.samples.len()];
    for (leg, r) in legs.iter().enumerate() {
        let grind = plan.legs.get(leg).is_some_and(|l| l.kind == LegKind::Grind);
        if grind {
            for i in r.clone() {
                let (a, b) = if i + 1 < r.end {
                    (i, i + 1)
                } else {
                    (i - 1, i)
                };
                out[i] = dir(i, at(b) - at(a));
            }
        } else if !r.is_empty() {
            let d = dir(r.start, at(r.end - 1) - at(r.start));
            out[r.clone()].fill(d);
        }
    }
    out
}

impl SampleRows {
    /// Every sample's point, rows at the plan's conditions and unit-wrench torques.
    fn of(
        ctx: &model::Ctx,
        actuators: &ActuatorLimits,
        plan: &Plan,
        (legs, leg_ds): (&[Range<usize>], &[f64]),
        friction_dir: &[Vector3<f64>],
        normal: Vector3<f64>,
    ) -> SampleRows {
        let robot = &ctx.robot;
        let rc = RowContext {
            robot,
            polygon: &ctx.polygon,
            actuators,
            tool_speed_m_s: plan.limits.tool_speed_m_s,
            lambda: (plan.limits.critical_percent + GUARD_BAND_PERCENT).min(99.9),
        };
        let at: Vec<(usize, usize)> = (legs.iter().enumerate())
            .flat_map(|(leg, r)| r.clone().map(move |i| (leg, i)))
            .collect();
        // One sample's forward kinematics and dynamics each, on the pool.
        let (points, (rows, unit_tau)) = at
            .par_iter()
            .with_min_len(64)
            .map_init(
                || KinState::new(robot),
                |ws, &(leg, i)| {
                    let s = &plan.samples[i];
                    let ds = leg_ds.get(leg).copied().unwrap_or(0.0);
                    let p = point_of(s, leg, near_blend_of(plan, leg, s.s, ds));
                    let w = model::wrench_at(s, Vector3::from(s.contact_point));
                    let row = rc.point_rows(ws, &p, w);
                    // point_rows leaves ws at p's poses: the unit wrenches' torques there.
                    let unit = if s.contact {
                        unit_torques(robot, ws, p.tool, normal, friction_dir[i])
                    } else {
                        [JointVector::zeros(); 3]
                    };
                    (p, (row, unit))
                },
            )
            .unzip();
        SampleRows {
            points,
            rows,
            unit_tau,
        }
    }
}

/// The torques (at `ws`'s poses) of a unit normal force, a unit friction force along `d`
/// and a unit disc torque, applied at `tool`.
fn unit_torques(
    robot: &Robot,
    ws: &KinState,
    tool: Vector3<f64>,
    normal: Vector3<f64>,
    d: Vector3<f64>,
) -> [JointVector; 3] {
    let at = |force: Vector3<f64>, torque: Vector3<f64>| {
        let w = Wrench {
            force,
            torque,
            point: tool,
        };
        wrench_torques(robot, ws, &w.external())
    };
    [
        at(normal, Vector3::zeros()),
        at(d, Vector3::zeros()),
        at(Vector3::zeros(), normal),
    ]
}

/// A sample's path point (its q, q′, q″ and tool point as the plan has them).
/// Whether position `s` of the plan's leg `leg` (sampled `ds` apart) is on one of its blends
/// or within one segment of one.
fn near_blend_of(plan: &Plan, leg: usize, s: f64, ds: f64) -> bool {
    let blends = plan.legs[leg]
        .pieces
        .iter()
        .filter(|p| p.kind == LegKind::Blend)
        .map(|p| (p.s_start, p.s_end));
    crate::joint_path::near_blend(s, ds, blends)
}

fn point_of(s: &Sample, leg: usize, near_blend: bool) -> PathPoint {
    let v = |x: &plan_format::JointValues| kinematics::joint_vector(x);
    PathPoint {
        s: s.s,
        leg,
        q: v(&s.q),
        dq: v(&s.dq_ds),
        ddq: v(&s.d2q_ds2),
        tool: Vector3::from(s.tool_position),
        dir: Vector3::from(s.tool_velocity),
        near_blend,
    }
}

fn add(a: &ZmpTerms, b: &ZmpTerms) -> ZmpTerms {
    ZmpTerms {
        n: a.n + b.n,
        num_x: a.num_x + b.num_x,
        num_y: a.num_y + b.num_y,
    }
}

/// The ZMP rows of `r` recombined for critical line `lambda`.
pub(super) fn relined(r: &PointRows, polygon: &zmp::SupportPolygon, lambda: f64) -> zmp::ZmpRows {
    let z = &r.zmp;
    rows_from_terms(
        [z.terms_sdd, z.terms_sd2, z.terms_const],
        z.torque,
        polygon,
        lambda,
        MIN_NORMAL_FORCE_N,
    )
}
