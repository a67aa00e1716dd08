//! The job's pictures: the wall with each placement's region in its own colour, the strokes,
//! the keep-outs, what is left out hatched, and the base stops drawn below the floor line;
//! and the removal over the whole surface, every placement's added.

use std::path::Path;

use anyhow::Result;
use job::JobOutcome;
use plotters::prelude::*;

use crate::plan_plots::removal;
use crate::plot::{colour, plot_err, write_figure, Figure};

/// Writes `stem.svg` and `stem.png` (the layout), `stem-removal.svg` and `.png` (the
/// removal map).
pub fn draw(outcome: &JobOutcome, stem: &Path) -> Result<()> {
    let dir = stem.parent().unwrap_or(Path::new("."));
    let name = stem.file_name().and_then(|n| n.to_str()).unwrap_or("job");
    write_figure(dir, name, (1400, 1000), &JobFigure { o: outcome })?;
    let removal = JobRemovalFigure {
        o: outcome,
        map: planner_cli::figures::removal::job_removal(outcome),
    };
    write_figure(dir, &format!("{name}-removal"), removal.size(), &removal)
}

/// The removal over the whole surface: the heat map on the clearable cells, the surface's
/// outline, keep-outs and placements' regions, the pieces outlined, the key and the bar.
struct JobRemovalFigure<'a> {
    o: &'a JobOutcome,
    map: planner_cli::figures::removal::RemovalMap,
}

/// Width of the removal picture's map (px).
const REMOVAL_MAP_PX: f64 = 1100.0;

impl JobRemovalFigure<'_> {
    /// The map about [`REMOVAL_MAP_PX`] wide (one metre as long on both axes), the key and
    /// the bar beside it.
    fn size(&self) -> (u32, u32) {
        let w = &self.o.report.wall;
        let aspect = (w.height() / w.width().max(1e-6)).clamp(0.3, 1.5);
        (
            REMOVAL_MAP_PX as u32 + removal::KEY_PX + removal::BAR_PX,
            (REMOVAL_MAP_PX * aspect) as u32 + 110,
        )
    }
}

impl Figure for JobRemovalFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let r = &self.o.report;
        let s = &self.map.summary;
        root.fill(&WHITE).map_err(plot_err)?;
        let width = root.dim_in_pixel().0;
        let (main, rest) = root.split_horizontally(width - removal::KEY_PX - removal::BAR_PX);
        let (key, bar) = rest.split_horizontally(removal::KEY_PX);
        let (pw, ph) = main.dim_in_pixel();
        let ((x0, x1), (y0, y1)) =
            crate::plan_plots::equal_aspect(&corners(&r.wall), pw as f64 - 90.0, ph as f64 - 100.0);
        let mut chart = ChartBuilder::on(&main)
            .caption(
                format!(
                    "{}: removal, every placement's added — cleared {:.1} %, over {:.1} % ({:.1} % under the footprint)",
                    r.job,
                    s.cleared_percent(),
                    s.over_percent(),
                    r.coverage.coverage_percent
                ),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("u (m)")
            .y_desc("v (m)")
            .disable_mesh()
            .draw()
            .map_err(plot_err)?;
        removal::draw_heat(&mut chart, &self.map)?;
        draw_outline(&mut chart, r)?;
        for k in &r.keep_outs {
            chart
                .draw_series([PathElement::new(
                    closed(&k.polygon_m),
                    BLACK.stroke_width(1),
                )])
                .map_err(plot_err)?;
        }
        for p in &r.placements {
            chart
                .draw_series([Rectangle::new(
                    rect(p.region.u, p.region.v),
                    RGBColor(90, 90, 90).stroke_width(1),
                )])
                .map_err(plot_err)?;
            chart
                .draw_series([Text::new(
                    format!("{}", p.index),
                    (p.region.u[0] + 0.03, p.region.v[1] - 0.03),
                    ("sans-serif", 16),
                )])
                .map_err(plot_err)?;
        }
        removal::draw_pieces(&mut chart, &s.pieces)?;
        removal::draw_key(&key, "grey rectangles: the placements' regions", s)?;
        removal::draw_bar(&bar, s)
    }
}

struct JobFigure<'a> {
    o: &'a JobOutcome,
}

/// Side of the blocks the left-out raster is drawn in (m).
const BLOCK_M: f64 = 0.02;

