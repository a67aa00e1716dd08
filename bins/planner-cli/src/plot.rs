//! Contour pictures of stability maps (SVG and PNG): coloured cells in %, the 0 % and
//! critical lines drawn by marching squares and labelled, unreachable points greyed.

use std::path::Path;

use anyhow::{Context, Result};
use nalgebra::Vector2;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use zmp::maps::Grid;

/// One scalar field over a map grid; NaN where the point has no value.
pub struct Field<'a> {
    pub grid: Grid,
    /// Row-major over `grid.shape()`.
    pub values: &'a [f64],
    /// Points that are colliding rather than out of reach (drawn darker).
    pub colliding: &'a [bool],
}

pub struct PlotSpec<'a> {
    pub title: &'a str,
    pub unit: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    /// Contour levels with labels, e.g. [(0.0, "0 %"), (25.0, "25 %")].
    pub levels: &'a [(f64, String)],
    /// Fixed colour range; `None` uses the data's range.
    pub range: Option<(f64, f64)>,
}

static FONT: std::sync::Once = std::sync::Once::new();

pub(crate) fn ensure_font() {
    FONT.call_once(|| {
        // A font embedded in the binary: PNGs render the same on a machine without fonts.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// A picture drawn the same way on the SVG and the PNG backend.
pub(crate) trait Figure {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<()>
    where
        DB::ErrorType: 'static;
}

/// plotters' errors carry the backend's type; as text they are enough to report.
pub(crate) fn plot_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow::anyhow!("{e:?}")
}

/// Writes `stem.svg` and `stem.png` of `size` pixels into `dir`.
pub(crate) fn write_figure(
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    fig: &impl Figure,
) -> Result<()> {
    ensure_font();
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        fig.draw(&root)
            .with_context(|| format!("drawing {}", svg.display()))?;
        root.present()
            .with_context(|| format!("writing {}", svg.display()))?;
    }
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        fig.draw(&root)
            .with_context(|| format!("drawing {}", png.display()))?;
        root.present()
            .with_context(|| format!("writing {}", png.display()))?;
    }
    Ok(())
}

struct MapFigure<'a> {
    field: &'a Field<'a>,
    spec: &'a PlotSpec<'a>,
}

impl Figure for MapFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        draw(root, self.field, self.spec)
    }
}

/// Writes `stem.svg` and `stem.png` into `dir`.
pub fn write_map(dir: &Path, stem: &str, field: &Field, spec: &PlotSpec) -> Result<()> {
    write_figure(dir, stem, (900, 760), &MapFigure { field, spec })
}

pub(crate) fn colour(t: f64) -> RGBColor {
    // Blue (low) → cyan → green → yellow → red (high), like the thesis's MATLAB maps.
    let t = t.clamp(0.0, 1.0);
    let stops = [
        (0.0, (30, 60, 200)),
        (0.25, (40, 180, 230)),
        (0.5, (60, 200, 90)),
        (0.75, (240, 220, 40)),
        (1.0, (220, 40, 30)),
    ];
    for w in stops.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let f = (t - t0) / (t1 - t0);
            let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
            return RGBColor(mix(c0.0, c1.0), mix(c0.1, c1.1), mix(c0.2, c1.2));
        }
    }
    RGBColor(220, 40, 30)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    field: &Field,
    spec: &PlotSpec,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let (main, bar) = root.split_horizontally(780);
    let (ni, nj) = field.grid.shape();
    let cells: Vec<(usize, usize)> = (0..ni).flat_map(|i| (0..nj).map(move |j| (i, j))).collect();
    let corners = |i: usize, j: usize| -> [Vector2<f64>; 4] {
        let (fi, fj) = (i as f64, j as f64);
        [
            field.grid.uv_frac(fi - 0.5, fj - 0.5),
            field.grid.uv_frac(fi - 0.5, fj + 0.5),
            field.grid.uv_frac(fi + 0.5, fj + 0.5),
            field.grid.uv_frac(fi + 0.5, fj - 0.5),
        ]
    };
    let (mut umin, mut umax, mut vmin, mut vmax) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(i, j) in &cells {
        for c in corners(i, j) {
            umin = umin.min(c.x);
            umax = umax.max(c.x);
            vmin = vmin.min(c.y);
            vmax = vmax.max(c.y);
        }
    }
    let finite: Vec<f64> = field
        .values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let (lo, hi) = spec.range.unwrap_or_else(|| {
        let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() && hi > lo {
            (lo, hi)
        } else {
            (0.0, 1.0)
        }
    });
    let mut chart = ChartBuilder::on(&main)
        .caption(spec.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(umin..umax, vmin..vmax)
        .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    chart
        .configure_mesh()
        .x_desc(spec.x_label)
        .y_desc(spec.y_label)
        .disable_mesh()
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let plot_err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("{e:?}");
    for &(i, j) in &cells {
        let k = i * nj + j;
        let v = field.values[k];
        let fill = if v.is_finite() {
            colour((v - lo) / (hi - lo))
        } else if field.colliding[k] {
            RGBColor(90, 90, 90)
        } else {
            RGBColor(215, 215, 215)
        };
        let pts: Vec<(f64, f64)> = corners(i, j).iter().map(|c| (c.x, c.y)).collect();
        chart
            .draw_series(std::iter::once(Polygon::new(pts, fill.filled())))
            .map_err(plot_err)?;
    }
    for (n, (level, label)) in spec.levels.iter().enumerate() {
        let style = if n == 0 {
            BLACK.stroke_width(2)
        } else {
            RED.stroke_width(2)
        };
        let segs = contour_segments(field, *level);
        for s in &segs {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(s[0].x, s[0].y), (s[1].x, s[1].y)],
                    style,
                )))
                .map_err(plot_err)?;
        }
        if let Some(s) = segs.get(segs.len() / 2) {
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (s[0].x, s[0].y),
                    ("sans-serif", 15).into_font().color(&style.color),
                )))
                .map_err(plot_err)?;
        }
    }
    colour_bar(&bar, lo, hi, spec.unit, 0)?;
    Ok(())
}

