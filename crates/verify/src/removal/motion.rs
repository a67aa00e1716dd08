//! The disc centre's motion along one segment between two contact samples: straight from
//! one sample's surface position to the next, with the path speed changing linearly in time
//! (the plan's time law: s̈ constant between samples, docs/plan-format.md §6).

/// Path speed below which a segment counts as a rest (m/s).
const AT_REST_M_S: f64 = 1e-12;

/// One segment of contact motion, in surface coordinates.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Segment {
    /// The disc centre at the segment's start (m).
    pub(crate) from: [f64; 2],
    /// Its displacement to the segment's end (m).
    pub(crate) chord: [f64; 2],
    /// Duration (s, > 0).
    pub(crate) dt: f64,
    /// Path speed at the start and at the end (m/s, ≥ 0).
    v0: f64,
    v1: f64,
}

impl Segment {
    /// The segment from `from` (path speed `v0`) to `to` (`v1`) taking `dt` seconds; None
    /// when it takes no time or a value is not finite.
    pub(crate) fn new(from: [f64; 2], to: [f64; 2], v0: f64, v1: f64, dt: f64) -> Option<Self> {
        let finite = from
            .iter()
            .chain(&to)
            .chain(&[v0, v1, dt])
            .all(|x| x.is_finite());
        (finite && dt > 0.0).then(|| Segment {
            from,
            chord: [to[0] - from[0], to[1] - from[1]],
            dt,
            // A negative speed is no motion the time law knows; such a plan fails the
            // time-law check, here it only moves forwards.
            v0: v0.max(0.0),
            v1: v1.max(0.0),
        })
    }

    /// Whether the path speed stays (numerically) zero: the chord, if any, is then crossed
    /// at a uniform pace (a plan that does so breaks the time law, which verify flags).
    fn creeps(&self) -> bool {
        self.v0 + self.v1 <= AT_REST_M_S
    }

    /// Seconds from the start until the fraction `f` ∈ [0, 1] of the chord is covered:
    /// the root of v0·τ + ½·a·τ² = f·L with a = (v1 − v0)/dt and L = ½·(v0 + v1)·dt,
    /// written without cancellation.
    pub(crate) fn time_at(&self, f: f64) -> f64 {
        if f <= 0.0 {
            return 0.0;
        }
        if f >= 1.0 {
            return self.dt;
        }
        if self.creeps() {
            return f * self.dt;
        }
        let (v0, v1) = (self.v0, self.v1);
        let v_at = (v0 * v0 + f * (v1 * v1 - v0 * v0)).max(0.0).sqrt();
        (f * self.dt * (v0 + v1) / (v0 + v_at)).min(self.dt)
    }

    /// The fraction of the chord covered `tau` seconds after the start.
    pub(crate) fn fraction_at(&self, tau: f64) -> f64 {
        let tau = tau.clamp(0.0, self.dt);
        if self.creeps() {
            return tau / self.dt;
        }
        let a = (self.v1 - self.v0) / self.dt;
        let length = 0.5 * (self.v0 + self.v1) * self.dt;
        ((self.v0 * tau + 0.5 * a * tau * tau) / length).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_and_fraction_are_inverse_and_follow_the_time_law() {
        // From rest to 0.25 m/s over 0.01 s: s = ½·25·τ², L = 1.25 mm.
        let seg = Segment::new([0.0, 0.0], [0.00125, 0.0], 0.0, 0.25, 0.01).unwrap();
        for k in 0..=10 {
            let tau = 0.001 * k as f64;
            let f = seg.fraction_at(tau);
            assert!((f - 12.5 * tau * tau / 0.00125).abs() < 1e-12, "{tau}: {f}");
            assert!((seg.time_at(f) - tau).abs() < 1e-12, "{tau}");
        }
        // Decelerating to rest, and at constant speed.
        for (v0, v1) in [(0.2, 0.0), (0.25, 0.25), (0.1, 0.3)] {
            let seg = Segment::new([0.0, 0.0], [0.0, 0.001], v0, v1, 0.002 / (v0 + v1)).unwrap();
            for k in 0..=20 {
                let f = k as f64 / 20.0;
                assert!(
                    (seg.fraction_at(seg.time_at(f)) - f).abs() < 1e-9,
                    "{v0} {v1} {f}"
                );
            }
        }
    }

    #[test]
    fn a_rest_and_a_creep_spread_the_time_evenly() {
        let rest = Segment::new([0.1, 0.2], [0.1, 0.2], 0.0, 0.0, 0.5).unwrap();
        assert_eq!(rest.chord, [0.0, 0.0]);
        assert_eq!(rest.fraction_at(0.3), 0.6);
        let creep = Segment::new([0.0, 0.0], [0.01, 0.0], 0.0, 0.0, 1.0).unwrap();
        assert!((creep.time_at(0.25) - 0.25).abs() < 1e-15);
        assert!(Segment::new([0.0, 0.0], [0.0, 0.0], 0.1, 0.1, 0.0).is_none());
        assert!(Segment::new([f64::NAN, 0.0], [0.0, 0.0], 0.1, 0.1, 1.0).is_none());
    }
}
