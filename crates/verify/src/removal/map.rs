//! Verify's cells against the plan's own map: the plan's pieces drawn on verify's cells (a
//! region cell is its piece's kind where its centre lies inside the piece's rings, cleared
//! elsewhere), and every cell whose class differs from verify's counted as unexplained
//! unless two integrations may honestly round it apart: the plan's map gives verify's class
//! to one of its 8 neighbours (the cell is on the plan's own boundary of that class), or
//! verify's removal there lies within [`THRESHOLD_SLACK`] of the threshold between the two
//! classes (a plateau at a threshold, e.g. Preston's single-pass rows at 0.7507).
//! An area check alone lets a change smaller than the pieces' boundary band pass (one rest
//! of the disc changes at most a disc's area); the map check does not.

use plan_format::removal::{PieceKind, RemovalSummary};
use serde::Serialize;

use super::figures::class_of;
use super::region::winds_around;
use super::{Class, Raster, Region, Targets};

/// How close to a threshold (relative; of `min` for the untouched/under one at 0) verify's
/// removal may lie for the plan's raster to put a cell on its other side: a 1 mm stepping's
/// half step at each end of a 10 cm chord.
pub const THRESHOLD_SLACK: f64 = 0.01;

/// How verify's cells compare with the plan's map.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct MapComparison {
    /// Region cells whose class differs (m²).
    pub differing_m2: f64,
    /// Those of them with no neighbour of verify's class in the plan's map, by verify's
    /// class (m²): what verify finds where the plan's map says otherwise.
    pub unexplained_m2: ByClass,
}

/// An area per cell class (m²; `cleared`: min ≤ removal ≤ max).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct ByClass {
    /// Cleared and not over-ground.
    pub cleared: f64,
    /// Under-ground.
    pub under: f64,
    /// Untouched.
    pub untouched: f64,
    /// Over-ground.
    pub over: f64,
}

impl ByClass {
    /// The area of a class.
    pub fn of(&self, class: Class) -> f64 {
        match class {
            Class::Cleared => self.cleared,
            Class::Under => self.under,
            Class::Untouched => self.untouched,
            Class::Over => self.over,
        }
    }

    fn add(&mut self, class: Class, area: f64) {
        match class {
            Class::Cleared => self.cleared += area,
            Class::Under => self.under += area,
            Class::Untouched => self.untouched += area,
            Class::Over => self.over += area,
        }
    }
}

/// Compares verify's classes of the region's cells with the plan's pieces.
pub(crate) fn compare_map(
    summary: &RemovalSummary,
    raster: &Raster,
    region: &Region,
    targets: Targets,
) -> MapComparison {
    let plan = plan_classes(summary, raster, region);
    let (nx, ny) = raster.size();
    let cell_m2 = raster.cell_m() * raster.cell_m();
    let mut differing = 0usize;
    let mut unexplained = ByClass::default();
    for j in 0..ny {
        for i in 0..nx {
            let Some(theirs) = plan[j * nx + i] else {
                continue;
            };
            let ours = class_of(raster, i, j, targets);
            if ours == theirs {
                continue;
            }
            differing += 1;
            let near = (j.saturating_sub(1)..=(j + 1).min(ny - 1)).any(|jj| {
                (i.saturating_sub(1)..=(i + 1).min(nx - 1))
                    .any(|ii| plan[jj * nx + ii] == Some(ours))
            });
            if !near && !at_threshold(raster.removal(i, j), ours, theirs, targets) {
                unexplained.add(ours, cell_m2);
            }
        }
    }
    MapComparison {
        differing_m2: differing as f64 * cell_m2,
        unexplained_m2: unexplained,
    }
}

/// Whether a cell of removal `v` that verify puts in class `ours` and the plan in `theirs`
/// lies within [`THRESHOLD_SLACK`] of the one threshold between them.
fn at_threshold(v: f64, ours: Class, theirs: Class, targets: Targets) -> bool {
    let rank = |c: Class| -> u8 {
        match c {
            Class::Untouched => 0,
            Class::Under => 1,
            Class::Cleared => 2,
            Class::Over => 3,
        }
    };
    let (a, b) = (rank(ours), rank(theirs));
    if a.abs_diff(b) != 1 {
        return false;
    }
    let threshold = match a.min(b) {
        0 => 0.0,
        1 => targets.min,
        _ => targets.max,
    };
    (v - threshold).abs() <= THRESHOLD_SLACK * threshold.max(targets.min)
}

