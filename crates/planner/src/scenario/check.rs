//! The field checks of a scenario (shared with job files) and the error they give: the
//! file, the field, and what is wrong with it.

use nalgebra::Vector3;

/// A scenario error: the file, the field, and what is wrong with it.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {field}: {reason}")]
pub struct ScenarioError {
    file: String,
    /// The field, as a path into the file (`limits.segment_m`, `region.polygon_m[2]`).
    pub field: String,
    /// What is wrong with it.
    pub reason: String,
}

/// YAML text as `T`; a syntax or shape error names its line and column (shared with job files).
pub fn parse_yaml<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &str,
) -> Result<T, ScenarioError> {
    serde_yaml_ng::from_str(text).map_err(|e| {
        let field = e
            .location()
            .map(|l| format!("line {}, column {}", l.line(), l.column()))
            .unwrap_or_else(|| "(document)".into());
        err(file, &field, e.to_string())
    })
}

/// An error naming `file` and `field`.
pub fn err(file: &str, field: &str, reason: impl Into<String>) -> ScenarioError {
    ScenarioError {
        file: file.to_string(),
        field: field.to_string(),
        reason: reason.into(),
    }
}

/// Checks `lo ≤ v ≤ hi` and finiteness.
pub fn in_range(file: &str, field: &str, v: f64, lo: f64, hi: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(err(
            file,
            field,
            format!("{v} is out of range (allowed {lo} to {hi})"),
        ))
    }
}

/// Checks `0 < v ≤ hi` and finiteness.
pub fn positive(file: &str, field: &str, v: f64, hi: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 && v <= hi {
        Ok(v)
    } else {
        Err(err(
            file,
            field,
            format!("{v} must be positive and at most {hi}"),
        ))
    }
}

/// Checks that every coordinate of `v` is finite.
pub(super) fn finite3(file: &str, field: &str, v: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::new(v[0], v[1], v[2]))
    } else {
        Err(err(file, field, format!("{v:?} has a non-finite value")))
    }
}
