//! The phase plane ṡ(s): the plan's ṡ on top of the limit curve of every constraint kind.

use std::path::Path;

use anyhow::Result;
use planner::Plan;
use planner_cli::figures::leg_ranges;
use planner_cli::figures::limit_curves::{dynamic_curves, DynamicCurves};
use planner_cli::figures::phase::{self as data, PhaseLeg};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::{legend_at, runs, series_colour};
use crate::plot::{plot_err, write_figure, Figure};

const PHASE_NO_ROBOT: &str =
    "torque, ZMP and e-stop curves not drawn: the robot files the plan names did not load";

const TORQUE: RGBColor = RGBColor(200, 0, 0);
const ZMP: RGBColor = RGBColor(150, 0, 200);
const STOP: RGBColor = RGBColor(240, 150, 0);

/// A marker series: label, colour, which samples.
type Marker = (String, RGBColor, fn(&PhaseLeg) -> &Vec<bool>);

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

struct Phase<'a> {
    plan: &'a Plan,
    legs: Vec<PhaseLeg>,
    /// Each leg's sample range `[a, b)`, in the order of `legs`.
    ranges: Vec<(usize, usize)>,
    dynamic: Result<DynamicCurves, String>,
}

/// One limit curve as drawn: its legend text, line style, and whether dashed.
struct Curve {
    label: String,
    style: ShapeStyle,
    dashed: bool,
}

/// What a panel shows: its s range and ṡ up to `y_max`.
struct View {
    s: (f64, f64),
    y_max: f64,
}

/// Draws one curve's runs that are finite and in view (legend entry once, if any run is
/// drawn); NaN (not evaluated) samples are skipped, so a subsampled curve stays joined.
fn draw_curve<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    curve: &Curve,
    pieces: impl Iterator<Item = (Vec<f64>, Vec<f64>)>,
    view: &View,
) -> Result<bool>
where
    DB::ErrorType: 'static,
{
    let mut labelled = false;
    let (s0, s1) = view.s;
    for (s, v) in pieces {
        // Out of the s range as if above the picture: the run breaks there.
        let (s, v): (Vec<f64>, Vec<f64>) = s
            .iter()
            .zip(&v)
            .filter(|p| !p.1.is_nan())
            .map(|(&s, &v)| {
                (
                    s,
                    if (s0..=s1).contains(&s) {
                        v
                    } else {
                        f64::INFINITY
                    },
                )
            })
            .unzip();
        for r in runs(&s, &v, 0.0, view.y_max) {
            let style = curve.style;
            let anno = if curve.dashed {
                chart.draw_series(std::iter::once(DashedPathElement::new(r, 6, 4, style)))
            } else {
                chart.draw_series(std::iter::once(PathElement::new(r, style)))
            }
            .map_err(plot_err)?;
            if !labelled {
                labelled = true;
                anno.label(curve.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
            }
        }
    }
    Ok(labelled)
}

impl Phase<'_> {
    fn y_max(&self) -> f64 {
        let sd_max = self
            .legs
            .iter()
            .flat_map(|l| &l.sd)
            .fold(0.0, |a: f64, &b| a.max(b));
        // Room above the plan and the tool cap; caps far above are cut off.
        1.6 * sd_max.max(self.plan.limits.tool_speed_m_s)
    }

    /// Per leg (s, values) of one per-sample series.
    fn per_leg<'s>(&'s self, v: &'s [f64]) -> impl Iterator<Item = (Vec<f64>, Vec<f64>)> + 's {
        self.legs
            .iter()
            .zip(&self.ranges)
            .map(move |(l, &(a, b))| (l.s.clone(), v[a..b].to_vec()))
    }

    /// The speed caps the plan file gives (joint and tool speed).
    fn speed_caps<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>, view: &View) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        for (k, name) in self.plan.robot.joint_names.iter().enumerate() {
            let curve = Curve {
                label: format!("{name} speed cap"),
                style: series_colour(k + 1).stroke_width(1),
                dashed: false,
            };
            let pieces = self
                .legs
                .iter()
                .map(|l| (l.s.clone(), l.joint_speed_cap[k].clone()));
            draw_curve(chart, &curve, pieces, view)?;
        }
        Ok(())
    }

    /// The curves from the robot's dynamics; returns what the footnote should add.
    fn dynamic_caps<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        d: &DynamicCurves,
        view: &View,
    ) -> Result<Vec<String>>
    where
        DB::ErrorType: 'static,
    {
        let lam = self.plan.limits.critical_percent;
        let mut notes = Vec::new();
        let kinds = [
            ("joint torque", TORQUE, &d.torque, "|τ| ≤ effort"),
            ("ZMP", ZMP, &d.zmp, "critical lines at λ_DC"),
        ];
        for (name, colour, k, what) in kinds {
            if name == "joint torque" && !d.has_effort_limits {
                notes.push("no joint has an effort limit: no torque curve".into());
                continue;
            }
            let mvc = Curve {
                label: format!("{name} ({what}): largest ṡ, any s̈"),
                style: colour.stroke_width(1),
                dashed: true,
            };
            if !draw_curve(chart, &mvc, self.per_leg(&k.mvc), view)? {
                notes.push(format!("{name} ṡ cap (any s̈) above the picture"));
            }
            let reach = Curve {
                label: format!("{name} ({what}): from and to rest at leg ends"),
                style: colour.stroke_width(2),
                dashed: false,
            };
            draw_curve(chart, &reach, self.per_leg(&k.reach), view)?;
        }
        let stop = Curve {
            label: format!("e-stop cap (stop margins ≥ λ_DC {lam} %)"),
            style: STOP.stroke_width(2),
            dashed: false,
        };
        draw_curve(chart, &stop, self.per_leg(&d.estop), view)?;
        if d.estop_stride > 1 {
            notes.push(format!(
                "e-stop cap at every {}th sample and the legs' last ones",
                d.estop_stride
            ));
        }
        Ok(notes)
    }

    /// Where the plan's stored state is at a limit, a marker on its curve.
    fn markers<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        (s0, s1): (f64, f64),
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let near = data::LINE_NEAR_PERCENT;
        let marks: [Marker; 3] = [
            (
                format!("plan: torque ≥ {} % of effort", data::TORQUE_BINDS * 100.0),
                TORQUE,
                |l| &l.torque_at_limit,
            ),
            (
                format!("plan: S_long/S_lat within {near} % of λ_DC"),
                ZMP,
                |l| &l.zmp_near_line,
            ),
            (
                format!("plan: e-stop margin within {near} % of λ_DC"),
                STOP,
                |l| &l.stop_near_line,
            ),
        ];
        for (n, (label, c, pick)) in marks.into_iter().enumerate() {
            let pts: Vec<(f64, f64)> = self
                .legs
                .iter()
                .flat_map(|l| {
                    (0..l.s.len())
                        .filter(|&i| pick(l)[i] && (s0..=s1).contains(&l.s[i]))
                        .map(|i| (l.s[i], l.sd[i]))
                        .collect::<Vec<_>>()
                })
                .collect();
            let size = 4 - n as i32;
            chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, size, c.filled())))
                .map_err(plot_err)?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 9, y), size, c.filled()));
        }
        Ok(())
    }
}

