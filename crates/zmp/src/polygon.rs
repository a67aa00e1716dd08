//! Support polygon, signed stability percentages and critical lines.

use nalgebra::Vector2;

/// Most edges a support polygon may have: the ZMP rows hold one row per edge and one for N.
pub const MAX_EDGES: usize = crate::rows::MAX_ROWS - 1;

/// Why a support polygon was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolygonError {
    /// Fewer than 3 vertices.
    #[error("support polygon needs at least 3 vertices")]
    TooFewVertices,
    /// More edges than the fixed-capacity ZMP rows hold: refused here, where the polygon is
    /// made, so that the rows never drop an edge.
    #[error("support polygon: {0}")]
    TooManyEdges(#[from] crate::rows::RowCapacity),
    /// Edge k (1-based) has zero length.
    #[error("support polygon edge {0} has zero length")]
    ZeroEdge(usize),
    /// S is not strictly inside the polygon.
    #[error("the support polygon must contain S (its centre) strictly inside")]
    CentreOutside,
}

impl From<PolygonError> for String {
    fn from(e: PolygonError) -> String {
        e.to_string()
    }
}

/// Convex support polygon in S, with S strictly inside.
///
/// Each edge e has an outward unit normal nₑ and distance hₑ > 0 from S. The margin of a
/// point z to edge e is (hₑ − nₑ·z)/hₑ · 100 %: 100 % at S, 0 % on the edge, negative
/// outside. Edges facing mostly ±x are *longitudinal*, the others *lateral*; S_long and
/// S_lat are the minima over each family. For the l × w rectangle centred on S this is
/// exactly thesis eq. 4.3 with signed distances: S_long = (l/2 − |x|)/(l/2) · 100.
#[derive(Debug, Clone)]
pub struct SupportPolygon {
    vertices: Vec<Vector2<f64>>,
    /// (outward normal, distance from S, is_longitudinal) per edge.
    edges: Vec<(Vector2<f64>, f64, bool)>,
    /// nₑ·100/hₑ per edge: the margin to edge e is 100 − gradientₑ·z (no division in the
    /// hot loops that evaluate margins).
    gradient: Vec<Vector2<f64>>,
}

/// Signed stability percentages of one ZMP.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Margins {
    /// Longitudinal margin S_long (%): the minimum over the edges facing mostly ±x.
    pub s_long: f64,
    /// Lateral margin S_lat (%): the minimum over the other edges.
    pub s_lat: f64,
}

impl Margins {
    /// The smaller of the two margins.
    pub fn min(&self) -> f64 {
        self.s_long.min(self.s_lat)
    }
    /// Component-wise minimum.
    pub fn worst(&self, other: &Margins) -> Margins {
        Margins {
            s_long: self.s_long.min(other.s_long),
            s_lat: self.s_lat.min(other.s_lat),
        }
    }
    /// Margins that mean "tipped" (used for lift-off).
    pub const LIFT_OFF: Margins = Margins {
        s_long: f64::NEG_INFINITY,
        s_lat: f64::NEG_INFINITY,
    };
}

impl SupportPolygon {
    /// From counter-clockwise convex vertices; errors if S is not strictly inside, or if
    /// the polygon has more than [`MAX_EDGES`] edges (the ZMP rows' capacity).
    pub fn new(vertices: &[[f64; 2]]) -> Result<Self, PolygonError> {
        if vertices.len() < 3 {
            return Err(PolygonError::TooFewVertices);
        }
        if vertices.len() > MAX_EDGES {
            return Err(crate::rows::RowCapacity {
                what: "the ZMP rows (one per support polygon edge, one for N)",
                needed: vertices.len() + 1,
                capacity: crate::rows::MAX_ROWS,
            }
            .into());
        }
        let v: Vec<Vector2<f64>> = vertices.iter().map(|p| Vector2::new(p[0], p[1])).collect();
        let mut edges = Vec::with_capacity(v.len());
        for i in 0..v.len() {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            let t = b - a;
            let len = t.norm();
            if len.is_nan() || len <= 0.0 {
                return Err(PolygonError::ZeroEdge(i + 1));
            }
            // Counter-clockwise: the outward normal is the edge direction turned clockwise.
            let n = Vector2::new(t.y, -t.x) / len;
            let h = n.dot(&a);
            if h.is_nan() || h <= 0.0 {
                return Err(PolygonError::CentreOutside);
            }
            edges.push((n, h, n.x.abs() >= n.y.abs()));
        }
        let gradient = edges.iter().map(|&(n, h, _)| n * (100.0 / h)).collect();
        Ok(SupportPolygon {
            vertices: v,
            edges,
            gradient,
        })
    }

    /// Vertices, counter-clockwise.
    pub fn vertices(&self) -> &[Vector2<f64>] {
        &self.vertices
    }

    /// (outward unit normal nₑ, distance hₑ from S, is_longitudinal) per edge.
    pub fn edges(&self) -> &[(Vector2<f64>, f64, bool)] {
        &self.edges
    }

    /// nₑ·100/hₑ per edge, in the order of [`SupportPolygon::edges`]: the margin of a ZMP z
    /// to edge e is 100 − gradientₑ·z.
    pub fn gradients(&self) -> &[Vector2<f64>] {
        &self.gradient
    }

    /// The l × w rectangle centred on S (l, w > 0).
    pub fn rectangle(length: f64, width: f64) -> Result<Self, PolygonError> {
        let (a, b) = (length / 2.0, width / 2.0);
        Self::new(&[[a, -b], [a, b], [-a, b], [-a, -b]])
    }

    /// Signed margins of a ZMP.
    pub fn margins(&self, zmp: &Vector2<f64>) -> Margins {
        let mut m = Margins {
            s_long: f64::INFINITY,
            s_lat: f64::INFINITY,
        };
        for (&(_, _, longitudinal), g) in self.edges.iter().zip(&self.gradient) {
            let s = 100.0 - g.dot(zmp);
            if longitudinal {
                m.s_long = m.s_long.min(s);
            } else {
                m.s_lat = m.s_lat.min(s);
            }
        }
        m
    }

    /// Signed distance (m) from the ZMP to the nearest edge line, positive inside.
    pub fn signed_distance(&self, zmp: &Vector2<f64>) -> f64 {
        self.edges
            .iter()
            .map(|&(n, h, _)| h - n.dot(zmp))
            .fold(f64::INFINITY, f64::min)
    }

    /// Vertices of the critical polygon at λ % (where the margin equals λ): the polygon
    /// scaled about S by (1 − λ/100).
    pub fn critical_polygon(&self, lambda_percent: f64) -> Vec<Vector2<f64>> {
        let k = 1.0 - lambda_percent / 100.0;
        self.vertices.iter().map(|v| v * k).collect()
    }
}
