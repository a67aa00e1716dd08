//! Verify's own removal map (docs/verify.md): per 5 mm surface cell, the disc's influence
//! integrated over the plan's contact motion with an integration of its own (exact chord
//! times per cell, not the planner's stepping), normalised so that 1.0 is the centre line
//! of one straight pass at the tool speed limit; the region's cells classified against the
//! targets; and the figures compared with the plan's `summary.removal`.

mod compare;
mod figures;
mod map;
mod motion;
mod raster;
mod region;

pub use compare::{AreaCheck, RemovalCheck, MAP_TOLERANCE_M2};
pub use figures::{class_of, figures, Class, RemovalFigures, Targets};
pub use map::{ByClass, MapComparison, THRESHOLD_SLACK};
pub use plan_format::removal::{Influence, RemovalSummary, REMOVAL_CELL_M};
pub use raster::{Raster, Tool, MAX_CELLS};
pub use region::Region;

pub(crate) use compare::check_plan;

use plan_format::plan::{Plan, Sample, SurfaceInfo};

/// Why a removal map cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum RemovalError {
    /// The disc or the reference speed is not a positive number.
    #[error("the removal's tool: {0}")]
    Tool(String),
    /// The region's rectangle is not finite or is inverted.
    #[error("the removal's region: {0}")]
    Region(String),
    /// The region needs more cells than a raster may have.
    #[error("the region needs {cells} raster cells, more than {MAX_CELLS}")]
    TooLarge {
        /// Cells it would need.
        cells: usize,
    },
    /// The targets are not 0 < min ≤ max.
    #[error("the removal targets: {0}")]
    Targets(String),
}

/// The motion a plan's removal is of: a resampled plan's knots (the planner's samples, on
/// which the time law holds exactly), else its samples.
pub fn trajectory(plan: &Plan) -> &[Sample] {
    if plan.resampled_rate_hz.is_some() && !plan.knots.is_empty() {
        &plan.knots
    } else {
        &plan.samples
    }
}

/// The surface coordinates of a point of S: ((p − origin)·x_axis, (p − origin)·y_axis).
pub fn surface_coordinates(surface: &SurfaceInfo) -> impl Fn(&[f64; 3]) -> [f64; 2] + '_ {
    move |p| {
        let d = [
            p[0] - surface.origin[0],
            p[1] - surface.origin[1],
            p[2] - surface.origin[2],
        ];
        let dot = |a: &[f64; 3]| a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
        [dot(&surface.x_axis), dot(&surface.y_axis)]
    }
}

/// Checks that the targets are 0 < min ≤ max, finite.
pub fn check_targets(targets: Targets) -> Result<Targets, RemovalError> {
    let Targets { min, max } = targets;
    if min.is_finite() && max.is_finite() && min > 0.0 && min <= max {
        Ok(targets)
    } else {
        Err(RemovalError::Targets(format!(
            "min {min} and max {max} must be finite with 0 < min ≤ max"
        )))
    }
}

/// A plan's contact motion rasterised over its region's bounds (5 mm cells), with the tool.
pub fn raster_of(plan: &Plan, influence: Influence) -> Result<(Raster, Region), RemovalError> {
    let tool = Tool::of_plan(plan, influence)?;
    let region = Region::of_surface(&plan.surface);
    let mut raster = Raster::new(region.bounds, REMOVAL_CELL_M)?;
    raster.add_contact_motion(trajectory(plan), &surface_coordinates(&plan.surface), &tool);
    Ok((raster, region))
}

/// Verify's removal figures of a plan over its own region.
pub fn measure(
    plan: &Plan,
    influence: Influence,
    targets: Targets,
) -> Result<RemovalFigures, RemovalError> {
    let targets = check_targets(targets)?;
    let (raster, region) = raster_of(plan, influence)?;
    Ok(figures(&raster, &region, targets, influence))
}

#[cfg(test)]
mod tests;
