//! The optim crate's error type.

use gait_model::ModelError;
use thiserror::Error;

/// What can fail while evaluating or optimising a gait.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OptimError {
    /// The model failed at this point (shooting, integration, impact, invalid geometry).
    #[error("model: {0}")]
    Model(#[from] ModelError),
    /// An input value is out of range; `field` names the run-file field.
    #[error("invalid {field} = {value}: {reason}")]
    InvalidInput {
        /// The run-file field.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// Why it is rejected.
        reason: String,
    },
    /// The QP subproblem could not be solved.
    #[error("QP subproblem failed: {0}")]
    Qp(String),
    /// The optimisation ran past its time limit.
    #[error("time limit of {seconds} s exceeded")]
    TimeLimit {
        /// The limit, s.
        seconds: f64,
    },
    /// The problem reported a non-finite objective or constraint.
    #[error("non-finite {what} at the design point")]
    NonFinite {
        /// `objective` or the constraint's name.
        what: String,
    },
}