/// One panel of the figure: its s range and caption; the whole plan's panel has the legend.
struct Panel {
    s: (f64, f64),
    caption: String,
    legend: bool,
}

/// Path length from a leg's start (or end) to its first (last) sample at 98 % of its top ṡ:
/// how long it accelerates (brakes).
fn ramp_len(leg: &PhaseLeg, at_end: bool) -> f64 {
    let top = leg.sd.iter().fold(0.0, |a: f64, &b| a.max(b));
    let fast = |i: &usize| leg.sd[*i] >= 0.98 * top;
    let n = leg.s.len();
    let i = if at_end {
        (0..n).rev().find(fast)
    } else {
        (0..n).find(fast)
    };
    match (i, leg.s.first(), leg.s.last()) {
        (Some(i), Some(&s0), Some(&s1)) => {
            if at_end {
                s1 - leg.s[i]
            } else {
                leg.s[i] - s0
            }
        }
        _ => 0.0,
    }
}

/// The zoom panels: the first two leg boundaries (a plan of one or two legs: its first
/// start, then its first boundary or end), each window 2.5 times the ramps next to it.
fn zooms(legs: &[PhaseLeg], s_max: f64) -> Vec<Panel> {
    // (boundary s, leg before, leg after) as indices into `legs`.
    let mut at: Vec<(f64, Option<usize>, Option<usize>)> = (1..legs.len())
        .filter_map(|k| Some((*legs[k].s.first()?, Some(k - 1), Some(k))))
        .take(2)
        .collect();
    if at.len() < 2 {
        if let Some(&s0) = legs.first().and_then(|l| l.s.first()) {
            at.insert(0, (s0, None, Some(0)));
        }
    }
    if at.len() < 2 {
        if let Some(&s1) = legs.last().and_then(|l| l.s.last()) {
            at.push((s1, Some(legs.len() - 1), None));
        }
    }
    let name = |k: usize| format!("leg {} ({:?})", legs[k].leg, legs[k].kind).to_lowercase();
    at.into_iter()
        .map(|(b, before, after)| {
            let step = legs[before.or(after).unwrap_or(0)]
                .s
                .windows(2)
                .map(|w| w[1] - w[0])
                .fold(0.0, f64::max);
            let ramp = before
                .map_or(0.0, |k| ramp_len(&legs[k], true))
                .max(after.map_or(0.0, |k| ramp_len(&legs[k], false)))
                .max(3.0 * step);
            let w = 2.5 * ramp.max(1e-6);
            let what: Vec<String> = [
                before.map(|k| format!("end of {}", name(k))),
                after.map(|k| format!("start of {}", name(k))),
            ]
            .into_iter()
            .flatten()
            .collect();
            Panel {
                s: ((b - w).max(0.0), (b + w).min(s_max.max(b + 1e-6))),
                caption: format!("zoom at s = {b:.3} m: {}", what.join(", ")),
                legend: false,
            }
        })
        .collect()
}

