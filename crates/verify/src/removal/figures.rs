//! A raster's cells in a region classified against the removal targets: the areas cleared,
//! under-ground, untouched and over-ground, and the distribution's 95th percentile and peak.

use plan_format::removal::Influence;
use serde::Serialize;

use super::raster::Raster;
use super::region::Region;

/// The removal every cell should get (nominal passes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Targets {
    /// Least removal that clears a cell.
    pub min: f64,
    /// Most removal before a cell is over-ground.
    pub max: f64,
}

impl Default for Targets {
    /// The scenario's defaults: 0.75 and 1.5.
    fn default() -> Self {
        Targets {
            min: 0.75,
            max: 1.5,
        }
    }
}

/// A class of cells. As an area, `Cleared` includes the over-ground cells; as one cell's
/// class ([`class_of`]), it is min ≤ removal ≤ max.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// Removal ≥ min (over-ground cells included).
    Cleared,
    /// Touched, removal < min.
    Under,
    /// Never under the disc.
    Untouched,
    /// Removal > max.
    Over,
}

/// Verify's removal figures over a region.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RemovalFigures {
    /// The influence function they are for.
    pub influence: Influence,
    /// The targets they are counted against.
    pub targets: Targets,
    /// Side of the raster's cells (m).
    pub cell_m: f64,
    /// Area of the cells whose centres lie in the region (m²).
    pub region_m2: f64,
    /// Cells with removal ≥ min, over-ground ones included (m²).
    pub cleared_m2: f64,
    /// Cells the disc covered with removal < min (m²).
    pub under_m2: f64,
    /// Cells never under the disc (m²).
    pub untouched_m2: f64,
    /// Cells with removal > max (m²).
    pub over_m2: f64,
    /// 95th percentile of the region's cells' removal (nearest rank).
    pub p95: f64,
    /// Largest removal in the region.
    pub peak: f64,
    /// Seconds of contact motion rasterised (the region's or not).
    pub contact_time_s: f64,
}

impl RemovalFigures {
    /// The area of a class (m²).
    pub fn area_m2(&self, class: Class) -> f64 {
        match class {
            Class::Cleared => self.cleared_m2,
            Class::Under => self.under_m2,
            Class::Untouched => self.untouched_m2,
            Class::Over => self.over_m2,
        }
    }

    /// The area of a class as a share of the region (%; 0 for an empty region).
    pub fn percent(&self, class: Class) -> f64 {
        if self.region_m2 > 0.0 {
            100.0 * self.area_m2(class) / self.region_m2
        } else {
            0.0
        }
    }
}

/// The class of cell (i, j): untouched, under, cleared (min ≤ removal ≤ max) or over.
pub fn class_of(raster: &Raster, i: usize, j: usize, targets: Targets) -> Class {
    let v = raster.removal(i, j);
    if !raster.touched(i, j) {
        Class::Untouched
    } else if v < targets.min {
        Class::Under
    } else if v > targets.max {
        Class::Over
    } else {
        Class::Cleared
    }
}

/// Classifies the cells of `raster` whose centres lie in `region`.
pub fn figures(
    raster: &Raster,
    region: &Region,
    targets: Targets,
    influence: Influence,
) -> RemovalFigures {
    let (nx, ny) = raster.size();
    let mut counts = [0usize; 4];
    let mut inside = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            if !region.contains(raster.centre(i, j)) {
                continue;
            }
            inside.push(raster.removal(i, j));
            let class = class_of(raster, i, j, targets);
            counts[class as usize] += 1;
            // An over-ground cell is cleared as well.
            if class == Class::Over {
                counts[Class::Cleared as usize] += 1;
            }
        }
    }
    inside.sort_by(f64::total_cmp);
    let p95 = match inside.len() {
        0 => 0.0,
        n => inside[(0.95 * n as f64).ceil() as usize - 1],
    };
    let area = |class: Class| counts[class as usize] as f64 * raster.cell_m() * raster.cell_m();
    RemovalFigures {
        influence,
        targets,
        cell_m: raster.cell_m(),
        region_m2: inside.len() as f64 * raster.cell_m() * raster.cell_m(),
        cleared_m2: area(Class::Cleared),
        under_m2: area(Class::Under),
        untouched_m2: area(Class::Untouched),
        over_m2: area(Class::Over),
        p95,
        peak: inside.last().copied().unwrap_or(0.0),
        contact_time_s: raster.contact_time_s(),
    }
}
