//! The removal picture (docs/pictures.md): every cell's removal as a heat map on the fixed
//! scale 0 … 2 with the targets marked on the bar, the under-, un- and over-ground pieces
//! outlined, and a key with the figures. The parts are shared with the job's removal picture,
//! which draws them in the job's coordinates.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;
use plan_format::removal::{PieceKind, RemovalPiece, RemovalSummary};
use planner::Plan;
use planner_cli::figures::removal::{self as data, RemovalMap, TOUCHED};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::surface::{region_outlines, surface_chart, surface_size};
use crate::plot::{colour, colour_bar_marked, plot_err, write_figure, Figure};

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Top of the colour scale: twice one pass's centre line.
pub(crate) const SCALE_TOP: f64 = 2.0;
/// Colour steps over 0 … [`SCALE_TOP`]: equal neighbours merge into one rectangle, which
/// keeps the SVG small.
const LEVELS: f64 = 40.0;
/// Most blocks along the map's longer side; a larger map is drawn in blocks of several
/// cells, each the mean of its cells in the region.
const MAX_BLOCKS: usize = 400;
/// Width of the key beside the map (px).
pub(crate) const KEY_PX: u32 = 330;
/// Width of the colour bar (px).
pub(crate) const BAR_PX: u32 = 190;

const UNTOUCHED_FILL: RGBColor = RGBColor(215, 215, 215);
const UNDER_LINE: RGBColor = RGBColor(20, 30, 140);
const UNTOUCHED_LINE: RGBColor = BLACK;
const OVER_LINE: RGBColor = RGBColor(200, 0, 170);

/// What a block of cells shows.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Level {
    /// No cell of it is in the region.
    Outside,
    /// Every cell of it in the region is untouched.
    Untouched,
    /// A colour step.
    Step(u32),
}

fn level(map: &RemovalMap, iu: std::ops::Range<usize>, iv: std::ops::Range<usize>) -> Level {
    let (mut sum, mut n) = (0.0, 0usize);
    for j in iv {
        for i in iu.clone() {
            let k = j * map.nu + i;
            if map.in_region[k] {
                sum += map.values[k];
                n += 1;
            }
        }
    }
    if n == 0 {
        return Level::Outside;
    }
    let mean = sum / n as f64;
    if mean < TOUCHED {
        Level::Untouched
    } else {
        Level::Step((mean.min(SCALE_TOP) / SCALE_TOP * LEVELS).round() as u32)
    }
}

/// The heat map: blocks of cells in the region coloured by removal, untouched ones grey.
/// Equal neighbours along a row merge into one run, and a run repeated in the rows above
/// into one rectangle (strokes run along either axis), which keeps the SVG small.
pub(crate) fn draw_heat<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    map: &RemovalMap,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let step = map.nu.max(map.nv).div_ceil(MAX_BLOCKS).max(1);
    let (nbu, nbv) = (map.nu.div_ceil(step), map.nv.div_ceil(step));
    let block = |b: usize, n: usize| b * step..((b + 1) * step).min(n);
    // Open rectangles: (first block, one past the last, level) → first block row.
    let mut open: BTreeMap<(usize, usize, Level), usize> = BTreeMap::new();
    let mut rects = Vec::new();
    let mut close = |(u0, u1, l): (usize, usize, Level), v0: usize, v1: usize| {
        let fill = match l {
            Level::Outside => return,
            Level::Untouched => UNTOUCHED_FILL,
            Level::Step(s) => colour(s as f64 / LEVELS),
        };
        let (lo, _) = map.cell_corners(u0 * step, v0 * step);
        let (_, hi) = map.cell_corners((u1 * step).min(map.nu) - 1, (v1 * step).min(map.nv) - 1);
        rects.push(Rectangle::new(
            [(lo[0], lo[1]), (hi[0], hi[1])],
            fill.filled(),
        ));
    };
    for bv in 0..nbv {
        let mut runs = Vec::new();
        let mut bu = 0;
        while bu < nbu {
            let l = level(map, block(bu, map.nu), block(bv, map.nv));
            let start = bu;
            while bu < nbu && level(map, block(bu, map.nu), block(bv, map.nv)) == l {
                bu += 1;
            }
            runs.push((start, bu, l));
        }
        let ended: Vec<_> = open.keys().filter(|k| !runs.contains(k)).copied().collect();
        for k in ended {
            let v0 = open.remove(&k).unwrap_or(bv);
            close(k, v0, bv);
        }
        for run in runs {
            open.entry(run).or_insert(bv);
        }
    }
    for (k, v0) in open {
        close(k, v0, nbv);
    }
    chart.draw_series(rects).map_err(plot_err)?;
    Ok(())
}

