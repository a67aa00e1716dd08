//! Joint path q(s) along the legs, with q′(s) and q″(s) from differences of the samples.
//!
//! The redundancy is resolved the same way all along by the differential IK law
//! q′ = J⁺·[t; 0; 0] + (I − J⁺J)·k·(q_ref − q) (t: the leg's unit direction, the disc axis
//! fixed), integrated per sample and corrected onto the task by minimum-norm Newton steps
//! to 1e-11. The stored q′ and q″ are five-point differences of the samples themselves
//! (fourth order in q′, see `differentiate`), so they are the derivatives of the curve the
//! samples lie on (not of the integration law, which differs from it by the integration
//! error): interpolating q, q′, q″ between samples then reproduces that curve. The Newton
//! tolerance keeps the difference noise near 1e-4 rad/m² at Δs = 0.5 mm. A leg whose samples
//! do not resolve its curve (near singular poses) is tracked again with shorter segments.

use std::sync::atomic::{AtomicBool, Ordering};

use kinematics::{forward_kinematics, JointVector, KinState, Robot, TaskInverse, TaskVector};
use nalgebra::Vector3;

use crate::model::Model;
use crate::path::Leg;
use crate::problem::Problem;
use plan_format::Exclusion;

/// Null-space pull towards the seed posture, per metre of path.
const POSTURE_GAIN_PER_M: f64 = 0.3;
/// Largest joint step between samples of a joint-space transfer (rad).
const JOINT_STEP_RAD: f64 = 0.001;

/// One point of the joint path: where along the path, the joint positions and their
/// derivatives in s, and the tool's position.
#[derive(Debug, Clone, Copy)]
pub struct PathPoint {
    /// Arc length from the start of the whole path (m).
    pub(crate) s: f64,
    pub(crate) leg: usize,
    /// The joint positions (rad, or m for a prismatic joint).
    pub q: JointVector,
    /// dq/ds and d²q/ds².
    pub(crate) dq: JointVector,
    pub(crate) ddq: JointVector,
    pub(crate) tool: Vector3<f64>,
    /// The direction the tool moves in along the leg here (not unit on straight legs:
    /// their `end − start`; zero where the tool does not move along the surface).
    pub(crate) dir: Vector3<f64>,
    /// Whether the point is on a blend of a grind leg or within one segment of one: the
    /// motion interpolated between samples follows the curve less closely there (its third
    /// derivative jumps where the blend meets a line), so its rows keep a margin
    /// ([`crate::point_rows::BLEND_TORQUE_USE`]).
    pub(crate) near_blend: bool,
}

/// Whether a point at `x` along a leg sampled `ds` apart lies on one of the `blends`
/// ((start, end), same origin as `x`) or within one segment of one.
pub(crate) fn near_blend(x: f64, ds: f64, blends: impl IntoIterator<Item = (f64, f64)>) -> bool {
    let d = ds * (1.0 + 1e-9);
    blends.into_iter().any(|(a, b)| x > a - d && x < b + d)
}

/// The coverage path in joint space: q(s) sampled along every leg.
#[derive(Default)]
pub struct JointPath {
    /// Every leg's points in path order.
    pub points: Vec<PathPoint>,
    /// For each leg, the index range of its points (both ends included; consecutive legs
    /// share no point: the junction appears as the end of one and the start of the next).
    pub(crate) leg_ranges: Vec<std::ops::Range<usize>>,
    /// Segment length of each leg (the leg length divided into equal parts, eq. A.1).
    pub leg_ds: Vec<f64>,
}

