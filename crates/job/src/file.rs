//! Job files: which wall to clear, with which robot, from where, under which limits.
//! Parsed with serde and validated once; errors name the file and the field.

use std::path::{Path, PathBuf};

use planner::scenario::{LimitsSpec, ProcessSpec, ToolSpec};
use serde::Deserialize;

use crate::geometry::Rect;
use planner::polygon::Polygon;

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
    tool: ToolSpec,
    process: ProcessSpec,
    limits: LimitsSpec,
    base: RawBase,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase", tag = "kind")]
enum RawSurface {
    Wall {
        width_m: f64,
        height_m: f64,
        /// The clearable outline within the width × height, if not all of it (a wall with a
        /// sloped top under stairs).
        #[serde(default)]
        outline_m: Option<Vec<[f64; 2]>>,
    },
    /// A ceiling `height_m` above the floor; `size_m`: its extent along u and v.
    Ceiling {
        height_m: f64,
        size_m: [f64; 2],
        #[serde(default)]
        outline_m: Option<Vec<[f64; 2]>>,
    },
    /// A floor area; `size_m`: its extent along u (the robot's forward direction) and v.
    Floor {
        size_m: [f64; 2],
        #[serde(default)]
        outline_m: Option<Vec<[f64; 2]>>,
    },
}

/// A keep-out: a rectangle (`u_m`, `v_m`) or a polygon (`polygon_m`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawKeepOut {
    name: String,
    #[serde(default)]
    u_m: Option<[f64; 2]>,
    #[serde(default)]
    v_m: Option<[f64; 2]>,
    #[serde(default)]
    polygon_m: Option<Vec<[f64; 2]>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRoom {
    /// Required for a wall; a ceiling job's ceiling is its surface.
    #[serde(default)]
    ceiling_height_m: Option<f64>,
    /// Neighbouring walls at both ends of the wall (u = 0 and u = width).
    #[serde(default)]
    side_walls: bool,
}

/// Wall: `distance_m` and `lateral_m`; ceiling: `u_m` and `v_m` (where S may stand below it).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCorridor {
    #[serde(default)]
    distance_m: Option<[f64; 2]>,
    #[serde(default)]
    lateral_m: Option<[f64; 2]>,
    #[serde(default)]
    u_m: Option<[f64; 2]>,
    #[serde(default)]
    v_m: Option<[f64; 2]>,
    /// Where the first and last stops stand: `centred` on their shares (a wall's default)
    /// or `pushed` as close to the surface's ends as still reaches them (a ceiling's).
    #[serde(default)]
    end_stops: Option<EndStops>,
}

/// Where the first and last base stops stand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum EndStops {
    /// Centred on their shares.
    Centred,
    /// As close to the surface's ends as still reaches their shares.
    Pushed,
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

/// A keep-out (window, door, socket, pipe) in wall coordinates.
#[derive(Debug, Clone, serde::Serialize)]
pub struct KeepOut {
    /// Its name (for messages and the report).
    pub name: String,
    /// Its bounding box (the keep-out itself when given as a rectangle).
    pub rect: Rect,
    /// Its outline, counter-clockwise (a rectangle's four corners).
    pub polygon_m: Vec<[f64; 2]>,
}

impl KeepOut {
    pub(crate) fn polygon(&self) -> Polygon {
        polygon(&self.polygon_m)
    }
}

/// A validated vertex list as a polygon.
pub(crate) fn polygon(vertices: &[[f64; 2]]) -> Polygon {
    Polygon {
        vertices: vertices
            .iter()
            .map(|v| nalgebra::Vector2::new(v[0], v[1]))
            .collect(),
    }
}

/// The holonomic base's drive limits.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct BaseLimits {
    /// Drive speed (m/s).
    pub drive_speed_m_s: f64,
    /// Drive acceleration (m/s²).
    pub drive_accel_m_s2: f64,
    /// Emergency-stop deceleration (m/s²).
    pub estop_decel_m_s2: f64,
    /// Set-up time per base stop (s).
    pub setup_time_s: f64,
}

/// Which surface the job clears.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SurfaceKind {
    /// Wall coordinates: u along the wall from its left end, v up from the floor; the base
    /// stands in front of it and translates along u.
    Wall,
    /// Ceiling coordinates: the scenarios' ceiling frame (u towards the robot's rear, v to
    /// its left), origin at a corner; the base stands below it anywhere in the corridor.
    Ceiling,
    /// Floor coordinates: the scenarios' ground frame (u along the robot's forward x_S, v
    /// to its left), origin at a corner; the base stands on the floor behind what it grinds
    /// and works from the far end back, so it never stands or drives on ground floor.
    Floor,
}

