//! Stability maps (thesis ch. 5): per grid point on a surface, IK to the point, then
//! static and dynamic margins, kinematic indices, or why the point cannot be worked.

use kinematics::{
    forward_kinematics, joint_accel_for_tool_accel, manipulability_5dof, CollisionModel,
    CollisionScene, IkError, IkOptions, IkTarget, IkTask, JointVector, KinState, Plane, Robot,
};
use nalgebra::Vector2;

use crate::polygon::{Margins, SupportPolygon};
use crate::surface::Surface;
use crate::wrench::{ProcessParams, Wrench};
use crate::zmp::evaluate;

/// Where the map's points lie, in surface coordinates (m).
#[derive(Debug, Clone, Copy)]
pub enum Grid {
    /// Polar grid of eq. 5.1: rings r = radius·i/(rings−1), spokes θ = 2π·j/spokes.
    Polar {
        /// Centre of the rings (m).
        centre: Vector2<f64>,
        /// Radius of the outermost ring (m).
        radius: f64,
        /// Number of rings, the centre's included.
        rings: usize,
        /// Number of spokes.
        spokes: usize,
    },
    /// Rectangle [min, max] sampled nu × nv (corners included).
    Rect {
        /// Lower corner (m).
        min: Vector2<f64>,
        /// Upper corner (m).
        max: Vector2<f64>,
        /// Samples along u.
        nu: usize,
        /// Samples along v.
        nv: usize,
    },
}

impl Grid {
    /// (n_i, n_j): rows are rings (polar) or v samples (rect).
    pub fn shape(&self) -> (usize, usize) {
        match *self {
            Grid::Polar { rings, spokes, .. } => (rings, spokes),
            Grid::Rect { nu, nv, .. } => (nv, nu),
        }
    }

    /// Surface coordinates of grid index (i, j).
    pub(crate) fn uv(&self, i: usize, j: usize) -> Vector2<f64> {
        self.uv_frac(i as f64, j as f64)
    }

    /// Surface coordinates at fractional indices (cell corners are at ±½); rings are clamped
    /// to [0, rings−1], rectangle indices to the rectangle.
    pub fn uv_frac(&self, fi: f64, fj: f64) -> Vector2<f64> {
        match *self {
            Grid::Polar {
                centre,
                radius,
                rings,
                spokes,
            } => {
                let r = radius * fi.clamp(0.0, (rings - 1) as f64) / (rings - 1).max(1) as f64;
                let th = std::f64::consts::TAU * fj / spokes as f64;
                centre + Vector2::new(r * th.cos(), r * th.sin())
            }
            Grid::Rect { min, max, nu, nv } => {
                let fu = fj.clamp(0.0, (nu - 1) as f64) / (nu - 1).max(1) as f64;
                let fv = fi.clamp(0.0, (nv - 1) as f64) / (nv - 1).max(1) as f64;
                Vector2::new(min.x + (max.x - min.x) * fu, min.y + (max.y - min.y) * fv)
            }
        }
    }

    /// True when index j wraps around (polar spokes).
    pub fn wraps(&self) -> bool {
        matches!(self, Grid::Polar { .. })
    }

    /// Checks sizes; names the bad field.
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            Grid::Polar {
                radius,
                rings,
                spokes,
                centre,
            } => {
                if !(radius.is_finite() && radius > 0.0) {
                    return Err(format!("grid.radius_m must be positive, got {radius}"));
                }
                if rings < 2 || spokes < 3 {
                    return Err(format!(
                        "grid needs rings ≥ 2 and spokes ≥ 3, got {rings} × {spokes}"
                    ));
                }
                if !centre.iter().all(|v| v.is_finite()) {
                    return Err("grid.centre is not finite".into());
                }
            }
            Grid::Rect { min, max, nu, nv } => {
                let finite = min.iter().chain(max.iter()).all(|v| v.is_finite());
                if !(finite && max.x > min.x && max.y > min.y) {
                    return Err(format!(
                        "grid rectangle must have max > min, got u {}..{}, v {}..{}",
                        min.x, max.x, min.y, max.y
                    ));
                }
                if nu < 2 || nv < 2 {
                    return Err(format!("grid needs at least 2 × 2 points, got {nu} × {nv}"));
                }
            }
        }
        Ok(())
    }
}

