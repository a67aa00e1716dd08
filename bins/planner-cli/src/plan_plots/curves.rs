//! Figures over t: the margins and the joints.

use std::path::Path;

use anyhow::Result;
use planner::path::LegKind;
use planner::Plan;
use planner_cli::figures::curves::{self as data, JointSeries, MarginSeries};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{finite_range, runs, series_colour};
use crate::plot::{plot_err, write_figure, Figure};

/// Light fills of the leg kinds, behind the curves.
pub(crate) fn leg_fill(kind: LegKind) -> RGBColor {
    match kind {
        LegKind::Stroke | LegKind::Grind => RGBColor(225, 238, 250),
        LegKind::Blend => RGBColor(238, 244, 220),
        LegKind::Step => RGBColor(250, 236, 210),
        LegKind::Air => RGBColor(228, 228, 228),
        LegKind::Transfer => RGBColor(236, 222, 246),
    }
}

struct Margins<'a> {
    plan: &'a Plan,
    m: MarginSeries,
}

impl Figure for Margins<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(plot_err)?;
        let m = &self.m;
        let lam = self.plan.limits.critical_percent;
        let (lo, hi) = finite_range(
            m.s_long
                .iter()
                .chain(&m.s_lat)
                .chain(&m.stop_s_long)
                .chain(&m.stop_s_lat),
        )
        .unwrap_or((0.0, 100.0));
        let (y0, y1) = ((lo.min(lam) - 5.0).max(-100.0), (hi + 5.0).min(100.0));
        let t1 = m.t.last().copied().unwrap_or(1.0).max(1e-3);
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!(
                    "Stability margins over time (λ_DC = {lam} %) — {}",
                    self.plan.scenario
                ),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(m.t[0]..t1, y0..y1)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc("margin [%]")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(plot_err)?;
        let mut seen = Vec::new();
        for &(a, b, kind) in &m.legs {
            let fill = leg_fill(kind);
            let s = chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(a, y0), (b, y1)],
                    fill.filled(),
                )))
                .map_err(plot_err)?;
            if !seen.contains(&kind) {
                seen.push(kind);
                s.label(format!("{kind:?} leg").to_lowercase())
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 18, y + 5)], fill.filled())
                    });
            }
        }
        let lines: [(&[f64], &str, RGBColor, u32); 4] = [
            (&m.s_long, "S_long", series_colour(0), 2),
            (&m.s_lat, "S_lat", series_colour(2), 2),
            (&m.stop_s_long, "stop S_long", series_colour(4), 1),
            (&m.stop_s_lat, "stop S_lat", series_colour(1), 1),
        ];
        for (ys, label, c, w) in lines {
            let style = c.stroke_width(w);
            for (n, r) in runs(&m.t, ys, y0, y1).into_iter().enumerate() {
                let s = chart
                    .draw_series(std::iter::once(PathElement::new(r, style)))
                    .map_err(plot_err)?;
                if n == 0 {
                    s.label(label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
                }
            }
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(m.t[0], lam), (t1, lam)],
                RED.stroke_width(2),
            )))
            .map_err(plot_err)?
            .label(format!("λ_DC {lam} %"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RED.stroke_width(2)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(plot_err)?;
        Ok(())
    }
}

pub fn margins(plan: &Plan, dir: &Path, stem: &str) -> Result<()> {
    let m = data::margins(plan);
    write_figure(dir, stem, (1100, 600), &Margins { plan, m })
}

struct Joints<'a> {
    plan: &'a Plan,
    j: JointSeries,
}

impl Figure for Joints<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(plot_err)?;
        let j = &self.j;
        let names = &self.plan.robot.joint_names;
        let no_effort: Vec<&str> = names
            .iter()
            .zip(&j.torque)
            .filter(|(_, t)| t.is_none())
            .map(|(n, _)| n.as_str())
            .collect();
        let torque_title = if no_effort.is_empty() {
            "joint torque τ / effort limit".to_string()
        } else {
            format!(
                "joint torque τ / effort limit (no limit, not drawn: {})",
                no_effort.join(", ")
            )
        };
        let panels = root.split_evenly((3, 1));
        let rows: [(&str, Vec<Option<&Vec<f64>>>); 3] = [
            (
                "joint position, −1 lower … +1 upper limit",
                j.position.iter().map(Some).collect(),
            ),
            (
                "joint speed q̇ / velocity limit",
                j.speed.iter().map(Some).collect(),
            ),
            (&torque_title, j.torque.iter().map(|t| t.as_ref()).collect()),
        ];
        let t1 = j.t.last().copied().unwrap_or(1.0).max(1e-3);
        for (p, (title, series)) in panels.iter().zip(rows) {
            let mut chart = ChartBuilder::on(p)
                .caption(
                    format!("{title} — {}", self.plan.scenario),
                    ("sans-serif", 16),
                )
                .margin(8)
                .x_label_area_size(34)
                .y_label_area_size(50)
                .build_cartesian_2d(j.t[0]..t1, -1.1..1.1)
                .map_err(plot_err)?;
            chart
                .configure_mesh()
                .x_desc("t [s]")
                .y_desc("fraction of limit [–]")
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(plot_err)?;
            for (k, ys) in series.into_iter().enumerate() {
                let Some(ys) = ys else { continue };
                let style = series_colour(k).stroke_width(1);
                for (n, r) in runs(&j.t, ys, -1.1, 1.1).into_iter().enumerate() {
                    let s = chart
                        .draw_series(std::iter::once(PathElement::new(r, style)))
                        .map_err(plot_err)?;
                    if n == 0 {
                        s.label(names[k].clone()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], style)
                        });
                    }
                }
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 11))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(plot_err)?;
        }
        Ok(())
    }
}

pub fn joints(plan: &Plan, dir: &Path, stem: &str) -> Result<()> {
    let j = data::joints(plan);
    write_figure(dir, stem, (1100, 960), &Joints { plan, j })
}