/// A validated job.
#[derive(Debug, Clone)]
pub struct Job {
    /// The job file.
    pub path: PathBuf,
    /// The robot sidecar, resolved against the job file's folder.
    pub robot: PathBuf,
    /// Which surface the job clears.
    pub kind: SurfaceKind,
    /// The surface's extent along u (a wall's width).
    pub width_m: f64,
    /// The surface's extent along v (a wall's height; a ceiling's depth).
    pub height_m: f64,
    /// The keep-outs, validated.
    pub keep_outs: Vec<KeepOut>,
    /// The clearable outline (counter-clockwise) if not the whole width × height.
    pub outline_m: Option<Vec<[f64; 2]>>,
    /// The ceiling above the floor (a ceiling job's surface).
    pub ceiling_height_m: f64,
    /// Wall: the neighbouring walls at u = 0 and u = width; ceiling: walls along all four
    /// edges. Collision planes of every placement.
    pub side_walls: bool,
    /// Wall: S to the wall; ceiling: the ceiling's height (S to the surface along its normal).
    pub distance_range_m: [f64; 2],
    /// Where S may stand along u (the wall's corridor; below a ceiling, its u range).
    pub lateral_range_m: [f64; 2],
    /// Where S may stand along v below a ceiling; `[0, 0]` for a wall.
    pub base_v_range_m: [f64; 2],
    /// Where the first and last stops stand.
    pub end_stops: EndStops,
    /// The distances from the surface to choose among (m).
    pub distance_candidates_m: Vec<f64>,
    /// `None`: the robot has no slider.
    pub slider_candidates_m: Option<Vec<f64>>,
    /// Passed on to every placement's scenario unchanged (validated there).
    pub tool: ToolSpec,
    /// The grinding process, as the job file gives it.
    pub process: ProcessSpec,
    /// The limits, as the job file gives it.
    pub limits: LimitsSpec,
    /// The base's drive limits.
    pub base: BaseLimits,
}

impl Job {
    /// The wall's rectangle in wall coordinates (u from its left end, v up from the floor).
    pub(crate) fn wall(&self) -> Rect {
        Rect::new([0.0, self.width_m], [0.0, self.height_m])
    }

