//! The rows at each path point (TOPP-RA style: the solver never knows which physics made a
//! row): the ZMP critical lines and N > 0 from the zmp crate, joint torques and
//! accelerations, and the tool and joint speeds as a cap on ṡ², built once per tracked path.

use kinematics::{tool_velocity, JointVector, KinState};
use zmp::rows::ZmpRows;
use zmp::{LinearRow, SupportCondition, SupportPolygon, Wrench};

use crate::joint_path::{JointPath, PathPoint};
use crate::model::{ActuatorLimits, Model};
use crate::path::Leg;
use crate::problem::Problem;

/// The optimal mode plans this far inside the critical lines (percentage points) so that
/// the ZMP between samples (where rows are not evaluated) stays inside them too.
pub const GUARD_BAND_PERCENT: f64 = 0.2;
/// Fraction of each joint's speed limit the plan uses at its samples, so that the joint
/// speeds between samples (which vary with the path's curvature) stay within the limit.
const JOINT_SPEED_USE: f64 = 0.999;
/// Smallest vertical ground reaction accepted (N): well away from lift-off.
pub(crate) const MIN_NORMAL_FORCE_N: f64 = 50.0;
/// Fraction of each joint's effort (and acceleration) limit the plan uses at its samples,
/// so that the torques between samples (which curve with the path) stay within the limit:
/// the sub-region property test found a stretch of `stress.yaml` where the full limit at the
/// samples gave 330.00096 N·m between them against 330 (2.9e-6 over, verify allows 1e-6);
/// 1e-4 leaves thirty times that.
pub(crate) const TORQUE_USE: f64 = 0.9999;
/// Fraction used along an emergency stop: the planner evaluates a stop at the samples it
/// passes, verify at 9 interpolated points, and a hard stop near a singularity went 1.3e-6
/// above the limit between samples.
pub(crate) const STOP_TORQUE_USE: f64 = 0.999;
/// Fraction of each actuator limit used, in the plan and in its stops, on a grind leg's
/// blends and within one segment of them, where the path curves and its third derivative
/// jumps, so the motion interpolated between samples swings more: the samples' 99.99 % gave
/// 330.15 N·m between them against 330 on `stress.yaml` (next to a junction) and 330.20 in
/// a random scenario's tight turn (inside a blend).
pub(crate) const BLEND_TORQUE_USE: f64 = 0.998;
/// Extra guard on the critical lines at those points (percentage points).
pub(crate) const BLEND_GUARD_PERCENT: f64 = 0.3;

/// Constraints at one path point.
#[derive(Debug, Clone, Copy)]
pub struct PointRows {
    /// ZMP rows, with the joint torques' affine terms.
    pub zmp: ZmpRows,
    /// q′ and q″ of the joint path (joint accelerations are q′s̈ + q″ṡ²).
    pub(crate) dq: JointVector,
    pub(crate) ddq: JointVector,
    /// How much `max(s̈-coefficient scale, 1)·ṡ²` a stop may reach here before any actuator
    /// row could bind: min over joints of (use·limit − |value at rest|) / (|s̈ coef| + |ṡ² coef|).
    /// A stop whose bound stays below it skips the actuator rows (an exact shortcut).
    pub actuator_slack: f64,
    /// Cap on ṡ² from tool and joint speeds.
    pub speed_cap: f64,
    pub(crate) wrench: Wrench,
    /// Tool velocity per unit ṡ: J_v(q)·q′.
    pub tool_dir: nalgebra::Vector3<f64>,
    /// On a blend or within one segment of one.
    pub(crate) near_blend: bool,
}

impl PointRows {
    /// The fraction of the actuator limits the plan uses here.
    pub(crate) fn torque_use(&self) -> f64 {
        if self.near_blend {
            BLEND_TORQUE_USE
        } else {
            TORQUE_USE
        }
    }

    /// The fraction its emergency stops use here.
    pub(crate) fn stop_torque_use(&self) -> f64 {
        stop_torque_use(self.near_blend)
    }

    /// The actuator rows at this point: |τ_i| ≤ `use_fraction`·effort_i for every joint with
    /// a finite effort limit, and |q′_i s̈ + q″_i ṡ²| ≤ `use_fraction`·a_i for every joint with
    /// an acceleration limit (at most [`crate::row_source::MAX_TORQUE_ROWS`]).
    pub(crate) fn actuator_rows(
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

/// The fraction of the actuator limits a stop uses at a point (`near_blend`: see
/// [`PathPoint::near_blend`]).
pub(crate) fn stop_torque_use(near_blend: bool) -> f64 {
    if near_blend {
        BLEND_TORQUE_USE
    } else {
        STOP_TORQUE_USE
    }
}

/// See [`PointRows::actuator_slack`]: for |v₀ + a·s̈ + b·ṡ²| ≤ L with |s̈| ≤ g·ṡ²
/// (g ≥ 1 the stop's deceleration per unit ṡ²), no row binds while g·ṡ² ≤ (L − |v₀|)/(|a| + |b|).
/// L is the stop's share `use_fraction` of each limit (the plan's is larger).
pub(crate) fn actuator_slack(
    lim: &ActuatorLimits,
    t: &zmp::TorqueTerms,
    (dq, ddq): (&JointVector, &JointVector),
    use_fraction: f64,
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
            use_fraction * lim.effort[k],
            t.constant[k],
            t.sdd[k],
            t.sd2[k],
        );
        term(use_fraction * lim.accel[k], 0.0, dq[k], ddq[k]);
    }
    slack
}