/// Why the coverage path could not be tracked in joint space. Every variant says where:
/// `at_m` is the arc length along the whole path (m), `tool` the tool's position there (m,
/// world frame).
#[derive(Debug, Clone, thiserror::Error)]
pub enum JointPathError {
    /// A joint would leave its range.
    #[error("the joint path leaves the range of joint '{joint}' at {at_m:.3} m along the path (tool at {tool:?})")]
    JointLimit {
        /// The joint's name.
        joint: String,
        /// Where along the path (m).
        at_m: f64,
        /// The tool's position (m).
        tool: [f64; 3],
    },
    /// The arm would collide with itself or a plane.
    #[error("the arm would collide at {at_m:.3} m along the path (tool at {tool:?}): {what}")]
    Collision {
        /// Where along the path (m).
        at_m: f64,
        /// The tool's position (m).
        tool: [f64; 3],
        /// What collides with what.
        what: String,
    },
    /// The inverse kinematics lost the path (a singularity, or out of reach).
    #[error("the arm cannot follow the path at {at_m:.3} m (tool at {tool:?}): near a singularity or out of reach")]
    Lost {
        /// Where along the path (m).
        at_m: f64,
        /// The tool's position (m).
        tool: [f64; 3],
    },
    /// The leg's joint path curves faster than the finest segments can sample.
    #[error("the joint path of the leg starting at {at_m:.3} m (tool at {tool:?}) curves too fast to be sampled even at {ds:.2e} m segments; shrink the region or move the base")]
    Unresolved {
        /// Where the leg starts along the path (m).
        at_m: f64,
        /// The tool's position there (m).
        tool: [f64; 3],
        /// The finest segment length tried (m).
        ds: f64,
    },
    /// The arm would come closer to a plane than the clearance allows.
    #[error("the arm would come too close to a surface at {at_m:.3} m along the path (tool at {tool:?}): {what}")]
    Clearance {
        /// Where along the path (m).
        at_m: f64,
        /// The tool's position (m).
        tool: [f64; 3],
        /// Which part and which plane, and how close.
        what: String,
    },
    /// The joints would have to move too fast per metre of tool motion.
    #[error("the joint path comes too close to a singularity at {at_m:.3} m (tool at {tool:?}): {rate:.1} rad per metre of tool motion; shrink the region or move the base")]
    NearSingular {
        /// Where along the path (m).
        at_m: f64,
        /// The tool's position (m).
        tool: [f64; 3],
        /// The joint rate (rad per metre of tool motion).
        rate: f64,
    },
    /// The caller's cancel flag was set.
    #[error("planning was cancelled")]
    Cancelled,
}

impl JointPathError {
    /// The collision `hit` at point `p`.
    pub(crate) fn collision(p: &PathPoint, hit: &kinematics::CollisionHit) -> Self {
        JointPathError::Collision {
            at_m: p.s,
            tool: p.tool.into(),
            what: hit.to_string(),
        }
    }

    /// Where the tool was when the joint path failed.
    pub(crate) fn tool(&self) -> Option<[f64; 3]> {
        match self {
            JointPathError::JointLimit { tool, .. }
            | JointPathError::Collision { tool, .. }
            | JointPathError::Lost { tool, .. }
            | JointPathError::Unresolved { tool, .. }
            | JointPathError::Clearance { tool, .. }
            | JointPathError::NearSingular { tool, .. } => Some(*tool),
            JointPathError::Cancelled => None,
        }
    }

    /// The reason a stretch given up after this failure is reported with.
    pub(crate) fn exclusion(&self) -> Exclusion {
        match self {
            JointPathError::JointLimit { .. } | JointPathError::Lost { .. } => {
                Exclusion::Unreachable
            }
            JointPathError::Collision { .. } | JointPathError::Clearance { .. } => {
                Exclusion::Colliding
            }
            JointPathError::Unresolved { .. }
            | JointPathError::NearSingular { .. }
            | JointPathError::Cancelled => Exclusion::NearSingular,
        }
    }
}

/// Joint rate per metre of tool motion beyond which a tracked leg is refused: twice the
/// probes' limit (the tracked posture may differ from the probed one).
const MAX_TRACKED_RATE_PER_M: f64 = 2.0 * MAX_JOINT_RATE_PER_M;

