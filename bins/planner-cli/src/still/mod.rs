//! A still of a plan log as the README's Foxglove layout shows it: the 3D panel (display
//! frame S, the scene topics posed by `/tf`) and two Plot panels of `/zmpath/samples`, all
//! drawn from what [`plan_log::snapshot::Snapshot`] reads back from the file.

use anyhow::Result;
use plan_log::snapshot::Snapshot;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::Value;

use crate::plan_plots::{finite_range, legend_at, runs, series_colour};
use crate::plot::{plot_err, Figure};

pub mod pieces;
pub mod view;

/// Pixel size of the still.
pub const SIZE: (u32, u32) = (1500, 860);
/// Width of the 3D panel; the plots share the rest.
const SCENE_WIDTH: u32 = 900;
const TITLE_BAR: u32 = 28;
/// The 3D panel's view: from behind the robot's right side, 30° above the ground.
const AZIMUTH_DEG: f64 = -125.0;
const ELEVATION_DEG: f64 = 28.0;
/// Margins below this are off the plot (lift-off logs −1000 %).
const MARGIN_FLOOR: f64 = -100.0;

pub struct Still<'a> {
    pub snap: &'a Snapshot,
    pub pieces: &'a pieces::Pieces,
}

/// A field of every sample, NaN where it is missing.
fn field(samples: &[(u64, Value)], key: &str) -> Vec<f64> {
    samples
        .iter()
        .map(|(_, v)| v.get(key).and_then(Value::as_f64).unwrap_or(f64::NAN))
        .collect()
}

impl Still<'_> {
    fn plan_number(&self, path: &[&str]) -> Option<f64> {
        let mut v = self.snap.plan.as_ref()?;
        for key in path {
            v = v.get(key)?;
        }
        v.as_f64()
    }

    /// Plan time of the snapshot (log time − the plan's log offset).
    fn plan_t(&self) -> f64 {
        self.snap.log_time_ns as f64 * 1e-9 - self.plan_number(&["log_offset_s"]).unwrap_or(0.0)
    }
}

/// Splits off a Foxglove-like title bar with `title`; returns the panel's body.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>>
where
    DB::ErrorType: 'static,
{
    let (bar, body) = area.split_vertically(TITLE_BAR);
    bar.fill(&RGBColor(228, 228, 234)).map_err(plot_err)?;
    bar.draw(&Text::new(
        title.to_string(),
        (10, 6),
        ("sans-serif", 15).into_font().color(&RGBColor(40, 40, 50)),
    ))
    .map_err(plot_err)?;
    area.draw(&Rectangle::new(
        [
            (0, 0),
            (
                area.dim_in_pixel().0 as i32 - 1,
                area.dim_in_pixel().1 as i32 - 1,
            ),
        ],
        RGBColor(190, 190, 200),
    ))
    .map_err(plot_err)?;
    Ok(body)
}

/// One Plot panel: `keys` of `/zmpath/samples` over plan time, a cursor at the still's time
/// and, if given, a level line.
fn plot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    still: &Still,
    keys: &[&str],
    (y_desc, floor): (&str, Option<f64>),
    level: Option<(f64, String)>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let samples = &still.snap.samples;
    let t = field(samples, "t");
    let series: Vec<Vec<f64>> = keys.iter().map(|k| field(samples, k)).collect();
    let (t0, t1) = finite_range(&t).unwrap_or((0.0, 1.0));
    let shown = series
        .iter()
        .flatten()
        .filter(|v| floor.is_none_or(|f| **v >= f));
    let (mut lo, mut hi) = finite_range(shown).unwrap_or((0.0, 1.0));
    if let Some((l, _)) = &level {
        (lo, hi) = (lo.min(*l), hi.max(*l));
    }
    let pad = 0.05 * (hi - lo).max(1e-6);
    let (lo, hi) = (lo - pad, hi + pad);
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(52)
        .build_cartesian_2d(t0..t1.max(t0 + 1e-6), lo..hi)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(y_desc)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(plot_err)?;
    for (k, (key, y)) in keys.iter().zip(&series).enumerate() {
        let c = series_colour(k);
        for (n, run) in runs(&t, y, lo, hi).into_iter().enumerate() {
            let s = chart
                .draw_series(LineSeries::new(run, c.stroke_width(1)))
                .map_err(plot_err)?;
            if n == 0 {
                s.label(format!("/zmpath/samples.{key}"))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                    });
            }
        }
    }
    if let Some((l, label)) = level {
        chart
            .draw_series(LineSeries::new([(t0, l), (t1, l)], RED.stroke_width(1)))
            .map_err(plot_err)?
            .label(label)
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RED.stroke_width(1)));
    }
    let now = still.plan_t();
    chart
        .draw_series(LineSeries::new(
            [(now, lo), (now, hi)],
            BLACK.stroke_width(1),
        ))
        .map_err(plot_err)?;
    legend_at(&mut chart, SeriesLabelPosition::LowerRight)
}

impl Figure for Still<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&RGBColor(244, 244, 247)).map_err(plot_err)?;
        let (scene, plots) = root.split_horizontally(SCENE_WIDTH);
        let title = format!(
            "3D — display frame S — /zmpath/robot, /zmpath/scene, /zmpath/zmp, /tf at log time {:.2} s (plan t = {:.2} s)",
            self.snap.log_time_ns as f64 * 1e-9,
            self.plan_t()
        );
        let body = panel(&scene, &title)?;
        let camera = view::Camera::new(AZIMUTH_DEG.to_radians(), ELEVATION_DEG.to_radians());
        view::draw_scene(&body, self.pieces, &camera)?;

        let (top, bottom) = plots.split_vertically(plots.dim_in_pixel().1 / 2);
        let critical = self
            .plan_number(&["limits", "critical_percent"])
            .map(|l| (l, format!("critical line λ_DC {l} %")));
        let margins = ["s_long", "s_lat", "stop_s_long", "stop_s_lat"];
        let body = panel(&top, "Plot — ZMP margins and their e-stop worst (%)")?;
        plot(
            &body,
            self,
            &margins,
            ("margin [%]", Some(MARGIN_FLOOR)),
            critical,
        )?;
        let body = panel(&bottom, "Plot — path speed ṡ (m/s; rad/s on transfer legs)")?;
        plot(&body, self, &["sd"], ("ṡ", None), None)
    }
}
