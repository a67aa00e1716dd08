//! Every limit of the plan as rows over (s̈, ṡ²) at each path point (TOPP-RA style: the
//! solver never knows which physics made a row): ZMP critical lines and N > 0 from the zmp
//! crate, joint torques and accelerations, tool speed and joint speeds as caps on ṡ², the
//! optional tool acceleration limit, and the emergency-stop cap. Each is a
//! [`RowSource`]; [`LegConstraints`] lists them for the solver.

use kinematics::{tool_velocity, JointVector, KinState};
use zmp::rows::ZmpRows;
use zmp::{LinearRow, Margins, SupportCondition, SupportPolygon, Wrench};

use crate::joint_path::{JointPath, PathPoint};
use crate::model::Model;
use crate::path::Leg;
use crate::problem::Problem;
use crate::row_source::{RowBuf, RowSet, RowSource};

/// The optimal mode plans this far inside the critical lines (percentage points) so that
/// the ZMP between samples (where rows are not evaluated) stays inside them too.
pub const GUARD_BAND_PERCENT: f64 = 0.2;
/// Fraction of each joint's speed limit the plan uses at its samples, so that the joint
/// speeds between samples (which vary with the path's curvature) stay within the limit.
pub const JOINT_SPEED_USE: f64 = 0.999;
/// Extra margin (percentage points) the emergency stop keeps on top of the guard band: a stop
/// brakes hard over a few samples, and the margins along it vary fastest.
pub const STOP_EXTRA_PERCENT: f64 = 0.3;
/// Smallest vertical ground reaction accepted (N): well away from lift-off.
pub const MIN_NORMAL_FORCE_N: f64 = 50.0;
/// Fraction of each joint's effort (and acceleration) limit the plan uses at its samples,
/// so that the torques between samples (which curve with the path) stay within the limit:
/// the sub-region property test found a stretch of `stress.yaml` where the full limit at the
/// samples gave 330.00096 N·m between them against 330 (2.9e-6 over, verify allows 1e-6);
/// 1e-4 leaves thirty times that.
pub const TORQUE_USE: f64 = 0.9999;
/// Fraction used along an emergency stop: the planner evaluates a stop at the samples it
/// passes, verify at 9 interpolated points, and a hard stop near a singularity went 1.3e-6
/// above the limit between samples.
pub const STOP_TORQUE_USE: f64 = 0.999;
/// Most actuator rows at a point: two per joint for torques, two for accelerations.
pub const MAX_TORQUE_ROWS: usize = 4 * kinematics::MAX_DOF;

/// The actuators' limits the rows come from: effort and acceleration per joint (+inf where
/// none), locked joints without acceleration rows. Small and `Copy`: rows are made from it and
/// each point's affine terms when the solver needs them, not stored per point.
#[derive(Debug, Clone, Copy)]
pub struct ActuatorLimits {
    pub effort: JointVector,
    pub accel: JointVector,
    pub dof: usize,
}

impl ActuatorLimits {
    pub fn of(robot: &kinematics::Robot) -> Self {
        let mut accel = robot.accel_limit;
        for i in 0..robot.dof() {
            if robot.is_locked(i) {
                accel[i] = f64::INFINITY;
            }
        }
        ActuatorLimits {
            effort: robot.effort_limit,
            accel,
            dof: robot.dof(),
        }
    }

    /// These limits times `factor` (a replan's transition may relax the actuator rows by
    /// the same percentage as the critical lines).
    pub fn scaled(&self, factor: f64) -> Self {
        ActuatorLimits {
            effort: self.effort * factor,
            accel: self.accel * factor,
            dof: self.dof,
        }
    }

    /// The largest share (1 = at a limit) of any joint's effort or acceleration limit that
    /// torques `tau` and joint accelerations `qdd` use.
    pub fn use_of(&self, tau: &JointVector, qdd: &JointVector) -> f64 {
        (0..self.dof)
            .map(|k| (tau[k].abs() / self.effort[k]).max(qdd[k].abs() / self.accel[k]))
            .fold(0.0, f64::max)
    }
}

