//! Job files: which wall to clear, with which robot, from where, under which limits.
//! Parsed with serde and validated once; errors name the file and the field.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde_yaml_ng::Value;

use crate::geometry::Rect;

pub(crate) use planner::scenario::{err, in_range as range, positive};
/// A job-file error: the file, the field, and what is wrong with it (the scenarios' error).
pub use planner::ScenarioError as JobError;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJob {
    robot: PathBuf,
    surface: RawSurface,
    #[serde(default)]
    keep_outs: Vec<RawKeepOut>,
    room: RawRoom,
    corridor: RawCorridor,
    #[serde(default)]
    candidates: RawCandidates,
    #[serde(default)]
    tool: Option<Value>,
    process: Value,
    limits: Value,
    base: RawBase,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase", tag = "kind")]
enum RawSurface {
    Wall { width_m: f64, height_m: f64 },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawKeepOut {
    name: String,
    u_m: [f64; 2],
    v_m: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRoom {
    ceiling_height_m: f64,
    /// Neighbouring walls at both ends of the wall (u = 0 and u = width).
    #[serde(default)]
    side_walls: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCorridor {
    distance_m: [f64; 2],
    lateral_m: [f64; 2],
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCandidates {
    #[serde(default)]
    distance_m: Option<Vec<f64>>,
    #[serde(default)]
    slider_m: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBase {
    drive_speed_m_s: f64,
    drive_accel_m_s2: f64,
    estop_decel_m_s2: f64,
    setup_time_s: f64,
}

/// A keep-out rectangle (window, door, socket) in wall coordinates.
#[derive(Debug, Clone, serde::Serialize)]
pub struct KeepOut {
    pub name: String,
    pub rect: Rect,
}

/// The holonomic base's drive limits.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct BaseLimits {
    pub drive_speed_m_s: f64,
    pub drive_accel_m_s2: f64,
    pub estop_decel_m_s2: f64,
    pub setup_time_s: f64,
}

/// A validated job.
#[derive(Debug, Clone)]
pub struct Job {
    pub path: PathBuf,
    /// The robot sidecar, resolved against the job file's folder.
    pub robot: PathBuf,
    pub width_m: f64,
    pub height_m: f64,
    pub keep_outs: Vec<KeepOut>,
    pub ceiling_height_m: f64,
    pub side_walls: bool,
    pub distance_range_m: [f64; 2],
    pub lateral_range_m: [f64; 2],
    pub distance_candidates_m: Vec<f64>,
    /// `None`: the robot has no slider.
    pub slider_candidates_m: Option<Vec<f64>>,
    /// Passed on to every placement's scenario unchanged (validated there).
    pub tool: Option<Value>,
    pub process: Value,
    pub limits: Value,
    pub base: BaseLimits,
}

impl Job {
    /// The wall's rectangle in wall coordinates (u from its left end, v up from the floor).
    pub fn wall(&self) -> Rect {
        Rect::new([0.0, self.width_m], [0.0, self.height_m])
    }

    pub fn load(path: &Path) -> Result<Job, JobError> {
        let file = path.display().to_string();
        let text = kinematics::read_text_file(path, kinematics::MAX_MODEL_FILE_BYTES)
            .map_err(|r| err(&file, "(file)", r))?;
        let raw: RawJob = planner::scenario::parse_yaml(&text, &file)?;
        validate(raw, path, &file)
    }
}

fn interval(
    file: &str,
    field: &str,
    [a, b]: [f64; 2],
    lo: f64,
    hi: f64,
) -> Result<[f64; 2], JobError> {
    range(file, field, a, lo, hi)?;
    range(file, field, b, lo, hi)?;
    if b < a {
        return Err(err(file, field, format!("[{a}, {b}] needs min ≤ max")));
    }
    Ok([a, b])
}

fn validate(raw: RawJob, path: &Path, file: &str) -> Result<Job, JobError> {
    let RawSurface::Wall { width_m, height_m } = raw.surface;
    let width_m = range(file, "surface.width_m", width_m, 0.3, 20.0)?;
    let height_m = range(file, "surface.height_m", height_m, 0.3, 6.0)?;
    let ceiling = range(
        file,
        "room.ceiling_height_m",
        raw.room.ceiling_height_m,
        height_m,
        6.0,
    )?;
    let mut keep_outs = Vec::new();
    for (i, k) in raw.keep_outs.iter().enumerate() {
        let f = |s: &str| format!("keep_outs[{i}].{s}");
        let u = interval(file, &f("u_m"), k.u_m, 0.0, width_m)?;
        let v = interval(file, &f("v_m"), k.v_m, 0.0, height_m)?;
        let rect = Rect::new(u, v);
        if rect.area() <= 0.0 {
            return Err(err(file, &f("u_m"), "the keep-out has no area"));
        }
        keep_outs.push(KeepOut {
            name: k.name.clone(),
            rect,
        });
    }
    let distance = interval(
        file,
        "corridor.distance_m",
        raw.corridor.distance_m,
        0.3,
        5.0,
    )?;
    let lateral = interval(
        file,
        "corridor.lateral_m",
        raw.corridor.lateral_m,
        -5.0,
        width_m + 5.0,
    )?;
    let distances = match raw.candidates.distance_m {
        Some(d) if d.is_empty() => return Err(err(file, "candidates.distance_m", "is empty")),
        Some(d) => d,
        None => vec![0.5 * (distance[0] + distance[1])],
    };
    for &d in &distances {
        range(file, "candidates.distance_m", d, distance[0], distance[1])?;
    }
    let sliders = match raw.candidates.slider_m {
        Some(s) if s.is_empty() => return Err(err(file, "candidates.slider_m", "is empty")),
        s => s,
    };
    let b = &raw.base;
    let base = BaseLimits {
        drive_speed_m_s: positive(file, "base.drive_speed_m_s", b.drive_speed_m_s, 5.0)?,
        drive_accel_m_s2: positive(file, "base.drive_accel_m_s2", b.drive_accel_m_s2, 20.0)?,
        estop_decel_m_s2: positive(file, "base.estop_decel_m_s2", b.estop_decel_m_s2, 20.0)?,
        setup_time_s: range(file, "base.setup_time_s", b.setup_time_s, 0.0, 3600.0)?,
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    Ok(Job {
        path: path.to_path_buf(),
        robot: dir.join(&raw.robot),
        width_m,
        height_m,
        keep_outs,
        ceiling_height_m: ceiling,
        side_walls: raw.room.side_walls,
        distance_range_m: distance,
        lateral_range_m: lateral,
        distance_candidates_m: distances,
        slider_candidates_m: sliders,
        tool: raw.tool,
        process: raw.process,
        limits: raw.limits,
        base,
    })
}