impl Figure for JobFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let r = &self.o.report;
        let (w, h) = (r.wall.width(), r.wall.height());
        use job::file::SurfaceKind;
        let ceiling = r.surface == SurfaceKind::Ceiling;
        let floor = r.surface == SurfaceKind::Floor;
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!(
                    "{}: {} placements, {:.1} % covered, {:.2} m²/h",
                    r.job,
                    r.placements.len(),
                    r.coverage.coverage_percent,
                    r.summary.m2_per_h
                ),
                ("sans-serif", 24),
            )
            .margin(20)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(x_range(r, w), -0.75..h + 0.15)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc(match r.surface {
                SurfaceKind::Ceiling => "u along the ceiling, towards the robot's rear (m)",
                SurfaceKind::Floor => "u along the floor, the robot's forward direction (m)",
                SurfaceKind::Wall => "u along the wall (m)",
            })
            .y_desc(match r.surface {
                SurfaceKind::Ceiling => "v along the ceiling, to the robot's left (m)",
                SurfaceKind::Floor => "v along the floor, to the robot's left (m)",
                SurfaceKind::Wall => "v up from the floor (m)",
            })
            .disable_mesh()
            .draw()
            .map_err(plot_err)?;
        draw_outline(&mut chart, r)?;
        draw_placements(&mut chart, self.o)?;
        draw_keep_outs(&mut chart, r)?;
        draw_left_out(&mut chart, &self.o.raster)?;
        if ceiling || floor {
            draw_ceiling_stops(&mut chart, r)?;
        } else {
            draw_wall_stops(&mut chart, r)?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(plot_err)?;
        Ok(())
    }
}

type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The drawn u range: the surface and every base stop, with a margin.
fn x_range(r: &job::JobReport, w: f64) -> std::ops::Range<f64> {
    let (lo, hi) = r.stops.iter().fold((0.0f64, w), |(a, b), s| {
        (a.min(s.lateral_m - 0.45), b.max(s.lateral_m + 0.45))
    });
    lo - 0.3..hi + 0.3
}

/// A rectangle's two opposite corners, as plotters draws it.
fn rect(u: [f64; 2], v: [f64; 2]) -> [(f64, f64); 2] {
    [(u[0], v[0]), (u[1], v[1])]
}

/// A polygon's vertices with the first repeated at the end.
fn closed(p: &[[f64; 2]]) -> Vec<(f64, f64)> {
    p.iter().chain(p.first()).map(|v| (v[0], v[1])).collect()
}

/// The surface: the wall's box thin and the clearable outline in it bold, or the box bold.
fn draw_outline<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, r: &job::JobReport) -> Result<()>
where
    DB::ErrorType: 'static,
{
    match &r.outline_m {
        Some(o) => chart
            .draw_series([
                PathElement::new(closed(&corners(&r.wall)), BLACK.stroke_width(1)),
                PathElement::new(closed(o), BLACK.stroke_width(2)),
            ])
            .map(|_| ()),
        None => chart
            .draw_series([Rectangle::new(
                rect(r.wall.u, r.wall.v),
                BLACK.stroke_width(2),
            )])
            .map(|_| ()),
    }
    .map_err(plot_err)
}

/// Each placement's region in its own colour, its plan's strokes and its index.
fn draw_placements<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, o: &JobOutcome) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let r = &o.report;
    let n = r.placements.len().max(2) - 1;
    for (k, p) in r.placements.iter().enumerate() {
        let c = colour(k as f64 / n as f64);
        chart
            .draw_series([
                Rectangle::new(rect(p.region.u, p.region.v), c.mix(0.3).filled()),
                Rectangle::new(rect(p.region.u, p.region.v), c.stroke_width(1)),
            ])
            .map_err(plot_err)?;
        if let Some(plan) = &o.plans[k] {
            let uv = job::coverage::surface_uv(plan);
            let [du, dv] = p.uv_offset_m;
            let pts: Vec<(f64, f64)> = plan
                .samples
                .iter()
                .step_by(10)
                .filter(|s| s.contact)
                .map(|s| {
                    let p = uv(&s.tool_position);
                    (p[0] + du, p[1] + dv)
                })
                .collect();
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 1, c.filled())))
                .map_err(plot_err)?;
        }
        let mid = (
            0.5 * (p.region.u[0] + p.region.u[1]),
            0.5 * (p.region.v[0] + p.region.v[1]),
        );
        chart
            .draw_series([Text::new(format!("{k}"), mid, ("sans-serif", 18))])
            .map_err(plot_err)?;
    }
    Ok(())
}

