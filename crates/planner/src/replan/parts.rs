//! The values the replan's steps hand each other: where the replan starts, the legs of the
//! new plan and the current leg's remainder, and how the transition went.

use std::borrow::Cow;

use crate::joint_path::PathPoint;
use crate::path::LegKind;
use crate::point_rows::PointRows;
use crate::toppra::{self, Profile, Start};

/// A state on the plan: on leg `leg`, `off` past sample `k` (0: at it), speed `sd`, at `t`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Loc {
    pub(super) leg: usize,
    pub(super) k: usize,
    pub(super) off: f64,
    pub(super) sd: f64,
    pub(super) t: f64,
}

/// Where a replan starts (see [`Base::start_at`]).
pub(super) struct StartAt {
    pub(super) loc: Loc,
    /// For a resume: the planned stop that brought the unit to rest.
    pub(super) stop: Option<model::StopFrom>,
    /// The instant asked for.
    pub(super) at_t: f64,
}

/// One leg of the new plan: the original leg it is, its points and rows, its profile.
pub(super) struct LegWork<'a> {
    /// The original plan's leg this is (a part of), or `None` for a leg a skip added.
    pub(super) leg: Option<usize>,
    pub(super) kind: LegKind,
    pub(super) sub_path: usize,
    pub(super) contact: bool,
    pub(super) points: Cow<'a, [PathPoint]>,
    pub(super) rows: Cow<'a, [PointRows]>,
    pub(super) ds: f64,
    pub(super) start: Start,
    pub(super) profile: Profile,
}

/// The current leg from the state on: its points (the state's own first), their rows under
/// the replan's conditions, and the state.
pub(super) struct Remainder<'a> {
    pub(super) points: Cow<'a, [PathPoint]>,
    pub(super) rows: Cow<'a, [PointRows]>,
    pub(super) start: Start,
}

/// Whether the state `start` lies in the first of the controllable sets `sets`.
pub(super) fn admissible(start: Start, sets: &[(f64, f64)]) -> bool {
    start.x0 >= sets[0].0 && start.x0 <= sets[0].1 * (1.0 + toppra::START_TOL)
}

/// A profile not solved yet.
pub(super) fn no_profile() -> Profile {
    Profile {
        x: Vec::new(),
        u: Vec::new(),
    }
}

/// How a transition went: its kind, the relaxation ε (percentage points, 0 for slowing
/// down) and the current leg's first point (an index into its points) back inside the
/// new limits.
#[derive(Debug, Clone, Copy)]
pub(super) struct TransitionAt {
    pub(super) kind: TransitionKind,
    pub(super) relaxed_by: f64,
    pub(super) back_at: usize,
    /// The tool speed limit (m/s) in force at the state: the plan's own.
    pub(super) tool_speed_before: f64,
    /// Whether the transition keeps every limit (λ_DC, the actuators', the speed limits in
    /// force at the state), not only the relaxed rows.
    pub(super) keeps_every_limit: bool,
}

/// Why a continuation needs a transition before it is admissible.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TransitionKind {
    /// Above the new tool or joint speed limit, braking as hard as the rows allow.
    SlowingDown,
    /// Below λ_DC or over an actuator limit (or the stop from it would be): the least
    /// violation there is, every row relaxed alike.
    BelowCritical,
    /// Outside the new rows, but braking at the e-stop's deceleration until back inside
    /// them keeps every limit (the rows are stricter: the guard band, their share of the
    /// actuators, the stops' extra margin), where the least relaxation of the rows would not.
    StopBraking,
}
