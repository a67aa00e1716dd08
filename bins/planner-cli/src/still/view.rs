//! The still's 3D panel: an orthographic view of the pieces from a fixed direction, drawn
//! far to near (painter's algorithm) over a ground grid, with the axes of S, as Foxglove's
//! 3D panel shows the scene with display frame S.

use anyhow::Result;
use nalgebra::{Point3, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::pieces::{Piece, Pieces, Rgba, Shape};
use crate::plan_plots::equal_aspect;
use crate::plot::plot_err;

/// Background and grid of the panel, dark as Foxglove's 3D panel (the log's colours are
/// chosen for it).
const BACKGROUND: RGBColor = RGBColor(36, 36, 44);
const GRID: RGBColor = RGBColor(78, 78, 92);
/// Ground grid spacing (m), as Foxglove's default grid.
const GRID_M: f64 = 0.5;
/// Length of the drawn axes of S (m).
const AXIS_M: f64 = 0.3;
/// The grid covers the scene within this distance of S (m), as Foxglove's default 10 m
/// grid; a far-off point in a bad log cannot make it huge.
const GRID_REACH_M: f64 = 10.0;
/// Points on the outline of a drawn ball.
const BALL_POINTS: usize = 28;

pub struct Camera {
    forward: Vector3<f64>,
    right: Vector3<f64>,
    up: Vector3<f64>,
}

impl Camera {
    /// Looking at the scene from azimuth `azimuth` (rad, from +x towards +y) and `elevation`
    /// (rad) above the ground, from far away (orthographic).
    pub fn new(azimuth: f64, elevation: f64) -> Camera {
        let towards_eye = Vector3::new(
            elevation.cos() * azimuth.cos(),
            elevation.cos() * azimuth.sin(),
            elevation.sin(),
        );
        let forward = -towards_eye;
        let right = forward.cross(&Vector3::z()).normalize();
        let up = right.cross(&forward);
        Camera { forward, right, up }
    }

    fn screen(&self, p: &Point3<f64>) -> (f64, f64) {
        (self.right.dot(&p.coords), self.up.dot(&p.coords))
    }

    fn depth(&self, p: &Point3<f64>) -> f64 {
        self.forward.dot(&p.coords)
    }

    /// The piece's outline on the screen; `None` for a solid's face turned away.
    fn outline(&self, piece: &Piece) -> Option<Vec<(f64, f64)>> {
        match &piece.shape {
            Shape::Polygon { pts, normal } => {
                if normal.is_some_and(|n| n.dot(&self.forward) >= 0.0) {
                    return None;
                }
                Some(pts.iter().map(|p| self.screen(p)).collect())
            }
            Shape::Segment(ends) => Some(ends.iter().map(|p| self.screen(p)).collect()),
            Shape::Ball { centre, radius } => {
                let (x, y) = self.screen(centre);
                Some(
                    (0..BALL_POINTS)
                        .map(|k| {
                            let a = std::f64::consts::TAU * k as f64 / BALL_POINTS as f64;
                            (x + radius * a.cos(), y + radius * a.sin())
                        })
                        .collect(),
                )
            }
        }
    }

    /// Depth the piece is sorted by: its mean, but a sheet's farthest point. Sheets are the
    /// surfaces the robot works on, a backdrop seen from the room; by their mean, a large
    /// one would be painted over the robot in front of it.
    fn sort_depth(&self, piece: &Piece) -> f64 {
        let depths = piece.points().into_iter().map(|p| self.depth(p));
        match piece.shape {
            Shape::Polygon { normal: None, .. } => depths.fold(f64::NEG_INFINITY, f64::max),
            _ => {
                let (sum, n) = depths.fold((0.0, 0usize), |(s, n), d| (s + d, n + 1));
                sum / n.max(1) as f64
            }
        }
    }
}

fn colour(c: Rgba, shade: f64) -> RGBAColor {
    let byte = |v: f64| (v * shade * 255.0).round().clamp(0.0, 255.0) as u8;
    RGBAColor(byte(c[0]), byte(c[1]), byte(c[2]), c[3].clamp(0.0, 1.0))
}

/// Brightness of a solid's face: a light from the viewer and a little from above.
fn shade(normal: &Vector3<f64>, camera: &Camera) -> f64 {
    0.5 + 0.35 * (-normal.dot(&camera.forward)).max(0.0) + 0.15 * normal.z.max(0.0)
}

/// Grid lines on the ground every [`GRID_M`] over the pieces' extent in x and y.
fn ground_grid(pieces: &[Piece]) -> Vec<[Point3<f64>; 2]> {
    let (mut lo, mut hi) = (Vector3::repeat(-1.0), Vector3::repeat(1.0));
    let all = pieces.iter().flat_map(Piece::points);
    for p in all.filter(|p| p.coords.iter().all(|v| v.is_finite())) {
        lo = lo.inf(&p.coords);
        hi = hi.sup(&p.coords);
    }
    let reach = Vector3::repeat(GRID_REACH_M);
    let (lo, hi) = (lo.sup(&-reach), hi.inf(&reach));
    // Whole grid cells, from a multiple of the spacing to a multiple.
    let cells = |a: f64, b: f64| ((a / GRID_M).floor() as i64, (b / GRID_M).ceil() as i64);
    let ((i0, i1), (j0, j1)) = (cells(lo.x, hi.x), cells(lo.y, hi.y));
    let at = |k: i64| k as f64 * GRID_M;
    let mut out: Vec<[Point3<f64>; 2]> = (i0..=i1)
        .map(|i| {
            [
                Point3::new(at(i), at(j0), 0.0),
                Point3::new(at(i), at(j1), 0.0),
            ]
        })
        .collect();
    out.extend((j0..=j1).map(|j| {
        [
            Point3::new(at(i0), at(j), 0.0),
            Point3::new(at(i1), at(j), 0.0),
        ]
    }));
    out
}

/// Draws the pieces on `area` (its whole size), returning how many were drawn (faces turned
/// away are not).
pub fn draw_scene<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pieces: &Pieces,
    camera: &Camera,
) -> Result<usize>
where
    DB::ErrorType: 'static,
{
    let grid = ground_grid(&pieces.pieces);
    let axes = [
        (Vector3::x(), RGBColor(220, 50, 50)),
        (Vector3::y(), RGBColor(50, 170, 60)),
        (Vector3::z(), RGBColor(50, 90, 220)),
    ];
    // (sort depth, piece, outline on the screen)
    type Placed<'a> = (f64, &'a Piece, Vec<(f64, f64)>);
    let mut outlines: Vec<Placed> = pieces
        .pieces
        .iter()
        .filter_map(|p| Some((camera.sort_depth(p), p, camera.outline(p)?)))
        .collect();
    // Far first; NaN depths (unusable poses were dropped earlier) would sort anywhere.
    outlines.sort_by(|a, b| b.0.total_cmp(&a.0));

    let mut screen: Vec<[f64; 2]> = outlines
        .iter()
        .flat_map(|(_, _, o)| o.iter().map(|&(x, y)| [x, y]))
        .collect();
    screen.extend(grid.iter().flatten().map(|p| {
        let (x, y) = camera.screen(p);
        [x, y]
    }));
    area.fill(&BACKGROUND).map_err(plot_err)?;
    let inner = area.margin(8, 8, 8, 8);
    let (w, h) = inner.dim_in_pixel();
    let ((x0, x1), (y0, y1)) = equal_aspect(&screen, w as f64, h as f64);
    let mut chart = ChartBuilder::on(&inner)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_err)?;
    let grid_style = GRID.stroke_width(1);
    chart
        .draw_series(grid.iter().map(|ends| {
            PathElement::new(
                ends.iter().map(|p| camera.screen(p)).collect::<Vec<_>>(),
                grid_style,
            )
        }))
        .map_err(plot_err)?;
    for (_, piece, outline) in &outlines {
        let outline = outline.clone();
        match &piece.shape {
            Shape::Segment(_) => {
                let style = colour(piece.color, 1.0).stroke_width(2);
                chart.draw_series([PathElement::new(outline, style)])
            }
            Shape::Polygon { normal, .. } => {
                let s = normal.map_or(1.0, |n| shade(&n, camera));
                chart.draw_series([Polygon::new(outline, colour(piece.color, s).filled())])
            }
            Shape::Ball { .. } => {
                let mut ring = outline.clone();
                ring.extend(outline.first());
                let fill = Polygon::new(outline, colour(piece.color, 0.9).filled());
                chart.draw_series([fill]).map_err(plot_err)?;
                let edge = colour(piece.color, 0.6).stroke_width(1);
                chart.draw_series([PathElement::new(ring, edge)])
            }
        }
        .map_err(plot_err)?;
    }
    for (axis, c) in axes {
        let ends = [Point3::origin(), Point3::from(axis * AXIS_M)];
        chart
            .draw_series(std::iter::once(PathElement::new(
                ends.iter().map(|p| camera.screen(p)).collect::<Vec<_>>(),
                c.stroke_width(3),
            )))
            .map_err(plot_err)?;
    }
    Ok(outlines.len())
}
