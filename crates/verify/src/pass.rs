//! One check pass over a plan's samples (its own, a resampled plan's knots, or a resampled
//! plan's samples against its knots): at every sample its joint limits, its pose, its
//! stored state, its ZMP and the values reported with it; per the source of the samples the
//! segment to the next sample or its place on the knots' trajectory; and the emergency stop
//! from it.

use std::collections::BTreeMap;

use kinematics::{forward_kinematics, joint_vector, tool_jacobian, Jacobian6, JointVector, Plane};
use model::{stop_distance, stop_worst, vec3, Stop};
use plan_format::interp::{advance, quintic_hermite, Knot};
use plan_format::plan::{Plan, Sample};
use zmp::Margins;

use crate::checker::{check_torques, Checker, StopChecks};
use crate::clearance::ClearanceCheck;
use crate::{leg_runs, VerifyReport, MARGIN_TOL, REFINE, REL_TOL};

/// Relative slack of the speed limits at samples taken between a plan's own (a resampled
/// plan's, a splice's moving first): the interpolation error of the speeds there.
const BETWEEN_SAMPLES_SPEED_TOL: f64 = 1e-4;

/// Where in its leg a sample is, which names its ZMP violations: Appendix A accelerates from
/// rest in one segment (A.7) and stops in one (A.13), and those are where it breaks the lines.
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
pub(crate) enum Source<'a> {
    /// The planner's own: consecutive samples of a leg bound a segment of the time law.
    Planner,
    /// Taken between these knots (the planner's samples a resampled plan keeps).
    Knots(&'a [Sample]),
}

/// Worst margins between samples and along stops.
pub(crate) struct Worst {
    pub(crate) between: Margins,
    pub(crate) stop: Margins,
}

/// What every pass over one plan shares: the evaluator, the plan and its room's planes, and
/// where the passes' findings go.
pub(crate) struct Passes<'a> {
    pub(crate) c: Checker,
    pub(crate) plan: &'a Plan,
    pub(crate) planes: Vec<Plane>,
    pub(crate) rep: VerifyReport,
    pub(crate) worst: Worst,
}

impl Passes<'_> {
    /// Checks every sample of `samples` (the plan's, or a resampled plan's knots) and, per
    /// `source`, the trajectory between them and the stops; returns the smallest air
    /// clearance.
    pub(crate) fn check(&mut self, samples: &[Sample], source: Source) -> Option<f64> {
        let (leg_start, leg_end) = leg_extents(samples);
        let mut pass = Pass {
            c: &mut self.c,
            plan: self.plan,
            planes: &self.planes,
            rep: &mut self.rep,
            worst: &mut self.worst,
            samples,
            source,
            clearance: ClearanceCheck::new(self.plan, self.planes.to_vec()),
            jac: Jacobian6::zeros(),
            // Samples taken between knots: their speeds can exceed the limits by the
            // interpolation error (the planner holds them at its own samples).
            speed_tol: match source {
                Source::Planner => REL_TOL,
                Source::Knots(_) => BETWEEN_SAMPLES_SPEED_TOL,
            },
            knot_legs: match source {
                Source::Planner => BTreeMap::new(),
                Source::Knots(knots) => leg_runs(knots),
            },
            leg_start,
            leg_end,
        };
        for i in 0..samples.len() {
            pass.check_sample(i);
        }
        pass.clearance.min_air()
    }
}

/// Each sample's leg extent: the index of its leg's first sample and of its last.
fn leg_extents(samples: &[Sample]) -> (Vec<usize>, Vec<usize>) {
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
    (leg_start, leg_end)
}

/// A sample of the pass, its joint state read once.
struct At<'s> {
    i: usize,
    s: &'s Sample,
    q: JointVector,
    qd: JointVector,
    qdd: JointVector,
    /// dq/ds.
    dq: JointVector,
    /// d²q/ds².
    ddq: JointVector,
}

/// The path a sample's emergency stop runs along: samples `path[from..=end]`, from the
/// segment it starts on to its leg's last sample.
struct Ahead<'p> {
    path: &'p [Sample],
    from: usize,
    end: usize,
}

/// One pass in progress.
struct Pass<'a> {
    c: &'a mut Checker,
    plan: &'a Plan,
    planes: &'a [Plane],
    rep: &'a mut VerifyReport,
    worst: &'a mut Worst,
    samples: &'a [Sample],
    source: Source<'a>,
    clearance: ClearanceCheck,
    /// The tool Jacobian at the current sample.
    jac: Jacobian6,
    /// Relative slack of the speed and acceleration limits.
    speed_tol: f64,
    /// With knots: each leg's run of knots.
    knot_legs: BTreeMap<usize, (usize, usize)>,
    /// [`leg_extents`] of the samples.
    leg_start: Vec<usize>,
    leg_end: Vec<usize>,
}

