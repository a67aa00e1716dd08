//! What braking at the emergency stop's deceleration from a state would violate: the limit
//! rows a category-1 stop along the path (ṡ² = v²(1 − x/d), s̈ = −v²/(2d)) leaves, by how
//! much and for how long. A replan that cannot keep every limit says this, so a controller
//! can tell that stopping would not have been safer.

use zmp::{Margins, SupportPolygon};

use crate::estop::stop_points;
use crate::joint_path::PathPoint;
use crate::model::ActuatorLimits;
use crate::point_rows::PointRows;
use plan_format::plan::finite_margin;

/// A limit row of the plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitRow {
    /// The ZMP's longitudinal margin below λ_DC.
    SLong,
    /// The ZMP's lateral margin below λ_DC.
    SLat,
    /// Joint `k`'s torque over its effort limit.
    Torque(usize),
    /// Joint `k`'s acceleration over its limit.
    JointAccel(usize),
    /// The tool's speed over the speed limit in force (the original's).
    ToolSpeed,
    /// Joint `k`'s speed over its limit.
    JointSpeed(usize),
}

impl LimitRow {
    /// `S_long below λ_DC`, `j3 torque`, `tool speed`, …: a joint by its name in `joints`
    /// (the plan's `robot.joint_names`), `joint k` (from 0) if it has none.
    pub fn name(&self, joints: &[String]) -> String {
        let joint = |k: &usize| {
            joints
                .get(*k)
                .cloned()
                .unwrap_or_else(|| format!("joint {k}"))
        };
        match self {
            LimitRow::SLong => "S_long below λ_DC".into(),
            LimitRow::SLat => "S_lat below λ_DC".into(),
            LimitRow::Torque(k) => format!("{} torque", joint(k)),
            LimitRow::JointAccel(k) => format!("{} acceleration", joint(k)),
            LimitRow::ToolSpeed => "tool speed".into(),
            LimitRow::JointSpeed(k) => format!("{} speed", joint(k)),
        }
    }
}

/// One row braking at the e-stop's deceleration leaves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrakeViolation {
    /// Which.
    pub row: LimitRow,
    /// By how much at worst: percentage points below λ_DC for a margin, percent over the
    /// limit for the others.
    pub by_percent: f64,
    /// For how long (s) of the braking: from the first stop point past the limit to the last.
    pub for_s: f64,
    /// Where that begins: path length (m; rad on transfer legs) from the state.
    pub from_length: f64,
}

impl BrakeViolation {
    /// `S_long below λ_DC by 3.214 points for 0.0410 s from 0.0012`, `j3 torque by 0.326 %
    /// for …` (the length from the state in m, rad on transfer legs; joints named as in
    /// [`LimitRow::name`]).
    pub fn describe(&self, joints: &[String]) -> String {
        let unit = match self.row {
            LimitRow::SLong | LimitRow::SLat => "points",
            _ => "%",
        };
        format!(
            "{} by {:.3} {unit} for {:.4} s from {:.4}",
            self.row.name(joints),
            self.by_percent,
            self.for_s,
            self.from_length
        )
    }
}

/// What braking at the e-stop's deceleration over `d` from the state (speed² `x0` at the
/// first of one leg's `points`, their `rows`) violates: every row left, the first to be
/// left first. `critical` is λ_DC (%), `tool_speed` the tool speed limit in force (m/s),
/// `joint_speed` the joints' speed limits.
pub(super) fn brake_violations(
    polygon: &SupportPolygon,
    lim: &ActuatorLimits,
    limits: Limits<'_>,
    rows: &[PointRows],
    points: &[PathPoint],
    d: f64,
    x0: f64,
) -> Vec<BrakeViolation> {
    // Each row left, with the instants of the first and the last stop point past it.
    let mut found: Vec<(BrakeViolation, f64, f64)> = Vec::new();
    if d <= 0.0 || x0 <= 0.0 {
        return Vec::new();
    }
    let sdd = -x0 / (2.0 * d);
    let mut note = |row: LimitRow, by: f64, t: f64, x: f64| {
        if by <= 0.0 {
            return;
        }
        match found.iter_mut().find(|(v, ..)| v.row == row) {
            Some((v, _, last)) => {
                v.by_percent = v.by_percent.max(by);
                *last = t;
            }
            None => {
                let v = BrakeViolation {
                    row,
                    by_percent: by,
                    for_s: 0.0,
                    from_length: x,
                };
                found.push((v, t, t));
            }
        }
    };
    stop_points(points, 0, d, |x, j| {
        let f = (1.0 - x / d).max(0.0);
        let v2 = x0 * f;
        // Time from the state along the stop: ∫dx/ṡ with ṡ = √(x0(1 − x/d)).
        let t = 2.0 * d * (1.0 - f.sqrt()) / x0.sqrt();
        let r = &rows[j];
        let m = (r.zmp.terms_at(sdd, v2).zmp()).map_or(Margins::LIFT_OFF, |z| polygon.margins(&z));
        note(
            LimitRow::SLong,
            limits.critical - finite_margin(m.s_long),
            t,
            x,
        );
        note(
            LimitRow::SLat,
            limits.critical - finite_margin(m.s_lat),
            t,
            x,
        );
        let tq = &r.zmp.torque;
        let tau = tq.constant + tq.sdd * sdd + tq.sd2 * v2;
        let qdd = r.dq * sdd + r.ddq * v2;
        let v = v2.sqrt();
        for k in 0..lim.dof {
            note(LimitRow::Torque(k), over(tau[k], lim.effort[k]), t, x);
            note(LimitRow::JointAccel(k), over(qdd[k], lim.accel[k]), t, x);
            note(
                LimitRow::JointSpeed(k),
                over(r.dq[k] * v, limits.joint_speed[k]),
                t,
                x,
            );
        }
        note(
            LimitRow::ToolSpeed,
            over(r.tool_dir.norm() * v, limits.tool_speed),
            t,
            x,
        );
        true
    });
    (found.into_iter())
        .map(|(v, first, last)| BrakeViolation {
            for_s: last - first,
            ..v
        })
        .collect()
}

/// The limits a brake is held to.
#[derive(Debug, Clone, Copy)]
pub(super) struct Limits<'a> {
    pub(super) critical: f64,
    pub(super) tool_speed: f64,
    pub(super) joint_speed: &'a [f64],
}

/// Percent by which |value| is over `limit` (≤ 0 within it; a relative tolerance of 1e-9
/// keeps rounding at a limit from counting).
fn over(value: f64, limit: f64) -> f64 {
    if !limit.is_finite() {
        return 0.0;
    }
    let r = value.abs() / limit;
    if r > 1.0 + 1e-9 {
        100.0 * (r - 1.0)
    } else {
        0.0
    }
}
