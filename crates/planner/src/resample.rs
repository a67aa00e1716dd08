//! `--rate HZ`: the plan resampled uniformly in time for a controller. States between
//! samples follow the plan's time law and quintic joint interpolation; margins and stop
//! margins are evaluated directly at the new instants. The planner's samples stay in the
//! plan as `knots` and every leg keeps its exact rest instants, so that `verify` can derive
//! the state at any instant from the file alone.

use kinematics::{forward_kinematics, tool_jacobian, Jacobian6, JointVector};

use model::{load, stop_worst, wrench_at, Ctx, ModelError, Stop};
use plan_format::interp::advance;
use plan_format::joint_values::JointValues;
use plan_format::plan::{finite_margin, Plan, Sample};

/// A copy of `plan` whose samples are at t = k / `rate_hz` (plus the final instant), with
/// the planner's samples kept as `knots` (a resampled plan is resampled from its knots).
/// Loads the plan's robot from its files; [`crate::Trajectory::resample`] reuses a loaded one.
pub fn resample(plan: &Plan, rate_hz: f64) -> Result<Plan, ModelError> {
    resample_with(&mut load(plan)?, plan, rate_hz)
}

/// The samples a state at any instant is interpolated from: a resampled plan's knots, else
/// its samples.
fn sources(plan: &Plan) -> Result<&[Sample], ModelError> {
    if plan.resampled_rate_hz.is_some() {
        if plan.knots.is_empty() && !plan.samples.is_empty() {
            return Err(ModelError::Mismatch(
                "a resampled plan without its knots cannot be resampled again".into(),
            ));
        }
        Ok(&plan.knots)
    } else {
        Ok(&plan.samples)
    }
}

/// [`resample`] on a robot already loaded (no file is read).
pub fn resample_on(model: &model::Model, plan: &Plan, rate_hz: f64) -> Result<Plan, ModelError> {
    resample_with(&mut Ctx::new(model, plan)?, plan, rate_hz)
}

/// [`resample`] with the plan's robot already in `c`.
fn resample_with(c: &mut Ctx, plan: &Plan, rate_hz: f64) -> Result<Plan, ModelError> {
    let src = sources(plan)?;
    let mut out = Vec::new();
    let Some(last) = src.last() else {
        return Ok(plan.clone());
    };
    let dt = 1.0 / rate_hz;
    let n_out = (last.t / dt).floor() as usize;
    // A replanned remainder starts later on its original's clock: its grid starts at its
    // first sample (0 for a plan from the planner). One that starts on the grid (t/dt within
    // 1e-9 of a whole number: a controller's switch tick) starts with its own first sample,
    // the state itself, rather than a tick later.
    let k0 = (src[0].t / dt - 1e-9).ceil().max(0.0) as usize;
    let mut i = 0;
    let mut leg_end = usize::MAX;
    for k in k0..=n_out + 1 {
        let t = if k <= n_out {
            (k as f64 * dt).max(src[0].t)
        } else {
            last.t
        };
        if k == n_out + 1 && (t - n_out as f64 * dt).abs() < 1e-12 {
            break;
        }
        i = segment_from(src, i, t);
        if leg_end == usize::MAX || leg_end < i || src[leg_end].leg != src[i].leg {
            leg_end = leg_end_of(src, i);
        }
        out.push(instant(c, plan, src, i, leg_end, t));
    }
    let mut p = plan.clone();
    summarise(
        &mut p.summary,
        &out,
        &c.robot.effort_limit,
        plan.limits.critical_percent,
    );
    p.resampled_rate_hz = Some(rate_hz);
    // Leg ranges in the new samples (a leg shorter than one period gets an empty range), and
    // each leg's rest instants from its knots (which no sample need fall on).
    let mut next = 0;
    let mut knot = 0;
    for (k, leg) in p.legs.iter_mut().enumerate() {
        leg.first_sample = next;
        while next < out.len() && out[next].leg == k {
            next += 1;
        }
        leg.end_sample = next;
        while knot < src.len() && src[knot].leg < k {
            knot += 1;
        }
        let first = knot;
        while knot < src.len() && src[knot].leg == k {
            knot += 1;
        }
        leg.start_t = (knot > first).then(|| src[first].t);
        leg.end_t = (knot > first).then(|| src[knot - 1].t);
    }
    if p.knots.is_empty() {
        p.knots = std::mem::take(&mut p.samples);
    }
    p.samples = out;
    Ok(p)
}

/// The state of `plan` at instant `t` (the plan's clock), interpolated as `verify` does and with
/// its margins, torques and stop margins evaluated directly; `None` outside the plan's span or
/// for a plan without samples.
pub(crate) fn state_at(c: &mut Ctx, plan: &Plan, t: f64) -> Result<Option<Sample>, ModelError> {
    let src = sources(plan)?;
    let (Some(first), Some(last)) = (src.first(), src.last()) else {
        return Ok(None);
    };
    if !(t >= first.t && t <= last.t) {
        return Ok(None);
    }
    // One before the first sample at or after t: the segment search only moves forward and,
    // started at 0, passes every earlier index (their successors all lie before t).
    let start = src.partition_point(|s| s.t < t).saturating_sub(1);
    let i = segment_from(src, start, t);
    Ok(Some(instant(c, plan, src, i, leg_end_of(src, i), t)))
}