/// Constraints at one path point.
#[derive(Debug, Clone, Copy)]
pub struct PointRows {
    /// ZMP rows, with the joint torques' affine terms.
    pub zmp: ZmpRows,
    /// q′ and q″ of the joint path (joint accelerations are q′s̈ + q″ṡ²).
    pub dq: JointVector,
    pub ddq: JointVector,
    /// How much `max(s̈-coefficient scale, 1)·ṡ²` a stop may reach here before any actuator
    /// row could bind: min over joints of (use·limit − |value at rest|) / (|s̈ coef| + |ṡ² coef|).
    /// A stop whose bound stays below it skips the actuator rows (an exact shortcut).
    pub actuator_slack: f64,
    /// Cap on ṡ² from tool and joint speeds.
    pub speed_cap: f64,
    pub wrench: Wrench,
    /// Tool velocity per unit ṡ: J_v(q)·q′.
    pub tool_dir: nalgebra::Vector3<f64>,
}

impl PointRows {
    /// The actuator rows at this point: |τ_i| ≤ `use_fraction`·effort_i for every joint with
    /// a finite effort limit, and |q′_i s̈ + q″_i ṡ²| ≤ `use_fraction`·a_i for every joint with
    /// an acceleration limit (at most [`MAX_TORQUE_ROWS`]).
    pub fn actuator_rows(
        &self,
        lim: &ActuatorLimits,
        use_fraction: f64,
        mut row: impl FnMut(LinearRow),
    ) {
        let t = &self.zmp.torque;
        for i in 0..lim.dof {
            let (effort, accel) = (lim.effort[i], lim.accel[i]);
            for sign in [1.0, -1.0] {
                if effort.is_finite() {
                    row(t.row(i, sign, use_fraction * effort));
                }
                if accel.is_finite() {
                    row(LinearRow {
                        a: sign * self.dq[i],
                        b: sign * self.ddq[i],
                        c: -use_fraction * accel,
                    });
                }
            }
        }
    }
}

/// The ZMP critical lines at each point: one row per support polygon edge (zmp crate).
pub struct CriticalLines<'a>(pub &'a [PointRows]);

impl RowSource for CriticalLines<'_> {
    fn max_rows(&self) -> usize {
        zmp::polygon::MAX_EDGES
    }
    fn rows(&self, k: usize, out: &mut RowBuf) {
        out.extend_from_slice(self.0[k].zmp.edge_rows());
    }
}

/// N ≥ [`MIN_NORMAL_FORCE_N`]: the wheels stay loaded (zmp crate).
pub struct NormalForce<'a>(pub &'a [PointRows]);

impl RowSource for NormalForce<'_> {
    fn max_rows(&self) -> usize {
        1
    }
    fn rows(&self, k: usize, out: &mut RowBuf) {
        out.extend_from_slice(self.0[k].zmp.normal_row());
    }
}

/// Joint torques and accelerations within [`TORQUE_USE`] of their limits: many rows that
/// rarely bind, so lazy (their slack is [`PointRows::actuator_slack`], taken at the stop's
/// 99.9 % of each limit, so it holds at the plan's 99.99 % with room to spare for rounding).
pub struct Actuators<'a> {
    pub rows: &'a [PointRows],
    pub limits: &'a ActuatorLimits,
}

impl RowSource for Actuators<'_> {
    fn max_rows(&self) -> usize {
        MAX_TORQUE_ROWS
    }
    fn rows(&self, k: usize, out: &mut RowBuf) {
        self.rows[k].actuator_rows(self.limits, TORQUE_USE, |row| out.push(row));
    }
    fn slack(&self, k: usize) -> Option<f64> {
        Some(self.rows[k].actuator_slack)
    }
}

/// |s̈| ≤ the tool acceleration limit (s is the tool's arc length), where there is one.
pub struct ToolAccel(pub Option<f64>);

impl RowSource for ToolAccel {
    fn max_rows(&self) -> usize {
        0
    }
    fn rows(&self, _k: usize, _out: &mut RowBuf) {}
    fn u_bounds(&self, _k: usize) -> (f64, f64) {
        self.0
            .map_or((f64::NEG_INFINITY, f64::INFINITY), |a| (-a, a))
    }
}

