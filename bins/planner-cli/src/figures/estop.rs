//! The phase plane's e-stop cap: the largest ṡ at a sample from which the planned
//! category-1 stop (constant deceleration over `limits.stop_distance_m` of tool travel, or
//! what is left of the leg) keeps both stop margins ≥ λ_DC, as verify models the stop
//! ([`verify::stop_worst`]). Found by bisection on ṡ², sample by sample.

use kinematics::{forward_kinematics, joint_vector, tool_velocity};
use planner::plan::{Plan, Sample};
use verify::{load, stop_worst, Ctx, Stop};

/// Relative width in ṡ² at which the bisection stops (5e-5 in ṡ).
pub(crate) const ESTOP_REL_TOL: f64 = 1e-4;
/// Samples evaluated per plan at most, about: beyond, every k-th sample of a leg is.
pub(crate) const ESTOP_SAMPLES: usize = 20000;
/// Points below the cap re-checked per sample (the feasible speeds must be one interval).
const MONOTONE_CHECKS: usize = 3;

pub(crate) struct StopCurve {
    /// ṡ cap per sample; NaN where not evaluated or where even the sample's own speed fails.
    pub cap: Vec<f64>,
    pub stride: usize,
    pub not_monotone: usize,
}

/// The trajectory a stop runs along: a resampled plan's knots (the planner's samples, as
/// verify does), else the samples themselves.
pub(super) fn trajectory(plan: &Plan) -> &[Sample] {
    if plan.resampled_rate_hz.is_some() && !plan.knots.is_empty() {
        &plan.knots
    } else {
        &plan.samples
    }
}

/// First and last index of `leg`'s run in `path`, or None.
pub(super) fn leg_run(path: &[Sample], leg: usize) -> Option<(usize, usize)> {
    let a = path.iter().position(|s| s.leg == leg)?;
    let e = a + path[a..].iter().take_while(|s| s.leg == leg).count() - 1;
    Some((a, e))
}

/// Where one stop starts: the path segment holding `s`, its leg's last index and the
/// stop's path distance.
struct Start {
    from: usize,
    end: usize,
    d: f64,
}

fn start(c: &mut Ctx, plan: &Plan, path: &[Sample], s: &Sample) -> Option<Start> {
    let (a, e) = leg_run(path, s.leg)?;
    let from = a + path[a..=e].partition_point(|k| k.s <= s.s).max(1) - 1;
    forward_kinematics(&c.robot, &mut c.ws, &joint_vector(&s.q));
    let gain = tool_velocity(&c.robot, &c.ws, &joint_vector(&s.dq_ds)).norm();
    // verify's stop distance: d_stop of tool travel, or what is left of the leg.
    let d = (plan.limits.stop_distance_m / gain.max(1e-9)).min(path[e].s - s.s);
    Some(Start { from, end: e, d })
}

/// The worse stop margin of the stop from `s` at ṡ² = `v2`, less λ_DC.
fn stop_slack(c: &mut Ctx, plan: &Plan, path: &[Sample], s: &Sample, st: &Start, v2: f64) -> f64 {
    let mut points = 0;
    let stop = Stop {
        from: st.from,
        end: st.end,
        s0: s.s,
        v2,
        d: st.d,
    };
    let m = stop_worst(c, path, &stop, s, &mut points, None).margins;
    m.min() - plan.limits.critical_percent
}

/// The top of {x : f(x) ≥ 0} in [lo, hi] to `tol · hi`, given f(lo) ≥ 0 > f(hi): Illinois
/// regula falsi (f is smooth between the kinks of a minimum, so it takes a handful of
/// steps where bisection takes a dozen), halving where a value is not finite.
fn top_of_feasible(
    mut f: impl FnMut(f64) -> f64,
    (mut lo, mut f_lo): (f64, f64),
    (mut hi, mut f_hi): (f64, f64),
    tol: f64,
) -> f64 {
    let mut last = 0;
    for _ in 0..100 {
        if hi - lo <= tol * hi {
            break;
        }
        let secant = hi - f_hi * (hi - lo) / (f_hi - f_lo);
        let x = if f_lo.is_finite() && f_hi.is_finite() && f_lo > f_hi {
            // A step at least a quarter of the tolerance from either end, so both ends move.
            let eps = 0.25 * tol * hi;
            secant.clamp(lo + eps, hi - eps)
        } else {
            0.5 * (lo + hi)
        };
        let fx = f(x);
        if fx >= 0.0 {
            (lo, f_lo) = (x, fx);
            if last == 1 {
                f_hi *= 0.5;
            }
            last = 1;
        } else {
            (hi, f_hi) = (x, fx);
            if last == -1 {
                f_lo *= 0.5;
            }
            last = -1;
        }
    }
    lo
}