    /// Reads and validates a job file (errors name the file and the field).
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

/// A polygon field on the surface's width × height, counter-clockwise (the scenarios' check).
fn checked_polygon(
    file: &str,
    field: &str,
    vertices: &[[f64; 2]],
    width: f64,
    height: f64,
) -> Result<Vec<[f64; 2]>, JobError> {
    let poly =
        planner::scenario::polygon_field(file, field, vertices, [0.0, width], [0.0, height])?;
    Ok(poly.vertices.iter().map(|v| [v.x, v.y]).collect())
}

fn validate(raw: RawJob, path: &Path, file: &str) -> Result<Job, JobError> {
    let extent = surface_extent(raw.surface, &raw.room, file)?;
    let (kind, width_m, height_m) = (extent.kind, extent.width_m, extent.height_m);
    let outline_m = match &extent.outline {
        Some(o) => Some(checked_polygon(
            file,
            "surface.outline_m",
            o,
            width_m,
            height_m,
        )?),
        None => None,
    };
    let keep_outs = raw
        .keep_outs
        .iter()
        .enumerate()
        .map(|(i, k)| keep_out(i, k, file, width_m, height_m))
        .collect::<Result<Vec<_>, _>>()?;
    let corridor = corridor(&raw.corridor, &raw.candidates, &extent, file)?;
    let distances = match raw.candidates.distance_m {
        Some(d) if d.is_empty() => return Err(err(file, "candidates.distance_m", "is empty")),
        Some(d) => d,
        None => vec![0.5 * (corridor.distance[0] + corridor.distance[1])],
    };
    for &d in &distances {
        range(
            file,
            "candidates.distance_m",
            d,
            corridor.distance[0],
            corridor.distance[1],
        )?;
    }
    let sliders = match raw.candidates.slider_m {
        Some(s) if s.is_empty() => return Err(err(file, "candidates.slider_m", "is empty")),
        s => s,
    };
    let base = base_limits(&raw.base, file)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    Ok(Job {
        path: path.to_path_buf(),
        robot: dir.join(&raw.robot),
        kind,
        width_m,
        height_m,
        keep_outs,
        outline_m,
        ceiling_height_m: extent.ceiling_m,
        side_walls: raw.room.side_walls,
        distance_range_m: corridor.distance,
        lateral_range_m: corridor.lateral,
        base_v_range_m: corridor.base_v,
        end_stops: raw.corridor.end_stops.unwrap_or(match kind {
            SurfaceKind::Wall | SurfaceKind::Floor => EndStops::Centred,
            SurfaceKind::Ceiling => EndStops::Pushed,
        }),
        distance_candidates_m: distances,
        slider_candidates_m: sliders,
        tool: raw.tool,
        process: raw.process,
        limits: raw.limits,
        base,
    })
}

/// The surface's kind and extent, checked with the room around it.
struct Extent {
    kind: SurfaceKind,
    width_m: f64,
    height_m: f64,
    /// The ceiling above the floor (∞ for a floor job without one).
    ceiling_m: f64,
    /// The outline as given (checked against the extent next).
    outline: Option<Vec<[f64; 2]>>,
}

fn surface_extent(surface: RawSurface, room: &RawRoom, file: &str) -> Result<Extent, JobError> {
    let (kind, width_m, height_m, ceiling_m, outline) = match surface {
        RawSurface::Wall {
            width_m,
            height_m,
            outline_m,
        } => {
            let width_m = range(file, "surface.width_m", width_m, 0.3, 20.0)?;
            let height_m = range(file, "surface.height_m", height_m, 0.3, 6.0)?;
            let c = room
                .ceiling_height_m
                .ok_or_else(|| err(file, "room.ceiling_height_m", "is required for a wall job"))?;
            let c = range(file, "room.ceiling_height_m", c, height_m, 6.0)?;
            (SurfaceKind::Wall, width_m, height_m, c, outline_m)
        }
        RawSurface::Ceiling {
            height_m,
            size_m,
            outline_m,
        } => {
            let h = range(file, "surface.height_m", height_m, 1.0, 6.0)?;
            let w = range(file, "surface.size_m", size_m[0], 0.3, 20.0)?;
            let d = range(file, "surface.size_m", size_m[1], 0.3, 20.0)?;
            if room.ceiling_height_m.is_some() {
                return Err(err(
                    file,
                    "room.ceiling_height_m",
                    "a ceiling job's ceiling is its surface (surface.height_m)",
                ));
            }
            (SurfaceKind::Ceiling, w, d, h, outline_m)
        }
        RawSurface::Floor { size_m, outline_m } => {
            let w = range(file, "surface.size_m", size_m[0], 0.3, 20.0)?;
            let d = range(file, "surface.size_m", size_m[1], 0.3, 20.0)?;
            let c = match room.ceiling_height_m {
                Some(c) => range(file, "room.ceiling_height_m", c, 1.0, 6.0)?,
                None => f64::INFINITY,
            };
            if room.side_walls {
                return Err(err(
                    file,
                    "room.side_walls",
                    "walls around a floor job are not supported yet",
                ));
            }
            (SurfaceKind::Floor, w, d, c, outline_m)
        }
    };
    Ok(Extent {
        kind,
        width_m,
        height_m,
        ceiling_m,
        outline,
    })
}

/// Keep-out `i`: a rectangle or a polygon on the surface's width × height.
fn keep_out(
    i: usize,
    k: &RawKeepOut,
    file: &str,
    width_m: f64,
    height_m: f64,
) -> Result<KeepOut, JobError> {
    let f = |s: &str| format!("keep_outs[{i}].{s}");
    let polygon_m = match (k.u_m, k.v_m, &k.polygon_m) {
        (Some(u), Some(v), None) => {
            let u = interval(file, &f("u_m"), u, 0.0, width_m)?;
            let v = interval(file, &f("v_m"), v, 0.0, height_m)?;
            if Rect::new(u, v).area() <= 0.0 {
                return Err(err(file, &f("u_m"), "the keep-out has no area"));
            }
            vec![[u[0], v[0]], [u[1], v[0]], [u[1], v[1]], [u[0], v[1]]]
        }
        (None, None, Some(p)) => checked_polygon(file, &f("polygon_m"), p, width_m, height_m)?,
        (None, None, None) => {
            return Err(err(
                file,
                &format!("keep_outs[{i}]"),
                "needs u_m and v_m (a rectangle) or polygon_m",
            ))
        }
        (_, _, Some(_)) => {
            return Err(err(
                file,
                &f("polygon_m"),
                "give either u_m and v_m or polygon_m, not both",
            ))
        }
        (Some(_), None, None) => return Err(err(file, &f("v_m"), "is required with u_m")),
        (None, Some(_), None) => return Err(err(file, &f("u_m"), "is required with v_m")),
    };
    let (lo, hi) = polygon(&polygon_m).bbox();
    Ok(KeepOut {
        name: k.name.clone(),
        rect: Rect::new([lo.x, hi.x], [lo.y, hi.y]),
        polygon_m,
    })
}

/// Where S may stand: the validated ranges of [`Job::distance_range_m`],
/// [`Job::lateral_range_m`] and [`Job::base_v_range_m`].
struct Corridor {
    distance: [f64; 2],
    lateral: [f64; 2],
    base_v: [f64; 2],
}

/// A corridor field the job's kind needs.
fn need(
    file: &str,
    kind: SurfaceKind,
    v: Option<[f64; 2]>,
    field: &str,
) -> Result<[f64; 2], JobError> {
    v.ok_or_else(|| {
        err(
            file,
            field,
            format!("is required for a {kind:?} job").to_lowercase(),
        )
    })
}

/// A corridor field the job's kind does not have.
fn refuse(file: &str, kind: SurfaceKind, v: Option<[f64; 2]>, field: &str) -> Result<(), JobError> {
    match v {
        Some(_) => Err(err(
            file,
            field,
            format!("is not a field of a {kind:?} job").to_lowercase(),
        )),
        None => Ok(()),
    }
}

fn corridor(
    c: &RawCorridor,
    candidates: &RawCandidates,
    extent: &Extent,
    file: &str,
) -> Result<Corridor, JobError> {
    let kind = extent.kind;
    match kind {
        SurfaceKind::Wall => {
            refuse(file, kind, c.u_m, "corridor.u_m")?;
            refuse(file, kind, c.v_m, "corridor.v_m")?;
            let d = interval(
                file,
                "corridor.distance_m",
                need(file, kind, c.distance_m, "corridor.distance_m")?,
                0.3,
                5.0,
            )?;
            let l = interval(
                file,
                "corridor.lateral_m",
                need(file, kind, c.lateral_m, "corridor.lateral_m")?,
                -5.0,
                extent.width_m + 5.0,
            )?;
            Ok(Corridor {
                distance: d,
                lateral: l,
                base_v: [0.0, 0.0],
            })
        }
        SurfaceKind::Ceiling | SurfaceKind::Floor => {
            refuse(file, kind, c.distance_m, "corridor.distance_m")?;
            refuse(file, kind, c.lateral_m, "corridor.lateral_m")?;
            let u = interval(
                file,
                "corridor.u_m",
                need(file, kind, c.u_m, "corridor.u_m")?,
                -5.0,
                extent.width_m + 5.0,
            )?;
            let v = interval(
                file,
                "corridor.v_m",
                need(file, kind, c.v_m, "corridor.v_m")?,
                -5.0,
                extent.height_m + 5.0,
            )?;
            if candidates.distance_m.is_some() {
                return Err(err(
                    file,
                    "candidates.distance_m",
                    "is not a field of a ceiling or floor job (the distance is the surface's height)",
                ));
            }
            let height = if kind == SurfaceKind::Floor {
                0.0
            } else {
                extent.ceiling_m
            };
            Ok(Corridor {
                distance: [height, height],
                lateral: u,
                base_v: v,
            })
        }
    }
}

fn base_limits(b: &RawBase, file: &str) -> Result<BaseLimits, JobError> {
    Ok(BaseLimits {
        drive_speed_m_s: positive(file, "base.drive_speed_m_s", b.drive_speed_m_s, 5.0)?,
        drive_accel_m_s2: positive(file, "base.drive_accel_m_s2", b.drive_accel_m_s2, 20.0)?,
        estop_decel_m_s2: positive(file, "base.estop_decel_m_s2", b.estop_decel_m_s2, 20.0)?,
        setup_time_s: range(file, "base.setup_time_s", b.setup_time_s, 0.0, 3600.0)?,
    })
}