/// Caps on ṡ² per point: the tool and joint speeds and the emergency stop from the point
/// ([`estop_cap`] folds the speed cap into the stop's).
pub struct SpeedAndStopCaps<'a>(pub &'a [f64]);

impl RowSource for SpeedAndStopCaps<'_> {
    fn max_rows(&self) -> usize {
        0
    }
    fn rows(&self, _k: usize, _out: &mut RowBuf) {}
    fn x_cap(&self, k: usize) -> f64 {
        self.0[k]
    }
}

/// The constraint sources of one leg's time scaling, in the order the solver sees their rows:
/// the ZMP lines, N > 0 and the actuators under each wrench the leg must hold for (one, or
/// a band's corners), then the tool acceleration and the ṡ² caps.
pub struct LegConstraints<'a> {
    wrenches: Vec<(CriticalLines<'a>, NormalForce<'a>, Actuators<'a>)>,
    accel: ToolAccel,
    caps: SpeedAndStopCaps<'a>,
}

impl<'a> LegConstraints<'a> {
    /// The leg's point rows `rows`, ṡ² caps `caps` (one per point), tool acceleration limit
    /// `a_max` and actuator limits `lim`.
    pub fn new(
        rows: &'a [PointRows],
        caps: &'a [f64],
        a_max: Option<f64>,
        lim: &'a ActuatorLimits,
    ) -> Self {
        Self::band(&[rows], caps, a_max, lim)
    }

    /// [`LegConstraints::new`] with the point rows of several wrenches (a band's corners, each
    /// of the leg's length), every one kept.
    pub fn band(
        corners: &[&'a [PointRows]],
        caps: &'a [f64],
        a_max: Option<f64>,
        lim: &'a ActuatorLimits,
    ) -> Self {
        LegConstraints {
            wrenches: corners
                .iter()
                .map(|&rows| {
                    (
                        CriticalLines(rows),
                        NormalForce(rows),
                        Actuators { rows, limits: lim },
                    )
                })
                .collect(),
            accel: ToolAccel(a_max),
            caps: SpeedAndStopCaps(caps),
        }
    }

    /// The sources as the solver takes them.
    pub fn set(&self) -> Result<RowSet<'_>, zmp::RowCapacity> {
        let mut sources: Vec<&dyn RowSource> = Vec::with_capacity(3 * self.wrenches.len() + 2);
        for (lines, normal, actuators) in &self.wrenches {
            sources.extend([lines as &dyn RowSource, normal, actuators]);
        }
        sources.extend([&self.accel as &dyn RowSource, &self.caps]);
        RowSet::new(sources, self.caps.0.len())
    }
}

/// See [`PointRows::actuator_slack`]: for |v₀ + a·s̈ + b·ṡ²| ≤ L with |s̈| ≤ g·ṡ²
/// (g ≥ 1 the stop's deceleration per unit ṡ²), no row binds while g·ṡ² ≤ (L − |v₀|)/(|a| + |b|).
pub fn actuator_slack(
    lim: &ActuatorLimits,
    t: &zmp::TorqueTerms,
    dq: &JointVector,
    ddq: &JointVector,
) -> f64 {
    let mut slack = f64::INFINITY;
    let mut term = |limit: f64, v0: f64, a: f64, b: f64| {
        if limit.is_finite() {
            let room = (limit - v0.abs()) / (a.abs() + b.abs());
            // A NaN or negative room leaves no slack (the rows are then evaluated).
            slack = if room >= 0.0 {
                slack.min(room)
            } else {
                f64::NEG_INFINITY
            };
        }
    };
    for k in 0..lim.dof {
        term(
            STOP_TORQUE_USE * lim.effort[k],
            t.constant[k],
            t.sdd[k],
            t.sd2[k],
        );
        term(STOP_TORQUE_USE * lim.accel[k], 0.0, dq[k], ddq[k]);
    }
    slack
}

/// The rows of a whole joint path, kept per leg as the legs were built (in parallel): joining
/// them into one buffer cost a tenth of the demo wall's plan (a 9 MB copy into fresh pages).
/// Indexing by the path's point index finds the leg; hot loops take [`PathRows::leg`].
#[derive(Debug, Clone, Default)]
pub struct PathRows {
    legs: Vec<Vec<PointRows>>,
    /// Path index of each leg's first point.
    starts: Vec<usize>,
    len: usize,
}

