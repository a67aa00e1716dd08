//! Figures in the plane: the ZMP on the ground, the tool path and the dwell on the surface.

use std::path::Path;

use anyhow::Result;
use nalgebra::Vector3;
use planner::Plan;
use planner_cli::figures::estop;
use planner_cli::figures::surface::{self as data, DwellMap, ZmpFigure};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::{colour, colour_bar, plot_err, write_figure, Figure};

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Axis ranges around `pts` with a margin, widened so one metre is as long on both axes in
/// an area of `w × h` pixels.
pub(crate) fn equal_aspect(pts: &[[f64; 2]], w: f64, h: f64) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in pts {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    let pad = 0.05 * (x1 - x0).max(y1 - y0).max(1e-3);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let (mut hw, mut hh) = ((x1 - x0) / 2.0 + pad, (y1 - y0) / 2.0 + pad);
    if hw / hh < w / h {
        hw = hh * w / h;
    } else {
        hh = hw * h / w;
    }
    ((cx - hw, cx + hw), (cy - hh, cy + hh))
}

fn closed(poly: &[[f64; 2]]) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = poly.iter().map(|p| (p[0], p[1])).collect();
    if let Some(&first) = v.first() {
        v.push(first);
    }
    v
}

fn outline<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    poly: &[[f64; 2]],
    style: ShapeStyle,
    label: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .draw_series(std::iter::once(PathElement::new(closed(poly), style)))
        .map_err(plot_err)?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
    Ok(())
}

fn legend<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>) -> Result<()>
where
    DB::ErrorType: 'static,
{
    legend_at(chart, SeriesLabelPosition::UpperRight)
}

/// The series' legend in a box at `position`.
pub(crate) fn legend_at<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    position: SeriesLabelPosition,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(position)
        .draw()
        .map_err(plot_err)
}

struct Zmp<'a> {
    plan: &'a Plan,
    f: ZmpFigure,
    /// The ZMP at the worst point of each sample's emergency stop, or why it is not drawn.
    stops: Result<Vec<(f64, f64, f64)>, String>,
}

impl Figure for Zmp<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(plot_err)?;
        let (main, bar) = root.split_horizontally(root.dim_in_pixel().0 - 130);
        let lim = &self.plan.limits;
        let title = format!("ZMP trace in the support polygon — {}", self.plan.scenario);
        let axes = ("x in S [m]", "y in S [m]");
        let mut chart = square_chart(&main, &title, 18, &self.f.polygon, axes)?;
        outline(
            &mut chart,
            &self.f.polygon,
            BLACK.stroke_width(2),
            "support polygon (0 %)",
        )?;
        outline(
            &mut chart,
            &self.f.static_line,
            RGBColor(230, 140, 20).stroke_width(2),
            &format!("static limit {} %", lim.static_percent),
        )?;
        outline(
            &mut chart,
            &self.f.critical,
            RED.stroke_width(2),
            &format!("critical line λ_DC {} %", lim.critical_percent),
        )?;
        let t1 = self.plan.samples.last().map_or(1.0, |s| s.t).max(1e-9);
        chart
            .draw_series(
                self.f
                    .trace
                    .iter()
                    .map(|&(t, x, y)| Circle::new((x, y), 2, colour(t / t1).filled())),
            )
            .map_err(plot_err)?
            .label("ZMP of each sample (colour: t)")
            .legend(|(x, y)| Circle::new((x, y), 3, colour(0.5).filled()));
        match &self.stops {
            Ok(stops) => {
                chart
                    .draw_series(
                        stops.iter().map(|&(t, x, y)| {
                            Cross::new((x, y), 3, colour(t / t1).stroke_width(1))
                        }),
                    )
                    .map_err(plot_err)?
                    .label("ZMP at the worst point of each sample's e-stop")
                    .legend(|(x, y)| Cross::new((x, y), 4, BLACK.stroke_width(1)));
            }
            Err(why) => {
                main.draw(&Text::new(
                    format!("e-stop points not drawn: {why}"),
                    (12, main.dim_in_pixel().1 as i32 - 20),
                    ("sans-serif", 13),
                ))
                .map_err(plot_err)?;
            }
        }
        legend(&mut chart)?;
        colour_bar(&bar, 0.0, t1, "t [s]", 0)
    }
}

