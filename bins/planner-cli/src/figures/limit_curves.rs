//! The phase plane's limit curves that need the robot's masses: for each sample the
//! maximum velocity curve of one constraint kind alone — the largest ṡ at which *some* s̈
//! keeps the ZMP inside the λ_DC critical lines, or every joint torque within its effort
//! limit — and the e-stop cap ([`super::estop`]). From the plan file alone: the
//! robot is loaded from the files the plan names, as verify does; the rows come from the zmp
//! crate (never from the planner's own rows).

use kinematics::{joint_vector, JointVector};
use planner::lp2::{x_range, Row2};
use planner::plan::{Plan, Sample};
use verify::{load, wrench_at, Ctx};
use zmp::{LinearRow, SupportCondition, ZmpRows};

use super::estop;

/// One constraint kind's limit curves, ṡ per sample (in plan order). +∞ where the limit is
/// not reached below [`DynamicCurves::sd_top`] (far above the picture); NaN where no ṡ at all
/// satisfies the kind's rows.
pub struct KindCurve {
    /// The maximum velocity curve of the kind alone: the largest ṡ at which some s̈
    /// satisfies every row of the kind at the sample.
    pub mvc: Vec<f64>,
    /// The largest ṡ the kind alone allows with the path's ends: reachable from rest at the
    /// leg's start and able to brake to rest at its end, along the plan's own s grid. At most
    /// `mvc`; it is where the kind binds the accelerations at the leg ends.
    pub reach: Vec<f64>,
}

/// The limit curves the robot's masses give, for the phase plane.
pub struct DynamicCurves {
    /// The ZMP rows' curves.
    pub zmp: KindCurve,
    /// The joint torque rows' curves.
    pub torque: KindCurve,
    /// The e-stop cap per sample; NaN where not evaluated (see `estop_stride`) or where even
    /// the sample's own speed fails.
    pub estop: Vec<f64>,
    /// The caps are searched for in ṡ ∈ [0, sd_top].
    pub sd_top: f64,
    /// The e-stop cap is evaluated at every `estop_stride`-th sample of each leg and at the
    /// leg's last `estop_stride` samples (bisection is dozens of stops per sample).
    pub estop_stride: usize,
    /// Evaluated samples whose feasible stop speeds were found not to be one interval
    /// (the bisection would then be wrong; 0 by the physics, checked).
    pub estop_not_monotone: usize,
    /// False when no joint has a finite effort limit (the torque curves are then all +∞).
    pub has_effort_limits: bool,
}

/// λ_DC rows "ZMP inside the critical polygon" need N > 0; the bound is the closure N ≥ 0
/// (the planner's own 50 N floor against lift-off is not a critical line).
const MIN_NORMAL_N: f64 = 0.0;

/// The ZMP rows and torque terms of sample `s` at λ % (leaves `c.ws` at the sample's pose).
pub fn sample_rows(c: &mut Ctx, s: &Sample, lambda: f64) -> ZmpRows {
    let (q, d1, d2) = (
        joint_vector(&s.q),
        joint_vector(&s.dq_ds),
        joint_vector(&s.d2q_ds2),
    );
    let w = wrench_at(s, nalgebra::Vector3::from(s.contact_point));
    let condition = SupportCondition {
        polygon: &c.polygon,
        line_percent: lambda,
        min_normal_n: MIN_NORMAL_N,
    };
    condition.rows(&c.robot, &mut c.ws, &q, &d1, &d2, &w)
}

/// a·u + b·x + c ≤ 0 as lp2's α·u + β·x ≤ r.
fn row2(r: &LinearRow) -> Row2 {
    Row2 {
        alpha: r.a,
        beta: r.b,
        r: -r.c,
    }
}

/// The torque rows |τ_k| ≤ effort_k of every joint with a finite effort limit.
pub(crate) fn torque_rows(rows: &ZmpRows, effort: &JointVector, dof: usize) -> Vec<Row2> {
    let mut out = Vec::with_capacity(2 * dof);
    for k in (0..dof).filter(|&k| effort[k].is_finite()) {
        for sign in [1.0, -1.0] {
            out.push(row2(&rows.torque.row(k, sign, effort[k])));
        }
    }
    out
}

/// The ZMP rows (critical lines and N ≥ 0) as lp2 rows.
pub fn zmp_rows2(rows: &ZmpRows) -> Vec<Row2> {
    rows.as_slice().iter().map(row2).collect()
}

