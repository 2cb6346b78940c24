//! The design variables and geometry the closures share (MODEL.md section 6).

use super::interface::DesignVariable;
use gait_model::body::Body;
use gait_model::scalar::Scalar;

/// The step length `S`, m, between 0.15 and 1.6 leg lengths (`leg_length` m).
pub fn step_length(leg_length: f64) -> DesignVariable {
    DesignVariable {
        name: "step_length",
        lower: 0.15 * leg_length,
        upper: 1.6 * leg_length,
        start: None,
    }
}

/// The step length and the stance angle at toe-off `theta_i` (rad, in [-0.3, 0.8]): the design
/// of every closure that leaves the stance angle free.
pub fn step_and_stance(leg_length: f64) -> Vec<DesignVariable> {
    vec![
        step_length(leg_length),
        DesignVariable {
            name: "stance_angle",
            lower: -0.3,
            upper: 0.8,
            start: None,
        },
    ]
}

/// The stance angle `x[1]` (rad) and the hip's travel in double support
/// `D_ds = S/2 - L sin theta_i` (m) of a design `x = (S, theta_i)` whose stance angle is free.
pub fn free_stance<T: Scalar>(body: &Body, x: &[T]) -> (T, T) {
    (x[1], x[0] / T::of(2.0) - T::of(body.leg_length()) * x[1].sin())
}
