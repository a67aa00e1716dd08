//! The planner's settings a [`crate::Problem`] carries as plain values: the limits, the
//! mode, how the region is split and stroked, the force band and the stability maps. They
//! live below the scenario module (which reads them from YAML) so that the pipeline
//! depends on the values alone.

pub use plan_format::band::ForceBand;
pub use plan_format::{Limits, Split};
pub use plan_format::{Mode, Stroke};

/// Map settings of a scenario.
#[derive(Debug, Clone, Copy)]
pub struct MapSettings {
    /// The tool acceleration the dynamic maps apply (m/s²).
    pub accel_m_s2: f64,
    /// The points the maps are evaluated at.
    pub grid: zmp::maps::Grid,
}

/// The removal a cell of the region should get, in nominal passes (docs/removal.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RemovalTargets {
    /// Least removal that clears the coating.
    pub min: f64,
    /// Most removal before the substrate is gouged.
    pub max: f64,
}

impl Default for RemovalTargets {
    fn default() -> Self {
        RemovalTargets {
            min: 0.75,
            max: 1.5,
        }
    }
}