impl PathRows {
    /// Rows of consecutive legs, in path order.
    pub fn from_legs(legs: Vec<Vec<PointRows>>) -> Self {
        let mut starts = Vec::with_capacity(legs.len());
        let mut len = 0;
        for leg in &legs {
            starts.push(len);
            len += leg.len();
        }
        PathRows { legs, starts, len }
    }

    /// Rows of the whole path in path order, split into legs at `leg_ranges`.
    pub fn split(all: Vec<PointRows>, leg_ranges: &[std::ops::Range<usize>]) -> Self {
        Self::from_legs(leg_ranges.iter().map(|r| all[r.clone()].to_vec()).collect())
    }

    /// The rows of leg `l`, indexed from its first point.
    pub fn leg(&self, l: usize) -> &[PointRows] {
        &self.legs[l]
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Every point's rows in path order.
    pub fn iter(&self) -> impl Iterator<Item = &PointRows> {
        self.legs.iter().flatten()
    }
}

impl std::ops::Index<usize> for PathRows {
    type Output = PointRows;

    fn index(&self, i: usize) -> &PointRows {
        let leg = self.starts.partition_point(|&s| s <= i) - 1;
        &self.legs[leg][i - self.starts[leg]]
    }
}

/// Wrench at a point of `leg`.
pub fn leg_wrench(problem: &Problem, leg: &Leg, tool: &nalgebra::Vector3<f64>) -> Wrench {
    wrench_under(&problem.site.surface, &problem.process, leg, tool)
}

/// Wrench at a point of `leg` under process `process` (a band's corner, or the scenario's).
pub fn wrench_under(
    surface: &zmp::Surface,
    process: &zmp::ProcessParams,
    leg: &Leg,
    tool: &nalgebra::Vector3<f64>,
) -> Wrench {
    if leg.contact() {
        Wrench::grinding(surface, process, &(leg.end - leg.start), *tool)
    } else {
        Wrench::zero(*tool)
    }
}

/// Rows at every point of the joint path, for critical line `lambda` (%).
pub fn build(
    model: &Model,
    problem: &Problem,
    path: &JointPath,
    legs: &[Leg],
    lambda: f64,
) -> PathRows {
    let chunks = crate::parallel::map_chunks(
        &path.points,
        |chunk, ws| build_chunk(model, problem, ws, chunk, legs, lambda),
        &model.robot,
    );
    PathRows::split(chunks.into_iter().flatten().collect(), &path.leg_ranges)
}

fn build_chunk(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    points: &[PathPoint],
    legs: &[Leg],
    lambda: f64,
) -> Vec<PointRows> {
    points
        .iter()
        .map(|p| point_rows(model, problem, ws, p, legs, lambda))
        .collect()
}

/// Rows at one path point; leaves `ws` at the point's forward kinematics (poses of `p.q`).
pub fn point_rows(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    p: &PathPoint,
    legs: &[Leg],
    lambda: f64,
) -> PointRows {
    let wrench = leg_wrench(problem, &legs[p.leg], &p.tool);
    RowContext::of(model, problem, lambda).point_rows(ws, p, wrench)
}

/// What the rows at a point are made of besides the point and its wrench: a scenario's, or
/// a plan's when it is replanned.
#[derive(Clone, Copy)]
pub struct RowContext<'a> {
    pub robot: &'a kinematics::Robot,
    pub polygon: &'a SupportPolygon,
    pub actuators: &'a ActuatorLimits,
    pub tool_speed_m_s: f64,
    /// Critical line the rows keep (%, guard band included).
    pub lambda: f64,
}

impl<'a> RowContext<'a> {
    pub fn of(model: &'a Model, problem: &'a Problem, lambda: f64) -> Self {
        RowContext {
            robot: &model.robot,
            polygon: &model.polygon,
            actuators: &model.actuators,
            tool_speed_m_s: problem.limits.tool_speed_m_s,
            lambda,
        }
    }

