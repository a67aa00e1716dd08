//! Which surface points belong to the region a removal is counted over: a plan's rectangle,
//! or its polygon (the outline, within its clip rectangle and bounding box, less the
//! keep-outs), or a job's whole surface.

use plan_format::plan::SurfaceInfo;

/// A region of the surface (surface coordinates, m).
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// [u_min, v_min, u_max, v_max]: nothing outside it belongs to the region.
    pub bounds: [f64; 4],
    /// The outline, if the region is not the whole of `bounds` (either orientation).
    pub outline: Option<Vec<[f64; 2]>>,
    /// Polygons cut out of it.
    pub keep_outs: Vec<Vec<[f64; 2]>>,
}

impl Region {
    /// The region a plan's removal is counted over (`surface.region`, and
    /// `surface.region_polygon` where there is one).
    pub fn of_surface(surface: &SurfaceInfo) -> Region {
        let mut bounds = surface.region;
        let Some(poly) = &surface.region_polygon else {
            return Region {
                bounds,
                outline: None,
                keep_outs: Vec::new(),
            };
        };
        if let Some([u0, v0, u1, v1]) = poly.clip {
            bounds = [
                bounds[0].max(u0),
                bounds[1].max(v0),
                bounds[2].min(u1),
                bounds[3].min(v1),
            ];
        }
        Region {
            bounds,
            outline: Some(poly.outline.clone()),
            keep_outs: poly.keep_outs.clone(),
        }
    }

    /// Whether `p` is in the region (on an edge it may fall either way).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let [u0, v0, u1, v1] = self.bounds;
        let in_box = p[0] >= u0 && p[0] <= u1 && p[1] >= v0 && p[1] <= v1;
        in_box
            && self.outline.as_ref().is_none_or(|o| winds_around(o, p))
            && !self.keep_outs.iter().any(|k| winds_around(k, p))
    }
}

/// Whether the closed polygon `poly` winds around `p` (non-zero winding number).
pub(crate) fn winds_around(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    if poly.is_empty() {
        return false;
    }
    let mut winding = 0i32;
    for (k, a) in poly.iter().enumerate() {
        let b = poly[(k + 1) % poly.len()];
        // Which side of the edge a→b the point is on.
        let side = (b[0] - a[0]) * (p[1] - a[1]) - (p[0] - a[0]) * (b[1] - a[1]);
        if a[1] <= p[1] && b[1] > p[1] && side > 0.0 {
            winding += 1;
        } else if a[1] > p[1] && b[1] <= p[1] && side < 0.0 {
            winding -= 1;
        }
    }
    winding != 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_polygon_less_its_keep_outs_in_either_orientation() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let hole: Vec<[f64; 2]> = vec![[0.4, 0.4], [0.4, 0.6], [0.6, 0.6], [0.6, 0.4]];
        let r = Region {
            bounds: [0.0, 0.0, 1.0, 0.8],
            outline: Some(square.iter().rev().copied().collect()),
            keep_outs: vec![hole],
        };
        assert!(r.contains([0.2, 0.2]));
        assert!(!r.contains([0.5, 0.5]), "in the keep-out");
        assert!(!r.contains([0.5, 0.9]), "outside the bounds (a clip)");
        assert!(!r.contains([1.2, 0.5]));
        let triangle = Region {
            bounds: [0.0, 0.0, 1.0, 1.0],
            outline: Some(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]),
            keep_outs: vec![],
        };
        assert!(triangle.contains([0.2, 0.7]) && !triangle.contains([0.6, 0.6]));
    }
}
