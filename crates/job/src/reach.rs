//! One base configuration's workable region, found with the planner's own probes: a grid of
//! disc-centre positions on the wall, each reachable and collision-free (IK with the room),
//! statically stable, and dynamically groundable (the direction rule of thesis §5.7 along
//! both stroke directions and at least one step direction). The largest rectangle of
//! workable points is the placement's region.

use kinematics::{JointVector, KinState};
use nalgebra::Vector2;
use planner::probe::{direction_allowed, probe_static, Exclusion};
use planner::Scenario;
use rayon::prelude::*;

use crate::geometry::Rect;

/// Probe spacing of the reach grid (m).
pub(crate) const REACH_STEP_M: f64 = 0.04;
/// How far sideways from the robot's centre line the grid reaches (m).
pub(crate) const REACH_HALF_WIDTH_M: f64 = 1.0;

/// What a probe found at one grid point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Cell {
    /// Reachable, statically stable, and every required grinding direction allowed.
    Workable,
    /// Not workable, and why.
    Excluded(Exclusion),
    /// Reachable and statically stable, but grinding along some required direction breaks
    /// the critical lines when accelerating or braking.
    DirectionForbidden,
}

/// The probe grid of one configuration (u relative to the robot's centre line, v absolute).
#[derive(Debug, Clone)]
pub struct ReachMap {
    /// u of the first column, relative to the centre line (m).
    pub u0: f64,
    /// v of the first row (m).
    pub v0: f64,
    /// Grid spacing (m).
    pub step: f64,
    /// Columns.
    pub nu: usize,
    /// Rows.
    pub nv: usize,
    /// Every point, row-major (`cells[j * nu + i]`).
    pub cells: Vec<Cell>,
}

/// How the probe grid is swept: lines of constant v outwards from u = 0 (a wall: rows out
/// from the robot's centre line), or lines of constant u outwards from v = 0 (a ceiling:
/// columns out from the centre line). The lines' seeds are solved along the centre line,
/// each warm-started from the one before.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Sweep {
    RowsFromU0,
    ColumnsFromV0,
}

impl ReachMap {
    /// Probes `[−REACH_HALF_WIDTH_M, REACH_HALF_WIDTH_M] × [v_lo, v_hi]` (a wall); `sc` must
    /// stand at lateral 0.
    pub(crate) fn probe(sc: &Scenario, v_lo: f64, v_hi: f64) -> ReachMap {
        let h = REACH_HALF_WIDTH_M;
        ReachMap::probe_grid(sc, [-h, h], [v_lo, v_hi], Sweep::RowsFromU0)
    }

    /// Probes the grid `u × v` (surface coordinates of `sc`) at [`REACH_STEP_M`].
    pub(crate) fn probe_grid(sc: &Scenario, u: [f64; 2], v: [f64; 2], sweep: Sweep) -> ReachMap {
        let step = REACH_STEP_M;
        let count = |r: [f64; 2]| (((r[1] - r[0]) / step + 1e-9).floor() as usize + 1).max(1);
        let (nu, nv) = (count(u), count(v));
        let (u0, v0) = (u[0], v[0]);
        let uv = |i: usize, j: usize| Vector2::new(u0 + i as f64 * step, v0 + j as f64 * step);
        let nearest = |x0: f64, n: usize| ((-x0 / step).round().max(0.0) as usize).min(n - 1);
        // (lines, points per line, the centre point's index, grid index of (line, point)).
        let (lines, points, centre) = match sweep {
            Sweep::RowsFromU0 => (nv, nu, nearest(u0, nu)),
            Sweep::ColumnsFromV0 => (nu, nv, nearest(v0, nv)),
        };
        let at = move |line: usize, point: usize| match sweep {
            Sweep::RowsFromU0 => (point, line),
            Sweep::ColumnsFromV0 => (line, point),
        };
        let grid = |line: usize, point: usize| {
            let (i, j) = at(line, point);
            uv(i, j)
        };
        // Line seeds along the centre line, each warm-started from the one before (with
        // restarts where that fails), so that neighbouring lines share a branch.
        let mut ws = KinState::new(&sc.model.robot);
        let home = sc.model.home_q();
        let mut seed = home;
        let seeds: Vec<JointVector> = (0..lines)
            .map(|l| {
                if let Ok(p) = probe_static(
                    &sc.model,
                    &sc.problem,
                    &mut ws,
                    &grid(l, centre),
                    &seed,
                    &home,
                    true,
                ) {
                    seed = p.q;
                }
                seed
            })
            .collect();
        let accel = sc
            .problem
            .limits
            .tool_accel_m_s2
            .unwrap_or(sc.problem.map.accel_m_s2);
        let per_line: Vec<Vec<Cell>> = (0..lines)
            .into_par_iter()
            .map_init(
                || KinState::new(&sc.model.robot),
                |ws, l| {
                    let mut line = vec![Cell::Excluded(Exclusion::Unreachable); points];
                    // Outwards from the centre line both ways, warm-starting from the last
                    // solved neighbour.
                    let halves: [Vec<usize>; 2] =
                        [(centre..points).collect(), (0..centre).rev().collect()];
                    for half in halves {
                        let mut q = seeds[l];
                        for k in half {
                            line[k] = match probe_static(
                                &sc.model,
                                &sc.problem,
                                ws,
                                &grid(l, k),
                                &q,
                                &seeds[l],
                                false,
                            ) {
                                Ok(p) => {
                                    q = p.q;
                                    groundable(sc, ws, &p.q, accel)
                                }
                                Err(e) => Cell::Excluded(e),
                            };
                        }
                    }
                    line
                },
            )
            .collect();
        let mut cells = vec![Cell::Excluded(Exclusion::Unreachable); nu * nv];
        for (l, line) in per_line.iter().enumerate() {
            for (k, c) in line.iter().enumerate() {
                let (i, j) = at(l, k);
                cells[j * nu + i] = *c;
            }
        }
        ReachMap {
            u0,
            v0,
            step,
            nu,
            nv,
            cells,
        }
    }

