//! The ZMP condition along a path as linear rows a·s̈ + b·ṡ² + c ≤ 0 (spec §7).
//!
//! Along a joint path q(s): q̇ = q′ṡ and q̈ = q′s̈ + q″ṡ². Every CoM acceleration and every
//! L̇ is linear in q̈ plus quadratic in q̇, so each ZMP sum is affine in (s̈, ṡ²):
//! T(s̈, ṡ²) = T(q̇=0, q̈=q′)·s̈ + [T(q̇=q′, q̈=q″) − T₀]·ṡ² + T₀ with T₀ = T(0, 0), as long as
//! the wrench is fixed (it depends only on the direction of motion). Nothing is neglected.

use kinematics::{
    forward_kinematics, inertial_torques, motion_at_current_pose, static_torques,
    update_world_inertias, JointVector, KinState, Robot,
};

use crate::polygon::SupportPolygon;
use crate::wrench::Wrench;
use crate::zmp::{static_terms, zmp_terms, ZmpTerms};

/// One constraint a·s̈ + b·ṡ² + c ≤ 0.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinearRow {
    /// Coefficient of s̈.
    pub a: f64,
    /// Coefficient of ṡ².
    pub b: f64,
    /// Constant term.
    pub c: f64,
}

impl LinearRow {
    /// a·s̈ + b·ṡ² + c (≤ 0 where the row holds).
    pub fn value(&self, sdd: f64, sd2: f64) -> f64 {
        self.a * sdd + self.b * sd2 + self.c
    }
}

/// Most rows one evaluation can give: one per polygon edge plus N > 0.
pub const MAX_ROWS: usize = 17;

/// A fixed-capacity row buffer would need more rows than it holds: a typed error where the
/// rows are sized (a support polygon with too many edges, a constraint set with too many
/// sources), never a row silently left out.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{what} need {needed} rows at a path point; the row buffer holds {capacity}")]
pub struct RowCapacity {
    /// What the rows are for (for the message).
    pub what: &'static str,
    /// Rows needed.
    pub needed: usize,
    /// Rows the buffer holds.
    pub capacity: usize,
}

/// Highest critical line the rows keep (%): at 100 % the critical polygon shrinks to S.
pub const MAX_LINE_PERCENT: f64 = 99.9;

/// The line the rows keep for critical line `critical_percent` with `guard_percent` more
/// (percentage points, e.g. a planner's band for the ZMP between samples), at most
/// [`MAX_LINE_PERCENT`].
pub fn guarded_line(critical_percent: f64, guard_percent: f64) -> f64 {
    (critical_percent + guard_percent).min(MAX_LINE_PERCENT)
}

/// Joint torques along the path, affine in (s̈, ṡ²) like the ZMP sums:
/// τ = τ_sdd·s̈ + τ_sd2·ṡ² + τ_const (M q′, M q″ + C(q′)q′, and g(q) − Jᵀw).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueTerms {
    /// Coefficient of s̈ (M q′).
    pub sdd: JointVector,
    /// Coefficient of ṡ² (M q″ + C(q′)q′).
    pub sd2: JointVector,
    /// Constant part (g(q) − Jᵀw).
    pub constant: JointVector,
}

impl TorqueTerms {
    /// Joint torques at (s̈, ṡ²).
    pub fn at(&self, sdd: f64, sd2: f64) -> JointVector {
        self.sdd * sdd + self.sd2 * sd2 + self.constant
    }

    /// Row "τ_i ≤ limit" (sign +1) or "−τ_i ≤ limit" (sign −1).
    pub fn row(&self, i: usize, sign: f64, limit: f64) -> LinearRow {
        LinearRow {
            a: sign * self.sdd[i],
            b: sign * self.sd2[i],
            c: sign * self.constant[i] - limit,
        }
    }
}

/// Fixed-capacity set of rows (no allocation).
#[derive(Debug, Clone, Copy)]
pub struct ZmpRows {
    /// The rows; the first `len` are set.
    pub rows: [LinearRow; MAX_ROWS],
    /// Rows set.
    pub len: usize,
    /// The affine ZMP sums themselves: coefficient of s̈, of ṡ², and constant.
    pub terms_sdd: ZmpTerms,
    /// Coefficient of ṡ² of the ZMP sums.
    pub terms_sd2: ZmpTerms,
    /// Constant part of the ZMP sums.
    pub terms_const: ZmpTerms,
    /// Joint torques from the same motion passes.
    pub torque: TorqueTerms,
}

impl ZmpRows {
    /// Every row: one per polygon edge, then N ≥ N_min.
    pub fn as_slice(&self) -> &[LinearRow] {
        &self.rows[..self.len]
    }

    /// The critical-line rows, one per polygon edge.
    pub fn edge_rows(&self) -> &[LinearRow] {
        &self.rows[..self.len.saturating_sub(1)]
    }

    /// The row N ≥ N_min.
    pub fn normal_row(&self) -> &[LinearRow] {
        &self.rows[self.len.saturating_sub(1)..self.len]
    }

