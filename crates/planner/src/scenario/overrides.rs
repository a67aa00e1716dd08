//! Values that replace a scenario's own before its one validation (a plan request's, the
//! command line's), and the mark on an error about one.

use super::check::ScenarioError;
use super::spec::ScenarioSpec;
use crate::settings::Mode;

/// Values that replace a scenario's own before it is validated: a plan request's or the
/// command line's overrides. `None` keeps the scenario's value.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    /// The time scaling.
    pub mode: Option<Mode>,
    /// The tool speed limit (m/s).
    pub tool_speed_m_s: Option<f64>,
    /// λ_DC, the critical line the ZMP keeps inside (%).
    pub critical_percent: Option<f64>,
    /// The emergency stop's braking distance (m).
    pub stop_distance_m: Option<f64>,
    /// The path's segment length Δs (m).
    pub segment_m: Option<f64>,
}

/// Appended to the field of an error about an overridden value.
const OVERRIDE_MARK: &str = " (override)";

impl Overrides {
    pub(super) fn apply(&self, raw: &mut ScenarioSpec) {
        let l = &mut raw.limits;
        // `+ 0.0` turns a −0.0 into 0.0, so that equal requests give equal plans.
        let set = |field: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *field = v + 0.0;
            }
        };
        set(&mut l.tool_speed_m_s, self.tool_speed_m_s);
        set(&mut l.critical_percent, self.critical_percent);
        set(&mut l.stop_distance_m, self.stop_distance_m);
        set(&mut l.segment_m, self.segment_m);
        if let Some(m) = self.mode {
            raw.mode = m;
        }
    }

    /// `e`, its field marked if it holds an overridden value.
    pub(super) fn mark(&self, mut e: ScenarioError) -> ScenarioError {
        if self.covers(&e.field) {
            e.field.push_str(OVERRIDE_MARK);
        }
        e
    }

    /// Whether `field` (as a [`ScenarioError`] names it) holds an overridden value.
    fn covers(&self, field: &str) -> bool {
        match field {
            "limits.tool_speed_m_s" => self.tool_speed_m_s.is_some(),
            "limits.critical_percent" => self.critical_percent.is_some(),
            "limits.stop_distance_m" => self.stop_distance_m.is_some(),
            "limits.segment_m" => self.segment_m.is_some(),
            _ => false,
        }
    }
}

impl ScenarioError {
    /// Whether this is about a value an [`Overrides`] gave, not the scenario text's own.
    pub fn is_about_an_override(&self) -> bool {
        self.field.ends_with(OVERRIDE_MARK)
    }
}