/// Largest joint motion per metre of tool motion accepted on the path (rad/m or m/m). Beyond
/// it the arm is near a singularity: joint speeds would cap the tool to a crawl and the joint
/// path's curvature outgrows any practical segment length.
pub(crate) const MAX_JOINT_RATE_PER_M: f64 = 12.0;

/// The task's error at the pose in `ws`: the tool's position from `target`, and its disc axis
/// from `tool_axis` (the two tilts; the spin about it is free).
fn task_error(
    robot: &Robot,
    tool_axis: &Vector3<f64>,
    ws: &KinState,
    target: &Vector3<f64>,
) -> TaskVector {
    let pose = ws.tool_pose(robot);
    let ep = target - pose.translation.vector;
    let z = pose.rotation * Vector3::z();
    let eo = z.cross(tool_axis);
    let (x, y) = (pose.rotation * Vector3::x(), pose.rotation * Vector3::y());
    TaskVector::new(ep.x, ep.y, ep.z, x.dot(&eo), y.dot(&eo))
}

/// Tracks every leg from `start_q` with segments of at most `ds_max`, and checks every
/// sample for collisions.
pub fn track(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    legs: &[Leg],
    start_q: &JointVector,
    reference: &JointVector,
    ds_max: f64,
) -> Result<JointPath, JointPathError> {
    let never = AtomicBool::new(false);
    let path = track_legs(
        model,
        problem,
        ws,
        LegsToTrack {
            legs,
            start_q,
            reference,
            ds_max,
        },
        &never,
        |_, _| {},
    )
    .map_err(|(_, e)| e)?;
    check_collisions(model, problem, &path)?;
    Ok(path)
}

/// The legs to track: from `start_q`, the redundancy pulled towards `reference` (a leg's own
/// reference where it has one), Cartesian legs in segments of at most `ds_max` (m).
#[derive(Debug, Clone, Copy)]
pub struct LegsToTrack<'a> {
    /// The legs, in path order.
    pub legs: &'a [Leg],
    /// The joint positions the first leg starts from.
    pub start_q: &'a JointVector,
    /// The posture the redundancy is pulled towards.
    pub reference: &'a JointVector,
    /// Longest segment of a Cartesian leg (m).
    pub ds_max: f64,
}

/// Tracks every leg like [`track`] without the collision check, handing each leg's finished
/// points (with their index in the whole path) to `on_leg` as soon as they are known, so
/// that other threads can work on them while the next leg is tracked. An error comes with
/// the index of the leg that failed; stops with [`JointPathError::Cancelled`] before the
/// next leg once `cancel` is set.
pub fn track_legs(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    to_track: LegsToTrack,
    cancel: &AtomicBool,
    mut on_leg: impl FnMut(usize, &[PathPoint]),
) -> Result<JointPath, (usize, JointPathError)> {
    let on_leg = |first: usize, points: &[PathPoint], _: f64, _: f64| on_leg(first, points);
    track_legs_after(
        model,
        problem,
        ws,
        to_track,
        KnownLegs::default(),
        cancel,
        on_leg,
    )
}

/// The first legs of a path, tracked already (by an earlier attempt whose legs were the same
/// up to there): their points, ranges and segment lengths, and the arc length after them.
#[derive(Default)]
pub(crate) struct KnownLegs {
    pub(crate) path: JointPath,
    pub(crate) s_end: f64,
}

