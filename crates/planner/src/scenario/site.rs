//! The site of a scenario: the worked surface at the placement and the room's planes, and
//! how far past each region edge the disc may reach before another plane.

use kinematics::Plane;
use nalgebra::{Vector2, Vector3};
use zmp::Surface;

use super::check::{err, finite3, in_range, positive, ScenarioError};
use super::spec::{RoomSpec, ScenarioSpec, SurfaceSpec};
use crate::model::Model;
use crate::problem::Site;

/// The worked surface at the placement, and the room's planes (the ground always).
pub(super) fn site_of(
    spec: &ScenarioSpec,
    model: &Model,
    file: &str,
) -> Result<Site, ScenarioError> {
    let lateral = in_range(
        file,
        "placement.lateral_m",
        spec.placement.lateral_m,
        -5.0,
        5.0,
    )?;
    let ground_plane = Plane::new("ground", Vector3::zeros(), Vector3::z_axis());
    let mut planes = vec![ground_plane];
    let distance = |field: &str| -> Result<f64, ScenarioError> {
        let d = spec
            .placement
            .distance_m
            .ok_or_else(|| err(file, field, "is required for this surface"))?;
        positive(file, field, d, 5.0)
    };
    let (surface, contact_plane) = match spec.surface {
        SurfaceSpec::Wall => {
            let d = distance("placement.distance_m")?;
            let half_length = model
                .polygon
                .vertices()
                .iter()
                .map(|v| v.x)
                .fold(f64::NEG_INFINITY, f64::max);
            if d <= half_length {
                return Err(err(
                    file,
                    "placement.distance_m",
                    format!(
                        "{d} m puts the wall inside the base (its front is at {half_length} m)"
                    ),
                ));
            }
            let s = Surface::wall(d, lateral);
            planes.push(Plane::new("wall", s.origin, s.normal));
            (s, 1)
        }
        SurfaceSpec::Ceiling { height_m } => {
            let h = positive(file, "surface.height_m", height_m, 6.0)?;
            let s = Surface::ceiling(h, 0.0, lateral);
            planes.push(Plane::new("ceiling", s.origin, s.normal));
            (s, 1)
        }
        SurfaceSpec::Ground => (Surface::ground(0.0, lateral), 0),
        SurfaceSpec::Plane {
            point,
            normal,
            x_hint,
        } => {
            let p = finite3(file, "surface.point", point)?;
            let n = finite3(file, "surface.normal", normal)?;
            let x = finite3(file, "surface.x_hint", x_hint)?;
            let s = Surface::plane(p, n, x).map_err(|e| err(file, "surface", e))?;
            if s.distance_of_s() <= 0.0 {
                return Err(err(
                    file,
                    "surface.normal",
                    "the surface is behind the robot: S must be on the side the normal points to",
                ));
            }
            planes.push(Plane::new("work surface", s.origin, s.normal));
            (s, 1)
        }
    };
    room_planes(&spec.room, &surface, &mut planes, file)?;
    Ok(Site {
        surface,
        planes,
        contact_plane,
    })
}

/// The room's planes besides the worked surface and the ground, appended to `planes`.
fn room_planes(
    room: &RoomSpec,
    surface: &Surface,
    planes: &mut Vec<Plane>,
    file: &str,
) -> Result<(), ScenarioError> {
    if let Some(h) = room.ceiling_height_m {
        let h = positive(file, "room.ceiling_height_m", h, 6.0)?;
        if !matches!(surface.kind, zmp::SurfaceKind::Ceiling) {
            planes.push(Plane::new(
                "ceiling",
                Vector3::new(0.0, 0.0, h),
                -Vector3::z_axis(),
            ));
        }
    }
    if let Some([left, right]) = room.side_walls_u_m {
        if !matches!(
            surface.kind,
            zmp::SurfaceKind::Wall | zmp::SurfaceKind::Plane
        ) {
            return Err(err(
                file,
                "room.side_walls_u_m",
                "side walls stand beside a wall or plane surface; use room.planes for others",
            ));
        }
        let left = in_range(file, "room.side_walls_u_m", left, -10.0, 10.0)?;
        let right = in_range(file, "room.side_walls_u_m", right, -10.0, 10.0)?;
        if right <= left {
            return Err(err(
                file,
                "room.side_walls_u_m",
                format!("[{left}, {right}] needs left < right"),
            ));
        }
        let x = surface.x_axis;
        let at = |u: f64| surface.point(&Vector2::new(u, 0.0));
        planes.push(Plane::new(
            "left wall",
            at(left),
            nalgebra::Unit::new_normalize(x),
        ));
        planes.push(Plane::new(
            "right wall",
            at(right),
            nalgebra::Unit::new_normalize(-x),
        ));
    }
    for (i, p) in room.planes.iter().enumerate() {
        let field = format!("room.planes[{i}]");
        let point = finite3(file, &format!("{field}.point"), p.point)?;
        let n = finite3(file, &format!("{field}.normal"), p.normal)?;
        if n.norm() <= 1e-9 {
            return Err(err(file, &format!("{field}.normal"), "must not be zero"));
        }
        let plane = Plane::new(&p.name, point, nalgebra::Unit::new_normalize(n));
        if plane.signed_distance(&Vector3::new(0.0, 0.0, 0.5)) <= 0.0 {
            return Err(err(
                file,
                &field,
                "the robot's base is behind this plane: its normal must point into the room",
            ));
        }
        planes.push(plane);
    }
    Ok(())
}

/// Overrun of each region edge ([u min, u max, v min, v max]) a round disc may use: the disc radius `r`
/// where the surface goes on past the edge, less where another room plane (the floor, the
/// ceiling, a side wall) meets the surface closer than that — 0 at a physical corner. The
/// distance is measured along the surface from both ends of the edge.
pub(crate) fn open_edge_overrun(
    surface: &Surface,
    planes: &[Plane],
    work: usize,
    [u0, u1, v0, v1]: [f64; 4],
    r: f64,
) -> [f64; 4] {
    let edges = [
        ([(u0, v0), (u0, v1)], Vector2::new(-1.0, 0.0)),
        ([(u1, v0), (u1, v1)], Vector2::new(1.0, 0.0)),
        ([(u0, v0), (u1, v0)], Vector2::new(0.0, -1.0)),
        ([(u0, v1), (u1, v1)], Vector2::new(0.0, 1.0)),
    ];
    edges.map(|(ends, out)| {
        let t = surface.direction(&out);
        let mut room = r;
        for (k, plane) in planes.iter().enumerate() {
            let closing = -plane.normal.dot(&t);
            if k == work || closing <= 1e-12 {
                continue; // the surface itself, or a plane the edge does not move towards
            }
            for (u, v) in ends {
                let d = plane.signed_distance(&surface.point(&Vector2::new(u, v)));
                room = room.min(d / closing);
            }
        }
        room.clamp(0.0, r)
    })
}