/// The keep-outs filled grey, outlined and named.
fn draw_keep_outs<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, r: &job::JobReport) -> Result<()>
where
    DB::ErrorType: 'static,
{
    for k in &r.keep_outs {
        let pts: Vec<(f64, f64)> = k.polygon_m.iter().map(|v| (v[0], v[1])).collect();
        chart
            .draw_series([Polygon::new(pts, RGBColor(200, 200, 200).filled())])
            .map_err(plot_err)?;
        chart
            .draw_series([PathElement::new(
                closed(&k.polygon_m),
                BLACK.stroke_width(1),
            )])
            .map_err(plot_err)?;
        let at = (k.rect.u[0] + 0.05, 0.5 * (k.rect.v[0] + k.rect.v[1]));
        chart
            .draw_series([Text::new(k.name.clone(), at, ("sans-serif", 18))])
            .map_err(plot_err)?;
    }
    Ok(())
}

/// Left out: blocks holding a missed cell, hatched by one diagonal each (with the legend's
/// entry).
fn draw_left_out<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    ras: &job::coverage::Raster,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let per = (BLOCK_M / ras.cell).round().max(1.0) as usize;
    let red = RGBColor(200, 0, 0);
    let mut blocks = Vec::new();
    for bj in 0..ras.nv.div_ceil(per) {
        for bi in 0..ras.nu.div_ceil(per) {
            let missed = (bj * per..((bj + 1) * per).min(ras.nv)).any(|j| {
                (bi * per..((bi + 1) * per).min(ras.nu)).any(|i| ras.missed(j * ras.nu + i))
            });
            if missed {
                blocks.push((bi as f64 * BLOCK_M, bj as f64 * BLOCK_M));
            }
        }
    }
    chart
        .draw_series(blocks.iter().map(|&(u, v)| {
            PathElement::new(
                vec![(u, v), (u + BLOCK_M, v + BLOCK_M)],
                red.stroke_width(1),
            )
        }))
        .map_err(plot_err)?
        .label("left out (hatched)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y + 5), (x + 10, y - 5)], red));
    Ok(())
}

/// Below a ceiling or on a floor: every base stop's body (0.78 × 0.58 m, x_S along −u
/// below a ceiling, +u on a floor) outlined where it stands, S marked, and the stop's index.
fn draw_ceiling_stops<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    r: &job::JobReport,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (hu, hv) = (0.39, 0.29);
    let mut k = 0;
    for s in &r.stops {
        for l in &r.levels {
            let (u, v) = (s.lateral_m, l.base_v_m);
            let outline = vec![
                (u - hu, v - hv),
                (u + hu, v - hv),
                (u + hu, v + hv),
                (u - hu, v + hv),
                (u - hu, v - hv),
            ];
            chart
                .draw_series([PathElement::new(
                    outline,
                    RGBColor(60, 60, 60).stroke_width(1),
                )])
                .map_err(plot_err)?;
            chart
                .draw_series([Circle::new((u, v), 4, BLACK.filled())])
                .map_err(plot_err)?;
            chart
                .draw_series([Text::new(
                    format!("S{k}"),
                    (u + 0.02, v - 0.05),
                    ("sans-serif", 14),
                )])
                .map_err(plot_err)?;
            k += 1;
        }
    }
    Ok(())
}

/// Below the floor line: each stop's base, its width along the wall.
fn draw_wall_stops<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, r: &job::JobReport) -> Result<()>
where
    DB::ErrorType: 'static,
{
    {
        let half = 0.275;
        for (k, s) in r.stops.iter().enumerate() {
            chart
                .draw_series([
                    Rectangle::new(
                        [(s.lateral_m - half, -0.6), (s.lateral_m + half, -0.2)],
                        RGBColor(90, 90, 90).mix(0.5).filled(),
                    ),
                    Rectangle::new(
                        [(s.lateral_m - half, -0.6), (s.lateral_m + half, -0.2)],
                        BLACK.stroke_width(1),
                    ),
                ])
                .map_err(plot_err)?;
            chart
                .draw_series([
                    Text::new(
                        format!("stop {k}: u = {:.2}", s.lateral_m),
                        (s.lateral_m - half + 0.02, -0.68),
                        ("sans-serif", 14),
                    ),
                    Text::new(
                        "▲".to_string(),
                        (s.lateral_m - 0.02, -0.18),
                        ("sans-serif", 14),
                    ),
                ])
                .map_err(plot_err)?;
        }
    }
    Ok(())
}

/// A rectangle's corners, counter-clockwise.
fn corners(r: &job::geometry::Rect) -> Vec<[f64; 2]> {
    vec![
        [r.u[0], r.v[0]],
        [r.u[1], r.v[0]],
        [r.u[1], r.v[1]],
        [r.u[0], r.v[1]],
    ]
}