/// [`track_legs`] after the legs `known` holds (the same points as tracking them again),
/// handing `on_leg` each leg's first index, points, segment length and the arc length at its
/// end.
pub(crate) fn track_legs_after(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    to_track: LegsToTrack,
    known: KnownLegs,
    cancel: &AtomicBool,
    mut on_leg: impl FnMut(usize, &[PathPoint], f64, f64),
) -> Result<JointPath, (usize, JointPathError)> {
    let LegsToTrack {
        legs,
        start_q,
        reference,
        ds_max,
    } = to_track;
    let robot = &model.robot;
    let tracker = Tracker {
        robot,
        tool_axis: problem.site.surface.tool_axis(),
        reference: *reference,
        names: robot.joint_names().collect(),
    };
    let JointPath {
        mut points,
        mut leg_ranges,
        mut leg_ds,
    } = known.path;
    let mut q = points.last().map_or(*start_q, |p| p.q);
    let mut s0 = known.s_end;
    for (li, leg) in legs.iter().enumerate().skip(leg_ranges.len()) {
        if cancel.load(Ordering::Relaxed) {
            return Err((li, JointPathError::Cancelled));
        }
        let first = points.len();
        let (ds, len) = match leg.joint_target {
            Some(goal) => {
                // The goal settled onto the next leg's first task point as that leg's tracking
                // will settle it, so that the junction's q is the same bit for bit (the air
                // move's own goal was 2.3e-7 rad from where those Newton steps took it on
                // stress.yaml).
                let goal = match legs.get(li + 1) {
                    Some(next) if next.joint_target.is_none() => {
                        let mut settled = goal;
                        match onto_task(&tracker, ws, &mut settled, &next.at(0.0).0) {
                            Some((true, _)) => settled,
                            _ => goal,
                        }
                    }
                    _ => goal,
                };
                // Straight in joint space: s advances by the joint distance (max-norm, rad).
                let len = (goal - q).amax().max(1e-9);
                let n = ((len / JOINT_STEP_RAD).ceil() as usize).max(4);
                let ds = len / n as f64;
                let start = q;
                for i in 0..=n {
                    let at = s0 + ds * i as f64;
                    // The last point is the goal itself (start + (goal − start) rounds).
                    let qi = if i == n {
                        goal
                    } else {
                        start + (goal - start) * (i as f64 / n as f64)
                    };
                    forward_kinematics(robot, ws, &qi);
                    let tool = ws.tool_pose(robot).translation.vector;
                    points.push(PathPoint {
                        s: at,
                        leg: li,
                        q: qi,
                        dq: JointVector::zeros(),
                        ddq: JointVector::zeros(),
                        tool,
                        dir: Vector3::zeros(),
                        near_blend: false,
                    });
                }
                differentiate(&mut points[first..], ds, &[]);
                q = goal;
                (ds, len)
            }
            None => {
                let len = leg.length();
                let breaks: Vec<f64> = leg.pieces.iter().skip(1).map(|p| p.s0).collect();
                let coarsest = ((len / ds_max).ceil() as usize).max(4);
                let start = q;
                let mut n = coarsest;
                // Re-tracked with halved segments while the samples do not resolve the curve.
                loop {
                    points.truncate(first);
                    q = start;
                    let ds = len / n as f64;
                    let line = Line { leg, li, s0, n, ds };
                    track_line(&tracker, ws, &line, &mut q, &mut points).map_err(|e| (li, e))?;
                    differentiate(&mut points[first..], ds, &breaks);
                    // Near a singularity refining would not help: refuse at once.
                    check_joint_rates(&points[first..]).map_err(|e| (li, e))?;
                    if resolves_curvature(&points[first..]) {
                        break (ds, len);
                    }
                    if n >= coarsest * MAX_REFINEMENT {
                        let p = &points[first];
                        return Err((
                            li,
                            JointPathError::Unresolved {
                                at_m: p.s,
                                tool: p.tool.into(),
                                ds,
                            },
                        ));
                    }
                    n *= 2;
                }
            }
        };
        s0 += len;
        on_leg(first, &points[first..], ds, s0);
        leg_ranges.push(first..points.len());
        leg_ds.push(ds);
    }
    Ok(JointPath {
        points,
        leg_ranges,
        leg_ds,
    })
}

/// Refuses a tracked leg whose joints move faster than [`MAX_TRACKED_RATE_PER_M`] per metre
/// of tool motion anywhere.
fn check_joint_rates(pts: &[PathPoint]) -> Result<(), JointPathError> {
    match pts.iter().find(|p| p.dq.amax() > MAX_TRACKED_RATE_PER_M) {
        Some(p) => Err(JointPathError::NearSingular {
            at_m: p.s,
            tool: p.tool.into(),
            rate: p.dq.amax(),
        }),
        None => Ok(()),
    }
}