/// From `i` on, the segment [i, i+1] of one leg containing `t` (zero-length junctions
/// between legs skipped).
fn segment_from(src: &[Sample], mut i: usize, t: f64) -> usize {
    while i + 1 < src.len()
        && (src[i + 1].t < t
            || (src[i + 1].t == t
                && src[i + 1].leg != src[i].leg
                && i + 2 < src.len()
                && src[i + 2].t <= t))
    {
        i += 1;
    }
    i
}

/// The last sample of the leg that sample `i` is on.
fn leg_end_of(src: &[Sample], i: usize) -> usize {
    let mut end = i;
    while end + 1 < src.len() && src[end + 1].leg == src[i].leg {
        end += 1;
    }
    end
}

/// The state at `t` on segment [i, i+1] of a leg whose last sample is `leg_end`.
fn instant(c: &mut Ctx, plan: &Plan, src: &[Sample], i: usize, leg_end: usize, t: f64) -> Sample {
    let vec = JointValues::from_vector;
    let n = c.robot.dof();
    let a = &src[i];
    let b = if i < leg_end { &src[i + 1] } else { a };
    let tau = (t - a.t).max(0.0);
    // At (or past, by rounding) the segment's end the state is its end sample's, exactly:
    // the time law evaluated there would leave ṡ ≈ 1e-14 at a leg's final rest.
    let (dsk, sd) = if i < leg_end && t >= b.t {
        (b.s - a.s, b.sd)
    } else {
        advance(a.sd, a.sdd, tau)
    };
    let (q, dq, ddq) = plan_format::interp::between_samples(a, b, dsk);
    let sd = if i == leg_end { 0.0 } else { sd };
    let qd = dq * sd;
    let qdd = dq * a.sdd + ddq * (sd * sd);
    forward_kinematics(&c.robot, &mut c.ws, &q);
    let pose = *c.ws.tool_pose(&c.robot);
    let tool = pose.translation.vector;
    let mut jac = Jacobian6::zeros();
    tool_jacobian(&c.robot, &c.ws, &mut jac);
    let tool_velocity = jac.fixed_rows::<3>(0) * qd;
    let w = wrench_at(a, tool);
    let r = zmp::evaluate(&c.robot, &mut c.ws, &q, &qd, &qdd, &w, &c.polygon);
    // evaluate's motion pass is in ws: the torques of the same state.
    let tau = kinematics::joint_torques(&c.robot, &c.ws, &w.external());
    let mut points = 0;
    let d = crate::estop::stop_distance(
        plan.limits.stop_distance_m,
        (jac.fixed_rows::<3>(0) * dq).norm(),
        a.s + dsk,
        src[leg_end].s,
    );
    let stop = if sd > 0.0 {
        let from_here = Stop {
            from: i,
            end: leg_end,
            s0: a.s + dsk,
            v2: sd * sd,
            d,
        };
        stop_worst(c, src, &from_here, a, &mut points, None).margins
    } else {
        // At rest the "stop" is standing still: the margins with no motion at all.
        let zero = JointVector::zeros();
        zmp::evaluate(&c.robot, &mut c.ws, &q, &zero, &zero, &w, &c.polygon).margins
    };
    Sample {
        t,
        s: a.s + dsk,
        sd,
        sdd: a.sdd,
        leg: a.leg,
        q: vec(&q, n),
        qd: vec(&qd, n),
        qdd: vec(&qdd, n),
        dq_ds: vec(&dq, n),
        d2q_ds2: vec(&ddq, n),
        tool_position: tool.into(),
        tool_velocity: tool_velocity.into(),
        contact: a.contact,
        force: a.force,
        torque: a.torque,
        contact_point: tool.into(),
        normal_force: r.terms.n,
        zmp: r.zmp.map(|z| [z.x, z.y]),
        s_long: finite_margin(r.margins.s_long),
        s_lat: finite_margin(r.margins.s_lat),
        stop_s_long: finite_margin(stop.s_long),
        stop_s_lat: finite_margin(stop.s_lat),
        tau: vec(&tau, n),
    }
}

/// The summary's per-sample figures recomputed from the samples written (durations, lengths
/// and coverage stay those of the plan): sample count, worst margins and stop margins, counts
/// below `lambda`, torques against `effort`.
pub(crate) fn summarise(
    summary: &mut plan_format::plan::Summary,
    samples: &[Sample],
    effort: &kinematics::JointVector,
    lambda: f64,
) {
    summary.sample_count = samples.len();
    summary.min_s_long = f64::INFINITY;
    summary.min_s_lat = f64::INFINITY;
    summary.min_stop_s_long = f64::INFINITY;
    summary.min_stop_s_lat = f64::INFINITY;
    summary.samples_below_critical = 0;
    summary.stops_below_critical = 0;
    summary.max_torque_ratio = 0.0;
    summary.samples_over_torque = 0;
    for s in samples {
        summary.min_s_long = summary.min_s_long.min(s.s_long);
        summary.min_s_lat = summary.min_s_lat.min(s.s_lat);
        summary.min_stop_s_long = summary.min_stop_s_long.min(s.stop_s_long);
        summary.min_stop_s_lat = summary.min_stop_s_lat.min(s.stop_s_lat);
        summary.samples_below_critical += usize::from(s.s_long.min(s.s_lat) < lambda);
        summary.stops_below_critical += usize::from(s.stop_s_long.min(s.stop_s_lat) < lambda);
        summary.add_torques(&s.tau, effort);
    }
    for v in [
        &mut summary.min_s_long,
        &mut summary.min_s_lat,
        &mut summary.min_stop_s_long,
        &mut summary.min_stop_s_lat,
    ] {
        *v = finite_margin(*v);
    }
}
