//! The one interface through which every limit reaches the time scaling (TOPP-RA's path /
//! constraint / solver split): a `RowSource` writes, at each path point, rows
//! a·s̈ + b·ṡ² + c ≤ 0 into a fixed-capacity `RowBuf`, and may bound ṡ² at the point or s̈
//! over the segment from it directly. The solver ([`crate::toppra`]) iterates over a
//! [`RowSet`] without knowing what physics made a row: adding a constraint never touches it.
//! The planner's own sources are in [`crate::leg_constraints`].

use zmp::{LinearRow, RowCapacity};

/// Most rows all sources of a set may write at one point: the ZMP rows and the actuator
/// rows of four parameter corners (a band over normal force and friction, see
/// `docs/robust-band.md`).
/// Most actuator rows at a point: two per joint for torques, two for accelerations.
pub(crate) const MAX_TORQUE_ROWS: usize = 4 * kinematics::MAX_DOF;
pub(crate) const POINT_ROWS: usize = 4 * (zmp::rows::MAX_ROWS + MAX_TORQUE_ROWS);

/// The rows of one point, in the order the sources wrote them. Fixed capacity, no
/// allocation: one buffer serves a whole pass.
#[derive(Debug, Clone)]
pub(crate) struct RowBuf {
    rows: [LinearRow; POINT_ROWS],
    len: usize,
}

impl Default for RowBuf {
    fn default() -> Self {
        RowBuf {
            rows: [LinearRow::default(); POINT_ROWS],
            len: 0,
        }
    }
}

impl RowBuf {
    /// Appends a row. A [`RowSet`] checks its sources' [`RowSource::max_rows`] against
    /// [`POINT_ROWS`] when it is made, so this fits; a source that writes more than it
    /// declared panics on the index here (a bug), it never loses a row.
    pub(crate) fn push(&mut self, row: LinearRow) {
        self.rows[self.len] = row;
        self.len += 1;
    }

    pub(crate) fn extend_from_slice(&mut self, rows: &[LinearRow]) {
        self.rows[self.len..self.len + rows.len()].copy_from_slice(rows);
        self.len += rows.len();
    }

    pub(crate) fn clear(&mut self) {
        self.len = 0;
    }

    pub(crate) fn as_slice(&self) -> &[LinearRow] {
        &self.rows[..self.len]
    }
}

/// One kind of limit as rows at every point of a leg (indexed from the leg's first point).
pub(crate) trait RowSource: Sync {
    /// Most rows [`RowSource::rows`] writes at any point.
    fn max_rows(&self) -> usize;

    /// Appends the rows at point `k`.
    fn rows(&self, k: usize, out: &mut RowBuf);

    /// For a source of many rows that rarely bind: how far max(|s̈|, |ṡ²|) may go at point
    /// `k` before any of its rows could bind. The solver first solves without such sources
    /// and adds their rows only where its answer goes past the least slack (an exact
    /// shortcut: an answer that satisfies rows it did not see is still the answer). `None`:
    /// the rows are always used.
    fn slack(&self, _k: usize) -> Option<f64> {
        None
    }

    /// Bound on ṡ² at point `k` (+∞: none).
    fn x_cap(&self, _k: usize) -> f64 {
        f64::INFINITY
    }

    /// Bounds (lowest, highest) on s̈ over the segment from point `k` (s̈ is constant there).
    fn u_bounds(&self, _k: usize) -> (f64, f64) {
        (f64::NEG_INFINITY, f64::INFINITY)
    }
}

/// The sources a leg is time scaled under, in the order their rows reach the solver. What
/// the solver asks at every point of both passes (the rows of the sources without a slack,
/// the least slack, the caps and the s̈ bounds) is asked of the sources once per point when
/// the set is made and kept in a table: a pass then reads arrays instead of calling every
/// source twice per segment.
pub struct RowSet<'a> {
    sources: Vec<&'a dyn RowSource>,
    len: usize,
    /// The rows of the sources without a slack at each point, point after point: point
    /// k's are `eager[first[k]..first[k + 1]]`.
    eager: Vec<LinearRow>,
    first: Vec<usize>,
    slack: Vec<f64>,
    x_cap: Vec<f64>,
    u_bounds: Vec<(f64, f64)>,
}

impl<'a> RowSet<'a> {
    /// The sources over a leg of `len` points; a typed error when their rows could exceed
    /// a point's buffer.
    pub(crate) fn new(sources: Vec<&'a dyn RowSource>, len: usize) -> Result<Self, RowCapacity> {
        let needed: usize = sources.iter().map(|s| s.max_rows()).sum();
        if needed > POINT_ROWS {
            return Err(RowCapacity {
                what: "the constraint sources of the time scaling",
                needed,
                capacity: POINT_ROWS,
            });
        }
        let mut set = RowSet {
            sources,
            len,
            eager: Vec::with_capacity(len * 6),
            first: Vec::with_capacity(len + 1),
            slack: Vec::with_capacity(len),
            x_cap: Vec::with_capacity(len),
            u_bounds: Vec::with_capacity(len),
        };
        set.tabulate();
        Ok(set)
    }