/// The plan's class of every cell of the raster (None outside the region).
fn plan_classes(summary: &RemovalSummary, raster: &Raster, region: &Region) -> Vec<Option<Class>> {
    let (nx, ny) = raster.size();
    let mut classes: Vec<Option<Class>> = (0..ny)
        .flat_map(|j| (0..nx).map(move |i| (i, j)))
        .map(|(i, j)| {
            region
                .contains(raster.centre(i, j))
                .then_some(Class::Cleared)
        })
        .collect();
    for piece in &summary.pieces {
        let Some((outer, holes)) = piece.rings.split_first() else {
            continue;
        };
        let class = match piece.kind {
            PieceKind::Under => Class::Under,
            PieceKind::Untouched => Class::Untouched,
            PieceKind::Over => Class::Over,
        };
        let Some(((i0, i1), (j0, j1))) = raster.cells_in_box(&bounding_box(outer)) else {
            continue;
        };
        for j in j0..=j1 {
            for i in i0..=i1 {
                let c = raster.centre(i, j);
                let k = j * nx + i;
                if classes[k].is_some()
                    && winds_around(outer, c)
                    && !holes.iter().any(|h| winds_around(h, c))
                {
                    classes[k] = Some(class);
                }
            }
        }
    }
    classes
}

/// [u_min, v_min, u_max, v_max] of a ring.
fn bounding_box(ring: &[[f64; 2]]) -> [f64; 4] {
    ring.iter().fold(
        [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ],
        |b, p| {
            [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ]
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::removal::{figures, Influence, Tool};
    use plan_format::removal::RemovalSummary;

    const TARGETS: Targets = Targets {
        min: 0.75,
        max: 1.5,
    };

    #[test]
    fn a_threshold_plateau_is_explained_a_jump_of_classes_is_not() {
        let t = TARGETS;
        assert!(at_threshold(0.7507, Class::Cleared, Class::Under, t));
        assert!(!at_threshold(0.80, Class::Cleared, Class::Under, t));
        assert!(at_threshold(1.51, Class::Over, Class::Cleared, t));
        assert!(at_threshold(0.005, Class::Under, Class::Untouched, t));
        assert!(!at_threshold(0.05, Class::Under, Class::Untouched, t));
        // Two thresholds apart: never rounding.
        assert!(!at_threshold(0.7501, Class::Cleared, Class::Untouched, t));
        assert!(!at_threshold(1.5001, Class::Over, Class::Under, t));
    }

    #[test]
    fn cells_the_plans_map_calls_otherwise_away_from_its_boundaries_are_counted() {
        // A disc at rest 0.8 s (1.0 under it) in a 0.4 m square; the plan claims no piece.
        let mut raster = Raster::new([-0.2, -0.2, 0.2, 0.2], 0.005).unwrap();
        let at = |t: f64| plan_format::plan::Sample::tool_motion(t, [0.0; 3], 0.0, true);
        let tool = Tool {
            radius_m: 0.1,
            reference_speed_m_s: 0.25,
            influence: Influence::Uniform,
        };
        raster.add_contact_motion(&[at(0.0), at(0.8)], &|p| [p[0], p[1]], &tool);
        let region = Region {
            bounds: [-0.2, -0.2, 0.2, 0.2],
            outline: None,
            keep_outs: vec![],
        };
        let f = figures(&raster, &region, TARGETS, Influence::Uniform);
        let summary = RemovalSummary {
            influence: Influence::Uniform,
            min: 0.75,
            max: 1.5,
            cell_m: 0.005,
            region_m2: f.region_m2,
            cleared_m2: f.region_m2,
            under_m2: 0.0,
            untouched_m2: 0.0,
            over_m2: 0.0,
            p95: 1.0,
            peak: 1.0,
            pieces: vec![],
        };
        let m = compare_map(&summary, &raster, &region, TARGETS);
        // Every untouched cell is one the plan calls cleared, none next to a plan's untouched.
        assert!(
            (m.unexplained_m2.untouched - f.untouched_m2).abs() < 1e-12,
            "{m:?} {f:?}"
        );
        assert!((m.differing_m2 - f.untouched_m2).abs() < 1e-12);
        assert_eq!(m.unexplained_m2.cleared + m.unexplained_m2.over, 0.0);
    }
}