/// The largest ṡ = √x with x ∈ [0, sd_top²] for which some s̈ satisfies every row: +∞ if
/// that is the top itself, NaN if no x is feasible.
pub(crate) fn cap_of(rows: &[Row2], sd_top: f64) -> f64 {
    let x_top = sd_top * sd_top;
    sd_of(x_range(rows, 0.0, x_top).map(|r| r.1), x_top)
}

/// Top of the search: twice the fastest ṡ of the plan or the tool-speed limit, above the
/// picture (which shows up to 1.6 times that).
pub(crate) fn sd_top(plan: &Plan) -> f64 {
    let sd_max = plan.samples.iter().map(|s| s.sd).fold(0.0, f64::max);
    2.0 * sd_max.max(plan.limits.tool_speed_m_s)
}

/// A largest feasible ṡ² as ṡ: +∞ at the top of the search, NaN if nothing is feasible.
fn sd_of(x: Option<f64>, x_top: f64) -> f64 {
    match x {
        Some(x) if x >= x_top => f64::INFINITY,
        Some(x) => x.max(0.0).sqrt(),
        None => f64::NAN,
    }
}

/// The ZMP rows and the torque rows at each point.
type KindRows = (Vec<Vec<Row2>>, Vec<Vec<Row2>>);

fn kind_rows(c: &mut Ctx, pts: &[Sample], lambda: f64, effort: &JointVector) -> KindRows {
    let dof = c.robot.dof();
    pts.iter()
        .map(|s| {
            let rows = sample_rows(c, s, lambda);
            (zmp_rows2(&rows), torque_rows(&rows, effort, dof))
        })
        .unzip()
}

/// Backward pass of one leg (TOPP-RA's controllable sets, of these rows alone): the ṡ²
/// interval at each point from which rest at the last point can be reached, with
/// ṡ²ᵢ₊₁ = ṡ²ᵢ + 2 s̈ᵢ Δsᵢ. None from where it is empty on.
fn controllable(rows: &[Vec<Row2>], s: &[f64], x_top: f64) -> Vec<Option<(f64, f64)>> {
    let n = rows.len();
    let mut k = vec![None; n];
    if n == 0 {
        return k;
    }
    k[n - 1] = Some((0.0, 0.0));
    for i in (0..n - 1).rev() {
        let Some((lo, hi)) = k[i + 1] else { break };
        let d2 = 2.0 * (s[i + 1] - s[i]);
        let mut r = rows[i].clone();
        // lo ≤ x + 2Δs·u ≤ hi.
        r.push(Row2 {
            alpha: d2,
            beta: 1.0,
            r: hi,
        });
        r.push(Row2 {
            alpha: -d2,
            beta: -1.0,
            r: -lo,
        });
        k[i] = x_range(&r, 0.0, x_top);
    }
    k
}

/// Forward pass of one leg (the reachable sets from rest at the first point). With
/// y = ṡ²ᵢ₊₁ the rows α·s̈ + β·ṡ²ᵢ ≤ r at point i read, as s̈ = (y − ṡ²ᵢ)/(2Δs),
/// (β − α/2Δs)·ṡ²ᵢ + (α/2Δs)·y ≤ r: lp2's u is ṡ²ᵢ (kept in its interval), its x is y.
fn reachable(rows: &[Vec<Row2>], s: &[f64], x_top: f64) -> Vec<Option<(f64, f64)>> {
    let n = rows.len();
    let mut r = vec![None; n];
    if n == 0 {
        return r;
    }
    r[0] = Some((0.0, 0.0));
    for i in 0..n - 1 {
        let Some((lo, hi)) = r[i] else { break };
        let d2 = 2.0 * (s[i + 1] - s[i]);
        if d2.is_nan() || d2 <= 0.0 {
            r[i + 1] = r[i];
            continue;
        }
        let mut m: Vec<Row2> = rows[i]
            .iter()
            .map(|w| Row2 {
                alpha: w.beta - w.alpha / d2,
                beta: w.alpha / d2,
                r: w.r,
            })
            .collect();
        m.push(Row2 {
            alpha: 1.0,
            beta: 0.0,
            r: hi,
        });
        m.push(Row2 {
            alpha: -1.0,
            beta: 0.0,
            r: -lo,
        });
        r[i + 1] = x_range(&m, 0.0, x_top);
    }
    r
}

