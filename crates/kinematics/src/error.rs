//! Errors of model loading. Each names the file and the URDF element at fault.

use thiserror::Error;

/// Why a URDF could not become a [`crate::Robot`].
#[derive(Debug, Error)]
pub enum ModelError {
    #[error("{file}: cannot read: {reason}")]
    Io { file: String, reason: String },
    #[error("{file}: malformed URDF: {reason}")]
    Parse { file: String, reason: String },
    #[error("{file}: malformed robot sidecar: {reason}")]
    Sidecar { file: String, reason: String },
    #[error("{file}: {element}: {reason}")]
    Invalid {
        file: String,
        element: String,
        reason: String,
    },
}

impl ModelError {
    pub(crate) fn invalid(
        file: &str,
        element: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        ModelError::Invalid {
            file: file.to_string(),
            element: element.into(),
            reason: reason.into(),
        }
    }
}