impl<'a> Pass<'a> {
    /// Every check at sample `i`, in the order the report lists them.
    fn check_sample(&mut self, i: usize) {
        let samples = self.samples;
        let s = &samples[i];
        let at = At {
            i,
            s,
            q: joint_vector(&s.q),
            qd: joint_vector(&s.qd),
            qdd: joint_vector(&s.qdd),
            dq: joint_vector(&s.dq_ds),
            ddq: joint_vector(&s.d2q_ds2),
        };
        self.check_joint_limits(&at);
        self.check_pose(&at);
        self.check_stored_derivatives(&at);
        let place = self.check_zmp(&at);
        if let Some(ahead) = self.check_ahead(&at, place) {
            self.check_stop(&at, &ahead);
        }
    }

    /// Joint position, acceleration and speed limits.
    fn check_joint_limits(&mut self, at: &At) {
        let (i, s) = (at.i, at.s);
        let robot = &self.c.ctx.robot;
        for k in 0..robot.dof() {
            let q = at.q[k];
            if q < robot.lower[k] - 1e-9 || q > robot.upper[k] + 1e-9 {
                let limit = if q < robot.lower[k] {
                    robot.lower[k]
                } else {
                    robot.upper[k]
                };
                self.rep.flag("joint-limit", i, s.t, q, limit);
            }
            if let Some(a) = self.plan.robot.accel_limits[k] {
                if at.qdd[k].abs() > a * (1.0 + self.speed_tol) {
                    self.rep.flag("joint-accel", i, s.t, at.qdd[k].abs(), a);
                }
            }
            let ratio = at.qd[k].abs() / robot.velocity_limit[k];
            self.rep.max_joint_speed_ratio = self.rep.max_joint_speed_ratio.max(ratio);
            if ratio > 1.0 + self.speed_tol_at(i) {
                let limit = robot.velocity_limit[k];
                self.rep.flag("joint-speed", i, s.t, at.qd[k].abs(), limit);
            }
        }
    }

    /// Forward kinematics against the stored tool position, collisions and clearance at
    /// the pose, and the tool speed from J q̇ (leaves the Jacobian in `self.jac`).
    fn check_pose(&mut self, at: &At) {
        let (i, s) = (at.i, at.s);
        let ctx = &mut self.c.ctx;
        forward_kinematics(&ctx.robot, &mut ctx.ws, &at.q);
        let tool = ctx.ws.tool_pose(&ctx.robot).translation.vector;
        let perr = (tool - vec3(&s.tool_position)).norm();
        self.rep.max_tool_position_error_m = self.rep.max_tool_position_error_m.max(perr);
        if perr > 1e-6 {
            self.rep.flag("tool-position", i, s.t, perr, 1e-6);
        }
        if let Some(d) = &ctx.collision {
            let contact_plane = self.plan.room.work_plane;
            if d.collision
                .check(&ctx.robot, &ctx.ws, self.planes, Some(contact_plane))
                .is_some()
            {
                self.rep.flag("collision", i, s.t, 1.0, 0.0);
            }
        }
        // The motion between resampled samples is the knots' motion, already bounded knot to
        // knot; a second, looser bound over a slow rate's longer steps would only add false
        // alarms.
        let sweep = matches!(self.source, Source::Planner);
        let leg_start = self.leg_start[i];
        self.clearance
            .at_sample(self.rep, ctx, self.samples, i, leg_start, sweep);
        tool_jacobian(&ctx.robot, &ctx.ws, &mut self.jac);
        let v_tool = (self.jac.fixed_rows::<3>(0) * at.qd).norm();
        self.rep.max_tool_speed_m_s = self.rep.max_tool_speed_m_s.max(v_tool);
        let v_max = self.plan.tool_speed_limit_at(s.t);
        if v_tool > v_max * (1.0 + self.speed_tol_at(i)) + 1e-9 {
            self.rep.flag("tool-speed", i, s.t, v_tool, v_max);
        }
    }

    /// The relative slack of the speed limits at sample `i`: a splice's moving first sample
    /// is the old plan's motion between two of its samples (continuity is checked), whose
    /// speeds can exceed the limits there by the interpolation error, as a resampled plan's.
    fn speed_tol_at(&self, i: usize) -> f64 {
        if i == 0 && self.c.moving_start {
            self.speed_tol.max(BETWEEN_SAMPLES_SPEED_TOL)
        } else {
            self.speed_tol
        }
    }

