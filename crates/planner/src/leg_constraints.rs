//! The time scaling's constraints on one leg: every limit at each point as a `RowSource`
//! (the critical lines, N > 0, the actuators, the tool acceleration, the speed and
//! emergency-stop caps), listed for the solver by [`LegConstraints`].

use crate::model::ActuatorLimits;
use crate::point_rows::PointRows;
use crate::row_source::{RowBuf, RowSet, RowSource, MAX_TORQUE_ROWS};

/// The ZMP critical lines at each point: one row per support polygon edge (zmp crate).
struct CriticalLines<'a>(&'a [PointRows]);

impl RowSource for CriticalLines<'_> {
    fn max_rows(&self) -> usize {
        zmp::polygon::MAX_EDGES
    }
    fn rows(&self, k: usize, out: &mut RowBuf) {
        out.extend_from_slice(self.0[k].zmp.edge_rows());
    }
}

/// N ≥ [`MIN_NORMAL_FORCE_N`]: the wheels stay loaded (zmp crate).
struct NormalForce<'a>(&'a [PointRows]);

impl RowSource for NormalForce<'_> {
    fn max_rows(&self) -> usize {
        1
    }
    fn rows(&self, k: usize, out: &mut RowBuf) {
        out.extend_from_slice(self.0[k].zmp.normal_row());
    }
}

/// Joint torques and accelerations within [`crate::point_rows::TORQUE_USE`] of their limits: many rows that
/// rarely bind, so lazy (their slack is [`PointRows::actuator_slack`], taken at the stop's
/// 99.9 % of each limit, so it holds at the plan's 99.99 % with room to spare for rounding).
struct Actuators<'a> {
    rows: &'a [PointRows],
    limits: &'a ActuatorLimits,
}

impl RowSource for Actuators<'_> {
    fn max_rows(&self) -> usize {
        MAX_TORQUE_ROWS
    }
    fn rows(&self, k: usize, out: &mut RowBuf) {
        let r = &self.rows[k];
        r.actuator_rows(self.limits, r.torque_use(), |row| out.push(row));
    }
    fn slack(&self, k: usize) -> Option<f64> {
        Some(self.rows[k].actuator_slack)
    }
}

/// |s̈| ≤ the tool acceleration limit (s is the tool's arc length), where there is one.
struct ToolAccel(Option<f64>);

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
struct SpeedAndStopCaps<'a>(&'a [f64]);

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
    pub(crate) fn band(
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