/// (ṡ cap, whether the speeds below it were all feasible when re-checked).
fn cap_at(c: &mut Ctx, plan: &Plan, path: &[Sample], s: &Sample, top: f64) -> (f64, bool) {
    let Some(st) = start(c, plan, path, s) else {
        return (f64::NAN, true);
    };
    // No room left to brake: only rest is safe (the planner's cap is 0 there too).
    if st.d.is_nan() || st.d <= 0.0 {
        return (0.0, true);
    }
    let mut f = |v2: f64| stop_slack(c, plan, path, s, &st, v2);
    let x_top = top * top;
    let f_top = f(x_top);
    if f_top >= 0.0 {
        return (f64::INFINITY, true);
    }
    let x0 = s.sd * s.sd;
    let (mut lo0, mut f0) = (x0, f(x0));
    if f0.is_nan() || f0 < 0.0 {
        (lo0, f0) = (0.0, f(0.0));
        if f0.is_nan() || f0 < 0.0 {
            return (f64::NAN, true);
        }
    }
    let lo = top_of_feasible(&mut f, (lo0, f0), (x_top, f_top), ESTOP_REL_TOL);
    // Each stop row is affine in ṡ² (ṡ² and s̈ along the stop both scale with it), so the
    // feasible ṡ² are one interval and the search from a feasible point finds its top; check.
    let monotone = (1..=MONOTONE_CHECKS)
        .all(|k| f(lo0 + (lo - lo0) * k as f64 / (MONOTONE_CHECKS + 1) as f64) >= 0.0);
    (lo.sqrt(), monotone)
}

/// Which samples are evaluated: every `stride`-th of each leg and each leg's last
/// `stride` (where the cap falls to rest and the stop binds the most).
fn evaluated(plan: &Plan, stride: usize) -> Vec<usize> {
    super::leg_ranges(plan)
        .into_iter()
        .flat_map(|(_, a, b)| (a..b).filter(move |&i| (i - a) % stride == 0 || i + stride >= b))
        .collect()
}

/// `f` at every evaluated sample (index, sample) on all cores, each chunk with a `Ctx` of
/// its own (`stop_worst` needs one), in sample order; with the stride used.
fn per_evaluated_sample<T: Send>(
    plan: &Plan,
    f: impl Fn(&mut Ctx, &[Sample], usize) -> T + Sync,
) -> Result<(Vec<T>, usize), String> {
    let stride = plan.samples.len().div_ceil(ESTOP_SAMPLES).max(1);
    let idx = evaluated(plan, stride);
    let path = trajectory(plan);
    load(plan).map_err(|e| e.to_string())?;
    let parts = planner::parallel::map_chunks(
        &idx,
        |part, _| {
            let mut c = load(plan).map_err(|e| e.to_string())?;
            Ok::<_, String>(part.iter().map(|&i| f(&mut c, path, i)).collect::<Vec<_>>())
        },
        &(),
    );
    let mut out = Vec::with_capacity(idx.len());
    for part in parts {
        out.extend(part?);
    }
    Ok((out, stride))
}

pub(crate) fn estop_curve(plan: &Plan, top: f64) -> Result<StopCurve, String> {
    let (caps, stride) = per_evaluated_sample(plan, |c, path, i| {
        (i, cap_at(c, plan, path, &plan.samples[i], top))
    })?;
    let mut out = StopCurve {
        cap: vec![f64::NAN; plan.samples.len()],
        stride,
        not_monotone: 0,
    };
    for (i, (cap, mono)) in caps {
        out.cap[i] = cap;
        out.not_monotone += usize::from(!mono);
    }
    Ok(out)
}

/// Where the ZMP is at the worst point of the stop from each evaluated sample at its own
/// speed (the e-stop counterpart of the ZMP trace): (t of the sample, x, y in S). Samples at
/// rest, with no room to brake or lifting off at the worst point give none.
pub fn estop_zmp_points(plan: &Plan) -> Result<Vec<(f64, f64, f64)>, String> {
    let (points, _) = per_evaluated_sample(plan, |c, path, i| {
        worst_stop_zmp(c, plan, path, &plan.samples[i])
    })?;
    Ok(points.into_iter().flatten().collect())
}

fn worst_stop_zmp(
    c: &mut Ctx,
    plan: &Plan,
    path: &[Sample],
    s: &Sample,
) -> Option<(f64, f64, f64)> {
    if s.sd <= 0.0 {
        return None;
    }
    let st = start(c, plan, path, s)?;
    let stop = Stop {
        from: st.from,
        end: st.end,
        s0: s.s,
        v2: s.sd * s.sd,
        d: st.d,
    };
    let z = stop_worst(c, path, &stop, s, &mut 0, None).zmp?;
    Some((s.t, z[0], z[1]))
}