pub fn zmp(plan: &Plan, dir: &Path, stem: &str) -> Result<()> {
    let f = data::zmp_figure(plan).map_err(anyhow::Error::msg)?;
    let stops = estop::estop_zmp_points(plan);
    write_figure(dir, stem, (900, 760), &Zmp { plan, f, stops })
}

fn region_poly(plan: &Plan) -> [[f64; 2]; 4] {
    let [u0, v0, u1, v1] = plan.surface.region;
    [[u0, v0], [u1, v0], [u1, v1], [u0, v1]]
}

/// The region's outlines: its rectangle, or its polygon's outline (with the rectangle it is
/// clipped to) and keep-outs.
pub(crate) fn region_outlines(plan: &Plan) -> Vec<Vec<[f64; 2]>> {
    let Some(p) = &plan.surface.region_polygon else {
        return vec![region_poly(plan).to_vec()];
    };
    let mut out = vec![p.outline.clone()];
    if let Some([u0, v0, u1, v1]) = p.clip {
        out.push(vec![[u0, v0], [u1, v0], [u1, v1], [u0, v1]]);
    }
    out.extend(p.keep_outs.iter().cloned());
    out
}

/// Pixel size of a surface figure: about 800 px on the region's longer side plus the bar.
pub(crate) fn surface_size(plan: &Plan) -> (u32, u32) {
    let [u0, v0, u1, v1] = plan.surface.region;
    let aspect = ((v1 - v0) / (u1 - u0).max(1e-6)).clamp(0.4, 2.5);
    let (w, h) = if aspect > 1.0 {
        (800.0 / aspect, 800.0)
    } else {
        (800.0, 800.0 * aspect)
    };
    (w as u32 + 240, h as u32 + 100)
}

/// Axes in surface coordinates around `region`, one metre as long on both, with its mesh.
pub(crate) fn surface_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    title_size: u32,
    region: &[[f64; 2]],
) -> Result<Chart<'a, DB>>
where
    DB::ErrorType: 'static,
{
    let axes = ("u (surface x axis) [m]", "v (surface y axis) [m]");
    square_chart(area, title, title_size, region, axes)
}

/// Axes around `pts`, one metre as long on both, with a mesh labelled `(x, y)`.
fn square_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    title_size: u32,
    pts: &[[f64; 2]],
    (x_desc, y_desc): (&str, &str),
) -> Result<Chart<'a, DB>>
where
    DB::ErrorType: 'static,
{
    let (w, h) = area.dim_in_pixel();
    let ((x0, x1), (y0, y1)) = equal_aspect(pts, w as f64 - 80.0, h as f64 - 90.0);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", title_size))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(plot_err)?;
    Ok(chart)
}

struct ToolPath<'a> {
    plan: &'a Plan,
}

impl Figure for ToolPath<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let plan = self.plan;
        root.fill(&WHITE).map_err(plot_err)?;
        let (main, bar) = root.split_horizontally(root.dim_in_pixel().0 - 130);
        let region = region_poly(plan);
        let title = format!(
            "Tool path on the surface, coloured by speed — {}",
            plan.scenario
        );
        let mut chart = surface_chart(&main, &title, 18, &region)?;
        let grey = RGBColor(150, 150, 150);
        for (n, u) in plan
            .uncovered
            .iter()
            .filter(|u| u.polygon_uv.len() >= 3)
            .enumerate()
        {
            let pts: Vec<(f64, f64)> = u.polygon_uv.iter().map(|p| (p[0], p[1])).collect();
            let s = chart
                .draw_series(std::iter::once(Polygon::new(pts, grey.mix(0.45).filled())))
                .map_err(plot_err)?;
            if n == 0 {
                s.label("left out (shaded)").legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 18, y + 5)], grey.mix(0.45).filled())
                });
            }
        }
        outline(&mut chart, &region, BLACK.stroke_width(2), "region")?;
        let uv: Vec<[f64; 2]> = plan
            .samples
            .iter()
            .map(|s| data::surface_uv(plan, &s.tool_position))
            .collect();
        let v_max = plan.limits.tool_speed_m_s;
        for (i, w) in plan.samples.windows(2).enumerate() {
            if w[0].leg != w[1].leg {
                continue;
            }
            let speed = Vector3::from(w[0].tool_velocity).norm();
            let style = if w[0].contact {
                colour(speed / v_max).stroke_width(3)
            } else {
                grey.stroke_width(1)
            };
            let seg = vec![(uv[i][0], uv[i][1]), (uv[i + 1][0], uv[i + 1][1])];
            chart
                .draw_series(std::iter::once(PathElement::new(seg, style)))
                .map_err(plot_err)?;
        }
        // Each sub-path's name and step direction at its first contact sample.
        for (k, sp) in plan.sub_paths.iter().enumerate() {
            let first = plan
                .samples
                .iter()
                .position(|s| s.contact && plan.legs.get(s.leg).is_some_and(|l| l.sub_path == k));
            if let Some(i) = first {
                let p = (uv[i][0], uv[i][1]);
                let dir = if sp.step_direction > 0.0 { "+" } else { "−" };
                chart
                    .draw_series(std::iter::once(Circle::new(p, 6, BLACK.stroke_width(2))))
                    .map_err(plot_err)?;
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at(p)
                            + Text::new(
                                format!("{} start, steps along {dir}", sp.name),
                                (8, -18),
                                ("sans-serif", 15),
                            ),
                    ))
                    .map_err(plot_err)?;
            }
        }
        legend(&mut chart)?;
        colour_bar(&bar, 0.0, v_max, "speed [m/s]", 2)
    }
}

