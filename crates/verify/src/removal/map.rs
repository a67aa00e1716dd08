//! Verify's cells against the plan's own map: the plan's pieces drawn on verify's cells (a
//! region cell is its piece's kind where its centre lies inside the piece's rings, cleared
//! elsewhere), and every cell whose class differs from verify's counted as unexplained
//! unless the plan's map gives verify's class to one of its 8 neighbours: a cell on the
//! plan's own boundary of that class, where two integrations may round a threshold apart.
//! An area check alone lets a change smaller than the pieces' boundary band pass (one rest
//! of the disc changes at most a disc's area); the map check does not.

use plan_format::removal::{PieceKind, RemovalSummary};
use serde::Serialize;

use super::figures::class_of;
use super::region::winds_around;
use super::{Class, Raster, Region, Targets};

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
            if !near {
                unexplained.add(ours, cell_m2);
            }
        }
    }
    MapComparison {
        differing_m2: differing as f64 * cell_m2,
        unexplained_m2: unexplained,
    }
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