impl Phase<'_> {
    fn s_max(&self) -> f64 {
        self.legs
            .iter()
            .flat_map(|l| l.s.last())
            .fold(0.0, |a: f64, &b| a.max(b))
    }

    /// Draws one panel; returns the notes on what its curves leave out.
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        p: &Panel,
    ) -> Result<Vec<String>>
    where
        DB::ErrorType: 'static,
    {
        let y_max = self.y_max();
        let (font, label_area) = if p.legend { (18, 60) } else { (14, 50) };
        let mut chart = ChartBuilder::on(area)
            .caption(&p.caption, ("sans-serif", font))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(label_area)
            .build_cartesian_2d(p.s.0..p.s.1, 0.0..y_max)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("s along the path [m]")
            .y_desc("ṡ [m/s]")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(plot_err)?;
        let view = View { s: p.s, y_max };
        self.speed_caps(&mut chart, &view)?;
        let mut notes = match &self.dynamic {
            Ok(d) => self.dynamic_caps(&mut chart, d, &view)?,
            Err(why) => vec![format!("{PHASE_NO_ROBOT} ({why})")],
        };
        let tool = Curve {
            label: "tool speed cap".into(),
            style: series_colour(0).stroke_width(5),
            dashed: false,
        };
        let tool_caps = self
            .legs
            .iter()
            .map(|l| (l.s.clone(), l.tool_speed_cap.clone()));
        draw_curve(&mut chart, &tool, tool_caps, &view)?;
        let plan_sd = Curve {
            label: "plan ṡ".into(),
            style: BLACK.stroke_width(2),
            dashed: false,
        };
        let sd = self.legs.iter().map(|l| (l.s.clone(), l.sd.clone()));
        draw_curve(&mut chart, &plan_sd, sd, &view)?;
        self.markers(&mut chart, p.s)?;
        if p.legend {
            legend_at(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        if self.dynamic.is_ok() {
            notes.insert(
                0,
                "curves at the limits themselves (the plan keeps a guard band inside them)".into(),
            );
        }
        Ok(notes)
    }
}

impl Figure for Phase<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(plot_err)?;
        let (area, foot) = root.split_vertically(root.dim_in_pixel().1 - 28);
        let (top, bottom) = area.split_vertically(560);
        let s_max = self.s_max();
        let main = Panel {
            s: (0.0, s_max.max(1e-3)),
            caption: format!("Phase plane ṡ(s) per leg — {}", self.plan.scenario),
            legend: true,
        };
        let notes = self.panel(&top, &main)?;
        let zooms = zooms(&self.legs, s_max);
        let halves = bottom.split_evenly((1, zooms.len().max(1)));
        for (p, a) in zooms.iter().zip(&halves) {
            self.panel(a, p)?;
        }
        foot.draw_text(
            &notes.join("; "),
            &("sans-serif", 13).into_font().color(&BLACK),
            (14, 6),
        )
        .map_err(plot_err)?;
        Ok(())
    }
}

pub fn phase_plane(plan: &Plan, dir: &Path, stem: &str) -> Result<()> {
    let fig = Phase {
        plan,
        legs: data::phase_plane(plan),
        ranges: leg_ranges(plan)
            .into_iter()
            .map(|(_, a, b)| (a, b))
            .collect(),
        dynamic: dynamic_curves(plan),
    };
    write_figure(dir, stem, (1100, 960), &fig)
}