/// Per point of one leg: the largest ṡ² both reachable and controllable (NaN where either
/// set is empty, which the plan's own feasible profile rules out but for rounding).
pub(crate) fn reach(rows: &[Vec<Row2>], s: &[f64], x_top: f64) -> Vec<f64> {
    let (k, r) = (controllable(rows, s, x_top), reachable(rows, s, x_top));
    k.iter()
        .zip(&r)
        .map(|(k, r)| match (k, r) {
            (Some(k), Some(r)) => k.1.min(r.1),
            _ => f64::NAN,
        })
        .collect()
}

/// Sample ranges `[start, end)` of each run of one leg in `pts`.
fn leg_spans(pts: &[Sample]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut a = 0;
    for i in 1..=pts.len() {
        if i == pts.len() || pts[i].leg != pts[a].leg {
            out.push((a, i));
            a = i;
        }
    }
    out
}

/// The reach curves of both kinds at the points of `pts`, as ṡ² per point.
fn reach_x(rows: &KindRows, pts: &[Sample], x_top: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut z, mut t) = (Vec::new(), Vec::new());
    for (a, b) in leg_spans(pts) {
        let s: Vec<f64> = pts[a..b].iter().map(|p| p.s).collect();
        z.extend(reach(&rows.0[a..b], &s, x_top));
        t.extend(reach(&rows.1[a..b], &s, x_top));
    }
    (z, t)
}

/// ṡ² given at the trajectory's points, at the plan's samples: the same where they are the
/// samples; a resampled plan's samples interpolate their knot segment linearly in s (as its
/// ṡ² does: s̈ is constant on a segment).
fn at_samples(plan: &Plan, traj: &[Sample], x: &[f64], x_top: f64) -> Vec<f64> {
    if std::ptr::eq(traj, plan.samples.as_slice()) {
        return x
            .iter()
            .map(|&x| sd_of((!x.is_nan()).then_some(x), x_top))
            .collect();
    }
    plan.samples
        .iter()
        .map(|p| {
            let Some((a, e)) = estop::leg_run(traj, p.leg) else {
                return f64::NAN;
            };
            let j = (a + traj[a..=e].partition_point(|k| k.s <= p.s).max(1) - 1).min(e);
            let k = (j + 1).min(e);
            let ds = traj[k].s - traj[j].s;
            let f = if ds > 0.0 {
                ((p.s - traj[j].s) / ds).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let v = x[j] + (x[k] - x[j]) * f;
            sd_of((!v.is_nan()).then_some(v), x_top)
        })
        .collect()
}

/// The effort limits the plan states (+∞ where it states none): the ones the plan was made
/// with, and the ones its joints figure shows.
fn plan_efforts(plan: &Plan) -> JointVector {
    let mut e = JointVector::from_element(f64::INFINITY);
    for (k, limit) in plan.robot.effort_limits.iter().enumerate().take(e.len()) {
        if let Some(v) = limit.filter(|v| *v > 0.0) {
            e[k] = v;
        }
    }
    e
}

/// The limit curves of `plan` (its robot loaded from the files it names).
pub fn dynamic_curves(plan: &Plan) -> Result<DynamicCurves, String> {
    let mut c = load(plan).map_err(|e| e.to_string())?;
    let lam = plan.limits.critical_percent;
    let top = sd_top(plan);
    let x_top = top * top;
    let effort = plan_efforts(plan);
    let rows = kind_rows(&mut c, &plan.samples, lam, &effort);
    let mvc = |r: &[Vec<Row2>]| r.iter().map(|r| cap_of(r, top)).collect::<Vec<_>>();
    let traj = estop::trajectory(plan);
    let (zx, tx) = if std::ptr::eq(traj, plan.samples.as_slice()) {
        reach_x(&rows, traj, x_top)
    } else {
        reach_x(&kind_rows(&mut c, traj, lam, &effort), traj, x_top)
    };
    let stop = estop::estop_curve(plan, top)?;
    Ok(DynamicCurves {
        zmp: KindCurve {
            mvc: mvc(&rows.0),
            reach: at_samples(plan, traj, &zx, x_top),
        },
        torque: KindCurve {
            mvc: mvc(&rows.1),
            reach: at_samples(plan, traj, &tx, x_top),
        },
        estop: stop.cap,
        sd_top: top,
        estop_stride: stop.stride,
        estop_not_monotone: stop.not_monotone,
        has_effort_limits: (0..c.robot.dof()).any(|k| effort[k].is_finite()),
    })
}
