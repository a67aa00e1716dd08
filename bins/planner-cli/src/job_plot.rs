//! The job's picture: the wall with each placement's region in its own colour, the strokes,
//! the keep-outs, what is left out hatched, and the base stops drawn below the floor line.

use std::path::Path;

use anyhow::Result;
use job::JobOutcome;
use plotters::prelude::*;

use crate::plot::{colour, plot_err, write_figure, Figure};

/// Writes `stem.svg` and `stem.png`.
pub fn draw(outcome: &JobOutcome, stem: &Path) -> Result<()> {
    let dir = stem.parent().unwrap_or(Path::new("."));
    let name = stem.file_name().and_then(|n| n.to_str()).unwrap_or("job");
    write_figure(dir, name, (1400, 1000), &JobFigure { o: outcome })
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
            .build_cartesian_2d(-0.3..w + 0.3, -0.75..h + 0.15)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("u along the wall (m)")
            .y_desc("v up from the floor (m)")
            .disable_mesh()
            .draw()
            .map_err(plot_err)?;
        let rect = |u: [f64; 2], v: [f64; 2]| [(u[0], v[0]), (u[1], v[1])];
        chart
            .draw_series([Rectangle::new(
                rect(r.wall.u, r.wall.v),
                BLACK.stroke_width(2),
            )])
            .map_err(plot_err)?;
        let n = r.placements.len().max(2) - 1;
        for (k, p) in r.placements.iter().enumerate() {
            let c = colour(k as f64 / n as f64);
            chart
                .draw_series([
                    Rectangle::new(rect(p.region.u, p.region.v), c.mix(0.3).filled()),
                    Rectangle::new(rect(p.region.u, p.region.v), c.stroke_width(1)),
                ])
                .map_err(plot_err)?;
            if let Some(plan) = &self.o.plans[k] {
                let uv = job::coverage::surface_uv(plan);
                let pts: Vec<(f64, f64)> = plan
                    .samples
                    .iter()
                    .step_by(10)
                    .filter(|s| s.contact)
                    .map(|s| {
                        let p = uv(&s.tool_position);
                        (p[0], p[1])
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
        for k in &r.keep_outs {
            chart
                .draw_series([
                    Rectangle::new(rect(k.rect.u, k.rect.v), RGBColor(200, 200, 200).filled()),
                    Rectangle::new(rect(k.rect.u, k.rect.v), BLACK.stroke_width(1)),
                ])
                .map_err(plot_err)?;
            let at = (k.rect.u[0] + 0.05, 0.5 * (k.rect.v[0] + k.rect.v[1]));
            chart
                .draw_series([Text::new(k.name.clone(), at, ("sans-serif", 18))])
                .map_err(plot_err)?;
        }
        // Left out: blocks holding a missed cell, hatched by one diagonal each.
        let ras = &self.o.raster;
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
        // Base stops below the floor line: the base's width along the wall.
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
