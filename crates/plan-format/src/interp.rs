//! State between two plan samples of one leg: the time law (constant s̈ on a segment) and
//! the joint path by quintic Hermite interpolation of q, q′, q″ in s.

use kinematics::{joint_vector, JointVector};

use crate::plan::Sample;

/// Joint position, dq/ds, d²q/ds² at fraction `f` ∈ [0, 1] of a segment of length `ds`
/// whose ends have (q0, d0, dd0) and (q1, d1, dd1).
#[allow(clippy::too_many_arguments)]
pub fn hermite5(
    q0: &JointVector,
    d0: &JointVector,
    dd0: &JointVector,
    q1: &JointVector,
    d1: &JointVector,
    dd1: &JointVector,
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
    let (a1, b1, c1) = (d0 * ds, dd0 * (ds * ds), q1);
    let (a2, b2) = (d1 * ds, dd1 * (ds * ds));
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
    hermite5(
        &joint_vector(&a.q),
        &joint_vector(&a.dq_ds),
        &joint_vector(&a.d2q_ds2),
        &joint_vector(&b.q),
        &joint_vector(&b.dq_ds),
        &joint_vector(&b.d2q_ds2),
        seg.max(1e-12),
        f,
    )
}