/// Largest factor by which a leg's segments are refined below Δs (see [`resolves_curvature`]).
const MAX_REFINEMENT: usize = 16;
/// Largest change of a joint's q″ from one sample to the next, relative to the largest |q″|
/// of that joint along the leg (at least [`CURVATURE_FLOOR`]), for the samples to resolve
/// the joint path.
const MAX_CURVATURE_CHANGE: f64 = 0.25;
/// Scale below which q″ counts as small (rad/m² or m/m²).
const CURVATURE_FLOOR: f64 = 20.0;

/// Whether the samples resolve the joint path: no joint's q″ changes by more than a quarter
/// of its peak along the leg from one sample to the next. Near a singularity the arm can
/// whip through a posture change within a few millimetres (q″ of thousands of rad/m²
/// changing sign between samples); there the rows at the samples no longer tell what happens
/// between them or along a stop, so the leg is sampled finer. On the bundled examples the
/// largest change is 0.07 of the peak (no refinement); on the V2 wall case of
/// `tests/regressions.rs` it is 1.15 at Δs = 1 mm.
fn resolves_curvature(pts: &[PathPoint]) -> bool {
    let mut peak = JointVector::repeat(CURVATURE_FLOOR);
    for p in pts {
        peak = peak.sup(&p.ddq.abs());
    }
    pts.windows(2).all(|w| {
        (w[1].ddq - w[0].ddq)
            .abs()
            .iter()
            .zip(peak.iter())
            .all(|(change, peak)| *change <= MAX_CURVATURE_CHANGE * peak)
    })
}

/// Five-point stencils (times 12·Δs, resp. 12·Δs²) for q′ and q″ at node j of five
/// consecutive samples: fourth-order q′ everywhere, fourth-order central q″ inside and
/// third-order q″ near the leg's ends.
const D1_STENCIL: [[f64; 5]; 5] = [
    [-25.0, 48.0, -36.0, 16.0, -3.0],
    [-3.0, -10.0, 18.0, -6.0, 1.0],
    [1.0, -8.0, 0.0, 8.0, -1.0],
    [-1.0, 6.0, -18.0, 10.0, 3.0],
    [3.0, -16.0, 36.0, -48.0, 25.0],
];
const D2_STENCIL: [[f64; 5]; 5] = [
    [35.0, -104.0, 114.0, -56.0, 11.0],
    [11.0, -20.0, 6.0, 4.0, -1.0],
    [-1.0, 16.0, -30.0, 16.0, -1.0],
    [-1.0, 4.0, 6.0, -20.0, 11.0],
    [11.0, -56.0, 114.0, -104.0, 35.0],
];

