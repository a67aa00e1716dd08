//! The region of a scenario: a rectangle, or an outline clipped to one, with keep-outs cut
//! out of it; each polygon checked (shared with job files).

use nalgebra::Vector2;

use super::check::{err, in_range, ScenarioError};
use super::spec::RegionSpec;

/// A region's rectangle `u_m` × `v_m` (min < max in both), checked.
fn rectangle_of(
    file: &str,
    u: [f64; 2],
    v: [f64; 2],
) -> Result<([f64; 2], [f64; 2]), ScenarioError> {
    let [u0, u1] = u;
    let [v0, v1] = v;
    for (f, x) in [
        ("region.u_m", u0),
        ("region.u_m", u1),
        ("region.v_m", v0),
        ("region.v_m", v1),
    ] {
        in_range(file, f, x, -10.0, 10.0)?;
    }
    // Both are finite (checked above).
    if u1 <= u0 {
        return Err(err(
            file,
            "region.u_m",
            format!("[{u0}, {u1}] has zero or negative size (need min < max)"),
        ));
    }
    if v1 <= v0 {
        return Err(err(
            file,
            "region.v_m",
            format!("[{v0}, {v1}] has zero or negative size (need min < max)"),
        ));
    }
    Ok((u, v))
}

/// A polygon field checked: simple, every vertex within ±10 m; faults name the vertex
/// (`field[i]`).
fn polygon_of(
    file: &str,
    field: &str,
    vertices: &[[f64; 2]],
) -> Result<crate::polygon::Polygon, ScenarioError> {
    polygon_field(file, field, vertices, [-10.0, 10.0], [-10.0, 10.0])
}

/// A polygon field checked: simple (faults name the vertex, `field[i]`), every vertex's u in
/// `u_range` and v in `v_range` (shared with job files); counter-clockwise.
pub fn polygon_field(
    file: &str,
    field: &str,
    vertices: &[[f64; 2]],
    u_range: [f64; 2],
    v_range: [f64; 2],
) -> Result<crate::polygon::Polygon, ScenarioError> {
    let poly = crate::polygon::check_simple(vertices).map_err(|f| {
        let at = f
            .vertex
            .map_or(field.to_string(), |i| format!("{field}[{i}]"));
        err(file, &at, f.reason)
    })?;
    for (i, v) in vertices.iter().enumerate() {
        let at = format!("{field}[{i}]");
        in_range(file, &at, v[0], u_range[0], u_range[1])?;
        in_range(file, &at, v[1], v_range[0], v_range[1])?;
    }
    Ok(poly)
}

/// The most keep-outs a region may have.
const MAX_KEEP_OUTS: usize = 200;

/// A region's shape (none: a plain rectangle) and its bounding box's u and v ranges.
type RegionOf = (Option<crate::region::RegionShape>, [f64; 2], [f64; 2]);

/// The region: a rectangle (`u_m`, `v_m`; no shape), or an outline (`polygon_m`, clipped to
/// `u_m` × `v_m` if given too) and keep-outs cutting it; with its bounding box.
pub(super) fn region_of(file: &str, raw: &RegionSpec) -> Result<RegionOf, ScenarioError> {
    let rect = match (raw.u_m, raw.v_m) {
        (Some(u), Some(v)) => Some(rectangle_of(file, u, v)?),
        (None, None) => None,
        (Some(_), None) => return Err(err(file, "region.v_m", "is required with region.u_m")),
        (None, Some(_)) => return Err(err(file, "region.u_m", "is required with region.v_m")),
    };
    let outline = match &raw.polygon_m {
        Some(p) => Some(polygon_of(file, "region.polygon_m", p)?),
        None => None,
    };
    // Every keep-out's edges meet every pass: bounded like a polygon's vertices.
    if raw.keep_outs_m.len() > MAX_KEEP_OUTS {
        return Err(err(
            file,
            "region.keep_outs_m",
            format!(
                "has {} keep-outs, at most {MAX_KEEP_OUTS}",
                raw.keep_outs_m.len()
            ),
        ));
    }
    let keep_outs = raw
        .keep_outs_m
        .iter()
        .enumerate()
        .map(|(i, k)| polygon_of(file, &format!("region.keep_outs_m[{i}]"), k))
        .collect::<Result<Vec<_>, _>>()?;
    let corners =
        |([u0, u1], [v0, v1]): ([f64; 2], [f64; 2])| (Vector2::new(u0, v0), Vector2::new(u1, v1));
    let shape = match (outline, rect) {
        (None, None) => {
            return Err(err(
                file,
                "region",
                "needs u_m and v_m (a rectangle) or polygon_m (an outline)",
            ))
        }
        (None, Some(r)) if keep_outs.is_empty() => return Ok((None, r.0, r.1)),
        (None, Some(r)) => {
            let (lo, hi) = corners(r);
            crate::region::RegionShape {
                outline: crate::polygon::Polygon::rectangle(&lo, &hi),
                clip: None,
                keep_outs,
            }
        }
        (Some(outline), clip) => crate::region::RegionShape {
            outline,
            clip: clip.map(corners),
            keep_outs,
        },
    };
    let (lo, hi) = shape.bbox();
    if hi.x <= lo.x || hi.y <= lo.y {
        return Err(err(
            file,
            "region.u_m",
            "the rectangle u_m × v_m does not overlap region.polygon_m",
        ));
    }
    // A keep-out that cuts nothing is a typo, not a no-op.
    let uncut = crate::region::RegionShape {
        keep_outs: Vec::new(),
        ..shape.clone()
    };
    let full = uncut.area();
    for (i, k) in shape.keep_outs.iter().enumerate() {
        let one = crate::region::RegionShape {
            keep_outs: vec![k.clone()],
            ..uncut.clone()
        };
        if one.area() >= full - 1e-12 {
            return Err(err(
                file,
                &format!("region.keep_outs_m[{i}]"),
                "lies outside the region: it cuts nothing out of it",
            ));
        }
    }
    if shape.area() <= 1e-9 {
        return Err(err(
            file,
            "region.keep_outs_m",
            "the keep-outs cut away the whole region",
        ));
    }
    Ok((Some(shape), [lo.x, hi.x], [lo.y, hi.y]))
}