    /// Rows at `p` under `wrench`; leaves `ws` at the point's forward kinematics.
    pub fn point_rows(&self, ws: &mut KinState, p: &PathPoint, wrench: Wrench) -> PointRows {
        let robot = self.robot;
        let condition = SupportCondition {
            polygon: self.polygon,
            line_percent: self.lambda,
            min_normal_n: MIN_NORMAL_FORCE_N,
        };
        let zmp = condition.rows(robot, ws, &p.q, &p.dq, &p.ddq, &wrench);
        let tool_dir = tool_velocity(robot, ws, &p.dq);
        PointRows {
            dq: p.dq,
            ddq: p.ddq,
            actuator_slack: actuator_slack(self.actuators, &zmp.torque, &p.dq, &p.ddq),
            zmp,
            speed_cap: speed_cap(robot, self.tool_speed_m_s, &tool_dir, &p.dq),
            wrench,
            tool_dir,
        }
    }
}

/// Cap on ṡ² from the tool speed limit and the joints' speed limits at a point whose tool
/// moves `tool_dir` per unit ṡ and whose joints `dq`.
pub fn speed_cap(
    robot: &kinematics::Robot,
    tool_speed_m_s: f64,
    tool_dir: &nalgebra::Vector3<f64>,
    dq: &JointVector,
) -> f64 {
    // s is the tool's arc length, so its speed is ṡ·|J_v q′| with |J_v q′| = 1 up to the
    // O(Δs²) error of the differenced q′; the cap uses the actual value.
    let mut cap = (tool_speed_m_s / tool_dir.norm().max(1e-9)).powi(2);
    for k in 0..robot.dof() {
        let d = dq[k].abs();
        if d > 1e-12 && !robot.is_locked(k) {
            cap = cap.min((JOINT_SPEED_USE * robot.velocity_limit[k] / d).powi(2));
        }
    }
    cap
}

/// Path-parameter distance over which a stop from a point brakes: d_stop of tool travel
/// (`tool_gain` = tool metres per unit of s, 1 on Cartesian legs), or what is left of the
/// leg if that is shorter (the stop follows the path and the path ends there).
pub fn stop_distance(d_stop_m: f64, tool_gain: f64, s_i: f64, s_leg_end: f64) -> f64 {
    (d_stop_m / tool_gain.max(1e-9)).min(s_leg_end - s_i)
}

/// Points along a stop from point `i` of one leg's `points` over distance `d` where it is
/// evaluated: every sample it passes, and the sample at or after its end (with the end's
/// speed, ṡ = 0), as (distance from the start at which the state is evaluated, index in the
/// leg).
fn stop_points(points: &[PathPoint], i: usize, d: f64, mut visit: impl FnMut(f64, usize) -> bool) {
    let s_i = points[i].s;
    for (j, p) in points.iter().enumerate().skip(i) {
        let x = (p.s - s_i).min(d);
        if !visit(x, j) || x >= d {
            return;
        }
    }
}

