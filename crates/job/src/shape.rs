//! The job's polygons as the planner takes them: a slab of the surface (one base stop ×
//! one level) is planned as the surface's outline clipped to the slab, with the keep-outs
//! that cut it as the planner's keep-outs (`region.polygon_m`, `u_m`/`v_m`,
//! `keep_outs_m`); and which points are clearable, for the coverage raster.

use nalgebra::Vector2;
use planner::polygon::Polygon;
use planner::region::RegionShape;
use planner::scenario::RegionSpec;

use crate::file::{polygon, Job};
use crate::geometry::Rect;

/// Slabs with less area than this are not planned (m²; what they hold is reported through
/// the coverage).
pub(crate) const MIN_REGION_M2: f64 = 1e-4;

/// One slab's region.
#[derive(Debug, Clone)]
pub(crate) struct SlabRegion {
    /// `None`: the slab itself, a plain rectangle (no outline, no keep-out cuts it).
    pub shape: Option<RegionShape>,
    /// Indices of the keep-outs cutting it.
    pub cut: Vec<usize>,
    pub area_m2: f64,
}

/// The surface's clearable outline: `outline_m`, or its width × height.
pub(crate) fn outline(job: &Job) -> Polygon {
    match &job.outline_m {
        Some(o) => polygon(o),
        None => Polygon::rectangle(&Vector2::zeros(), &Vector2::new(job.width_m, job.height_m)),
    }
}

/// Whether the point (u, v) is to be ground: inside the outline, outside every keep-out.
pub(crate) fn clearable(outline: &Polygon, keep_outs: &[Polygon], u: f64, v: f64) -> bool {
    let p = Vector2::new(u, v);
    outline.contains(&p) && !keep_outs.iter().any(|k| k.contains(&p))
}

/// What of `slab` is planned: the outline clipped to it, the keep-outs that cut it.
pub(crate) fn slab_region(job: &Job, slab: &Rect) -> SlabRegion {
    let (lo, hi) = (
        Vector2::new(slab.u[0], slab.v[0]),
        Vector2::new(slab.u[1], slab.v[1]),
    );
    let base = match &job.outline_m {
        Some(o) => RegionShape {
            outline: polygon(o),
            clip: Some((lo, hi)),
            keep_outs: Vec::new(),
        },
        None => RegionShape {
            outline: Polygon::rectangle(&lo, &hi),
            clip: None,
            keep_outs: Vec::new(),
        },
    };
    let full = base.area();
    // A keep-out cuts the slab when the slab loses area to it (the planner refuses others).
    let cut: Vec<usize> = (0..job.keep_outs.len())
        .filter(|&i| {
            let one = RegionShape {
                keep_outs: vec![job.keep_outs[i].polygon()],
                ..base.clone()
            };
            one.area() < full - 1e-9
        })
        .collect();
    if job.outline_m.is_none() && cut.is_empty() {
        return SlabRegion {
            shape: None,
            cut,
            area_m2: slab.area(),
        };
    }
    let shape = RegionShape {
        keep_outs: cut.iter().map(|&i| job.keep_outs[i].polygon()).collect(),
        ..base
    };
    SlabRegion {
        area_m2: shape.area(),
        shape: Some(shape),
        cut,
    }
}

/// The scenario's region of `slab` (without its overrun), shifted by −`offset` (a ceiling
/// scenario's frame sits above S): the rectangle, or the outline clipped to it and the
/// keep-outs cutting it.
pub(crate) fn region_spec(job: &Job, slab: &Rect, offset: [f64; 2]) -> RegionSpec {
    let [du, dv] = offset;
    let shift =
        |p: &[[f64; 2]]| -> Vec<[f64; 2]> { p.iter().map(|v| [v[0] - du, v[1] - dv]).collect() };
    let rect = RegionSpec::rectangle(
        [slab.u[0] - du, slab.u[1] - du],
        [slab.v[0] - dv, slab.v[1] - dv],
    );
    let region = slab_region(job, slab);
    let Some(shape) = region.shape else {
        return rect;
    };
    let mut out = match &job.outline_m {
        Some(o) => RegionSpec {
            polygon_m: Some(shift(o)),
            ..rect
        },
        None => RegionSpec {
            polygon_m: Some(shift(&rect_vertices(slab))),
            ..RegionSpec::default()
        },
    };
    out.keep_outs_m = shape
        .keep_outs
        .iter()
        .map(|k| shift(&k.vertices.iter().map(|v| [v.x, v.y]).collect::<Vec<_>>()))
        .collect();
    out
}

fn rect_vertices(r: &Rect) -> Vec<[f64; 2]> {
    vec![
        [r.u[0], r.v[0]],
        [r.u[1], r.v[0]],
        [r.u[1], r.v[1]],
        [r.u[0], r.v[1]],
    ]
}
