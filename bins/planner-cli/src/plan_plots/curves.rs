//! Figures over s or t: the phase plane, the margins and the joints.

use std::path::Path;

use anyhow::Result;
use planner::path::LegKind;
use planner::plan_figures::{self, JointSeries, MarginSeries, PhaseLeg};
use planner::Plan;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{finite_range, runs, series_colour};
use crate::plot::{plot_err, write_figure, Figure};

/// What the phase plane does not draw as a curve, said in the picture.
const PHASE_NOT_DRAWN: &str =
    "e-stop cap not drawn (markers show where the e-stop margins come near the line)";
const PHASE_NO_ROBOT: &str =
    "torque, ZMP and e-stop caps not drawn: the robot files the plan names did not load";

/// A marker series: label, colour, which samples.
type Marker = (String, RGBColor, fn(&PhaseLeg) -> &Vec<bool>);

struct Phase<'a> {
    plan: &'a Plan,
    legs: Vec<PhaseLeg>,
    /// Per leg: (torque cap, ZMP cap); None if the robot did not load.
    dynamic: Option<Vec<(Vec<f64>, Vec<f64>)>>,
    /// Why the robot did not load.
    no_robot: Option<String>,
}

impl Figure for Phase<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(plot_err)?;
        let (area, foot) = root.split_vertically(root.dim_in_pixel().1 - 28);
        let s_max = self
            .legs
            .iter()
            .flat_map(|l| l.s.last())
            .fold(0.0, |a: f64, &b| a.max(b));
        let sd_max = self
            .legs
            .iter()
            .flat_map(|l| &l.sd)
            .fold(0.0, |a: f64, &b| a.max(b));
        // Room above the plan and the tool cap; joint caps far above are cut off.
        let y_max = 1.6 * sd_max.max(self.plan.limits.tool_speed_m_s);
        let mut chart = ChartBuilder::on(&area)
            .caption(
                format!("Phase plane ṡ(s) per leg — {}", self.plan.scenario),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..s_max.max(1e-3), 0.0..y_max)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("s along the path [m]")
            .y_desc("ṡ [m/s]")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(plot_err)?;
        let n = self.plan.robot.joint_names.len();
        let mut labelled = vec![false; n + 4];
        let mut line = |pts: Vec<(f64, f64)>, style: ShapeStyle, label: Option<(usize, String)>| {
            let series = chart
                .draw_series(std::iter::once(PathElement::new(pts, style)))
                .map_err(plot_err)?;
            if let Some((slot, text)) = label {
                if !labelled[slot] {
                    labelled[slot] = true;
                    series
                        .label(text)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
                }
            }
            anyhow::Ok(())
        };
        for (li, leg) in self.legs.iter().enumerate() {
            if let Some(d) = &self.dynamic {
                let (tau, zmp) = &d[li];
                for r in runs(&leg.s, tau, 0.0, y_max) {
                    line(
                        r,
                        RGBColor(200, 0, 0).stroke_width(2),
                        Some((n + 2, "joint torque cap".into())),
                    )?;
                }
                for r in runs(&leg.s, zmp, 0.0, y_max) {
                    line(
                        r,
                        RGBColor(150, 0, 200).stroke_width(2),
                        Some((n + 3, "ZMP cap (λ_DC)".into())),
                    )?;
                }
            }
            for k in 0..n {
                let style = series_colour(k + 1).stroke_width(1);
                let name = &self.plan.robot.joint_names[k];
                for r in runs(&leg.s, &leg.joint_speed_cap[k], 0.0, y_max) {
                    line(r, style, Some((k + 2, format!("{name} speed cap"))))?;
                }
            }
            for r in runs(&leg.s, &leg.tool_speed_cap, 0.0, y_max) {
                line(
                    r,
                    series_colour(0).stroke_width(5),
                    Some((1, "tool speed cap".into())),
                )?;
            }
            for r in runs(&leg.s, &leg.sd, 0.0, y_max) {
                line(r, BLACK.stroke_width(2), Some((0, "plan ṡ".into())))?;
            }
        }
        // Where a limit without a drawable cap is reached, a marker on the plan's curve.
        let near = plan_figures::LINE_NEAR_PERCENT;
        let marks: [Marker; 3] = [
            (
                format!(
                    "joint torque ≥ {} % of its effort limit",
                    plan_figures::TORQUE_BINDS * 100.0
                ),
                RGBColor(200, 0, 0),
                |l| &l.torque_at_limit,
            ),
            (
                format!("S_long/S_lat within {near} % of λ_DC"),
                RGBColor(150, 0, 200),
                |l| &l.zmp_near_line,
            ),
            (
                format!("e-stop margin within {near} % of λ_DC"),
                RGBColor(240, 150, 0),
                |l| &l.stop_near_line,
            ),
        ];
        for (n, (label, c, pick)) in marks.into_iter().enumerate() {
            let pts: Vec<(f64, f64)> = self
                .legs
                .iter()
                .flat_map(|l| {
                    (0..l.s.len())
                        .filter(|&i| pick(l)[i])
                        .map(|i| (l.s[i], l.sd[i]))
                        .collect::<Vec<_>>()
                })
                .collect();
            let size = 5 - n as i32;
            chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, size, c.filled())))
                .map_err(plot_err)?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 9, y), size, c.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(plot_err)?;
        let note = match &self.no_robot {
            None => PHASE_NOT_DRAWN.to_string(),
            Some(why) => format!("{PHASE_NO_ROBOT} ({why})"),
        };
        foot.draw_text(
            &note,
            &("sans-serif", 13).into_font().color(&BLACK),
            (14, 6),
        )
        .map_err(plot_err)?;
        Ok(())
    }
}

pub fn phase_plane(plan: &Plan, dir: &Path, stem: &str) -> Result<()> {
    let legs = plan_figures::phase_plane(plan);
    let (dynamic, no_robot) = match planner::plan_figures_dynamic::dynamic_caps(plan) {
        Ok(c) => {
            let per_leg = plan_figures::leg_ranges(plan)
                .into_iter()
                .map(|(_, a, b)| (c.torque[a..b].to_vec(), c.zmp[a..b].to_vec()))
                .collect();
            (Some(per_leg), None)
        }
        Err(e) => (None, Some(e)),
    };
    let fig = Phase {
        plan,
        legs,
        dynamic,
        no_robot,
    };
    write_figure(dir, stem, (1100, 640), &fig)
}

/// Light fills of the leg kinds, behind the curves.
pub(crate) fn leg_fill(kind: LegKind) -> RGBColor {
    match kind {
        LegKind::Stroke => RGBColor(225, 238, 250),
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
    let m = plan_figures::margins(plan);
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
    let j = plan_figures::joints(plan);
    write_figure(dir, stem, (1100, 960), &Joints { plan, j })
}
