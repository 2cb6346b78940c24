//! The fixed-fraction closure: the swing takes a given share of the step period.

use super::interface::{Closure, DesignVariable, Kinematics, SwingTime};
use crate::error::OptimError;
use gait_model::body::Body;
use gait_model::scalar::Scalar;
use serde::{Deserialize, Serialize};

/// The stance angle at toe-off is free; `T = f S / v`, and double support takes the rest of
/// the period, `T_ds = S / v - T`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FixedFraction {
    /// `f`, the swing's share of the step period, in (0, 1] (0.8 unless stated).
    #[serde(default = "default_fraction")]
    pub swing_fraction: f64,
}

fn default_fraction() -> f64 {
    0.8
}

impl Default for FixedFraction {
    fn default() -> Self {
        FixedFraction {
            swing_fraction: default_fraction(),
        }
    }
}

impl<T: Scalar> Kinematics<T> for FixedFraction {
    fn stance_and_travel(&self, body: &Body, x: &[T]) -> Result<(T, T), OptimError> {
        Ok(super::design::free_stance(body, x))
    }

    fn swing_time(&self, speed: f64, _leg_length: f64, step: T, _theta: T, _travel: T) -> SwingTime<T> {
        SwingTime::Closed(T::of(self.swing_fraction) * step / T::of(speed))
    }
}

impl Closure for FixedFraction {
    fn name(&self) -> &'static str {
        "fixed-fraction"
    }

    fn fields(&self) -> &'static [&'static str] {
        &["swing_fraction"]
    }

    fn validate(&self) -> Result<(), OptimError> {
        let f = self.swing_fraction;
        if f.is_finite() && f > 0.0 && f <= 1.0 {
            Ok(())
        } else {
            Err(OptimError::InvalidInput {
                field: "timing.swing_fraction",
                value: f,
                reason: "must lie in (0, 1]".into(),
            })
        }
    }

    fn design_variables(&self, leg_length: f64) -> Vec<DesignVariable> {
        super::design::step_and_stance(leg_length)
    }

    fn double_support_time(&self, speed: f64, step: f64, swing_time: f64, _travel: f64) -> f64 {
        step / speed - swing_time
    }
}
