//! A zigzag corner in contact rounded off: a quintic Bézier curve from a point on the incoming
//! leg to a point on the outgoing one, tangent to both and with zero curvature at both ends,
//! so that the path's direction and curvature (and the joint path's q′ and q″) are continuous
//! where it meets the straight legs and the tool need not stop there (spec §7c, "Corners").
//! Travelled by arc length.

use nalgebra::Vector3;

/// Where the inner control points sit, as a share of the setback: the value that makes the
/// greatest curvature of a 90° blend least (44/m for a 1 cm corner tolerance, against 46/m at
/// 1/3 and 61/m at 1/4), 0.376 of the setback from the corner at its middle.
const INNER: f64 = 0.3;
/// Intervals of the arc-length table.
const TABLE: usize = 64;
/// Gauss–Legendre nodes and weights on [0, 1] (5 points: exact for polynomials of degree 9).
const GL: [(f64, f64); 5] = [
    (0.046_910_077_030_668, 0.118_463_442_528_095),
    (0.230_765_344_947_158, 0.239_314_335_249_683),
    (0.5, 0.284_444_444_444_444),
    (0.769_234_655_052_842, 0.239_314_335_249_683),
    (0.953_089_922_969_332, 0.118_463_442_528_095),
];

/// The rounded corner.
#[derive(Debug, Clone, PartialEq)]
pub struct Blend {
    ctrl: [Vector3<f64>; 6],
    /// Arc length at t = k / TABLE.
    table: Vec<f64>,
}

impl Blend {
    /// The blend of the corner at `corner` between the incoming direction `t_in` and the
    /// outgoing `t_out` (unit), starting `setback` before the corner on the incoming leg and
    /// ending as far after it on the outgoing one.
    pub fn new(
        corner: &Vector3<f64>,
        t_in: &Vector3<f64>,
        t_out: &Vector3<f64>,
        setback: f64,
    ) -> Blend {
        let a = corner - t_in * setback;
        let b = corner + t_out * setback;
        let k = INNER * setback;
        let ctrl = [
            a,
            a + t_in * k,
            a + t_in * (2.0 * k),
            b - t_out * (2.0 * k),
            b - t_out * k,
            b,
        ];
        let mut blend = Blend {
            ctrl,
            table: vec![0.0; TABLE + 1],
        };
        for i in 0..TABLE {
            let (t0, t1) = (i as f64 / TABLE as f64, (i + 1) as f64 / TABLE as f64);
            blend.table[i + 1] = blend.table[i] + blend.arc(t0, t1);
        }
        blend
    }

    /// How far before (and after) a corner between unit directions `t_in` and `t_out` the
    /// blend starts so that it passes within `tolerance` of the corner: the curve scales
    /// with the setback, so one unit blend measures it.
    pub fn setback_for(t_in: &Vector3<f64>, t_out: &Vector3<f64>, tolerance: f64) -> f64 {
        let unit = Blend::new(&Vector3::zeros(), t_in, t_out, 1.0);
        let closest = (0..=200)
            .map(|k| unit.point(k as f64 / 200.0).norm())
            .fold(f64::INFINITY, f64::min);
        if closest > 1e-9 {
            tolerance / closest
        } else {
            0.0 // straight on: nothing to round
        }
    }

    /// The curve's length (m).
    pub fn length(&self) -> f64 {
        self.table[TABLE]
    }

    /// The point at arc length `s` from the start and the unit tangent there.
    pub fn at(&self, s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let s = s.clamp(0.0, self.length());
        let k = self.table.partition_point(|&l| l <= s).clamp(1, TABLE) - 1;
        let t0 = k as f64 / TABLE as f64;
        // Newton on the arc length from the table's knot below (the speed varies little
        // within one interval: three steps reach rounding).
        let mut t = t0 + (s - self.table[k]) / self.speed(t0).max(1e-12);
        for _ in 0..4 {
            let err = self.table[k] + self.arc(t0, t) - s;
            t -= err / self.speed(t).max(1e-12);
        }
        let t = t.clamp(0.0, 1.0);
        (self.point(t), self.derivative(t).normalize())
    }