    /// The stored joint speeds and accelerations follow the time law from q′ and q″.
    fn check_stored_derivatives(&mut self, at: &At) {
        let s = at.s;
        let qd_law = at.dq * s.sd;
        let qdd_law = at.dq * s.sdd + at.ddq * (s.sd * s.sd);
        let scale = 1.0 + qdd_law.amax();
        if (qd_law - at.qd).amax() > REL_TOL * (1.0 + at.qd.amax())
            || (qdd_law - at.qdd).amax() > REL_TOL * scale
        {
            let value = (qdd_law - at.qdd).amax();
            self.rep
                .flag("state-consistency", at.i, s.t, value, REL_TOL * scale);
        }
    }

    /// The ZMP at the sample and the torques of the same motion state, against the limits
    /// and against the values stored with the sample; returns where in its leg it is.
    fn check_zmp(&mut self, at: &At) -> Place {
        let (i, s) = (at.i, at.s);
        let lambda = self.plan.limits.critical_percent;
        let w = self.c.wrench(s, vec3(&s.contact_point));
        let ctx = &mut self.c.ctx;
        let (m, normal) = ctx.margins(&at.q, &at.qd, &at.qdd, &w);
        let tau = ctx.torques(&w);
        check_torques(&ctx.robot, self.rep, &tau, "torque", i, s.t);
        let rep = &mut *self.rep;
        let stored = joint_vector(&s.tau);
        if (stored - tau).amax() > 1e-6 * (1.0 + tau.amax()) {
            rep.flag("reported-torque", i, s.t, (stored - tau).amax(), 0.0);
        }
        if normal <= 0.0 {
            rep.flag("lift-off", i, s.t, normal, 0.0);
        }
        rep.worst_s_long = rep.worst_s_long.min(m.s_long);
        rep.worst_s_lat = rep.worst_s_lat.min(m.s_lat);
        let place = if i == self.leg_start[i] {
            Place::Start
        } else if i + 1 >= self.leg_end[i] {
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
        let v_actual = self.jac.fixed_rows::<3>(0) * at.qd;
        if (v_stored - v_actual).norm() > 1e-6 * (1.0 + v_actual.norm()) {
            let (value, limit) = (v_stored.norm(), v_actual.norm());
            rep.flag("reported-tool-velocity", i, s.t, value, limit);
        }
        place
    }

    /// The trajectory from the sample on: for the planner's samples rest at leg ends and the
    /// segment to the next sample, for samples between knots their place on the knots'
    /// trajectory. Returns the path the sample's stop runs along (None: no knots for its
    /// leg).
    fn check_ahead(&mut self, at: &At, place: Place) -> Option<Ahead<'a>> {
        let (i, s) = (at.i, at.s);
        match self.source {
            Source::Planner => {
                let (start, end) = (self.leg_start[i], self.leg_end[i]);
                let continues = i == 0 && self.c.moving_start;
                if ((i == start && !continues) || i == end) && s.sd != 0.0 {
                    self.rep.flag("rest-at-leg-end", i, s.t, s.sd, 0.0);
                }
                if i < end {
                    self.check_segment(place, i);
                }
                Some(Ahead {
                    path: self.samples,
                    from: i,
                    end,
                })
            }
            Source::Knots(knots) => match self.knot_legs.get(&s.leg) {
                Some(&(a, e)) => Some(Ahead {
                    path: knots,
                    from: on_knots(self.rep, knots, (a, e), i, s),
                    end: e,
                }),
                None => {
                    self.rep.flag("missing-knots", i, s.t, s.leg as f64, 0.0);
                    None
                }
            },
        }
    }

