//! Mochon & McMahon's (1980, eq. 8) closure: the hip travels `0.9 d` in double support.

use super::interface::{Closure, DesignVariable, Kinematics, SwingTime};
use crate::error::OptimError;
use gait_model::body::Body;
use gait_model::scalar::Scalar;
use serde::{Deserialize, Serialize};

/// The hip travels `0.9 d` (`d` the foot length) in double support, which fixes the stance angle
/// at toe-off; `T = S / v - T_ds`, `T_ds = 0.9 d / v`. Only the step length is free.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MochonMcmahon;

impl<T: Scalar> Kinematics<T> for MochonMcmahon {
    fn stance_and_travel(&self, body: &Body, x: &[T]) -> Result<(T, T), OptimError> {
        let step = x[0];
        let travel = T::of(0.9 * body.foot_length);
        let s = (step / T::of(2.0) - travel) / T::of(body.leg_length());
        if !(-1.0..=1.0).contains(&s.value()) {
            return Err(OptimError::InvalidInput {
                field: "step_length_m",
                value: step.value(),
                reason: "no stance angle gives the Mochon-McMahon double support".into(),
            });
        }
        Ok((s.asin(), travel))
    }

    fn swing_time(&self, speed: f64, _leg_length: f64, step: T, _theta: T, travel: T) -> SwingTime<T> {
        let v = T::of(speed);
        SwingTime::Closed(step / v - travel / v)
    }
}

impl Closure for MochonMcmahon {
    fn name(&self) -> &'static str {
        "mochon-mcmahon"
    }

    fn design_variables(&self, leg_length: f64) -> Vec<DesignVariable> {
        vec![super::design::step_length(leg_length)]
    }

    fn double_support_time(&self, speed: f64, _step: f64, _swing_time: f64, travel: f64) -> f64 {
        travel / speed
    }
}
