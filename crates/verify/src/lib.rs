//! Independent re-evaluation of a plan from its samples alone: the ZMP and margins by direct
//! Newton–Euler evaluation (never the planner's rows), at the samples and at interpolated
//! times between them, the emergency stop from every sample, tool and joint speeds, joint
//! limits, collisions (when the robot's sidecar loads), the time law, and the stored tool
//! positions, velocities, normal forces, margins and stop margins against recomputed ones.
//!
//! A resampled plan (`--rate`) carries the planner's samples as `knots`: they are checked
//! exactly as above, and every resampled sample is checked on their trajectory (its instant
//! on the time grid, its s, ṡ, s̈ by the time law, its joints by the interpolant, its wrench)
//! besides its own state and its own emergency stop.
//!
//! What a plan is checked against and how a state is evaluated ([`Model`], [`Ctx`], the
//! stop simulation [`stop_worst`] and [`stop_query`]) are the `model` crate's, shared with
//! the planner and re-exported here; the checks are verify's own.

mod checker;
mod clearance;
mod splice;

pub use model::{
    load, stop_query, stop_worst, stop_worst_point, wrench_at, Ctx, Model, ModelError, Stop,
    StopFrom, StopHook, StopWorst, STOP_POINTS,
};
pub use splice::{verify_splice, SpliceReport};

use std::collections::BTreeMap;

use kinematics::{forward_kinematics, joint_vector, tool_jacobian, Jacobian6, JointVector};
use model::{stop_distance, vec3};
use zmp::Margins;

use checker::{check_torques, Checker, CornerWrench, StopChecks};
use plan_format::interp::{advance, hermite5};
use plan_format::plan::{Plan, Sample};

/// Interpolated checks per segment: 4× finer means 3 extra points inside each segment.
pub const REFINE: usize = 4;
/// Numerical slack of the checks (margins in percentage points, others relative).
pub const MARGIN_TOL: f64 = 1e-6;
pub use plan_format::REL_TOL;

#[derive(Debug, Clone, serde::Serialize)]
pub struct Violation {
    pub kind: &'static str,
    /// Index into `samples`, or into `knots` when `knot` is true.
    pub sample: usize,
    pub knot: bool,
    pub t: f64,
    pub value: f64,
    pub limit: f64,
}

#[derive(Debug, Clone, serde::Serialize, Default)]
pub struct VerifyReport {
    /// Samples checked, and knots (the planner's samples a resampled plan keeps; 0 for a
    /// plan that was not resampled), each checked like a sample.
    pub samples: usize,
    pub knots: usize,
    /// Interpolated instants checked between consecutive planner samples (a resampled
    /// plan's knots).
    pub interpolated_points: usize,
    /// Points evaluated along emergency stops (from every moving sample and knot).
    pub stop_points: usize,
    pub worst_s_long: f64,
    pub worst_s_lat: f64,
    /// None when nothing was evaluated (no segment, no moving sample).
    pub worst_between_s_long: Option<f64>,
    pub worst_between_s_lat: Option<f64>,
    pub worst_stop_s_long: Option<f64>,
    pub worst_stop_s_lat: Option<f64>,
    pub max_tool_speed_m_s: f64,
    /// Largest |q̇ₖ| / q̇ₖ,max.
    pub max_joint_speed_ratio: f64,
    pub max_tool_position_error_m: f64,
    /// Largest |τ_i| / effort_i at the samples.
    pub max_torque_ratio: f64,
    /// Smallest distance to a plane where the air clearance applies (m), over samples and
    /// the swept motion between them; None if the plan has no air move.
    pub min_air_clearance_m: Option<f64>,
    pub max_reported_margin_error: f64,
    pub violation_counts: BTreeMap<String, usize>,
    /// False when the robot's sidecar (collision geometry) could not be loaded.
    pub collision_checked: bool,
    /// The first violations of each kind (at most 20 per kind).
    pub violations: Vec<Violation>,
    /// Set while the knots are checked: violations then index them.
    #[serde(skip)]
    on_knots: bool,
    /// Set on a band corner's pass.
    #[serde(skip)]
    corner_pass: bool,
    /// For a band plan (docs/robust-band.md): the same checks under each corner's wrench
    /// (the stored values, the centre's, are not compared there), in
    /// `ForceBand::corners` order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub band_corners: Vec<CornerReport>,
}

