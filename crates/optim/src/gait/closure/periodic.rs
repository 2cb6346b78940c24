//! The periodic closure (MODEL.md section 9): nothing about the timing is imposed.

use super::hip_travel::hip_travel_swing_time;
use super::interface::{Closure, DesignVariable, DoubleSupport, Kinematics, SwingTime};
use crate::error::OptimError;
use gait_model::body::Body;
use gait_model::scalar::Scalar;
use serde::{Deserialize, Serialize};

/// The stance angle at toe-off is free; the swing time `T` and the push-off force `tau` follow
/// from the step's two equalities, the speed `v = S / (T + T_ds)` (a root solve in `T`,
/// `crate::gait::periodic`) and the stance rate's continuity at toe-off (a root solve in `tau`
/// inside double support).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Periodic;

impl<T: Scalar> Kinematics<T> for Periodic {
    fn stance_and_travel(&self, body: &Body, x: &[T]) -> Result<(T, T), OptimError> {
        Ok(super::design::free_stance(body, x))
    }

    /// Solved with the step, from the hip-travel closure's swing time.
    fn swing_time(&self, speed: f64, leg_length: f64, step: T, theta: T, _travel: T) -> SwingTime<T> {
        SwingTime::Solved {
            guess: hip_travel_swing_time(speed, leg_length, step.value(), theta.value()),
        }
    }
}

impl Closure for Periodic {
    fn name(&self) -> &'static str {
        "periodic"
    }

    fn design_variables(&self, leg_length: f64) -> Vec<DesignVariable> {
        super::design::step_and_stance(leg_length)
    }

    /// The rest of the period: a first value, replaced by double support's integrated duration.
    fn double_support_time(&self, speed: f64, step: f64, swing_time: f64, _travel: f64) -> f64 {
        step / speed - swing_time
    }

    fn double_support(&self) -> DoubleSupport {
        DoubleSupport::Dynamic
    }
}
