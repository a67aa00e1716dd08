//! Verify's removal map of a plan against the figures the plan reports
//! (`summary.removal`): each area within the pieces' boundary length × the cell size, the
//! pieces consistent with the areas they claim.

use plan_format::plan::Plan;
use plan_format::removal::{PieceKind, RemovalPiece, RemovalSummary, REMOVAL_CELL_M};
use serde::Serialize;

use super::map::{compare_map, MapComparison};
use super::MAX_CELLS;
use super::{check_targets, figures, raster_of, Class, RemovalError, RemovalFigures, Targets};
use crate::VerifyReport;

/// How much of the region may differ from the plan's map away from the plan's own
/// boundaries (m²): 16 cells, a 2 cm square, for isolated cells whose removal lies within
/// the two integrations' difference of a threshold at a local extreme.
pub const MAP_TOLERANCE_M2: f64 = 16.0 * REMOVAL_CELL_M * REMOVAL_CELL_M + 1e-12;

/// One area as verify measured it and as the plan reports it.
#[derive(Debug, Clone, Serialize)]
pub struct AreaCheck {
    /// `region`, `cleared`, `under`, `untouched` or `over`.
    pub class: &'static str,
    /// Verify's area (m²).
    pub verify_m2: f64,
    /// The plan's (m²).
    pub plan_m2: f64,
}

impl AreaCheck {
    /// |verify − plan| (m²).
    pub fn difference_m2(&self) -> f64 {
        (self.verify_m2 - self.plan_m2).abs()
    }
}

/// The removal check of a plan that reports its removal.
#[derive(Debug, Clone, Serialize)]
pub struct RemovalCheck {
    /// Verify's figures, for the influence and targets the plan reports them for (None:
    /// no raster could be made, `problem` says why).
    pub figures: Option<RemovalFigures>,
    /// Why there are no figures.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub problem: Option<String>,
    /// Σ of the ring lengths of the plan's pieces (m).
    pub boundary_m: f64,
    /// How far each area may differ: `boundary_m` × 5 mm + 1e-9 (m²).
    pub tolerance_m2: f64,
    /// The areas compared.
    pub areas: Vec<AreaCheck>,
    /// Verify's cells against the plan's pieces.
    pub map: Option<MapComparison>,
}

/// Checks `plan.summary.removal` against verify's own raster of the plan's contact motion
/// (None, and nothing checked, for a plan without one: a replanned remainder).
pub(crate) fn check_plan(plan: &Plan, rep: &mut VerifyReport) -> Option<RemovalCheck> {
    let summary = plan.summary.removal.as_ref()?;
    if (summary.cell_m - REMOVAL_CELL_M).abs() > 1e-12 {
        rep.flag("removal-cell", 0, 0.0, summary.cell_m, REMOVAL_CELL_M);
    }
    let boundary_m: f64 = summary.pieces.iter().map(RemovalPiece::boundary_m).sum();
    let tolerance_m2 = boundary_m * REMOVAL_CELL_M + 1e-9;
    check_pieces(summary, boundary_m, rep);
    let targets = Targets {
        min: summary.min,
        max: summary.max,
    };
    let mut check = RemovalCheck {
        figures: None,
        problem: None,
        boundary_m,
        tolerance_m2,
        areas: Vec::new(),
        map: None,
    };
    let rasterised = check_targets(targets).and_then(|_| raster_of(plan, summary.influence));
    let (raster, region) = match rasterised {
        Ok(r) => r,
        Err(e) => {
            flag_no_raster(&e, summary, rep);
            check.problem = Some(e.to_string());
            return Some(check);
        }
    };
    let figures = figures(&raster, &region, targets, summary.influence);
    let map = compare_map(summary, &raster, &region, targets);
    flag_off_map(&map, rep);
    check.map = Some(map);
    check.areas = compare_areas(&figures, summary, tolerance_m2, rep);
    check.figures = Some(figures);
    Some(check)
}

/// Why there is no raster, as a violation.
fn flag_no_raster(e: &RemovalError, summary: &RemovalSummary, rep: &mut VerifyReport) {
    let (kind, value, limit) = match e {
        RemovalError::Targets(_) => ("removal-targets", summary.min, summary.max),
        RemovalError::TooLarge { cells } => ("removal-raster", *cells as f64, MAX_CELLS as f64),
        _ => ("removal-raster", 0.0, 0.0),
    };
    rep.flag(kind, 0, 0.0, value, limit);
}

