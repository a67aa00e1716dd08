//! Drawing of a plan's figures; the data comes from `planner_cli::figures`.

use std::path::Path;

use anyhow::Result;
use planner::Plan;
use plotters::prelude::*;

mod curves;
mod phase;
pub(crate) mod removal;
mod surface;

pub(crate) use surface::{equal_aspect, legend_at};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    PhasePlane,
    Zmp,
    Margins,
    ToolPath,
    Joints,
    Dwell,
    Removal,
}

impl Kind {
    pub const ALL: [Kind; 7] = [
        Kind::PhasePlane,
        Kind::Zmp,
        Kind::Margins,
        Kind::ToolPath,
        Kind::Joints,
        Kind::Dwell,
        Kind::Removal,
    ];
    /// The `--kind` name, also the file stem.
    pub fn name(self) -> &'static str {
        match self {
            Kind::PhasePlane => "phase-plane",
            Kind::Zmp => "zmp",
            Kind::Margins => "margins",
            Kind::ToolPath => "tool-path",
            Kind::Joints => "joints",
            Kind::Dwell => "dwell",
            Kind::Removal => "removal",
        }
    }
}

/// Writes `DIR/<kind>.svg` and `.png`; returns a line for the summary where the figure has
/// numbers worth printing (the dwell spread, the removal figures).
pub fn write(kind: Kind, plan: &Plan, dir: &Path) -> Result<Option<String>> {
    let stem = kind.name();
    match kind {
        Kind::PhasePlane => phase::phase_plane(plan, dir, stem).map(|_| None),
        Kind::Margins => curves::margins(plan, dir, stem).map(|_| None),
        Kind::Joints => curves::joints(plan, dir, stem).map(|_| None),
        Kind::Zmp => surface::zmp(plan, dir, stem).map(|_| None),
        Kind::ToolPath => surface::tool_path(plan, dir, stem).map(|_| None),
        Kind::Dwell => surface::dwell(plan, dir, stem).map(Some),
        Kind::Removal => removal::removal(plan, dir, stem).map(Some),
    }
}

/// Distinct line colours for joints and series.
pub(crate) fn series_colour(k: usize) -> RGBColor {
    const C: [(u8, u8, u8); 8] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
    ];
    let c = C[k % C.len()];
    RGBColor(c.0, c.1, c.2)
}

/// Splits a series into the runs of points that are finite and within `[lo, hi]`, so a
/// curve leaving the axes breaks instead of being drawn along the frame.
pub(crate) fn runs(x: &[f64], y: &[f64], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let (mut out, mut run) = (Vec::new(), Vec::new());
    for (&a, &b) in x.iter().zip(y) {
        if b.is_finite() && b >= lo && b <= hi {
            run.push((a, b));
        } else if !run.is_empty() {
            out.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        out.push(run);
    }
    out
}

/// Smallest and largest finite value of some series (`None` if there is none).
pub(crate) fn finite_range<'a>(values: impl IntoIterator<Item = &'a f64>) -> Option<(f64, f64)> {
    let mut r: Option<(f64, f64)> = None;
    for &v in values {
        if v.is_finite() {
            r = Some(r.map_or((v, v), |(a, b)| (a.min(v), b.max(v))));
        }
    }
    r
}
