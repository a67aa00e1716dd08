//! Scenario files: what to grind, with which robot standing where, under which limits.
//! Parsed with serde, then validated once; a `Scenario` that exists is valid.
//!
//! The scenario stands at the planner's edge: it reads YAML and makes the
//! [`crate::Model`] and [`crate::Problem`] the pipeline plans with; nothing in the pipeline
//! imports it. Its parts: the spec types as read from YAML (`spec`), the field checks and
//! their error (`check`), the overrides (`overrides`), the validation part by part
//! (`validate`; the site and the region in `site` and `region`), and the [`Scenario`] and
//! its loading (`load`).

mod check;
mod load;
mod overrides;
mod region;
mod site;
mod spec;
mod validate;

pub use check::{err, in_range, parse_yaml, positive, ScenarioError};
pub use load::Scenario;
pub use overrides::Overrides;
pub use region::polygon_field;
pub use spec::{
    AutoWord, BandSpec, FreeWord, GridKind, GridSpec, LimitsSpec, MapSpec, OverrunSpec,
    PlacementSpec, PlaneSpec, ProcessSpec, RegionSpec, RoomSpec, ScenarioSpec, SliderSpec,
    SurfaceSpec, ToolSpec,
};
