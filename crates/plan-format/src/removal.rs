//! The removal map's figures as a plan reports them (docs/removal.md): how much of the region
//! the disc clears, under-grinds, leaves untouched or over-grinds, each piece with its outline.

use serde::{Deserialize, Serialize};

/// How the removal rate is spread under the disc.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Influence {
    /// Uniform under the disc: removal ∝ time under it.
    #[default]
    Uniform,
    /// Preston's law with the rate ∝ distance from the disc centre (a flat disc spinning much
    /// faster than it travels).
    Preston,
}

impl Influence {
    /// Its name in files.
    pub fn name(self) -> &'static str {
        match self {
            Influence::Uniform => "uniform",
            Influence::Preston => "preston",
        }
    }
}

/// Side of a raster cell (m): the removal map's resolution.
pub const REMOVAL_CELL_M: f64 = 0.005;

/// What a piece of the region got.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PieceKind {
    /// Touched, but less than the minimum removal.
    Under,
    /// Never under the disc.
    Untouched,
    /// More than the maximum removal.
    Over,
}

/// A connected piece of under-, un- or over-ground cells.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RemovalPiece {
    /// What it got.
    pub kind: PieceKind,
    /// Its outline along the raster's cell edges, counter-clockwise, in surface coordinates
    /// (m), then the outlines of its holes (clockwise): `rings[0]` is the outer one.
    pub rings: Vec<Vec<[f64; 2]>>,
    /// Its area (m²): its cells'.
    pub area_m2: f64,
    /// The largest (over) or smallest (under, untouched) removal in it.
    pub extreme: f64,
    /// Why, in words.
    pub reason: String,
}

impl RemovalPiece {
    /// Length of all its rings (m).
    pub fn boundary_m(&self) -> f64 {
        self.rings
            .iter()
            .map(|ring| {
                (0..ring.len())
                    .map(|i| {
                        let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                        ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
                    })
                    .sum::<f64>()
            })
            .sum()
    }
}

/// The removal over the region: the areas by class and the pieces that are not cleared or
/// over-ground. 1.0 is the centre line of one straight pass at the tool speed limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RemovalSummary {
    /// The influence function the figures are for.
    pub influence: Influence,
    /// The least removal that counts as cleared (`process.removal_min`).
    pub min: f64,
    /// The most removal before a cell counts as over-ground (`process.removal_max`).
    pub max: f64,
    /// Side of the raster's cells (m).
    pub cell_m: f64,
    /// Area of the region's cells (m²).
    pub region_m2: f64,
    /// Cells with removal ≥ `min` (over-ground ones included, m²).
    pub cleared_m2: f64,
    /// Cells touched with removal < `min` (m²).
    pub under_m2: f64,
    /// Cells never under the disc (m²).
    pub untouched_m2: f64,
    /// Cells with removal > `max` (m²).
    pub over_m2: f64,
    /// The 95th percentile of the removal over the region's cells.
    pub p95: f64,
    /// The largest removal in the region.
    pub peak: f64,
    /// The under-, un- and over-ground pieces.
    pub pieces: Vec<RemovalPiece>,
}

impl RemovalSummary {
    /// `cleared_m2` as a share of the region (%).
    pub fn cleared_percent(&self) -> f64 {
        percent(self.cleared_m2, self.region_m2)
    }

    /// `over_m2` as a share of the region (%).
    pub fn over_percent(&self) -> f64 {
        percent(self.over_m2, self.region_m2)
    }

    /// The figures in one line, as the CLI prints them: "cleared 79.1 % (≥ 0.75), under
    /// 16.1 %, untouched 4.8 %, over 12.2 % (> 1.5); p95 1.85, peak 2.32".
    pub fn figures_line(&self) -> String {
        let of = |a: f64| percent(a, self.region_m2);
        format!(
            "cleared {:.1} % (≥ {}), under {:.1} %, untouched {:.1} %, over {:.1} % (> {}); p95 {:.2}, peak {:.2}",
            of(self.cleared_m2),
            self.min,
            of(self.under_m2),
            of(self.untouched_m2),
            of(self.over_m2),
            self.max,
            self.p95,
            self.peak
        )
    }
}

fn percent(a: f64, of: f64) -> f64 {
    if of > 0.0 {
        100.0 * a / of
    } else {
        0.0
    }
}