/// Verify's checks of a band plan under one corner's wrench.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CornerReport {
    pub corner: plan_format::band::Corner,
    pub report: VerifyReport,
}

impl VerifyReport {
    /// No violation, at the plan's own values and at every corner of its band.
    pub fn ok(&self) -> bool {
        self.violation_counts.is_empty() && self.band_corners.iter().all(|c| c.report.ok())
    }
    pub fn flag(&mut self, kind: &'static str, sample: usize, t: f64, value: f64, limit: f64) {
        // The stored values are the band centre's: a corner's pass does not compare them.
        if self.corner_pass && kind.starts_with("reported-") {
            return;
        }
        let n = self.violation_counts.entry(kind.to_string()).or_insert(0);
        *n += 1;
        if *n <= 20 {
            self.violations.push(Violation {
                kind,
                sample,
                knot: self.on_knots,
                t,
                value,
                limit,
            });
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    #[error("cannot load the plan's robot: {0}")]
    Robot(String),
    #[error("the plan is inconsistent with its robot: {0}")]
    Mismatch(String),
}

/// The model's errors are verify's: the same two cases, the same messages.
impl From<ModelError> for VerifyError {
    fn from(e: ModelError) -> Self {
        match e {
            ModelError::Robot(why) => VerifyError::Robot(why),
            ModelError::Mismatch(why) => VerifyError::Mismatch(why),
        }
    }
}

#[derive(Clone, Copy)]
enum Place {
    Start,
    Inside,
    Stop,
}

impl Place {
    fn kind(self, between: bool) -> &'static str {
        match (self, between) {
            (Place::Start, false) => "zmp-start-segment",
            (Place::Start, true) => "zmp-start-segment-between-samples",
            (Place::Inside, false) => "zmp",
            (Place::Inside, true) => "zmp-between-samples",
            (Place::Stop, false) => "zmp-stop-segment",
            (Place::Stop, true) => "zmp-stop-segment-between-samples",
        }
    }
}

/// Where the samples of one pass come from.
#[derive(Clone, Copy)]
enum Source<'a> {
    /// The planner's own: consecutive samples of a leg bound a segment of the time law.
    Planner,
    /// Taken between these knots (the planner's samples a resampled plan keeps).
    Knots(&'a [Sample]),
}

/// Worst margins between samples and along stops.
struct Worst {
    between: Margins,
    stop: Margins,
}

/// First and last index of each leg's run of samples (by `leg`; the first run if a leg
/// appears twice).
fn leg_runs(samples: &[Sample]) -> BTreeMap<usize, (usize, usize)> {
    let mut runs = BTreeMap::new();
    let mut i0 = 0;
    for i in 1..=samples.len() {
        if i == samples.len() || samples[i].leg != samples[i0].leg {
            runs.entry(samples[i0].leg).or_insert((i0, i - 1));
            i0 = i;
        }
    }
    runs
}

/// Verifies `plan`; violations are listed in the report, not returned as errors.
///
/// A resampled plan is checked in two passes: its knots (the planner's samples) exactly as a
/// plan that was not resampled (time law, rest at leg ends, states between knots, stops),
/// then every sample: its own state and stop, and that it lies on the knots' trajectory.
///
/// A band plan is then checked again under every corner's wrench ([`CornerReport`]).
pub fn verify(plan: &Plan) -> Result<VerifyReport, VerifyError> {
    verify_with(&Model::load(plan)?, plan)
}

/// [`verify`] against a model already loaded (no file is read).
pub fn verify_with(model: &Model, plan: &Plan) -> Result<VerifyReport, VerifyError> {
    let mut rep = verify_loaded(Checker::new(Ctx::new(model, plan)?), plan)?;
    if let Some(band) = &plan.process.band {
        let normal = vec3(&plan.surface.normal).normalize();
        for corner in band.corners() {
            let mut c = Checker::new(Ctx::new(model, plan)?);
            c.corner = Some(CornerWrench { corner, normal });
            let report = verify_loaded(c, plan)?;
            rep.band_corners.push(CornerReport { corner, report });
        }
    }
    Ok(rep)
}

/// [`verify`] with a pass's evaluator already loaded.
fn verify_loaded(mut c: Checker, plan: &Plan) -> Result<VerifyReport, VerifyError> {
    let mut rep = VerifyReport {
        worst_s_long: f64::INFINITY,
        worst_s_lat: f64::INFINITY,
        samples: plan.samples.len(),
        collision_checked: c.ctx.collision.is_some(),
        corner_pass: c.corner.is_some(),
        ..Default::default()
    };
    let unbounded = Margins {
        s_long: f64::INFINITY,
        s_lat: f64::INFINITY,
    };
    let mut worst = Worst {
        between: unbounded,
        stop: unbounded,
    };
    let planes: Vec<kinematics::Plane> = plan
        .room
        .planes
        .iter()
        .map(|p| {
            kinematics::Plane::new(
                &p.name,
                vec3(&p.point),
                nalgebra::Unit::new_normalize(vec3(&p.normal)),
            )
        })
        .collect();
    let (trajectory, min_air) = match plan.resampled_rate_hz {
        None => {
            let air = check_pass(
                &mut c,
                plan,
                &plan.samples,
                Source::Planner,
                &planes,
                &mut rep,
                &mut worst,
            );
            (&plan.samples, air)
        }
        Some(rate) => {
            rep.knots = plan.knots.len();
            rep.on_knots = true;
            let a = check_pass(
                &mut c,
                plan,
                &plan.knots,
                Source::Planner,
                &planes,
                &mut rep,
                &mut worst,
            );
            rep.on_knots = false;
            check_sample_times(plan, rate, &mut rep);
            let k = Source::Knots(&plan.knots);
            let b = check_pass(
                &mut c,
                plan,
                &plan.samples,
                k,
                &planes,
                &mut rep,
                &mut worst,
            );
            (&plan.knots, a.into_iter().chain(b).reduce(f64::min))
        }
    };
    check_legs(plan, trajectory, &mut rep);
    rep.min_air_clearance_m = min_air;
    for v in [&mut rep.worst_s_long, &mut rep.worst_s_lat] {
        *v = plan_format::plan::finite_margin(*v);
    }
    let evaluated = |v: f64| (v < f64::INFINITY).then(|| plan_format::plan::finite_margin(v));
    rep.worst_between_s_long = evaluated(worst.between.s_long);
    rep.worst_between_s_lat = evaluated(worst.between.s_lat);
    rep.worst_stop_s_long = evaluated(worst.stop.s_long);
    rep.worst_stop_s_lat = evaluated(worst.stop.s_lat);
    Ok(rep)
}

/// Checks every sample of `samples` (the plan's, or a resampled plan's knots) and, per
/// `source`, the trajectory between them and the stops; returns the smallest air clearance.
#[allow(clippy::too_many_arguments)]
fn check_pass(
    c: &mut Checker,
    plan: &Plan,
    samples: &[Sample],
    source: Source,
    planes: &[kinematics::Plane],
    rep: &mut VerifyReport,
    worst: &mut Worst,
) -> Option<f64> {
    let n = c.ctx.robot.dof();
    let lambda = plan.limits.critical_percent;
    let v_max = plan.limits.tool_speed_m_s;
    let mut jac = Jacobian6::zeros();
    let contact_plane = plan.room.work_plane;
    let mut clearance = crate::clearance::ClearanceCheck::new(plan, planes.to_vec());
    // Samples taken between knots: their speeds can exceed the limits by the interpolation
    // error (the planner holds them at its own samples).
    let speed_tol = match source {
        Source::Planner => REL_TOL,
        Source::Knots(_) => 1e-4,
    };
    let knot_legs = match source {
        Source::Planner => BTreeMap::new(),
        Source::Knots(knots) => leg_runs(knots),
    };
    // Leg extents (first and last sample index).
    let mut leg_end = vec![0usize; samples.len()];
    let mut leg_start = vec![0usize; samples.len()];
    let mut i0 = 0;
    for i in 0..=samples.len() {
        if i == samples.len() || samples[i].leg != samples[i0].leg {
            for k in i0..i {
                leg_start[k] = i0;
                leg_end[k] = i - 1;
            }
            i0 = i;
        }
    }
    for (i, s) in samples.iter().enumerate() {
        let (q, qd, qdd) = (
            joint_vector(&s.q),
            joint_vector(&s.qd),
            joint_vector(&s.qdd),
        );
        let (dq, ddq) = (joint_vector(&s.dq_ds), joint_vector(&s.d2q_ds2));
        // Limits.
        for k in 0..n {
            if q[k] < c.ctx.robot.lower[k] - 1e-9 || q[k] > c.ctx.robot.upper[k] + 1e-9 {
                rep.flag(
                    "joint-limit",
                    i,
                    s.t,
                    q[k],
                    if q[k] < c.ctx.robot.lower[k] {
                        c.ctx.robot.lower[k]
                    } else {
                        c.ctx.robot.upper[k]
                    },
                );
            }
            if let Some(a) = plan.robot.accel_limits[k] {
                if qdd[k].abs() > a * (1.0 + speed_tol) {
                    rep.flag("joint-accel", i, s.t, qdd[k].abs(), a);
                }
            }
            let ratio = qd[k].abs() / c.ctx.robot.velocity_limit[k];
            rep.max_joint_speed_ratio = rep.max_joint_speed_ratio.max(ratio);
            if ratio > 1.0 + speed_tol {
                rep.flag(
                    "joint-speed",
                    i,
                    s.t,
                    qd[k].abs(),
                    c.ctx.robot.velocity_limit[k],
                );
            }
        }
        // Forward kinematics against the stored tool position; tool speed from J q̇.
        forward_kinematics(&c.ctx.robot, &mut c.ctx.ws, &q);
        let tool = c.ctx.ws.tool_pose(&c.ctx.robot).translation.vector;
        let perr = (tool - vec3(&s.tool_position)).norm();
        rep.max_tool_position_error_m = rep.max_tool_position_error_m.max(perr);
        if perr > 1e-6 {
            rep.flag("tool-position", i, s.t, perr, 1e-6);
        }
        if let Some(d) = &c.ctx.collision {
            if d.collision
                .check(&c.ctx.robot, &c.ctx.ws, planes, Some(contact_plane))
                .is_some()
            {
                rep.flag("collision", i, s.t, 1.0, 0.0);
            }
        }
        // The motion between resampled samples is the knots' motion, already bounded knot to
        // knot; a second, looser bound over a slow rate's longer steps would only add false
        // alarms.
        let sweep = matches!(source, Source::Planner);
        clearance.at_sample(rep, &c.ctx, samples, i, leg_start[i], sweep);
        tool_jacobian(&c.ctx.robot, &c.ctx.ws, &mut jac);
        let v_tool = (jac.fixed_rows::<3>(0) * qd).norm();
        rep.max_tool_speed_m_s = rep.max_tool_speed_m_s.max(v_tool);
        if v_tool > v_max * (1.0 + speed_tol) + 1e-9 {
            rep.flag("tool-speed", i, s.t, v_tool, v_max);
        }
        // Stored derivatives follow the time law.
        let qd_law = dq * s.sd;
        let qdd_law = dq * s.sdd + ddq * (s.sd * s.sd);
        let scale = 1.0 + qdd_law.amax();
        if (qd_law - qd).amax() > REL_TOL * (1.0 + qd.amax())
            || (qdd_law - qdd).amax() > REL_TOL * scale
        {
            rep.flag(
                "state-consistency",
                i,
                s.t,
                (qdd_law - qdd).amax(),
                REL_TOL * scale,
            );
        }
        // ZMP at the sample; the torques of the same motion state.
        let w = c.wrench(s, vec3(&s.contact_point));
        let (m, normal) = c.ctx.margins(&q, &qd, &qdd, &w);
        let tau = c.ctx.torques(&w);
        check_torques(&c.ctx.robot, rep, &tau, "torque", i, s.t);
        let stored = joint_vector(&s.tau);
        if (stored - tau).amax() > 1e-6 * (1.0 + tau.amax()) {
            rep.flag("reported-torque", i, s.t, (stored - tau).amax(), 0.0);
        }
        if normal <= 0.0 {
            rep.flag("lift-off", i, s.t, normal, 0.0);
        }
        rep.worst_s_long = rep.worst_s_long.min(m.s_long);
        rep.worst_s_lat = rep.worst_s_lat.min(m.s_lat);
        // Name where in its leg a violation is: Appendix A accelerates from rest in one
        // segment (A.7) and stops in one (A.13), and those are where it breaks the lines.
        let place = if i == leg_start[i] {
            Place::Start
        } else if i + 1 >= leg_end[i] {
            Place::Stop
        } else {
            Place::Inside
        };
        if m.min() < lambda - MARGIN_TOL {
            rep.flag(place.kind(false), i, s.t, m.min(), lambda);
        }
        let merr = (plan_format::plan::finite_margin(m.s_long) - s.s_long)
            .abs()
            .max((plan_format::plan::finite_margin(m.s_lat) - s.s_lat).abs());
        rep.max_reported_margin_error = rep.max_reported_margin_error.max(merr);
        if merr > 1e-4 {
            rep.flag("reported-margin", i, s.t, merr, 1e-4);
        }
        if (normal - s.normal_force).abs() > 1e-6 * normal.abs().max(1.0) {
            rep.flag("reported-normal-force", i, s.t, s.normal_force, normal);
        }
        let v_stored = vec3(&s.tool_velocity);
        let v_actual = jac.fixed_rows::<3>(0) * qd;
        if (v_stored - v_actual).norm() > 1e-6 * (1.0 + v_actual.norm()) {
            rep.flag(
                "reported-tool-velocity",
                i,
                s.t,
                v_stored.norm(),
                v_actual.norm(),
            );
        }
        // The path ahead of this sample, for its stop: (samples it runs along, the segment
        // it starts on, the leg's last sample there).
        let ahead = match source {
            Source::Planner => {
                // Rest at leg ends.
                let continues = i == 0 && c.moving_start;
                if ((i == leg_start[i] && !continues) || i == leg_end[i]) && s.sd != 0.0 {
                    rep.flag("rest-at-leg-end", i, s.t, s.sd, 0.0);
                }
                if i < leg_end[i] {
                    let nx = &samples[i + 1];
                    check_segment(c, plan, rep, &mut clearance, worst, place, i, s, nx);
                }
                Some((samples, i, leg_end[i]))
            }
            Source::Knots(knots) => match knot_legs.get(&s.leg) {
                Some(&(a, e)) => Some((knots, on_knots(rep, knots, a, e, i, s), e)),
                None => {
                    rep.flag("missing-knots", i, s.t, s.leg as f64, 0.0);
                    None
                }
            },
        };
        let Some((path, from, end)) = ahead else {
            continue;
        };
        // Emergency stop from this sample, along the path.
        let v2 = s.sd * s.sd;
        if v2 > 0.0 {
            let gain = (jac.fixed_rows::<3>(0) * dq).norm();
            let d = stop_distance(plan.limits.stop_distance_m, gain, s.s, path[end].s);
            let mut stop_points = 0;
            let mut checks = StopChecks {
                corner: c.corner.as_ref(),
                rep: &mut *rep,
                i,
                t: s.t,
            };
            let stop = stop_worst(
                &mut c.ctx,
                path,
                from,
                end,
                s.s,
                v2,
                d,
                s,
                &mut stop_points,
                Some(&mut checks),
            );
            rep.stop_points += stop_points;
            worst.stop = worst.stop.worst(&stop);
            // The planner evaluates the stop on its own grid (samples and midpoints, rows
            // interpolated), verify at 9 points with interpolated joint states: the stored
            // value may be more optimistic only by their resolution difference.
            let stored = s.stop_s_long.min(s.stop_s_lat);
            if stored > stop.min() + 0.5 + 0.01 * stop.min().abs() {
                rep.flag("reported-stop-margin", i, s.t, stored, stop.min());
            }
            if stop.min() < lambda - MARGIN_TOL {
                rep.flag("stop", i, s.t, stop.min(), lambda);
            }
        } else {
            // At rest the stop is standing still: the stored stop margins are the pose's
            // with no motion at all (a lift-off written there would be false).
            let zero = JointVector::zeros();
            let w = c.wrench(s, vec3(&s.contact_point));
            let (m, _) = c.ctx.margins(&q, &zero, &zero, &w);
            let (fl, fa) = (
                plan_format::plan::finite_margin(m.s_long),
                plan_format::plan::finite_margin(m.s_lat),
            );
            if (fl - s.stop_s_long).abs().max((fa - s.stop_s_lat).abs()) > 1e-4 {
                let stored = s.stop_s_long.min(s.stop_s_lat);
                rep.flag("reported-stop-margin", i, s.t, stored, fl.min(fa));
            }
        }
    }
    clearance.min_air()
}

/// The segment from sample `s` (index `i`) to the next sample `nx` of its leg: the time law,
/// and the state at `REFINE - 1` interpolated instants inside it (ZMP, torques, joint
/// accelerations, clearance).
#[allow(clippy::too_many_arguments)]
fn check_segment(
    c: &mut Checker,
    plan: &Plan,
    rep: &mut VerifyReport,
    clearance: &mut crate::clearance::ClearanceCheck,
    worst: &mut Worst,
    place: Place,
    i: usize,
    s: &Sample,
    nx: &Sample,
) {
    let lambda = plan.limits.critical_percent;
    let ds = nx.s - s.s;
    let dt = nx.t - s.t;
    let law = 0.5 * (s.sd + nx.sd) * dt;
    if (law - ds).abs() > 1e-9 + REL_TOL * ds
        || (nx.sd * nx.sd - s.sd * s.sd - 2.0 * s.sdd * ds).abs() > 1e-9 + REL_TOL * (nx.sd * nx.sd)
    {
        rep.flag("time-law", i, s.t, law, ds);
    }
    let (q, dq, ddq) = (
        joint_vector(&s.q),
        joint_vector(&s.dq_ds),
        joint_vector(&s.d2q_ds2),
    );
    let (q1, d1, dd1) = (
        joint_vector(&nx.q),
        joint_vector(&nx.dq_ds),
        joint_vector(&nx.d2q_ds2),
    );
    for k in 1..REFINE {
        let tau_t = dt * k as f64 / REFINE as f64;
        let (dsk, sdk) = advance(s.sd, s.sdd, tau_t);
        let f = (dsk / ds).clamp(0.0, 1.0);
        let (qk, dqk, ddqk) = hermite5(&q, &dq, &ddq, &q1, &d1, &dd1, ds, f);
        forward_kinematics(&c.ctx.robot, &mut c.ctx.ws, &qk);
        let point = c.ctx.ws.tool_pose(&c.ctx.robot).translation.vector;
        let w = c.wrench(s, point);
        let (m, _) = c
            .ctx
            .margins(&qk, &(dqk * sdk), &(dqk * s.sdd + ddqk * (sdk * sdk)), &w);
        let tau = c.ctx.torques(&w);
        check_torques(
            &c.ctx.robot,
            rep,
            &tau,
            "torque-between-samples",
            i,
            s.t + tau_t,
        );
        let qdd_k = dqk * s.sdd + ddqk * (sdk * sdk);
        for (k, a) in plan.robot.accel_limits.iter().enumerate() {
            if a.is_some_and(|a| qdd_k[k].abs() > a * (1.0 + REL_TOL)) {
                rep.flag("joint-accel-between-samples", i, s.t + tau_t, qdd_k[k], 0.0);
            }
        }
        clearance.between(rep, &c.ctx, s, i, s.t + tau_t);
        rep.interpolated_points += 1;
        worst.between = worst.between.worst(&m);
        if m.min() < lambda - MARGIN_TOL {
            rep.flag(place.kind(true), i, s.t + tau_t, m.min(), lambda);
        }
    }
}

/// Checks resampled sample `s` (index `i`) against the knots `knots[a..=e]` of its leg: its
/// instant lies within the leg, its s, ṡ, s̈ follow the knots' time law at that instant
/// (`time-law`), its q, q′, q″ are their joint interpolant there (`joint-path`), its wrench is
/// the leg's, applied at the tool (`wrench`), and it is at rest if it falls on a leg end.
/// Returns the knot that starts the segment it lies on.
fn on_knots(
    rep: &mut VerifyReport,
    knots: &[Sample],
    a: usize,
    e: usize,
    i: usize,
    s: &Sample,
) -> usize {
    let t = s.t;
    let (t0, t1) = (knots[a].t, knots[e].t);
    if t < t0 - 1e-9 || t > t1 + 1e-9 {
        rep.flag("time-law", i, t, t, if t < t0 { t0 } else { t1 });
    }
    if (t <= t0 || t >= t1) && s.sd != 0.0 {
        rep.flag("rest-at-leg-end", i, t, s.sd, 0.0);
    }
    // The segment [j, j + 1] containing t; at a knot's own instant either neighbour (s̈
    // jumps there), whichever s̈ the sample carries.
    let mut j = a;
    if e > a {
        j = (a + knots[a + 1..=e].partition_point(|k| k.t < t)).min(e - 1);
        if j + 1 < e
            && knots[j + 1].t == t
            && (knots[j + 1].sdd - s.sdd).abs() < (knots[j].sdd - s.sdd).abs()
        {
            j += 1;
        }
    }
    let (ka, kb) = (&knots[j], &knots[(j + 1).min(e)]);
    // At (or past) the segment's end the state is its end knot's.
    let (dsk, sd) = if j < e && t >= kb.t {
        (kb.s - ka.s, kb.sd)
    } else {
        advance(ka.sd, ka.sdd, (t - ka.t).max(0.0))
    };
    let seg = (kb.s - ka.s).abs();
    if (s.s - (ka.s + dsk)).abs() > 1e-9 + REL_TOL * seg {
        rep.flag("time-law", i, t, s.s, ka.s + dsk);
    }
    if (s.sd - sd).abs() > 1e-9 + REL_TOL * sd {
        rep.flag("time-law", i, t, s.sd, sd);
    }
    if (s.sdd - ka.sdd).abs() > 1e-9 + REL_TOL * ka.sdd.abs() {
        rep.flag("time-law", i, t, s.sdd, ka.sdd);
    }
    let (q, dq, ddq) = plan_format::interp::between_samples(ka, kb, dsk);
    let off = |stored: &plan_format::JointValues, law: &JointVector| {
        (joint_vector(stored) - law).amax() / (1.0 + law.amax())
    };
    // q to 1e-9 (relative to its size), q′ and q″ to the usual relative tolerance.
    let q_err = off(&s.q, &q);
    let d_err = off(&s.dq_ds, &dq).max(off(&s.d2q_ds2, &ddq));
    if q_err > 1e-9 || d_err > REL_TOL {
        let (value, limit) = if q_err > 1e-9 {
            (q_err, 1e-9)
        } else {
            (d_err, REL_TOL)
        };
        rep.flag("joint-path", i, t, value, limit);
    }
    let gap = |x: &[f64; 3], y: &[f64; 3]| (vec3(x) - vec3(y)).norm();
    let wrench_err = gap(&s.force, &ka.force)
        .max(gap(&s.torque, &ka.torque))
        .max(gap(&s.contact_point, &s.tool_position));
    if wrench_err > 1e-6 || s.contact != ka.contact {
        rep.flag("wrench", i, t, wrench_err, 1e-6);
    }
    j
}

/// A resampled plan's samples are at t = k / rate, the last one at the trajectory's end
/// (the last knot), with no instant of the grid left out before it.
fn check_sample_times(plan: &Plan, rate: f64, rep: &mut VerifyReport) {
    let n = plan.samples.len();
    let Some(end) = plan.knots.last().map(|k| k.t) else {
        return;
    };
    if !(rate.is_finite() && rate > 0.0) {
        rep.flag("sample-time", 0, 0.0, rate, 0.0);
        return;
    }
    for (k, s) in plan.samples.iter().enumerate() {
        let want = if k + 1 == n { end } else { k as f64 / rate };
        if (s.t - want).abs() > 1e-9 {
            rep.flag("sample-time", k, s.t, s.t, want);
        }
    }
    // The last grid instant may lie a hair before the end, and then the end follows it.
    let complete =
        n > 0 && (n - 1) as f64 / rate >= end - 1e-9 && (n < 2 || ((n - 2) as f64 / rate) < end);
    if !complete {
        let t = plan.samples.last().map_or(0.0, |s| s.t);
        rep.flag("sample-time", n.saturating_sub(1), t, n as f64, end * rate);
    }
}

/// The legs' sample ranges partition the samples in order, and each leg's rest instants
/// are the `t` of its first and last sample of `trajectory` (the planner's samples: the
/// plan's own, or a resampled plan's knots). Plans written before the instants were added
/// have none; a resampled plan must have them.
fn check_legs(plan: &Plan, trajectory: &[Sample], rep: &mut VerifyReport) {
    let samples = &plan.samples;
    let t_at = |i: usize| samples.get(i).map_or(0.0, |s| s.t);
    let runs = leg_runs(trajectory);
    let mut next = 0;
    for (k, leg) in plan.legs.iter().enumerate() {
        let (first, end) = (leg.first_sample, leg.end_sample);
        let range_ok = first == next
            && first <= end
            && end <= samples.len()
            && samples[first..end].iter().all(|s| s.leg == k);
        if !range_ok {
            rep.flag("leg-range", first, t_at(first), k as f64, next as f64);
        }
        next = end;
        let want = runs
            .get(&k)
            .map(|&(a, e)| (trajectory[a].t, trajectory[e].t));
        let stored = match (leg.start_t, leg.end_t) {
            (Some(a), Some(b)) => Some((a, b)),
            (None, None) if plan.resampled_rate_hz.is_none() => continue,
            _ => None,
        };
        if stored.is_none() || stored != want {
            let (value, limit) = (
                stored.map_or(f64::NAN, |p| p.0),
                want.map_or(f64::NAN, |p| p.0),
            );
            rep.flag("leg-rest-instant", first, t_at(first), value, limit);
        }
    }
    if next != samples.len() {
        rep.flag(
            "leg-range",
            next,
            t_at(next),
            plan.legs.len() as f64,
            samples.len() as f64,
        );
    }
}
