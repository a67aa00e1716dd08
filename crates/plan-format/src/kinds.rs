//! The plain-data kinds a plan names: its mode, limits and stroke layout, its legs' kinds,
//! its sub-paths, and what it leaves out and why.

use serde::Deserialize;

/// Time-scaling method.
#[derive(Debug, Deserialize, Default, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Exact linear rows, reachability passes, minimum time (spec §7).
    #[default]
    Optimal,
    /// Thesis Algorithm 2, the baseline.
    AppendixA,
}

/// How the zigzag is split into sub-paths by the direction rules.
#[derive(Debug, Deserialize, Default, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Split {
    /// Split where the steps' allowed directions say, nearest the robot's centre line.
    #[default]
    Auto,
    /// Work outwards from the robot's centre line, in two sub-paths.
    CentreOut,
    /// One zigzag, stepping along +.
    None,
}

/// Stroke orientation on the surface.
#[derive(Debug, Deserialize, Default, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stroke {
    /// Strokes along the surface x axis, passes stepping along y.
    Horizontal,
    /// Strokes along the surface y axis (up/down a wall), passes stepping along x — the
    /// thesis's §5.7 zigzag.
    #[default]
    Vertical,
}

/// Limits of the plan (SI).
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct Limits {
    /// V_tmax, the cap on the tool speed (m/s).
    pub tool_speed_m_s: f64,
    /// Optional cap on |s̈| in the optimal time scaling (m/s²).
    pub tool_accel_m_s2: Option<f64>,
    /// λ_DC, the critical line the ZMP stays inside (%).
    pub critical_percent: f64,
    /// The static limit every pose at rest meets (%).
    pub static_percent: f64,
    /// Tool travel of a category-1 emergency stop (m).
    pub stop_distance_m: f64,
    /// Largest Δs between samples on Cartesian legs (m).
    pub segment_m: f64,
    /// Distance everything keeps from every surface in the air (m).
    pub clearance_m: f64,
    /// How far the disc and the grinder body may reach behind the worked surface (m).
    pub contact_tolerance_m: f64,
    /// How far a blend may cut a corner of the zigzag in contact (m); 0: the disc stops at
    /// every corner (the only value before plan format 3).
    #[serde(default)]
    pub corner_tolerance_m: f64,
}

/// What a leg of the path does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LegKind {
    /// A grinding stroke along a pass.
    Stroke,
    /// A grinding step from one pass to the next.
    Step,
    /// A straight positioning move in the air (no wrench): retract and approach.
    Air,
    /// A move in the air between sub-paths, straight in joint space to `joint_target`
    /// (a Cartesian line across the workspace could cross a wrist singularity).
    Transfer,
    /// A sub-path's grinding from landing to lift-off without a stop: its strokes and steps
    /// with the zigzag's corners rounded by blends (its pieces say which is where).
    Grind,
    /// A rounded corner between a stroke and a step (a piece of a `grind` leg only).
    Blend,
}

impl LegKind {
    /// Whether the disc is on the surface.
    pub fn contact(self) -> bool {
        matches!(
            self,
            LegKind::Stroke | LegKind::Step | LegKind::Grind | LegKind::Blend
        )
    }
}

/// A piece of a `grind` leg: a stroke, a step or a blend, from path position `s_start` to
/// `s_end` (m, the plan's `s`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PieceInfo {
    /// `stroke`, `step` or `blend`.
    pub kind: LegKind,
    /// The pass a stroke runs along, a step leads to, or a blend belongs to (the stroke's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pass: Option<usize>,
    /// Where it starts along the path (m).
    pub s_start: f64,
    /// Where it ends (m).
    pub s_end: f64,
}

/// Why a point of the region cannot be worked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Exclusion {
    /// No IK solution reaches it.
    Unreachable,
    /// Only colliding postures reach it.
    Colliding,
    /// Its static margin is below the static limit.
    StaticallyUnstable,
    /// Grinding there is below the critical line even at rest.
    UnstableWhileGrinding,
    /// Too close to a singularity: moving the tool needs joint rates above
    /// the planner's joint-rate bound (rad per metre of tool motion).
    NearSingular,
    /// No air move reaches the sub-path without coming closer to a surface than the
    /// clearance (the uncovered entry's detail says what is in the way).
    NoSafeTransfer,
    /// Holding the pose at rest (gravity and the process wrench) needs more than a joint's
    /// effort limit.
    Torque,
    /// Where the round disc's footprint does not reach although every pass around is ground:
    /// the region's corners and the scallops between passes at stroke ends where no step
    /// runs (less with `region.overrun_m`).
    DiscShape,
    /// Left by a replan that skipped it (`skip`: the rest of a pass or of a sub-path).
    Skipped,
}

impl std::fmt::Display for Exclusion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Exclusion::Unreachable => "out of reach",
            Exclusion::Colliding => "colliding",
            Exclusion::StaticallyUnstable => "below the static limit",
            Exclusion::UnstableWhileGrinding => "below the critical line while grinding at rest",
            Exclusion::NearSingular => "too close to a singularity",
            Exclusion::NoSafeTransfer => "no air move reaches it with the clearance kept",
            Exclusion::Torque => "beyond a joint's effort limit at rest",
            Exclusion::DiscShape => {
                "beyond the round disc's footprint (corners, scallops at stroke ends)"
            }
            Exclusion::Skipped => "skipped when replanning",
        })
    }
}

/// A stretch of a pass that is not ground, and why.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Uncovered {
    /// Index of the pass.
    pub pass: usize,
    /// Surface coordinates of the tool centre at the stretch's first excluded probe (for a
    /// `disc-shape` patch: its bounding box's lower corner).
    pub from_uv: [f64; 2],
    /// The same at its last (for a patch: the upper corner).
    pub to_uv: [f64; 2],
    /// What the disc misses of the region inside `polygon_uv` (m²).
    pub area_m2: f64,
    /// Why it is left out.
    pub reason: Exclusion,
    /// What is in the way, where a reason needs it said (e.g. which link meets which wall).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detail: Option<String>,
    /// The part of the region this entry stands for, as a polygon in surface coordinates
    /// (`area_m2` is what the disc misses inside it); absent in files written before it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub polygon_uv: Vec<[f64; 2]>,
}

/// One sub-path of the zigzag.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SubPathInfo {
    /// `"SE"`, or `"SE1"`, `"SE2"`… when there are several.
    pub name: String,
    /// Step direction along the surface axis perpendicular to the strokes: +1 or −1.
    pub step_direction: f64,
    /// Pass indices in travel order.
    pub passes: Vec<usize>,
}
