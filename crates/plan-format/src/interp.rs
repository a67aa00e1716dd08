//! State between two plan samples of one leg: the time law (constant s̈ on a segment) and
//! the joint path by quintic Hermite interpolation of q, q′, q″ in s.

use kinematics::{joint_vector, JointVector};

use crate::plan::Sample;

/// One end of a segment of the joint path: the joints and their first two derivatives in s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knot {
    /// The joints.
    pub q: JointVector,
    /// dq/ds.
    pub dq: JointVector,
    /// d²q/ds².
    pub ddq: JointVector,
}

/// Joint position, dq/ds, d²q/ds² at fraction `f` ∈ [0, 1] of a segment of length `ds`
/// from `start` to `end`.
pub fn quintic_hermite(
    start: &Knot,
    end: &Knot,
    ds: f64,
    f: f64,
) -> (JointVector, JointVector, JointVector) {
    let t = f;
    let (t2, t3, t4, t5) = (t * t, t * t * t, t.powi(4), t.powi(5));
    // Quintic Hermite basis on [0, 1] (value, first, second derivative at each end).
    let h = [
        1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5,
        t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
        0.5 * t2 - 1.5 * t3 + 1.5 * t4 - 0.5 * t5,
        10.0 * t3 - 15.0 * t4 + 6.0 * t5,
        -4.0 * t3 + 7.0 * t4 - 3.0 * t5,
        0.5 * t3 - t4 + 0.5 * t5,
    ];
    let dh = [
        -30.0 * t2 + 60.0 * t3 - 30.0 * t4,
        1.0 - 18.0 * t2 + 32.0 * t3 - 15.0 * t4,
        t - 4.5 * t2 + 6.0 * t3 - 2.5 * t4,
        30.0 * t2 - 60.0 * t3 + 30.0 * t4,
        -12.0 * t2 + 28.0 * t3 - 15.0 * t4,
        1.5 * t2 - 4.0 * t3 + 2.5 * t4,
    ];
    let ddh = [
        -60.0 * t + 180.0 * t2 - 120.0 * t3,
        -36.0 * t + 96.0 * t2 - 60.0 * t3,
        1.0 - 9.0 * t + 18.0 * t2 - 10.0 * t3,
        60.0 * t - 180.0 * t2 + 120.0 * t3,
        -24.0 * t + 84.0 * t2 - 60.0 * t3,
        3.0 * t - 12.0 * t2 + 10.0 * t3,
    ];
    // Scale the derivative data to the unit interval: d/df = ds · d/ds.
    let q0 = &start.q;
    let (a1, b1, c1) = (start.dq * ds, start.ddq * (ds * ds), &end.q);
    let (a2, b2) = (end.dq * ds, end.ddq * (ds * ds));
    let comb = |w: &[f64; 6]| q0 * w[0] + a1 * w[1] + b1 * w[2] + c1 * w[3] + a2 * w[4] + b2 * w[5];
    (comb(&h), comb(&dh) / ds, comb(&ddh) / (ds * ds))
}

/// Path position offset and speed after time τ from a sample with speed `sd` and
/// segment acceleration `sdd`.
pub fn advance(sd: f64, sdd: f64, tau: f64) -> (f64, f64) {
    (sd * tau + 0.5 * sdd * tau * tau, (sd + sdd * tau).max(0.0))
}

/// Time to cover `ds` from speed `sd0` to `sd1` at constant acceleration.
pub fn segment_time(ds: f64, sd0: f64, sd1: f64) -> f64 {
    2.0 * ds / (sd0 + sd1)
}

/// Joint state `offset` metres of path past sample `a`, towards sample `b` of the same leg.
pub fn between_samples(
    a: &Sample,
    b: &Sample,
    offset: f64,
) -> (JointVector, JointVector, JointVector) {
    let seg = b.s - a.s;
    let f = if seg > 0.0 {
        (offset / seg).clamp(0.0, 1.0)
    } else {
        0.0
    };
    quintic_hermite(&Knot::from(a), &Knot::from(b), seg.max(1e-12), f)
}

/// A sample's joint state as a segment end.
impl From<&Sample> for Knot {
    fn from(s: &Sample) -> Knot {
        Knot {
            q: joint_vector(&s.q),
            dq: joint_vector(&s.dq_ds),
            ddq: joint_vector(&s.d2q_ds2),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn knot(seed: f64) -> Knot {
        Knot {
            q: JointVector::from_fn(|i, _| seed + i as f64),
            dq: JointVector::from_fn(|i, _| seed * 0.5 - i as f64),
            ddq: JointVector::from_fn(|i, _| seed * 0.25 + 2.0 * i as f64),
        }
    }

    fn assert_near(x: &JointVector, y: &JointVector, tol: f64) {
        assert!((x - y).amax() < tol, "{x} vs {y}");
    }

    #[test]
    fn the_interpolant_meets_both_knots() {
        let (a, b, ds) = (knot(0.3), knot(-1.7), 0.4);
        for (f, k) in [(0.0, &a), (1.0, &b)] {
            let (q, dq, ddq) = quintic_hermite(&a, &b, ds, f);
            assert_near(&q, &k.q, 1e-12);
            assert_near(&dq, &k.dq, 1e-12);
            assert_near(&ddq, &k.ddq, 1e-9);
        }
    }
}