fn line_of(kind: PieceKind) -> ShapeStyle {
    match kind {
        PieceKind::Under => UNDER_LINE.stroke_width(2),
        PieceKind::Untouched => UNTOUCHED_LINE.stroke_width(1),
        PieceKind::Over => OVER_LINE.stroke_width(2),
    }
}

/// Every piece's rings outlined in its kind's line.
pub(crate) fn draw_pieces<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    pieces: &[RemovalPiece],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let paths = pieces.iter().flat_map(|p| {
        p.rings.iter().map(move |ring| {
            let pts: Vec<(f64, f64)> = ring
                .iter()
                .chain(ring.first())
                .map(|v| (v[0], v[1]))
                .collect();
            PathElement::new(pts, line_of(p.kind))
        })
    });
    chart.draw_series(paths).map_err(plot_err)?;
    Ok(())
}

/// One line of the key: its swatch and its text.
enum Swatch {
    Fill(RGBColor),
    Line(ShapeStyle),
    Boxed(RGBColor, ShapeStyle),
    None,
}

/// The key: what the colours and outlines are, with the figures.
pub(crate) fn draw_key<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    heading: &str,
    s: &RemovalSummary,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let pct = |a: f64| 100.0 * a / s.region_m2.max(f64::MIN_POSITIVE);
    let count = |k: PieceKind| match s.pieces.iter().filter(|p| p.kind == k).count() {
        1 => "1 piece".to_string(),
        n => format!("{n} pieces"),
    };
    let lines = [
        (Swatch::None, heading.to_string()),
        (
            Swatch::Fill(colour(1.0 / SCALE_TOP)),
            format!(
                "cleared (≥ {}): {:.1} % ({:.3} m²)",
                s.min,
                pct(s.cleared_m2),
                s.cleared_m2
            ),
        ),
        (
            Swatch::Line(line_of(PieceKind::Under)),
            format!(
                "under (< {}): {:.1} %, {}",
                s.min,
                pct(s.under_m2),
                count(PieceKind::Under)
            ),
        ),
        (
            Swatch::Boxed(UNTOUCHED_FILL, line_of(PieceKind::Untouched)),
            format!(
                "untouched: {:.1} %, {}",
                pct(s.untouched_m2),
                count(PieceKind::Untouched)
            ),
        ),
        (
            Swatch::Line(line_of(PieceKind::Over)),
            format!(
                "over (> {}): {:.1} %, {}",
                s.max,
                pct(s.over_m2),
                count(PieceKind::Over)
            ),
        ),
        (
            Swatch::None,
            format!("p95 {:.2}, peak {:.2}", s.p95, s.peak),
        ),
        (
            Swatch::None,
            format!(
                "{} model, {:.0} mm cells, region {:.3} m²",
                s.influence.name(),
                s.cell_m * 1e3,
                s.region_m2
            ),
        ),
        (
            Swatch::None,
            "1.0: one pass's centre line at V_tmax".to_string(),
        ),
    ];
    let font = ("sans-serif", 14).into_font();
    for (n, (swatch, text)) in lines.iter().enumerate() {
        let y = 60 + 26 * n as i32;
        let (x0, x1) = (8, 32);
        match swatch {
            Swatch::Fill(c) => area
                .draw(&Rectangle::new([(x0, y - 6), (x1, y + 6)], c.filled()))
                .map_err(plot_err)?,
            Swatch::Line(style) => area
                .draw(&PathElement::new(vec![(x0, y), (x1, y)], *style))
                .map_err(plot_err)?,
            Swatch::Boxed(c, style) => {
                area.draw(&Rectangle::new([(x0, y - 6), (x1, y + 6)], c.filled()))
                    .map_err(plot_err)?;
                area.draw(&Rectangle::new([(x0, y - 6), (x1, y + 6)], *style))
                    .map_err(plot_err)?;
            }
            Swatch::None => {}
        }
        let x = if matches!(swatch, Swatch::None) {
            x0
        } else {
            x1 + 8
        };
        area.draw(&Text::new(text.clone(), (x, y - 7), font.clone()))
            .map_err(plot_err)?;
    }
    Ok(())
}

