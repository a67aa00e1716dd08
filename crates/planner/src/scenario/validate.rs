//! A spec validated against its robot: the model it plans with (slider, disc) and the
//! problem, part by part (the tool, the process or its band, the limits, the map; the site
//! and the region in their own modules).

use nalgebra::Vector2;
use zmp::ProcessParams;

use super::check::{err, in_range, positive, ScenarioError};
use super::region::region_of;
use super::site::{open_edge_overrun, site_of};
use super::spec::{
    AutoWord, BandSpec, FreeWord, GridKind, LimitsSpec, MapSpec, OverrunSpec, ProcessSpec,
    ScenarioSpec, SliderSpec, ToolSpec,
};
use crate::model::Model;
use crate::problem::{Problem, Region, Tool};
use crate::settings::{ForceBand, Limits, MapSettings, RemovalTargets};

/// The robot a scenario plans with: `robot` with the slider locked as the placement says
/// and the tool's disc mounted.
pub(super) fn model_of(
    spec: &ScenarioSpec,
    robot: &Model,
    file: &str,
) -> Result<Model, ScenarioError> {
    let slider_m = match spec.placement.slider_m {
        Some(SliderSpec::Height(h)) => Some(h),
        Some(SliderSpec::Word(FreeWord::Free)) | None => None,
    };
    let model = robot
        .with_slider(slider_m)
        .map_err(|e| err(file, "placement.slider_m", e.to_string()))?;
    let disc = positive(
        file,
        "tool.disc_diameter_m",
        spec.tool
            .disc_diameter_m
            .unwrap_or(robot.description.disc_diameter_m),
        1.0,
    )?;
    model
        .with_disc(disc)
        .map_err(|e| err(file, "tool.disc_diameter_m", e.to_string()))
}

/// The task of `spec`, validated against the robot `model` it is planned with.
pub(super) fn problem_of(
    spec: &ScenarioSpec,
    model: &Model,
    file: &str,
) -> Result<Problem, ScenarioError> {
    let site = site_of(spec, model, file)?;
    let (shape, [u0, u1], [v0, v1]) = region_of(file, &spec.region)?;
    let tool = tool_of(&spec.tool, model, file)?;
    let disc = tool.disc_diameter_m;
    let checked = |edges: [f64; 4]| -> Result<[f64; 4], ScenarioError> {
        let mut out = [0.0; 4];
        for (o, v) in out.iter_mut().zip(edges) {
            *o = in_range(file, "region.overrun_m", v, 0.0, disc / 2.0)?;
        }
        Ok(out)
    };
    let overrun_m = match spec.region.overrun_m {
        // Not yet `auto` by default (an edge is ground evenly only with the disc past it):
        // with it, blended corners must be the default too (issue 22).
        None => [0.0; 4],
        Some(OverrunSpec::Word(AutoWord::Auto)) => open_edge_overrun(
            &site.surface,
            &site.planes,
            site.contact_plane,
            [u0, u1, v0, v1],
            disc / 2.0,
        ),
        Some(OverrunSpec::All(v)) => checked([v; 4])?,
        Some(OverrunSpec::Edges(e)) => checked(e)?,
    };
    let (process, band) = process_of(&spec.process, model, file)?;
    Ok(Problem {
        name: file.to_string(),
        site,
        region: Region {
            min: Vector2::new(u0, v0),
            max: Vector2::new(u1, v1),
            shape,
            overrun_m,
        },
        tool,
        process,
        band,
        limits: limits_of(&spec.limits, file)?,
        mode: spec.mode,
        split: spec.split,
        stroke: spec.stroke,
        map: map_of(&spec.map, [u0, u1], [v0, v1], file)?,
        removal: removal_of(&spec.process, file)?,
    })
}

/// How far a blend may cut a zigzag corner by default (m): 0 (a stop at every corner) until
/// replanning and skipping work on grind legs and the tests that look for stroke legs are
/// rewritten (issue 22); then 0.01 (a right-angled corner's blend curves at most 44/m).
const DEFAULT_CORNER_TOLERANCE_M: f64 = 0.0;

/// The removal targets: 0 < min < max ≤ 10 nominal passes.
fn removal_of(spec: &ProcessSpec, file: &str) -> Result<RemovalTargets, ScenarioError> {
    let default = RemovalTargets::default();
    let min = spec.removal_min.unwrap_or(default.min);
    let max = spec.removal_max.unwrap_or(default.max);
    let min = in_range(file, "process.removal_min", min, 0.0, 10.0)?;
    let max = in_range(file, "process.removal_max", max, 0.0, 10.0)?;
    if min <= 0.0 || min >= max {
        return Err(err(
            file,
            "process.removal_min",
            format!("{min} must be above 0 and below process.removal_max ({max})"),
        ));
    }
    Ok(RemovalTargets { min, max })
}

/// A value of `raw` checked like [`in_range`], and for a band both ends so and low ≤ high:
/// the band (a value is the band of zero width) and whether it was given as one.
fn band_in_range(
    file: &str,
    field: &str,
    raw: BandSpec,
    lo: f64,
    hi: f64,
) -> Result<([f64; 2], bool), ScenarioError> {
    match raw {
        BandSpec::One(v) => in_range(file, field, v, lo, hi).map(|v| ([v, v], false)),
        BandSpec::Band([a, b]) => {
            let a = in_range(file, &format!("{field}[0]"), a, lo, hi)?;
            let b = in_range(file, &format!("{field}[1]"), b, lo, hi)?;
            if a > b {
                return Err(err(
                    file,
                    field,
                    format!("[{a}, {b}]: a band is [low, high], and {a} is above {b}"),
                ));
            }
            Ok(([a, b], true))
        }
    }
}