pub fn tool_path(plan: &Plan, dir: &Path, stem: &str) -> Result<()> {
    write_figure(dir, stem, surface_size(plan), &ToolPath { plan })
}

/// Colour steps of the dwell picture: equal neighbours merge into one rectangle, which keeps
/// the SVG small at a few mm per cell.
const DWELL_LEVELS: f64 = 64.0;

struct Dwell<'a> {
    plan: &'a Plan,
    map: DwellMap,
    title: String,
}

impl Figure for Dwell<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (plan, m) = (self.plan, &self.map);
        root.fill(&WHITE).map_err(plot_err)?;
        let (main, bar) = root.split_horizontally(root.dim_in_pixel().0 - 130);
        let region = region_poly(plan);
        let mut chart = surface_chart(&main, &self.title, 16, &region)?;
        let hi = m.max().max(1e-9);
        let level = |v: f64| (v / hi * DWELL_LEVELS).round();
        let mut cells = Vec::new();
        for iv in 0..m.nv {
            let mut iu = 0;
            while iu < m.nu {
                let l = level(m.seconds[iv * m.nu + iu]);
                let start = iu;
                while iu < m.nu && level(m.seconds[iv * m.nu + iu]) == l {
                    iu += 1;
                }
                let (ua, ub) = (
                    m.origin[0] + start as f64 * m.cell_m,
                    m.origin[0] + iu as f64 * m.cell_m,
                );
                let (va, vb) = (
                    m.origin[1] + iv as f64 * m.cell_m,
                    m.origin[1] + (iv + 1) as f64 * m.cell_m,
                );
                let fill = if l == 0.0 {
                    RGBColor(215, 215, 215)
                } else {
                    colour(l / DWELL_LEVELS)
                };
                cells.push(Rectangle::new([(ua, va), (ub, vb)], fill.filled()));
            }
        }
        chart.draw_series(cells).map_err(plot_err)?;
        outline(
            &mut chart,
            &region,
            BLACK.stroke_width(2),
            "region (grey: never under the disc)",
        )?;
        legend(&mut chart)?;
        colour_bar(&bar, 0.0, hi, "dwell [s]", 2)
    }
}

/// Draws the dwell map and returns its spread for the summary.
pub fn dwell(plan: &Plan, dir: &Path, stem: &str) -> Result<String> {
    let map = data::dwell(plan, crate::plot_cmd::DWELL_CELL_M);
    let (p5, p95, max) = (map.percentile(0.05), map.percentile(0.95), map.max());
    let spread = format!("dwell over the region: p5 {p5:.3} s, p95 {p95:.3} s, max {max:.3} s");
    let title = format!(
        "Time under the disc ({:.0} mm cells) — {}: p5 {p5:.2} s, p95 {p95:.2} s, max {max:.2} s",
        map.cell_m * 1e3,
        plan.scenario
    );
    write_figure(dir, stem, surface_size(plan), &Dwell { plan, map, title })?;
    Ok(spread)
}
