//! The category-1 emergency stop along a plan's samples: constant deceleration over the stop
//! distance, evaluated directly at [`STOP_POINTS`]` + 1` points.

use kinematics::forward_kinematics;
use nalgebra::Vector3;
use plan_format::plan::Sample;
use zmp::{Margins, Wrench};

use crate::{wrench_at, Ctx};

/// Intervals along each emergency stop (it is evaluated at `STOP_POINTS + 1` points).
pub const STOP_POINTS: usize = 8;

/// Path distance a category-1 stop from path position `s` brakes over (plan-format §4):
/// d_stop of tool travel at tool gain |J_v·q′|, or what is left of the leg. Stated here from
/// the plan format's definition, independent of the planner's constraint code.
pub fn stop_distance(d_stop_m: f64, tool_gain: f64, s: f64, s_leg_end: f64) -> f64 {
    (d_stop_m / tool_gain.max(1e-9)).min(s_leg_end - s)
}

/// What a caller adds to the evaluation of a stop (verify: a band corner's wrench, and the
/// torque check at every point).
pub trait StopHook {
    /// The wrench the stop is evaluated under at `point` (the tool there), given the
    /// stopping sample `of`: by default the sample's own.
    fn wrench(&self, of: &Sample, point: Vector3<f64>) -> Wrench {
        wrench_at(of, point)
    }

    /// Called at every point of the stop once it is evaluated under `w`: the motion state is
    /// in `c.ws` ([`Ctx::torques`] gives its torques).
    fn at_point(&mut self, c: &Ctx, w: &Wrench);
}

/// A category-1 stop as [`stop_worst`] takes it: where it starts on a leg of the samples.
#[derive(Debug, Clone, Copy)]
pub struct Stop {
    /// The sample that starts the segment the stop begins on.
    pub from: usize,
    /// The last sample of the leg (the stop ends there at the latest).
    pub end: usize,
    /// Path position (m) the stop starts from.
    pub s0: f64,
    /// Path speed squared (m²/s²) it starts with.
    pub v2: f64,
    /// Path distance (m) it brakes over ([`stop_distance`]).
    pub d: f64,
}

/// The worst of one stop: both margins' minima over its points, and the ZMP at the point
/// where the smaller margin is lowest (None if no point was evaluated or the unit lifts off
/// there).
#[derive(Debug, Clone, Copy)]
pub struct StopWorst {
    /// Smallest of each margin (%) over the stop's points (infinite if none was evaluated).
    pub margins: Margins,
    /// The ZMP (m, in the ground frame) where the smaller margin is lowest.
    pub zmp: Option<[f64; 2]>,
}

/// The worst of a category-1 `stop` along `samples`: constant deceleration over the stop's
/// path distance (see [`stop_distance`]), evaluated directly at `STOP_POINTS + 1` points
/// under the wrench of `wrench_of` (or the hook's). `points` counts the points evaluated;
/// `hook` sees every one.
pub fn stop_worst(
    c: &mut Ctx,
    samples: &[Sample],
    stop: &Stop,
    wrench_of: &Sample,
    points: &mut usize,
    mut hook: Option<&mut dyn StopHook>,
) -> StopWorst {
    let Stop {
        from,
        end,
        s0,
        v2,
        d,
    } = *stop;
    let d = d.min(samples[end].s - s0);
    let mut worst = Margins {
        s_long: f64::INFINITY,
        s_lat: f64::INFINITY,
    };
    let (mut lowest, mut zmp_at_lowest) = (f64::INFINITY, None);
    if d <= 0.0 {
        return StopWorst {
            margins: worst,
            zmp: None,
        };
    }
    let mut j = from;
    for k in 0..=STOP_POINTS {
        let x = d * k as f64 / STOP_POINTS as f64;
        let target_s = s0 + x;
        while j + 1 < end && samples[j + 1].s < target_s {
            j += 1;
        }
        let (a, b) = (&samples[j], &samples[(j + 1).min(end)]);
        let (qk, dqk, ddqk) = plan_format::interp::between_samples(a, b, target_s - a.s);
        let sd2 = v2 * (1.0 - x / d).max(0.0);
        let sdd = -v2 / (2.0 * d);
        forward_kinematics(&c.robot, &mut c.ws, &qk);
        let point = c.ws.tool_pose(&c.robot).translation.vector;
        // The wrench the stop meets where it is: a stop on a grind leg's blend turns with
        // it, and its friction with it (on a straight leg every sample has the same).
        let here = if a.contact && wrench_of.contact {
            a
        } else {
            wrench_of
        };
        let w = match hook.as_deref() {
            Some(h) => h.wrench(here, point),
            None => wrench_at(here, point),
        };
        // The pose is in the workspace already (the wrench's point needed it).
        let r = c.evaluate_at_current_pose(&(dqk * sd2.sqrt()), &(dqk * sdd + ddqk * sd2), &w);
        if let Some(h) = hook.as_deref_mut() {
            h.at_point(c, &w);
        }
        *points += 1;
        worst = worst.worst(&r.margins);
        if r.margins.min() < lowest {
            lowest = r.margins.min();
            zmp_at_lowest = r.zmp.map(|z| [z.x, z.y]);
        }
    }
    StopWorst {
        margins: worst,
        zmp: zmp_at_lowest,
    }
}
