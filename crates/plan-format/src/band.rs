//! A force band: a plan made for every normal force and friction coefficient in a box, not
//! one value of each (docs/robust-band.md). What the box's corners are is part of the file's
//! meaning, so the planner (which keeps the rows of every corner) and verify (which evaluates
//! the ZMP at every corner) read it from here.

use serde::{Deserialize, Serialize};

/// The box [F_lo, F_hi] × [μ_lo, μ_hi] a plan holds for.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ForceBand {
    /// Normal force F_N, low and high (N).
    pub normal_force_n: [f64; 2],
    /// Coulomb friction coefficient μ, low and high.
    pub friction_coefficient: [f64; 2],
}

/// One process state of a band at which every row takes its extreme.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Corner {
    /// Normal force F_N (N).
    pub normal_force_n: f64,
    /// Friction coefficient μ.
    pub friction_coefficient: f64,
    /// False for the disc off the surface (no force, no friction and no disc torque), a
    /// band's extra case when it reaches F = 0.
    pub contact: bool,
}

impl ForceBand {
    /// The nominal state the samples report: the box's centre.
    pub fn centre(&self) -> (f64, f64) {
        let mid = |[lo, hi]: [f64; 2]| 0.5 * (lo + hi);
        (mid(self.normal_force_n), mid(self.friction_coefficient))
    }

    /// The corners of the box (each once: a band of zero width has one value; at F = 0
    /// friction is μ·0 whatever μ), then, when the band reaches F = 0, the disc off the
    /// surface. Every row is affine in F for fixed μ and in μ for fixed F, so its extremes
    /// over the box are among these.
    pub fn corners(&self) -> Vec<Corner> {
        let mut out: Vec<Corner> = Vec::with_capacity(5);
        for f in distinct(self.normal_force_n) {
            let mus = if f == 0.0 {
                vec![self.friction_coefficient[0]]
            } else {
                distinct(self.friction_coefficient)
            };
            for mu in mus {
                out.push(Corner {
                    normal_force_n: f,
                    friction_coefficient: mu,
                    contact: true,
                });
            }
        }
        if self.normal_force_n[0] == 0.0 {
            out.push(Corner {
                normal_force_n: 0.0,
                friction_coefficient: 0.0,
                contact: false,
            });
        }
        out
    }
}

fn distinct([lo, hi]: [f64; 2]) -> Vec<f64> {
    if lo == hi {
        vec![lo]
    } else {
        vec![lo, hi]
    }
}

/// The worst over one corner of a band plan (the same quantities as the plan's summary for
/// its nominal state).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CornerSummary {
    /// The corner.
    #[serde(flatten)]
    pub corner: Corner,
    /// Smallest longitudinal margin over the samples (%).
    pub min_s_long: f64,
    /// Smallest lateral margin over the samples (%).
    pub min_s_lat: f64,
    /// Smallest longitudinal stop margin over the samples (%).
    pub min_stop_s_long: f64,
    /// Smallest lateral stop margin over the samples (%).
    pub min_stop_s_lat: f64,
    /// Largest |τ_i| / effort_i over the samples.
    pub max_torque_ratio: f64,
    /// Smallest vertical ground reaction over the samples (N).
    pub min_normal_force_n: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn listed(b: &ForceBand) -> Vec<(f64, f64, bool)> {
        let c = b.corners();
        c.iter()
            .map(|c| (c.normal_force_n, c.friction_coefficient, c.contact))
            .collect()
    }

    #[test]
    fn corners_of_boxes() {
        let b = ForceBand {
            normal_force_n: [70.0, 110.0],
            friction_coefficient: [0.2, 0.4],
        };
        let all = [(70.0, 0.2), (70.0, 0.4), (110.0, 0.2), (110.0, 0.4)];
        assert_eq!(listed(&b), all.map(|(f, m)| (f, m, true)));
        assert_eq!(b.centre(), (90.0, 0.5 * (0.2 + 0.4)));
        // At F = 0 friction vanishes whatever μ; the disc off the surface comes last.
        let lost = ForceBand {
            normal_force_n: [0.0, 110.0],
            friction_coefficient: [0.3, 0.3],
        };
        let expected = [(0.0, 0.3, true), (110.0, 0.3, true), (0.0, 0.0, false)];
        assert_eq!(listed(&lost), expected);
    }
}
