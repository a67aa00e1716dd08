//! Every limit of the plan as rows over (s̈, ṡ²): the point rows ([`crate::point_rows`]),
//! the emergency stop ([`crate::estop`]) and the time scaling's constraint set
//! ([`crate::leg_constraints`]), under the names callers outside those modules use.

pub use crate::estop::*;
pub use crate::leg_constraints::*;
pub use crate::model::ActuatorLimits;
pub use crate::point_rows::*;