/// The rows of a whole joint path, kept per leg as the legs were built (in parallel): joining
/// them into one buffer cost a tenth of the demo wall's plan (a 9 MB copy into fresh pages).
/// Indexing by the path's point index finds the leg; hot loops take [`PathRows::leg`].
#[derive(Debug, Clone, Default)]
pub struct PathRows {
    /// Shared: a retry reuses the legs an earlier attempt built (see `pipeline::TrackCache`).
    legs: Vec<std::sync::Arc<[PointRows]>>,
    /// Path index of each leg's first point.
    starts: Vec<usize>,
    len: usize,
}

impl PathRows {
    /// Rows of consecutive legs, in path order.
    pub(crate) fn from_legs(legs: Vec<Vec<PointRows>>) -> Self {
        Self::from_shared(legs.into_iter().map(Into::into).collect())
    }

    /// Rows of consecutive legs, in path order, shared with whoever else holds them.
    pub(crate) fn from_shared(legs: Vec<std::sync::Arc<[PointRows]>>) -> Self {
        let mut starts = Vec::with_capacity(legs.len());
        let mut len = 0;
        for leg in &legs {
            starts.push(len);
            len += leg.len();
        }
        PathRows { legs, starts, len }
    }

    /// Rows of the whole path in path order, split into legs at `leg_ranges`.
    fn split(all: Vec<PointRows>, leg_ranges: &[std::ops::Range<usize>]) -> Self {
        Self::from_legs(leg_ranges.iter().map(|r| all[r.clone()].to_vec()).collect())
    }

    /// The rows of leg `l`, indexed from its first point.
    pub fn leg(&self, l: usize) -> &[PointRows] {
        &self.legs[l]
    }

    /// Points of the whole path.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when the path has no point.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Every point's rows in path order.
    pub fn iter(&self) -> impl Iterator<Item = &PointRows> {
        self.legs.iter().flat_map(|leg| leg.iter())
    }
}

impl std::ops::Index<usize> for PathRows {
    type Output = PointRows;

    fn index(&self, i: usize) -> &PointRows {
        let leg = self.starts.partition_point(|&s| s <= i) - 1;
        &self.legs[leg][i - self.starts[leg]]
    }
}

/// Wrench at point `p` of `leg`.
fn leg_wrench(problem: &Problem, leg: &Leg, p: &PathPoint) -> Wrench {
    wrench_under(&problem.site.surface, &problem.process, leg, p)
}

/// Wrench at a point of `leg` under process `process` (a band's corner, or the scenario's).
pub(crate) fn wrench_under(
    surface: &zmp::Surface,
    process: &zmp::ProcessParams,
    leg: &Leg,
    p: &PathPoint,
) -> Wrench {
    if leg.contact() {
        // Friction opposes the motion along the path at the point (a grind leg turns).
        Wrench::grinding(surface, process, &p.dir, p.tool)
    } else {
        Wrench::zero(p.tool)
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
        &KinState::new(&model.robot),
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
fn point_rows(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    p: &PathPoint,
    legs: &[Leg],
    lambda: f64,
) -> PointRows {
    let wrench = leg_wrench(problem, &legs[p.leg], p);
    RowContext::of(model, problem, lambda).point_rows(ws, p, wrench)
}

/// What the rows at a point are made of besides the point and its wrench: a scenario's, or
/// a plan's when it is replanned.
#[derive(Clone, Copy)]
pub(crate) struct RowContext<'a> {
    pub(crate) robot: &'a kinematics::Robot,
    pub(crate) polygon: &'a SupportPolygon,
    pub(crate) actuators: &'a ActuatorLimits,
    pub(crate) tool_speed_m_s: f64,
    /// Critical line the rows keep (%, guard band included).
    pub(crate) lambda: f64,
}

impl<'a> RowContext<'a> {
    pub(crate) fn of(model: &'a Model, problem: &'a Problem, lambda: f64) -> Self {
        RowContext {
            robot: &model.robot,
            polygon: &model.polygon,
            actuators: &model.actuators,
            tool_speed_m_s: problem.limits.tool_speed_m_s,
            lambda,
        }
    }

    /// Rows at `p` under `wrench`; leaves `ws` at the point's forward kinematics.
    pub(crate) fn point_rows(&self, ws: &mut KinState, p: &PathPoint, wrench: Wrench) -> PointRows {
        let robot = self.robot;
        let guard = if p.near_blend {
            BLEND_GUARD_PERCENT
        } else {
            0.0
        };
        let condition = SupportCondition {
            polygon: self.polygon,
            line_percent: (self.lambda + guard).min(99.9),
            min_normal_n: MIN_NORMAL_FORCE_N,
        };
        let zmp = condition.rows(robot, ws, &p.q, &p.dq, &p.ddq, &wrench);
        let tool_dir = tool_velocity(robot, ws, &p.dq);
        PointRows {
            dq: p.dq,
            ddq: p.ddq,
            actuator_slack: actuator_slack(
                self.actuators,
                &zmp.torque,
                (&p.dq, &p.ddq),
                stop_torque_use(p.near_blend),
            ),
            zmp,
            speed_cap: speed_cap(robot, self.tool_speed_m_s, &tool_dir, &p.dq),
            wrench,
            tool_dir,
            near_blend: p.near_blend,
        }
    }
}

/// Cap on ṡ² from the tool speed limit and the joints' speed limits at a point whose tool
/// moves `tool_dir` per unit ṡ and whose joints `dq`.
pub(crate) fn speed_cap(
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