/// The disc (the model's, which [`model_of`] mounted) and the passes' overlap.
fn tool_of(spec: &ToolSpec, model: &Model, file: &str) -> Result<Tool, ScenarioError> {
    let disc = model.description.disc_diameter_m;
    let overlap = in_range(
        file,
        "tool.overlap_m",
        spec.overlap_m.unwrap_or(0.2 * disc),
        0.0,
        disc,
    )?;
    if overlap >= disc {
        return Err(err(
            file,
            "tool.overlap_m",
            format!("{overlap} must be smaller than the disc diameter {disc}"),
        ));
    }
    Ok(Tool {
        disc_diameter_m: disc,
        overlap_m: overlap,
        influence: spec.influence.unwrap_or_default(),
    })
}

/// The process at the band's centre, and the band if one was given.
fn process_of(
    spec: &ProcessSpec,
    model: &Model,
    file: &str,
) -> Result<(ProcessParams, Option<ForceBand>), ScenarioError> {
    let (force, force_band) = band_in_range(
        file,
        "process.normal_force_n",
        spec.normal_force_n,
        0.0,
        500.0,
    )?;
    let (friction, friction_band) = band_in_range(
        file,
        "process.friction_coefficient",
        spec.friction_coefficient,
        0.0,
        2.0,
    )?;
    // A band plans for its corners and reports its centre; one value is itself.
    let band = (force_band || friction_band).then_some(ForceBand {
        normal_force_n: force,
        friction_coefficient: friction,
    });
    let (normal_force_n, friction_coefficient) =
        band.map_or((force[0], friction[0]), |b| b.centre());
    let process = ProcessParams {
        normal_force_n,
        friction_coefficient,
        torque_nm: in_range(file, "process.torque_nm", spec.torque_nm, 0.0, 100.0)?,
        spindle_sign: model.description.spindle_sign,
    };
    Ok((process, band))
}

fn limits_of(l: &LimitsSpec, file: &str) -> Result<Limits, ScenarioError> {
    let static_percent = in_range(file, "limits.static_percent", l.static_percent, 0.0, 99.0)?;
    let limits = Limits {
        tool_speed_m_s: positive(file, "limits.tool_speed_m_s", l.tool_speed_m_s, 5.0)?,
        tool_accel_m_s2: match l.tool_accel_m_s2 {
            Some(a) => Some(positive(file, "limits.tool_accel_m_s2", a, 100.0)?),
            None => None,
        },
        critical_percent: in_range(
            file,
            "limits.critical_percent",
            l.critical_percent,
            0.0,
            99.0,
        )?,
        static_percent,
        stop_distance_m: positive(file, "limits.stop_distance_m", l.stop_distance_m, 1.0)?,
        segment_m: positive(file, "limits.segment_m", l.segment_m, 0.05)?,
        clearance_m: positive(file, "limits.clearance_m", l.clearance_m, 0.5)?,
        contact_tolerance_m: positive(
            file,
            "limits.contact_tolerance_m",
            l.contact_tolerance_m,
            0.01,
        )?,
        corner_tolerance_m: in_range(
            file,
            "limits.corner_tolerance_m",
            l.corner_tolerance_m.unwrap_or(DEFAULT_CORNER_TOLERANCE_M),
            0.0,
            0.05,
        )?,
    };
    if limits.segment_m < 1e-4 {
        return Err(err(
            file,
            "limits.segment_m",
            format!(
                "{} is below 0.1 mm, finer than any controller needs",
                limits.segment_m
            ),
        ));
    }
    Ok(limits)
}

/// Map grid (defaults: polar over the region's circumscribed circle).
fn map_of(
    spec: &MapSpec,
    [u0, u1]: [f64; 2],
    [v0, v1]: [f64; 2],
    file: &str,
) -> Result<MapSettings, ScenarioError> {
    let g = &spec.grid;
    let centre = g
        .centre_m
        .map(|c| Vector2::new(c[0], c[1]))
        .unwrap_or(Vector2::new((u0 + u1) / 2.0, (v0 + v1) / 2.0));
    let grid = match g.kind {
        GridKind::Polar => zmp::maps::Grid::Polar {
            centre,
            radius: g
                .radius_m
                .unwrap_or(0.5 * ((u1 - u0).powi(2) + (v1 - v0).powi(2)).sqrt()),
            rings: g.rings.unwrap_or(25),
            spokes: g.spokes.unwrap_or(72),
        },
        GridKind::Rect => zmp::maps::Grid::Rect {
            min: Vector2::new(u0, v0),
            max: Vector2::new(u1, v1),
            nu: g.nu.unwrap_or(50),
            nv: g.nv.unwrap_or(50),
        },
    };
    grid.validate().map_err(|e| err(file, "map.grid", e))?;
    Ok(MapSettings {
        accel_m_s2: positive(file, "map.accel_m_s2", spec.accel_m_s2, 50.0)?,
        grid,
    })
}