    /// The segment from sample `i` to the next sample of its leg: the time law, and the state
    /// at `REFINE - 1` interpolated instants inside it (ZMP, torques, joint accelerations,
    /// clearance).
    fn check_segment(&mut self, place: Place, i: usize) {
        let samples = self.samples;
        let (s, nx) = (&samples[i], &samples[i + 1]);
        let lambda = self.plan.limits.critical_percent;
        let ds = nx.s - s.s;
        let dt = nx.t - s.t;
        let law = 0.5 * (s.sd + nx.sd) * dt;
        if (law - ds).abs() > 1e-9 + REL_TOL * ds
            || (nx.sd * nx.sd - s.sd * s.sd - 2.0 * s.sdd * ds).abs()
                > 1e-9 + REL_TOL * (nx.sd * nx.sd)
        {
            self.rep.flag("time-law", i, s.t, law, ds);
        }
        let (start, end) = (Knot::from(s), Knot::from(nx));
        for k in 1..REFINE {
            let tau_t = dt * k as f64 / REFINE as f64;
            let (dsk, sdk) = advance(s.sd, s.sdd, tau_t);
            let f = (dsk / ds).clamp(0.0, 1.0);
            let (qk, dqk, ddqk) = quintic_hermite(&start, &end, ds, f);
            let c = &mut *self.c;
            forward_kinematics(&c.ctx.robot, &mut c.ctx.ws, &qk);
            let point = c.ctx.ws.tool_pose(&c.ctx.robot).translation.vector;
            let w = c.wrench(s, point);
            let (m, _) = c
                .ctx
                .margins(&qk, &(dqk * sdk), &(dqk * s.sdd + ddqk * (sdk * sdk)), &w);
            let tau = c.ctx.torques(&w);
            let t = s.t + tau_t;
            check_torques(&c.ctx.robot, self.rep, &tau, "torque-between-samples", i, t);
            let qdd_k = dqk * s.sdd + ddqk * (sdk * sdk);
            for (k, a) in self.plan.robot.accel_limits.iter().enumerate() {
                if a.is_some_and(|a| qdd_k[k].abs() > a * (1.0 + REL_TOL)) {
                    self.rep
                        .flag("joint-accel-between-samples", i, t, qdd_k[k], 0.0);
                }
            }
            self.clearance.between(self.rep, &c.ctx, s, i, t);
            self.rep.interpolated_points += 1;
            self.worst.between = self.worst.between.worst(&m);
            if m.min() < lambda - MARGIN_TOL {
                self.rep.flag(place.kind(true), i, t, m.min(), lambda);
            }
        }
    }

    /// The emergency stop from the sample along `ahead`: its worst margins against the
    /// critical line and the stored stop margins; at rest the stored ones are the pose's.
    fn check_stop(&mut self, at: &At, ahead: &Ahead) {
        let (i, s) = (at.i, at.s);
        let lambda = self.plan.limits.critical_percent;
        let v2 = s.sd * s.sd;
        if v2 > 0.0 {
            let gain = (self.jac.fixed_rows::<3>(0) * at.dq).norm();
            let d_stop = self.plan.limits.stop_distance_m;
            let d = stop_distance(d_stop, gain, s.s, ahead.path[ahead.end].s);
            let mut stop_points = 0;
            let mut checks = StopChecks {
                corner: self.c.corner.as_ref(),
                rep: &mut *self.rep,
                i,
                t: s.t,
            };
            let from_here = Stop {
                from: ahead.from,
                end: ahead.end,
                s0: s.s,
                v2,
                d,
            };
            let stop = stop_worst(
                &mut self.c.ctx,
                ahead.path,
                &from_here,
                s,
                &mut stop_points,
                Some(&mut checks),
            )
            .margins;
            self.rep.stop_points += stop_points;
            self.worst.stop = self.worst.stop.worst(&stop);
            // The planner evaluates the stop on its own grid (samples and midpoints, rows
            // interpolated), verify at 9 points with interpolated joint states: the stored
            // value may be more optimistic only by their resolution difference.
            let stored = s.stop_s_long.min(s.stop_s_lat);
            if stored > stop.min() + 0.5 + 0.01 * stop.min().abs() {
                self.rep
                    .flag("reported-stop-margin", i, s.t, stored, stop.min());
            }
            if stop.min() < lambda - MARGIN_TOL {
                self.rep.flag("stop", i, s.t, stop.min(), lambda);
            }
        } else {
            // At rest the stop is standing still: the stored stop margins are the pose's
            // with no motion at all (a lift-off written there would be false).
            let zero = JointVector::zeros();
            let w = self.c.wrench(s, vec3(&s.contact_point));
            let (m, _) = self.c.ctx.margins(&at.q, &zero, &zero, &w);
            let (fl, fa) = (
                plan_format::plan::finite_margin(m.s_long),
                plan_format::plan::finite_margin(m.s_lat),
            );
            if (fl - s.stop_s_long).abs().max((fa - s.stop_s_lat).abs()) > 1e-4 {
                let stored = s.stop_s_long.min(s.stop_s_lat);
                self.rep
                    .flag("reported-stop-margin", i, s.t, stored, fl.min(fa));
            }
        }
    }
}

/// Checks resampled sample `s` (index `i`) against the knots `knots[a..=e]` of its leg
/// (`run` = (a, e)): its instant lies within the leg, its s, ṡ, s̈ follow the knots' time
/// law at that instant (`time-law`), its q, q′, q″ are their joint interpolant there
/// (`joint-path`), its wrench is the leg's, applied at the tool (`wrench`), and it is at
/// rest if it falls on a leg end. Returns the knot that starts the segment it lies on.
fn on_knots(
    rep: &mut VerifyReport,
    knots: &[Sample],
    run: (usize, usize),
    i: usize,
    s: &Sample,
) -> usize {
    let (a, e) = run;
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
