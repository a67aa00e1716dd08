//! Planar work surfaces and their frames (spec §1), expressed in S.

use nalgebra::{Unit, Vector2, Vector3};

/// Which kind of surface a scenario works: it picks the surface frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SurfaceKind {
    /// A wall in front of the robot (frame W).
    Wall,
    /// A ceiling above it (frame C).
    Ceiling,
    /// The ground in front of it.
    Ground,
    /// Any plane, from a point, a normal and a hint for its x axis.
    Plane,
}

/// A planar surface with a right-handed frame: `x_axis`, `y_axis` in the plane and
/// `normal` = x × y pointing into the room.
#[derive(Debug, Clone)]
pub struct Surface {
    /// Which kind of surface this is.
    pub kind: SurfaceKind,
    /// Origin of the surface frame, in S (m).
    pub origin: Vector3<f64>,
    /// The frame's x axis, in the plane (unit).
    pub x_axis: Vector3<f64>,
    /// The frame's y axis, in the plane (unit).
    pub y_axis: Vector3<f64>,
    /// The frame's z axis, x × y, pointing into the room.
    pub normal: Unit<Vector3<f64>>,
}

impl Surface {
    /// Wall frame W facing the robot at `distance` m in front of S (x_S), its origin at
    /// height 0 offset `lateral` m along y_S: z_W = −x_S (into the room), y_W = z_S (up),
    /// x_W = y_W × z_W = −y_S (to the robot's right).
    pub fn wall(distance: f64, lateral: f64) -> Self {
        Surface {
            kind: SurfaceKind::Wall,
            origin: Vector3::new(distance, lateral, 0.0),
            x_axis: -Vector3::y(),
            y_axis: Vector3::z(),
            normal: -Vector3::x_axis(),
        }
    }

    /// Ceiling frame C at `height`: z_C = −z_S, y_C = y_S, x_C = −x_S (thesis Table 4.2,
    /// R_y(−π)); origin above (`forward`, `lateral`) in S.
    pub fn ceiling(height: f64, forward: f64, lateral: f64) -> Self {
        Surface {
            kind: SurfaceKind::Ceiling,
            origin: Vector3::new(forward, lateral, height),
            x_axis: -Vector3::x(),
            y_axis: Vector3::y(),
            normal: -Vector3::z_axis(),
        }
    }

    /// Ground frame G parallel to S, origin at (`forward`, `lateral`, 0).
    pub fn ground(forward: f64, lateral: f64) -> Self {
        Surface {
            kind: SurfaceKind::Ground,
            origin: Vector3::new(forward, lateral, 0.0),
            x_axis: Vector3::x(),
            y_axis: Vector3::y(),
            normal: Vector3::z_axis(),
        }
    }

    /// Any plane through `origin` with `normal` into the room; x lies along the projection
    /// of `x_hint` on the plane. Errors if the hint is parallel to the normal.
    pub fn plane(
        origin: Vector3<f64>,
        normal: Vector3<f64>,
        x_hint: Vector3<f64>,
    ) -> Result<Self, String> {
        let n = Unit::try_new(normal, 1e-9).ok_or("plane normal has zero length")?;
        let x = x_hint - n.into_inner() * n.dot(&x_hint);
        let x = Unit::try_new(x, 1e-9)
            .ok_or("plane x_hint is parallel to the normal")?
            .into_inner();
        Ok(Surface {
            kind: SurfaceKind::Plane,
            origin,
            x_axis: x,
            y_axis: n.cross(&x),
            normal: n,
        })
    }

    /// Point of surface coordinates (u, v) in S.
    pub fn point(&self, uv: &Vector2<f64>) -> Vector3<f64> {
        self.origin + self.x_axis * uv.x + self.y_axis * uv.y
    }

    /// In-plane direction (du, dv) in S.
    pub fn direction(&self, duv: &Vector2<f64>) -> Vector3<f64> {
        self.x_axis * duv.x + self.y_axis * duv.y
    }

    /// Surface coordinates of a point in S (projected on the plane).
    pub fn coordinates(&self, p: &Vector3<f64>) -> Vector2<f64> {
        let d = p - self.origin;
        Vector2::new(d.dot(&self.x_axis), d.dot(&self.y_axis))
    }

    /// Signed distance of S's origin from the surface: positive when the robot is in the room.
    pub fn distance_of_s(&self) -> f64 {
        self.normal.dot(&(-self.origin))
    }

    /// The tool axis (+z of the tool frame) that presses the disc flat on this surface.
    pub fn tool_axis(&self) -> Unit<Vector3<f64>> {
        -self.normal
    }
}