/// IK restarts before a map point is declared unreachable or colliding.
pub(crate) const MAP_RESTARTS: usize = 16;

/// Why a grid point has no values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PointStatus {
    /// IK reached the point: its values are set.
    Ok,
    /// IK found no pose that reaches the point.
    Unreachable,
    /// Every pose IK found at the point collides.
    Colliding,
}

/// The four acceleration directions of the thesis maps, in surface axes.
pub const DIRECTIONS: [(&str, [f64; 2]); 4] = [
    ("+x", [1.0, 0.0]),
    ("-x", [-1.0, 0.0]),
    ("+y", [0.0, 1.0]),
    ("-y", [0.0, -1.0]),
];

/// The values at one grid point.
#[derive(Debug, Clone, Copy)]
pub struct MapPoint {
    /// Surface coordinates of the point (m).
    pub uv: Vector2<f64>,
    /// Whether the point could be worked.
    pub status: PointStatus,
    /// The joints IK found there.
    pub q: JointVector,
    /// Margins of the pose at rest, with no tool wrench.
    pub static_margins: Margins,
    /// Dynamic margins `[air, grinding][direction]` for the directions of [`DIRECTIONS`].
    pub dynamic: [[Margins; 4]; 2],
    /// Manipulability of the 5-DoF task there.
    pub manipulability: f64,
    /// Inverse condition number of the 5-DoF task there.
    pub inverse_condition: f64,
}

/// All inputs of one map.
pub struct MapSetup<'a> {
    /// The robot with any locked joints (e.g. V1's slider at the map's height).
    pub robot: &'a Robot,
    /// The robot's collision shapes.
    pub collision: &'a CollisionModel,
    /// The support polygon the margins are taken against.
    pub polygon: &'a SupportPolygon,
    /// The surface the map covers.
    pub surface: &'a Surface,
    /// Room planes for collision; `contact_plane` indexes the surface being worked.
    pub planes: &'a [Plane],
    /// Index into `planes` of the surface being worked.
    pub contact_plane: usize,
    /// The grinding process (its wrench for the grinding dynamic margins).
    pub process: ProcessParams,
    /// Tool acceleration magnitude of the dynamic maps (m/s²).
    pub accel_m_s2: f64,
    /// IK seed and posture reference.
    pub home_q: JointVector,
    /// Also compute the dynamic margins (8 evaluations per point).
    pub dynamic: bool,
}

/// The values over one grid.
pub struct StabilityMap {
    /// Where the points lie.
    pub grid: Grid,
    /// Row-major over [`Grid::shape`].
    pub points: Vec<MapPoint>,
}

impl StabilityMap {
    pub(crate) fn at(&self, i: usize, j: usize) -> &MapPoint {
        &self.points[i * self.grid.shape().1 + j]
    }
}

