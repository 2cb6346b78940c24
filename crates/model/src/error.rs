//! The model crate's one error type: every variant names the field or stage that failed and why.

use thiserror::Error;

/// Everything that can go wrong in the model: invalid input, a failed integration, a shooting
/// run that did not converge, or an impact that cannot be resolved.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    /// An input value is out of its physical range; `field` is the run-file name of the value.
    #[error("invalid {field} = {value}: {reason}")]
    InvalidInput {
        /// The run-file field (e.g. `body.thigh_mass_kg`).
        field: &'static str,
        /// The offending value, in the field's units.
        value: f64,
        /// Why it is rejected.
        reason: String,
    },
    /// The trajectory left the physical range (non-finite state or rates above the blow-up bound).
    #[error("integration blew up at t = {time_s:.6} s: {reason}")]
    BlowUp {
        /// Time of the failure, s from the start of the swing.
        time_s: f64,
        /// What was detected.
        reason: String,
    },
    /// The adaptive integrator could not meet its tolerance (step size underflow or step budget).
    #[error("integrator failed at t = {time_s:.6} s: {reason}")]
    IntegratorFailed {
        /// Time of the failure, s.
        time_s: f64,
        /// What was detected.
        reason: String,
    },
    /// Newton shooting ended without meeting its tolerance.
    #[error("shooting did not converge after {iterations} iterations: {reason} (residual {residual_rad:.3e} rad)")]
    ShootingFailed {
        /// Newton iterations performed.
        iterations: usize,
        /// Infinity norm of the final-angle residual reached, rad.
        residual_rad: f64,
        /// Why Newton stopped.
        reason: String,
    },
    /// Continuation in swing time could not reach its target.
    #[error("creeping stalled at T = {reached_s:.4} s before the target {target_s:.4} s: {reason}")]
    CreepingFailed {
        /// Last swing time solved, s.
        reached_s: f64,
        /// The target swing time, s.
        target_s: f64,
        /// The failure at the step that could not be taken.
        reason: String,
    },
    /// The double-support phase of a periodic step cannot be completed (MODEL.md section 9).
    #[error("double support: {reason}")]
    DoubleSupport {
        /// What failed: a rebound at heel strike, a stall before toe-off, a loop that cannot close.
        reason: String,
    },
    /// A linear system in an impact or a Newton step is singular.
    #[error("singular matrix in {stage}")]
    Singular {
        /// Where it happened (e.g. `knee-lock impact`).
        stage: &'static str,
    },
}

/// Checks that `value` is finite and within `[lo, hi]`, naming `field` otherwise.
pub(crate) fn check_range(field: &'static str, value: f64, lo: f64, hi: f64) -> Result<(), ModelError> {
    if !value.is_finite() {
        return Err(ModelError::InvalidInput {
            field,
            value,
            reason: "must be a finite number".into(),
        });
    }
    if value < lo || value > hi {
        return Err(ModelError::InvalidInput {
            field,
            value,
            reason: format!("must lie in [{lo}, {hi}]"),
        });
    }
    Ok(())
}