    /// The critical-line rows moved `extra_percent` further in (percentage points of each
    /// edge's distance hₑ from S: the row nₑ·num − k·hₑ·N ≤ 0 gains extra/100·hₑ·N), e.g. an
    /// emergency stop's margin on top of the plan's line. Added to the rows as they are,
    /// so the line's own part is the same to the last bit as in [`ZmpRows::edge_rows`].
    /// `polygon` must be the one the rows were made for.
    pub fn edge_rows_inset<'a>(
        &'a self,
        polygon: &'a SupportPolygon,
        extra_percent: f64,
    ) -> impl Iterator<Item = LinearRow> + 'a {
        let (a, b, c) = (self.terms_sdd.n, self.terms_sd2.n, self.terms_const.n);
        self.edge_rows()
            .iter()
            .zip(polygon.edges())
            .map(move |(row, (_, h, _))| {
                let k = extra_percent / 100.0 * h;
                LinearRow {
                    a: row.a + k * a,
                    b: row.b + k * b,
                    c: row.c + k * c,
                }
            })
    }

    /// ZMP sums at (s̈, ṡ²).
    pub fn terms_at(&self, sdd: f64, sd2: f64) -> ZmpTerms {
        let (a, b, c) = (&self.terms_sdd, &self.terms_sd2, &self.terms_const);
        ZmpTerms {
            n: a.n * sdd + b.n * sd2 + c.n,
            num_x: a.num_x * sdd + b.num_x * sd2 + c.num_x,
            num_y: a.num_y * sdd + b.num_y * sd2 + c.num_y,
        }
    }
}

impl ZmpRows {
    /// The rows of [`rows_from_terms`] with new constant sums `t0` (a changed wrench) and the
    /// same coefficient sums: only each row's constant is made again, with the arithmetic
    /// of [`rows_from_terms`] (so the rows are the same to the last bit as made anew, when
    /// `self` was made by it with the same polygon and line).
    pub fn set_constant(
        &mut self,
        t0: ZmpTerms,
        polygon: &SupportPolygon,
        lambda_percent: f64,
        min_normal_n: f64,
    ) {
        let k = 1.0 - lambda_percent / 100.0;
        let edges = self.len - 1;
        for (row, (n, h, _)) in self.rows[..edges].iter_mut().zip(polygon.edges()) {
            row.c = n.x * t0.num_x + n.y * t0.num_y - k * h * t0.n;
        }
        self.rows[edges].c = min_normal_n - t0.n;
        self.terms_const = t0;
    }
}

/// What the rows of one path point keep: the ZMP inside the `line_percent` % critical
/// polygon of `polygon` (any guard band included, [`guarded_line`]) and N ≥ `min_normal_n`.
#[derive(Debug, Clone, Copy)]
pub struct SupportCondition<'a> {
    /// The support polygon.
    pub polygon: &'a SupportPolygon,
    /// The critical line kept (%).
    pub line_percent: f64,
    /// Smallest normal ground reaction kept (N).
    pub min_normal_n: f64,
}

impl SupportCondition<'_> {
    /// The rows of this condition at one path point with joint-path derivatives `dq` =
    /// q′(s), `ddq` = q″(s) and a fixed wrench.
    pub fn rows(
        &self,
        robot: &Robot,
        ws: &mut KinState,
        q: &JointVector,
        dq: &JointVector,
        ddq: &JointVector,
        wrench: &Wrench,
    ) -> ZmpRows {
        let zero = JointVector::zeros();
        forward_kinematics(robot, ws, q);
        update_world_inertias(robot, ws);
        // At rest every acceleration and L̇ vanishes: the constant terms need no motion pass.
        let t0 = static_terms(robot, ws, wrench);
        let tau0 = static_torques(robot, ws, &wrench.external());
        motion_at_current_pose(robot, ws, &zero, dq);
        let ta = zmp_terms(robot, ws, wrench).sub(&t0);
        let tau_a = inertial_torques(robot, ws);
        motion_at_current_pose(robot, ws, dq, ddq);
        let tb = zmp_terms(robot, ws, wrench).sub(&t0);
        let tau_b = inertial_torques(robot, ws);
        let torque = TorqueTerms {
            sdd: tau_a,
            sd2: tau_b,
            constant: tau0,
        };
        rows_from_terms(
            [ta, tb, t0],
            torque,
            self.polygon,
            self.line_percent,
            self.min_normal_n,
        )
    }
}

/// The rows of [`SupportCondition::rows`] from its affine sums (`terms` = coefficient of s̈, of ṡ², and
/// constant) and torques: no motion pass, so a replan can move the critical line or change
/// the wrench's share of the constant terms with a few multiply-adds per point. Every edge
/// gets its row: a [`SupportPolygon`] has at most [`crate::polygon::MAX_EDGES`] edges (it
/// refuses more when it is made, [`RowCapacity`]), so they always fit.
pub fn rows_from_terms(
    terms: [ZmpTerms; 3],
    torque: TorqueTerms,
    polygon: &SupportPolygon,
    lambda_percent: f64,
    min_normal_n: f64,
) -> ZmpRows {
    let [ta, tb, t0] = terms;
    let mut out = ZmpRows {
        rows: [LinearRow::default(); MAX_ROWS],
        len: 0,
        terms_sdd: ta,
        terms_sd2: tb,
        terms_const: t0,
        torque,
    };
    let k = 1.0 - lambda_percent / 100.0;
    // nₑ·num − k·hₑ·N ≤ 0  ⇔  nₑ·zmp ≤ k·hₑ when N > 0.
    let row = |t: &ZmpTerms, n: &nalgebra::Vector2<f64>, h: f64| {
        n.x * t.num_x + n.y * t.num_y - k * h * t.n
    };
    for (n, h, _) in polygon.edges() {
        out.rows[out.len] = LinearRow {
            a: row(&ta, n, *h),
            b: row(&tb, n, *h),
            c: row(&t0, n, *h),
        };
        out.len += 1;
    }
    out.rows[out.len] = LinearRow {
        a: -ta.n,
        b: -tb.n,
        c: min_normal_n - t0.n,
    };
    out.len += 1;
    out
}
