//! The experiments crate's error type: every failure the CLI can print, in one line.

use gait_model::ModelError;
use gait_optim::error::OptimError;
use thiserror::Error;

/// Errors of the command line: bad run files, file system faults, and model or optimiser errors.
#[derive(Debug, Error)]
pub enum GaitError {
    /// The run file is not valid JSON or does not have the run-file form.
    #[error("{path}: {reason}")]
    RunFile {
        /// The file.
        path: String,
        /// What is wrong, with the field named.
        reason: String,
    },
    /// A field has a value out of range.
    #[error("{field}: {reason}")]
    Field {
        /// The run-file field (with the variant's name where it is a variant's).
        field: String,
        /// Why.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The model failed.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The optimiser failed.
    #[error(transparent)]
    Optim(#[from] OptimError),
    /// The caller asked the run to stop (Ctrl-C from Python): every finished point is kept, and
    /// the same call resumes from them.
    #[error("interrupted: the points finished so far are kept; run again to resume")]
    Interrupted,
    /// A plot could not be drawn.
    #[error("plot {path}: {reason}")]
    Plot {
        /// The figure file.
        path: String,
        /// The drawing error.
        reason: String,
    },
}

impl GaitError {
    /// An I/O error on `path`.
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        GaitError::Io {
            path: path.as_ref().display().to_string(),
            source,
        }
    }

    /// A field error.
    pub fn field(field: impl Into<String>, reason: impl Into<String>) -> Self {
        GaitError::Field {
            field: field.into(),
            reason: reason.into(),
        }
    }
}
