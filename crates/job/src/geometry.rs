//! Rectangles in wall coordinates (u along the wall, v up): the wall, the slabs, keep-outs'
//! bounding boxes (the polygons themselves are the planner's, see the `shape` module).

/// An axis-aligned rectangle [u0, u1] × [v0, v1] (m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Rect {
    /// [u0, u1] (m).
    pub u: [f64; 2],
    /// [v0, v1] (m).
    pub v: [f64; 2],
}

/// Pieces thinner than this are not planned (they are reported through the coverage).
pub(crate) const MIN_PIECE_M: f64 = 0.01;

impl Rect {
    pub(crate) fn new(u: [f64; 2], v: [f64; 2]) -> Self {
        Rect { u, v }
    }

    /// u1 − u0 (m).
    pub fn width(&self) -> f64 {
        self.u[1] - self.u[0]
    }

    /// v1 − v0 (m).
    pub fn height(&self) -> f64 {
        self.v[1] - self.v[0]
    }

    /// Area, 0 for an empty rectangle (m²).
    pub fn area(&self) -> f64 {
        self.width().max(0.0) * self.height().max(0.0)
    }

    pub(crate) fn contains(&self, u: f64, v: f64) -> bool {
        u >= self.u[0] && u <= self.u[1] && v >= self.v[0] && v <= self.v[1]
    }

    /// Open-interior overlap (touching edges do not count).
    pub(crate) fn intersection(&self, o: &Rect) -> Option<Rect> {
        let r = Rect::new(
            [self.u[0].max(o.u[0]), self.u[1].min(o.u[1])],
            [self.v[0].max(o.v[0]), self.v[1].min(o.v[1])],
        );
        (r.width() > 0.0 && r.height() > 0.0).then_some(r)
    }
}

/// How far the disc may grind past each edge of `piece` ([left, right, bottom, top], 0 to
/// `r`): up to `r` where the wall goes on clear of keep-outs, less where the wall ends or a
/// keep-out begins within `r` of the edge.
pub(crate) fn overrun(piece: &Rect, wall: &Rect, holes: &[Rect], r: f64) -> [f64; 4] {
    // Outward bands of depth r beside each edge, and the distance from the edge to a
    // blocking rectangle overlapping the band.
    let bands = [
        (Rect::new([piece.u[0] - r, piece.u[0]], piece.v), 0usize),
        (Rect::new([piece.u[1], piece.u[1] + r], piece.v), 1),
        (Rect::new(piece.u, [piece.v[0] - r, piece.v[0]]), 2),
        (Rect::new(piece.u, [piece.v[1], piece.v[1] + r]), 3),
    ];
    bands.map(|(band, side)| {
        let gap = |o: &Rect| match side {
            0 => piece.u[0] - o.u[1],
            1 => o.u[0] - piece.u[1],
            2 => piece.v[0] - o.v[1],
            _ => o.v[0] - piece.v[1],
        };
        let to_wall_end = match side {
            0 => piece.u[0] - wall.u[0],
            1 => wall.u[1] - piece.u[1],
            2 => piece.v[0] - wall.v[0],
            _ => wall.v[1] - piece.v[1],
        };
        holes
            .iter()
            .filter(|h| band.intersection(h).is_some())
            .map(gap)
            .fold(to_wall_end.min(r), f64::min)
            .clamp(0.0, r)
    })
}