    pub(crate) fn cell(&self, i: usize, j: usize) -> Cell {
        self.cells[j * self.nu + i]
    }

    /// The grid point nearest (u relative to the centre line, v), if inside the grid.
    pub(crate) fn nearest(&self, u: f64, v: f64) -> Option<Cell> {
        let i = ((u - self.u0) / self.step).round();
        let j = ((v - self.v0) / self.step).round();
        (i >= 0.0 && j >= 0.0 && (i as usize) < self.nu && (j as usize) < self.nv)
            .then(|| self.cell(i as usize, j as usize))
    }

    /// The largest rectangle whose grid points are all workable (disc-centre positions, u
    /// relative to the centre line), or `None` if no point is.
    pub(crate) fn centre_rect(&self) -> Option<Rect> {
        let (mut heights, mut best) = (vec![0usize; self.nu], None::<(usize, [usize; 4])>);
        for j in 0..self.nv {
            for (i, h) in heights.iter_mut().enumerate() {
                *h = if self.cell(i, j) == Cell::Workable {
                    *h + 1
                } else {
                    0
                };
            }
            // Largest rectangle under the histogram of column heights ending at row j.
            let mut stack: Vec<usize> = Vec::new();
            for i in 0..=self.nu {
                let h = if i < self.nu { heights[i] } else { 0 };
                while let Some(&top) = stack.last() {
                    if heights[top] <= h {
                        break;
                    }
                    stack.pop();
                    let left = stack.last().map_or(0, |&l| l + 1);
                    let (w, ht) = (i - left, heights[top]);
                    // Area of the rectangle through the points: (w−1)·(h−1) steps, ties by
                    // point count.
                    let area = (w - 1) * (ht - 1) * 1_000_000 + w * ht;
                    if best.is_none_or(|(a, _)| area > a) {
                        best = Some((area, [left, i - 1, j + 1 - ht, j]));
                    }
                }
                stack.push(i);
            }
        }
        best.map(|(_, [i0, i1, j0, j1])| {
            Rect::new(
                [
                    self.u0 + i0 as f64 * self.step,
                    self.u0 + i1 as f64 * self.step,
                ],
                [
                    self.v0 + j0 as f64 * self.step,
                    self.v0 + j1 as f64 * self.step,
                ],
            )
        })
    }
}

/// Workable if grinding up and down is allowed and stepping at least one way sideways.
fn groundable(sc: &Scenario, ws: &mut KinState, q: &JointVector, accel: f64) -> Cell {
    let ok = |d: [f64; 2], ws: &mut KinState| {
        direction_allowed(
            &sc.model,
            &sc.problem,
            ws,
            q,
            &Vector2::new(d[0], d[1]),
            accel,
        )
    };
    let strokes = ok([0.0, 1.0], ws) && ok([0.0, -1.0], ws);
    if strokes && (ok([1.0, 0.0], ws) || ok([-1.0, 0.0], ws)) {
        Cell::Workable
    } else {
        Cell::DirectionForbidden
    }
}