/// Evaluates every grid point. `progress(done, total)` is called after each point.
pub fn compute_map(
    setup: &MapSetup,
    grid: Grid,
    progress: &mut dyn FnMut(usize, usize),
) -> StabilityMap {
    let robot = setup.robot;
    let mut ws = KinState::new(robot);
    let (ni, nj) = grid.shape();
    let empty = MapPoint {
        uv: Vector2::zeros(),
        status: PointStatus::Unreachable,
        q: JointVector::zeros(),
        static_margins: Margins {
            s_long: f64::NAN,
            s_lat: f64::NAN,
        },
        dynamic: [[Margins {
            s_long: f64::NAN,
            s_lat: f64::NAN,
        }; 4]; 2],
        manipulability: f64::NAN,
        inverse_condition: f64::NAN,
    };
    let mut points = vec![empty; ni * nj];
    let opts = IkOptions::default();
    let scene = CollisionScene {
        model: setup.collision,
        planes: setup.planes,
        contact_plane: Some(setup.contact_plane),
    };
    let axis = setup.surface.tool_axis();
    let zero = JointVector::zeros();
    let mut done = 0;
    // Sweep so that each point is warm-started from a neighbour: polar outward along each
    // spoke, rectangle row by row in a serpentine.
    let order: Vec<(usize, usize)> = match grid {
        Grid::Polar { .. } => (0..nj).flat_map(|j| (0..ni).map(move |i| (i, j))).collect(),
        Grid::Rect { .. } => (0..ni)
            .flat_map(|i| (0..nj).map(move |k| (i, if i % 2 == 0 { k } else { nj - 1 - k })))
            .collect(),
    };
    let mut warm: Option<JointVector> = None;
    for (i, j) in order {
        if i == 0 && matches!(grid, Grid::Polar { .. }) {
            warm = None; // each spoke starts again at the centre
        }
        let uv = grid.uv(i, j);
        let target = IkTarget {
            position: setup.surface.point(&uv),
            axis,
        };
        let mut p = MapPoint { uv, ..empty };
        let mut result = Err(IkError::NonFiniteTarget);
        // Warm start from the neighbour with minimum-norm steps, so the redundancy is
        // resolved by continuity as along a planned path; then the home posture with
        // restarts over spread seeds (a point is only "unreachable" if none leads to a
        // solution).
        let seeds = warm
            .iter()
            .map(|q| (*q, 0))
            .chain(std::iter::once((setup.home_q, MAP_RESTARTS)));
        for (seed, restarts) in seeds {
            let task = IkTask {
                target: &target,
                objective: None,
                scene: Some(&scene),
            };
            result = task.solve_with_restarts(robot, &mut ws, &seed, &opts, restarts);
            if result.is_ok() {
                break;
            }
        }
        match result {
            Ok(sol) => {
                warm = Some(sol.q);
                p.status = PointStatus::Ok;
                p.q = sol.q;
                forward_kinematics(robot, &mut ws, &sol.q);
                let idx = manipulability_5dof(robot, &ws);
                p.manipulability = idx.manipulability;
                p.inverse_condition = idx.inverse_condition;
                let tool = target.position;
                p.static_margins = evaluate(
                    robot,
                    &mut ws,
                    &sol.q,
                    &zero,
                    &zero,
                    &Wrench::zero(tool),
                    setup.polygon,
                )
                .margins;
                let directions = if setup.dynamic { &DIRECTIONS[..] } else { &[] };
                for (d, (_, dir)) in directions.iter().enumerate() {
                    forward_kinematics(robot, &mut ws, &sol.q);
                    let dir_world = setup.surface.direction(&Vector2::new(dir[0], dir[1]));
                    let qdd =
                        joint_accel_for_tool_accel(robot, &ws, &(dir_world * setup.accel_m_s2));
                    let air = Wrench::zero(tool);
                    let grind = Wrench::grinding(setup.surface, &setup.process, &dir_world, tool);
                    p.dynamic[0][d] =
                        evaluate(robot, &mut ws, &sol.q, &zero, &qdd, &air, setup.polygon).margins;
                    p.dynamic[1][d] =
                        evaluate(robot, &mut ws, &sol.q, &zero, &qdd, &grind, setup.polygon)
                            .margins;
                }
            }
            Err(IkError::Collision(_)) => p.status = PointStatus::Colliding,
            Err(_) => p.status = PointStatus::Unreachable,
        }
        points[i * nj + j] = p;
        done += 1;
        progress(done, ni * nj);
    }
    StabilityMap { grid, points }
}

/// The statically stable task workspace of a polar map as a star-shaped polygon about the
/// grid centre: along each spoke, the last ring up to which every point is reachable and has
/// both static margins ≥ `line_percent`. Spokes stable nowhere contribute the centre.
pub fn stable_workspace_polygon(
    map: &StabilityMap,
    line_percent: f64,
) -> Option<Vec<Vector2<f64>>> {
    let Grid::Polar { centre, .. } = map.grid else {
        return None;
    };
    let (ni, nj) = map.grid.shape();
    let ok = |p: &MapPoint| p.status == PointStatus::Ok && p.static_margins.min() >= line_percent;
    let mut poly = Vec::with_capacity(nj);
    for j in 0..nj {
        let mut last = None;
        for i in 0..ni {
            if ok(map.at(i, j)) {
                last = Some(i);
            } else {
                break;
            }
        }
        poly.push(last.map_or(centre, |i| map.at(i, j).uv));
    }
    Some(poly)
}