/// `removal-map-<class>` where verify finds more of a class off the plan's map than the
/// tolerance.
fn flag_off_map(map: &MapComparison, rep: &mut VerifyReport) {
    for (kind, class) in [
        ("removal-map-cleared", Class::Cleared),
        ("removal-map-under", Class::Under),
        ("removal-map-untouched", Class::Untouched),
        ("removal-map-over", Class::Over),
    ] {
        let misplaced = map.unexplained_m2.of(class);
        if !within(misplaced, 0.0, MAP_TOLERANCE_M2) {
            rep.flag_within(kind, misplaced, 0.0, MAP_TOLERANCE_M2);
        }
    }
}

/// Each area of verify's against the plan's, flagged beyond `tolerance_m2`.
fn compare_areas(
    figures: &RemovalFigures,
    summary: &RemovalSummary,
    tolerance_m2: f64,
    rep: &mut VerifyReport,
) -> Vec<AreaCheck> {
    let classes = [
        ("region", None),
        ("cleared", Some(Class::Cleared)),
        ("under", Some(Class::Under)),
        ("untouched", Some(Class::Untouched)),
        ("over", Some(Class::Over)),
    ];
    classes
        .into_iter()
        .map(|(name, class)| {
            let (verify_m2, plan_m2) = match class {
                None => (figures.region_m2, summary.region_m2),
                Some(c) => (figures.area_m2(c), reported(summary, c)),
            };
            if !within(verify_m2, plan_m2, tolerance_m2) {
                rep.flag_within(kind_of(name), verify_m2, plan_m2, tolerance_m2);
            }
            AreaCheck {
                class: name,
                verify_m2,
                plan_m2,
            }
        })
        .collect()
}

/// |a − b| ≤ `tolerance`, and false where either is NaN.
fn within(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance
}

/// The violation kind of a class's area.
fn kind_of(class: &str) -> &'static str {
    match class {
        "region" => "removal-region",
        "cleared" => "removal-cleared",
        "under" => "removal-under",
        "untouched" => "removal-untouched",
        _ => "removal-over",
    }
}

/// The plan's area of a class.
fn reported(summary: &RemovalSummary, class: Class) -> f64 {
    match class {
        Class::Cleared => summary.cleared_m2,
        Class::Under => summary.under_m2,
        Class::Untouched => summary.untouched_m2,
        Class::Over => summary.over_m2,
    }
}

/// The pieces add up to the areas of their kinds, each piece's rings enclose its area, and
/// no ring is longer than its cells' edges could be: the tolerance the pieces set is what
/// the plan's own map gives, not inflated (`removal-pieces`).
fn check_pieces(summary: &RemovalSummary, boundary_m: f64, rep: &mut VerifyReport) {
    let kinds = [
        (PieceKind::Under, summary.under_m2),
        (PieceKind::Untouched, summary.untouched_m2),
        (PieceKind::Over, summary.over_m2),
    ];
    let mut pieces_m2 = 0.0;
    for (kind, area) in kinds {
        let sum: f64 = summary
            .pieces
            .iter()
            .filter(|p| p.kind == kind)
            .map(|p| p.area_m2)
            .sum();
        pieces_m2 += sum;
        if !within(sum, area, 1e-9 + 1e-9 * area.abs()) {
            rep.flag("removal-pieces", 0, 0.0, sum, area);
        }
    }
    for p in &summary.pieces {
        let enclosed = enclosed_m2(&p.rings);
        if !within(enclosed, p.area_m2, 1e-9 + 1e-6 * p.area_m2.abs()) {
            rep.flag("removal-pieces", 0, 0.0, enclosed, p.area_m2);
        }
    }
    // A piece of n cells has at most 4n cell edges around it.
    let longest = 4.0 * pieces_m2 / REMOVAL_CELL_M;
    // (a NaN length makes the tolerance NaN, and every area comparison fails)
    if boundary_m > longest * (1.0 + 1e-9) + 1e-9 {
        rep.flag("removal-pieces", 0, 0.0, boundary_m, longest);
    }
}

/// The area the rings enclose: the outer ring's less its holes' (m²).
fn enclosed_m2(rings: &[Vec<[f64; 2]>]) -> f64 {
    let area = |ring: &Vec<[f64; 2]>| {
        let n = ring.len();
        0.5 * (0..n)
            .map(|k| {
                let (a, b) = (ring[k], ring[(k + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
            .abs()
    };
    match rings.split_first() {
        Some((outer, holes)) => area(outer) - holes.iter().map(area).sum::<f64>(),
        None => 0.0,
    }
}