/// q′ and q″ of a leg's points (at least five, spaced `ds`) by differences of the samples.
///
/// Why fourth order for q′: the quintic Hermite interpolation between samples (verify,
/// resampling) turns an error ε in q′ common to both ends of a segment into a q″ error of
/// 60·ε/Δs·f(1−f)(1−2f) inside it — zero at the ends and the midpoint, ±5.8·ε/Δs at a fifth
/// and four fifths. The second-order central difference has ε = Δs²/6·q‴, so the
/// interpolated q″ swung by about one segment's change of q″ around the straight line
/// between its sample values, where q″ changes fast (near singular poses): the ZMP there
/// dipped 0.3 points below the rows' value at both samples. With ε = O(Δs⁴) the swing is
/// negligible and the interpolated curve is the one the rows describe.
///
/// `breaks`: where a grind leg's pieces meet (m from the leg's start). The path's third
/// derivative jumps there (a blend's curvature starts rising), so a window across one gave
/// q″ errors of a few per cent next to it and torques 0.8 N·m over the limit between
/// samples on `stress.yaml`; each sample's window stays within its own piece where that
/// piece has five samples.
fn differentiate(pts: &mut [PathPoint], ds: f64, breaks: &[f64]) {
    let m = pts.len();
    if m < 5 {
        return; // legs have at least 4 segments; keep the predictor's q′ otherwise
    }
    let (s1, s2) = (1.0 / (12.0 * ds), 1.0 / (12.0 * ds * ds));
    // The samples [lo, hi] of the piece that sample `i` (at i·ds) lies in.
    let piece_of = |i: usize| -> (usize, usize) {
        let x = i as f64 * ds;
        let k = breaks.partition_point(|&b| b <= x + 1e-12);
        let (a, b) = (
            if k == 0 {
                f64::NEG_INFINITY
            } else {
                breaks[k - 1]
            },
            breaks.get(k).copied().unwrap_or(f64::INFINITY),
        );
        let lo = ((a / ds - 1e-9).ceil().max(0.0) as usize).min(m - 1);
        let hi = ((b / ds + 1e-9).floor().min((m - 1) as f64)) as usize;
        (lo, hi)
    };
    for i in 0..m {
        // Window of five samples around i, shifted inwards at the leg's ends (and its
        // piece's).
        let (lo, hi) = piece_of(i);
        let w0 = if hi >= lo + 4 {
            i.saturating_sub(2).clamp(lo, hi - 4)
        } else {
            i.saturating_sub(2).min(m - 5)
        };
        let j = i - w0;
        let mut d = JointVector::zeros();
        let mut dd = JointVector::zeros();
        for k in 0..5 {
            let q = pts[w0 + k].q;
            d += q * D1_STENCIL[j][k];
            dd += q * D2_STENCIL[j][k];
        }
        pts[i].dq = d * s1;
        pts[i].ddq = dd * s2;
    }
}

/// Collision check of every sample, split over the machine's cores (each with its own
/// workspace); reports the first collision along the path.
pub(crate) fn check_collisions(
    model: &Model,
    problem: &Problem,
    path: &JointPath,
) -> Result<(), JointPathError> {
    let first_hit = crate::parallel::map_chunks(
        &path.points,
        |chunk, ws| {
            chunk.iter().find_map(|p| {
                forward_kinematics(&model.robot, ws, &p.q);
                collision_at(model, problem, ws, p)
            })
        },
        &KinState::new(&model.robot),
    );
    match first_hit.into_iter().flatten().next() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// The collision at point `p`, if any, with the state in `ws` already at `p.q`.
pub(crate) fn collision_at(
    model: &Model,
    problem: &Problem,
    ws: &KinState,
    p: &PathPoint,
) -> Option<JointPathError> {
    model
        .collision()
        .check(
            &model.robot,
            ws,
            &problem.site.planes,
            Some(problem.site.contact_plane),
        )
        .map(|hit| JointPathError::collision(p, &hit))
}

/// What tracking a Cartesian leg needs besides the leg: the robot, the disc axis the task
/// holds, the posture the redundancy is pulled towards, and the joints' names (for errors).
struct Tracker<'a> {
    robot: &'a Robot,
    tool_axis: nalgebra::Unit<Vector3<f64>>,
    reference: JointVector,
    names: Vec<&'a str>,
}

/// One straight leg to sample: leg `li` of the path from path parameter `s0`, in `n`
/// segments of `ds`.
struct Line<'a> {
    leg: &'a Leg,
    li: usize,
    s0: f64,
    n: usize,
    ds: f64,
}

