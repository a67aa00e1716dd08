//! Errors of model loading. Each names the file and the URDF element at fault.

use thiserror::Error;

/// Why a URDF could not become a [`crate::Robot`].
#[derive(Debug, Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("{file}: cannot read: {reason}")]
    Io {
        /// The file.
        file: String,
        /// What reading it reported.
        reason: String,
    },
    /// The file is not a URDF zmpath can read.
    #[error("{file}: malformed URDF: {reason}")]
    Parse {
        /// The file.
        file: String,
        /// What the parser reported.
        reason: String,
    },
    /// The robot's sidecar file is malformed.
    #[error("{file}: malformed robot sidecar: {reason}")]
    Sidecar {
        /// The file.
        file: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An element of the model is unusable (a joint, a link, a limit…).
    #[error("{file}: {element}: {reason}")]
    Invalid {
        /// The file.
        file: String,
        /// The element at fault.
        element: String,
        /// What is wrong with it.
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