/// The colour bar 0 … [`SCALE_TOP`] with the targets marked.
pub(crate) fn draw_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &RemovalSummary,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    colour_bar_marked(
        area,
        0.0,
        SCALE_TOP,
        "removal",
        2,
        &[
            (s.min, format!("min {}", s.min)),
            (s.max, format!("max {}", s.max)),
        ],
    )
}

struct PlanRemoval<'a> {
    plan: &'a Plan,
    map: RemovalMap,
}

impl Figure for PlanRemoval<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (plan, map) = (self.plan, &self.map);
        let s = &map.summary;
        root.fill(&WHITE).map_err(plot_err)?;
        let w = root.dim_in_pixel().0;
        let (main, rest) = root.split_horizontally(w - KEY_PX - BAR_PX);
        let (key, bar) = rest.split_horizontally(KEY_PX);
        let title = format!(
            "Removal — {}: cleared {:.1} %, over {:.1} %",
            plan.scenario,
            s.cleared_percent(),
            s.over_percent()
        );
        let [u0, v0, u1, v1] = plan.surface.region;
        let bbox = [[u0, v0], [u1, v0], [u1, v1], [u0, v1]];
        let mut chart = surface_chart(&main, &title, 16, &bbox)?;
        draw_heat(&mut chart, map)?;
        for ring in region_outlines(plan) {
            let pts: Vec<(f64, f64)> = ring
                .iter()
                .chain(ring.first())
                .map(|v| (v[0], v[1]))
                .collect();
            chart
                .draw_series(std::iter::once(PathElement::new(
                    pts,
                    BLACK.stroke_width(2),
                )))
                .map_err(plot_err)?;
        }
        draw_pieces(&mut chart, &s.pieces)?;
        draw_key(&key, "black: the region's outline", s)?;
        draw_bar(&bar, s)
    }
}

/// Draws the plan's removal map and returns its figures for the summary; an error names
/// what is missing when the plan has no `summary.removal`.
pub fn removal(plan: &Plan, dir: &Path, stem: &str) -> Result<String> {
    let map = data::plan_removal(plan).map_err(anyhow::Error::msg)?;
    let s = &map.summary;
    let line = format!(
        "removal over the region: cleared {:.1} %, under {:.1} %, untouched {:.1} %, over {:.1} %; p95 {:.2}, peak {:.2}",
        s.cleared_percent(),
        100.0 * s.under_m2 / s.region_m2.max(f64::MIN_POSITIVE),
        100.0 * s.untouched_m2 / s.region_m2.max(f64::MIN_POSITIVE),
        s.over_percent(),
        s.p95,
        s.peak
    );
    let (w, h) = surface_size(plan);
    write_figure(dir, stem, (w + KEY_PX, h), &PlanRemoval { plan, map })?;
    Ok(line)
}