pub(crate) fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    lo: f64,
    hi: f64,
    unit: &str,
    decimals: usize,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    colour_bar_marked(area, lo, hi, unit, decimals, &[])
}

/// A colour bar from `lo` to `hi` with a black line at each of `marks` and its label beside
/// the bar (which then takes half the area's width).
pub(crate) fn colour_bar_marked<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    lo: f64,
    hi: f64,
    unit: &str,
    decimals: usize,
    marks: &[(f64, String)],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let mut chart: ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>> =
        ChartBuilder::on(area)
            .margin_top(40)
            .margin_bottom(52)
            .margin_right(10)
            .y_label_area_size(60)
            .caption(unit, ("sans-serif", 15))
            .build_cartesian_2d(0.0..if marks.is_empty() { 1.0 } else { 2.0 }, lo..hi)
            .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    chart
        .configure_mesh()
        .disable_x_axis()
        .disable_mesh()
        .label_style(("sans-serif", 14))
        .y_label_formatter(&|v| format!("{v:.decimals$}"))
        .draw()
        .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let steps = 100;
    chart
        .draw_series((0..steps).map(|k| {
            let a = lo + (hi - lo) * k as f64 / steps as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                colour(k as f64 / steps as f64).filled(),
            )
        }))
        .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    for (at, label) in marks.iter().filter(|(at, _)| (lo..=hi).contains(at)) {
        chart
            .draw_series([PathElement::new(
                vec![(0.0, *at), (1.1, *at)],
                BLACK.stroke_width(3),
            )])
            .map_err(|e| anyhow::anyhow!("{e:?}"))?;
        chart
            .draw_series([Text::new(
                label.clone(),
                (1.15, *at),
                ("sans-serif", 13).into_font().color(&BLACK).pos(
                    plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Left,
                        plotters::style::text_anchor::VPos::Center,
                    ),
                ),
            )])
            .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    }
    Ok(())
}

/// Marching squares over the index grid: line segments (in surface coordinates) where the
/// field crosses `level`. Cells with a missing corner are skipped.
pub fn contour_segments(field: &Field, level: f64) -> Vec<[Vector2<f64>; 2]> {
    let (ni, nj) = field.grid.shape();
    let jmax = if field.grid.wraps() { nj } else { nj - 1 };
    let mut out = Vec::new();
    for i in 0..ni.saturating_sub(1) {
        for j in 0..jmax {
            let j1 = (j + 1) % nj;
            // Corners counter-clockwise in index space.
            let idx = [(i, j), (i, j1), (i + 1, j1), (i + 1, j)];
            let frac = [
                (i as f64, j as f64),
                (i as f64, j as f64 + 1.0),
                (i as f64 + 1.0, j as f64 + 1.0),
                (i as f64 + 1.0, j as f64),
            ];
            let v: Vec<f64> = idx.iter().map(|&(a, b)| field.values[a * nj + b]).collect();
            if v.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let mut crossings = Vec::with_capacity(4);
            for e in 0..4 {
                let (a, b) = (e, (e + 1) % 4);
                if (v[a] - level) * (v[b] - level) < 0.0 || (v[a] == level && v[b] != level) {
                    let t = (level - v[a]) / (v[b] - v[a]);
                    let fi = frac[a].0 + (frac[b].0 - frac[a].0) * t;
                    let fj = frac[a].1 + (frac[b].1 - frac[a].1) * t;
                    crossings.push(field.grid.uv_frac(fi, fj));
                }
            }
            // Two crossings: one segment; four (saddle): pair them in order.
            for pair in crossings.chunks_exact(2) {
                out.push([pair[0], pair[1]]);
            }
        }
    }
    out
}