/// Cap on ṡ² at point `i` (at most `cap`: the point's speed cap, or a replan's lifted one
/// where a faster state is still braking towards it) so that a category-1 stop (constant
/// deceleration over the stop distance d, along the path) keeps every row satisfied,
/// [`STOP_EXTRA_PERCENT`] inside the planned line: ṡ²(x) = v²(1 − x/d), s̈ = −v²/(2d), both
/// linear in v². `rows` and `points` are one leg's, `i` indexes them.
// The negated comparisons are deliberate: a NaN row must cap the speed, not vanish.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub fn estop_cap(
    polygon: &SupportPolygon,
    lim: &ActuatorLimits,
    rows: &[PointRows],
    points: &[PathPoint],
    i: usize,
    d: f64,
    cap: f64,
) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let half_inv_d = 0.5 / d;
    // Starting from the point's speed cap (the caller takes the minimum anyway) lets the
    // actuator shortcut below apply from the first stop point on.
    let mut cap = cap;
    stop_points(points, i, d, |x, j| {
        let f = 1.0 - x / d;
        let z = &rows[j].zmp;
        // The plan's lines moved in by the stop's extra margin, and N ≥ N_min as it is.
        let zmp_rows = z
            .edge_rows_inset(polygon, STOP_EXTRA_PERCENT)
            .chain(z.normal_row().iter().copied());
        // Row coef·v² + c ≤ 0: cap ← min(cap, −c/coef), dividing only when the cap shrinks;
        // written so that a NaN row gives cap 0 (NaN.max(0) = 0), never no cap. False when
        // the row fails even at rest (cap 0, nothing more to look at).
        let row = |cap: &mut f64, coef: f64, c: f64| {
            if coef > 0.0 {
                if !(-c >= *cap * coef) {
                    *cap = (-c / coef).max(0.0);
                }
            } else if !(c <= 0.0) {
                *cap = 0.0;
                return false;
            }
            true
        };
        for zmp::LinearRow { a, b, c } in zmp_rows {
            if !row(&mut cap, -a * half_inv_d + b * f, c) {
                return false;
            }
        }
        // A category-1 stop brakes under power: the drives' torques (and accelerations) stay
        // within their limits, |value₀ + coef·v²| ≤ limit as two rows per joint.
        let p = &rows[j];
        if cap.is_finite() && cap * half_inv_d.max(1.0) <= p.actuator_slack {
            // Every |s̈| ≤ ṡ²/(2d) and ṡ² ≤ cap along the stop keeps each actuator row slack.
            return true;
        }
        let t = &z.torque;
        for k in 0..lim.dof {
            let effort = STOP_TORQUE_USE * lim.effort[k];
            if effort.is_finite() {
                let coef = -t.sdd[k] * half_inv_d + t.sd2[k] * f;
                if !row(&mut cap, coef, t.constant[k] - effort)
                    || !row(&mut cap, -coef, -t.constant[k] - effort)
                {
                    return false;
                }
            }
            let accel = STOP_TORQUE_USE * lim.accel[k];
            if accel.is_finite() {
                let coef = -p.dq[k] * half_inv_d + p.ddq[k] * f;
                if !row(&mut cap, coef, -accel) || !row(&mut cap, -coef, -accel) {
                    return false;
                }
            }
        }
        true
    });
    cap
}

/// The largest share of an actuator limit ([`ActuatorLimits::use_of`]) the stop from point
/// `i` at speed² `v2` needs (at the points of [`estop_cap`]); at rest, standing still.
pub fn estop_actuator_use(
    lim: &ActuatorLimits,
    rows: &[PointRows],
    points: &[PathPoint],
    i: usize,
    d: f64,
    v2: f64,
) -> f64 {
    let use_at = |j: usize, sdd: f64, x: f64| {
        let (r, t) = (&rows[j], &rows[j].zmp.torque);
        let tau = t.constant + t.sdd * sdd + t.sd2 * x;
        lim.use_of(&tau, &(r.dq * sdd + r.ddq * x))
    };
    if d <= 0.0 || v2 == 0.0 {
        return use_at(i, 0.0, 0.0);
    }
    let decel = -v2 / (2.0 * d);
    let mut worst = 0.0f64;
    stop_points(points, i, d, |x, j| {
        worst = worst.max(use_at(j, decel, v2 * (1.0 - x / d)));
        true
    });
    worst
}

/// Worst margins reached by the stop from point `i` at speed² `v2` (at the points of
/// [`estop_cap`]); at rest, the margins standing still.
pub fn estop_margins(
    polygon: &SupportPolygon,
    rows: &[PointRows],
    points: &[PathPoint],
    i: usize,
    d: f64,
    v2: f64,
) -> Margins {
    let margins = |t: zmp::ZmpTerms| t.zmp().map_or(Margins::LIFT_OFF, |z| polygon.margins(&z));
    if d <= 0.0 || v2 == 0.0 {
        return margins(rows[i].zmp.terms_at(0.0, 0.0));
    }
    let mut worst = Margins {
        s_long: f64::INFINITY,
        s_lat: f64::INFINITY,
    };
    let decel = -v2 / (2.0 * d);
    stop_points(points, i, d, |x, j| {
        worst = worst.worst(&margins(rows[j].zmp.terms_at(decel, v2 * (1.0 - x / d))));
        true
    });
    worst
}