    /// Fills the table, folding the sources in their order (as the solver would).
    fn tabulate(&mut self) {
        let mut buf = RowBuf::default();
        for k in 0..self.len {
            self.first.push(self.eager.len());
            let (mut slack, mut cap) = (f64::INFINITY, f64::INFINITY);
            let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
            for s in &self.sources {
                match s.slack(k) {
                    Some(v) => slack = min_keeping_nan(slack, v),
                    None => {
                        buf.clear();
                        s.rows(k, &mut buf);
                        self.eager.extend_from_slice(buf.as_slice());
                    }
                }
                cap = min_keeping_nan(cap, s.x_cap(k));
                let (l, h) = s.u_bounds(k);
                (lo, hi) = (-min_keeping_nan(-lo, -l), min_keeping_nan(hi, h));
            }
            self.slack.push(slack);
            self.x_cap.push(cap);
            self.u_bounds.push((lo, hi));
        }
        self.first.push(self.eager.len());
    }

    /// Points of the leg.
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// The rows at point `k` of the sources without a slack there.
    pub(crate) fn eager_rows(&self, k: usize) -> &[LinearRow] {
        &self.eager[self.first[k]..self.first[k + 1]]
    }

    /// Every source's rows at point `k`, in the sources' order (those without a slack alone
    /// are [`RowSet::eager_rows`]).
    pub(crate) fn all_rows(&self, k: usize, out: &mut RowBuf) {
        for s in &self.sources {
            s.rows(k, out);
        }
    }

    /// Least slack of the sources that have one at point `k` (+∞: none has).
    pub(crate) fn slack(&self, k: usize) -> f64 {
        self.slack[k]
    }

    /// Least bound on ṡ² at point `k` (a NaN bound is kept: it must stop the solver, not
    /// vanish in a minimum).
    pub(crate) fn x_cap(&self, k: usize) -> f64 {
        self.x_cap[k]
    }

    /// Intersection of the sources' bounds on s̈ over the segment from point `k`.
    pub(crate) fn u_bounds(&self, k: usize) -> (f64, f64) {
        self.u_bounds[k]
    }
}

/// min(a, b), NaN if either is (f64::min would drop a NaN).
pub(crate) fn min_keeping_nan(a: f64, b: f64) -> f64 {
    if b < a || b.is_nan() {
        b
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Many(usize);
    impl RowSource for Many {
        fn max_rows(&self) -> usize {
            self.0
        }
        fn rows(&self, _k: usize, out: &mut RowBuf) {
            for _ in 0..self.0 {
                out.push(LinearRow::default());
            }
        }
    }

    #[test]
    fn a_set_whose_rows_could_overflow_is_an_error() {
        let (a, b) = (Many(POINT_ROWS - 1), Many(2));
        let e = RowSet::new(vec![&a, &b], 3).err().expect("too many rows");
        assert_eq!(e.needed, POINT_ROWS + 1);
        assert_eq!(e.capacity, POINT_ROWS);
        assert!(e.to_string().contains("row buffer holds"), "{e}");
        let c = Many(1);
        let set = RowSet::new(vec![&a, &c], 3).expect("fits exactly");
        let mut buf = RowBuf::default();
        set.all_rows(0, &mut buf);
        assert_eq!(buf.as_slice().len(), POINT_ROWS);
    }

    struct Cap(f64, (f64, f64));
    impl RowSource for Cap {
        fn max_rows(&self) -> usize {
            0
        }
        fn rows(&self, _k: usize, _out: &mut RowBuf) {}
        fn x_cap(&self, _k: usize) -> f64 {
            self.0
        }
        fn u_bounds(&self, _k: usize) -> (f64, f64) {
            self.1
        }
    }

    #[test]
    fn bounds_intersect_and_keep_nan() {
        let (a, b) = (Cap(2.0, (-1.0, 3.0)), Cap(1.5, (-2.0, 0.5)));
        let set = RowSet::new(vec![&a, &b], 1).unwrap();
        assert_eq!(set.x_cap(0), 1.5);
        assert_eq!(set.u_bounds(0), (-1.0, 0.5));
        let nan = Cap(f64::NAN, (f64::NAN, 1.0));
        for set in [
            RowSet::new(vec![&a, &nan], 1).unwrap(),
            RowSet::new(vec![&nan, &a], 1).unwrap(),
        ] {
            assert!(set.x_cap(0).is_nan());
            assert!(set.u_bounds(0).0.is_nan());
        }
    }
}