/// Newton onto the task at `target` from `q` (minimum-norm steps keep the null-space
/// coordinate): whether it converged within 30 steps, and the inverse of its last step (none
/// if `q` was on the task already); `None` where the Jacobian is singular.
fn onto_task(
    tracker: &Tracker,
    ws: &mut KinState,
    q: &mut JointVector,
    target: &Vector3<f64>,
) -> Option<(bool, Option<TaskInverse>)> {
    let robot = tracker.robot;
    let mut last_inv = None;
    for _ in 0..30 {
        forward_kinematics(robot, ws, q);
        let e = task_error(robot, &tracker.tool_axis, ws, target);
        if e.amax() < 1e-11 {
            return Some((true, last_inv));
        }
        let inv = TaskInverse::at_pose(robot, ws, TaskInverse::REGULARISATION)?;
        *q += inv.solve(&e);
        last_inv = Some(inv);
    }
    Some((false, last_inv))
}

/// Samples a straight Cartesian leg from the current `q`, appending to `points`.
fn track_line(
    tracker: &Tracker,
    ws: &mut KinState,
    line: &Line,
    q: &mut JointVector,
    points: &mut Vec<PathPoint>,
) -> Result<(), JointPathError> {
    let Line { leg, li, s0, n, ds } = *line;
    let (robot, reference, names) = (tracker.robot, &tracker.reference, &tracker.names);
    let len = leg.length();
    let straight = (leg.end - leg.start) / len;
    for i in 0..=n {
        // A straight leg's points as they always were; a grind leg's along its pieces.
        let (target, t, dir) = if leg.pieces.is_empty() {
            let target = leg.start + straight * (ds * i as f64);
            (target, straight, leg.end - leg.start)
        } else {
            let (target, dir) = leg.at(ds * i as f64);
            (target, dir.normalize(), dir)
        };
        let at = s0 + ds * i as f64;
        let lost = || JointPathError::Lost {
            at_m: at,
            tool: target.into(),
        };
        let (converged, last_inv) = onto_task(tracker, ws, q, &target).ok_or_else(lost)?;
        if !converged {
            forward_kinematics(robot, ws, q);
            if task_error(robot, &tracker.tool_axis, ws, &target).amax() > 1e-9 {
                return Err(lost());
            }
        }
        if let Some(k) = robot.limit_violation(q, 1e-12) {
            return Err(JointPathError::JointLimit {
                joint: names[k].to_string(),
                at_m: at,
                tool: target.into(),
            });
        }
        // The predictor may use the inverse from before the last (sub-micrometre) Newton
        // step: the stored derivatives come from the samples, not from this law.
        let inv = match last_inv {
            Some(inv) => inv,
            None => {
                TaskInverse::at_pose(robot, ws, TaskInverse::REGULARISATION).ok_or_else(lost)?
            }
        };
        // The projection drops the locked joints' share of the pull.
        let pull = (leg.reference.as_ref().unwrap_or(reference) - *q) * POSTURE_GAIN_PER_M;
        let dq = inv.solve(&TaskVector::new(t.x, t.y, t.z, 0.0, 0.0)) + inv.project_null(&pull);
        points.push(PathPoint {
            s: at,
            leg: li,
            q: *q,
            dq,
            ddq: JointVector::zeros(),
            tool: target,
            dir,
            near_blend: near_blend(ds * i as f64, ds, leg.blend_spans()),
        });
        if i < n {
            *q += dq * ds; // predictor; the next sample's Newton steps correct the task part
        }
    }
    Ok(())
}

/// `points` with s moved to start at `s0` (a tracked leg placed after others).
pub(crate) fn shifted(points: &[PathPoint], s0: f64) -> Vec<PathPoint> {
    let a = points.first().map_or(0.0, |p| p.s);
    points
        .iter()
        .map(|p| PathPoint {
            s: s0 + (p.s - a),
            ..*p
        })
        .collect()
}

/// A tracked leg travelled backwards from `s0` on: q′ changes sign, q″ does not (the
/// approach that is a retract reversed ends exactly in the posture the retract left).
pub(crate) fn reversed(points: &[PathPoint], s0: f64) -> Vec<PathPoint> {
    let b = points.last().map_or(0.0, |p| p.s);
    points
        .iter()
        .rev()
        .map(|p| PathPoint {
            s: s0 + (b - p.s),
            dq: -p.dq,
            ..*p
        })
        .collect()
}
