//! The hip-travel closure: the stance angle at toe-off free, the hip at the walking speed.

use super::interface::{Closure, DesignVariable, Kinematics, SwingTime};
use crate::error::OptimError;
use gait_model::body::Body;
use gait_model::scalar::Scalar;
use serde::{Deserialize, Serialize};

/// The stance angle at toe-off is free; the hip travels at the walking speed through both
/// phases: `T_ds = D_ds / v`, `T = (S/2 + L sin theta_i) / v`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HipTravel;

/// The swing time (s) of a step of `step` m with stance angle `theta` rad at toe-off, for a leg
/// of `leg_length` m at `speed` m/s: the hip's travel `S/2 + L sin(theta)` at the walking speed
/// (also the periodic closure's first guess).
pub fn hip_travel_swing_time<T: Scalar>(speed: f64, leg_length: f64, step: T, theta: T) -> T {
    (step / T::of(2.0) + T::of(leg_length) * theta.sin()) / T::of(speed)
}

impl<T: Scalar> Kinematics<T> for HipTravel {
    fn stance_and_travel(&self, body: &Body, x: &[T]) -> Result<(T, T), OptimError> {
        Ok(super::design::free_stance(body, x))
    }

    fn swing_time(&self, speed: f64, leg_length: f64, step: T, theta: T, _travel: T) -> SwingTime<T> {
        SwingTime::Closed(hip_travel_swing_time(speed, leg_length, step, theta))
    }
}

impl Closure for HipTravel {
    fn name(&self) -> &'static str {
        "hip-travel"
    }

    fn design_variables(&self, leg_length: f64) -> Vec<DesignVariable> {
        super::design::step_and_stance(leg_length)
    }

    fn double_support_time(&self, speed: f64, _step: f64, _swing_time: f64, travel: f64) -> f64 {
        travel / speed
    }
}