    fn point(&self, t: f64) -> Vector3<f64> {
        let c = &self.ctrl;
        let u = 1.0 - t;
        let b = [
            u.powi(5),
            5.0 * t * u.powi(4),
            10.0 * t * t * u.powi(3),
            10.0 * t.powi(3) * u * u,
            5.0 * t.powi(4) * u,
            t.powi(5),
        ];
        (0..6).map(|i| c[i] * b[i]).sum()
    }

    fn derivative(&self, t: f64) -> Vector3<f64> {
        let c = &self.ctrl;
        let u = 1.0 - t;
        let b = [
            u.powi(4),
            4.0 * t * u.powi(3),
            6.0 * t * t * u * u,
            4.0 * t.powi(3) * u,
            t.powi(4),
        ];
        (0..5).map(|i| (c[i + 1] - c[i]) * (5.0 * b[i])).sum()
    }

    fn speed(&self, t: f64) -> f64 {
        self.derivative(t).norm()
    }

    /// Arc length from parameter `t0` to `t1`.
    fn arc(&self, t0: f64, t1: f64) -> f64 {
        let h = t1 - t0;
        GL.iter()
            .map(|(x, w)| w * self.speed(t0 + h * x))
            .sum::<f64>()
            * h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn right_angle() -> (Vector3<f64>, Vector3<f64>) {
        (Vector3::x(), Vector3::y())
    }

    #[test]
    fn the_blend_keeps_the_tolerance_and_meets_both_legs_tangentially() {
        let (ti, to) = right_angle();
        let corner = Vector3::new(0.3, 1.2, 0.5);
        let setback = Blend::setback_for(&ti, &to, 0.01);
        assert!((setback - 0.01 / 0.376).abs() < 1e-3 * setback, "{setback}");
        let b = Blend::new(&corner, &ti, &to, setback);
        let (p0, t0) = b.at(0.0);
        let (p1, t1) = b.at(b.length());
        assert!((p0 - (corner - ti * setback)).norm() < 1e-12);
        assert!((p1 - (corner + to * setback)).norm() < 1e-12);
        assert!((t0 - ti).norm() < 1e-12 && (t1 - to).norm() < 1e-12);
        let closest = (0..=1000)
            .map(|k| (b.at(b.length() * k as f64 / 1000.0).0 - corner).norm())
            .fold(f64::INFINITY, f64::min);
        assert!((closest - 0.01).abs() < 1e-5, "{closest}");
    }

    #[test]
    fn arc_length_is_the_distance_travelled() {
        let (ti, to) = right_angle();
        let b = Blend::new(&Vector3::zeros(), &ti, &to, 0.03);
        // Chords of 1e-5 m sum to the length; each step's chord equals its arc length.
        let n = 10_000;
        let h = b.length() / n as f64;
        let mut sum = 0.0;
        for k in 0..n {
            let (a, _) = b.at(h * k as f64);
            let (c, _) = b.at(h * (k + 1) as f64);
            let chord = (c - a).norm();
            assert!((chord - h).abs() < 1e-9 * h.max(1e-3), "{chord} vs {h}");
            sum += chord;
        }
        assert!((sum - b.length()).abs() < 1e-9);
    }

    #[test]
    fn curvature_vanishes_at_the_ends_and_is_bounded_inside() {
        let (ti, to) = right_angle();
        let setback = Blend::setback_for(&ti, &to, 0.01);
        let b = Blend::new(&Vector3::zeros(), &ti, &to, setback);
        let h = 1e-4;
        let curvature = |s: f64| {
            let (_, a) = b.at(s);
            let (_, c) = b.at(s + h);
            (c - a).norm() / h
        };
        assert!(curvature(0.0) < 0.5, "{}", curvature(0.0));
        assert!(curvature(b.length() - h) < 0.5);
        let peak = (0..400)
            .map(|k| curvature(b.length() * k as f64 / 400.0))
            .fold(0.0, f64::max);
        assert!(peak > 40.0 && peak < 48.0, "{peak}");
    }
}
