//! What every timing closure answers. The gait problem, the run-file layer, `gait shoot`, the
//! figures and the provenance ask these methods; none of them names a closure.

use crate::error::OptimError;
use gait_model::body::Body;
use gait_model::scalar::{Dual64, Scalar};
use std::fmt::Debug;

/// What follows the swing under a closure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DoubleSupport {
    /// The closure imposes double support's duration in closed form. The run's heel-strike
    /// model ends the swing, and no cost term may read double support.
    Imposed,
    /// The swing lands onto a double support whose motion is integrated (MODEL.md section 9):
    /// its duration, the push-off force and the swing time follow from the dynamics. Both legs
    /// must then be the same leg, and the run's `heel_strike` does not apply.
    Dynamic,
}

/// One design variable of a closure: its name and the box the optimiser searches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignVariable {
    /// Its name, e.g. `step_length`: an optimum on a bound reports `{name}_min` or
    /// `{name}_max` among its active constraints.
    pub name: &'static str,
    /// Lower bound, in the variable's unit.
    pub lower: f64,
    /// Upper bound, in the variable's unit.
    pub upper: f64,
    /// Where the screening starts it when the screening grid does not span it (every variable
    /// after the step length and the stance angle), in the variable's unit; `None` for those two.
    pub start: Option<f64>,
}

/// How a closure's swing time follows from the design, in scalar `T`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SwingTime<T> {
    /// In closed form, s (as a dual number, its slope is the swing time's derivative along the
    /// design direction the inputs carry).
    Closed(T),
    /// Solved for with the step (the periodic closure's root of the period's residual), from
    /// this first guess, s.
    Solved {
        /// The first guess, s.
        guess: f64,
    },
}

/// A closure's closed-form geometry and timing (MODEL.md section 6) in scalar `T`: `f64` for
/// the evaluation, [`Dual64`] for the design sensitivities, from one generic implementation.
pub trait Kinematics<T: Scalar> {
    /// The stance angle at toe-off `theta_i` (rad, positive with the hip ahead of the stance
    /// toe) and the hip's travel in double support `D_ds` (m) at design `x`.
    fn stance_and_travel(&self, body: &Body, x: &[T]) -> Result<(T, T), OptimError>;

    /// The swing time at `speed` m/s of a step of `step` m with stance angle `theta` rad and
    /// double-support travel `travel` m, for a leg of `leg_length` m.
    fn swing_time(&self, speed: f64, leg_length: f64, step: T, theta: T, travel: T) -> SwingTime<T>;
}

/// A timing closure: how the swing time and double support follow from the step (MODEL.md
/// section 6), and what the run file, the figures and the provenance say about it.
pub trait Closure: Kinematics<f64> + Kinematics<Dual64> + Debug + Send + Sync {
    /// The run-file name (`timing.closure`).
    fn name(&self) -> &'static str;

    /// The closure with the options that make it a different hypothesis (the figures give each
    /// its own line style): its name, unless an option changes what it predicts.
    fn kind(&self) -> &'static str {
        self.name()
    }

    /// The run-file fields of `timing` the closure takes besides `closure` (each is refused
    /// elsewhere, naming the field).
    fn fields(&self) -> &'static [&'static str] {
        &[]
    }

    /// Checks the closure's own parameters, naming the run-file field (`timing.FIELD`).
    fn validate(&self) -> Result<(), OptimError> {
        Ok(())
    }

    /// The design variables in order, for a leg of `leg_length` m. The step length `S` (m) is
    /// always first.
    fn design_variables(&self, leg_length: f64) -> Vec<DesignVariable>;

    /// The double-support time (s) of a step of `step` m at `speed` m/s whose swing takes
    /// `swing_time` s and whose hip travels `travel` m in double support (a first value under
    /// [`DoubleSupport::Dynamic`], replaced by the integrated one).
    fn double_support_time(&self, speed: f64, step: f64, swing_time: f64, travel: f64) -> f64;

    /// What follows the swing.
    fn double_support(&self) -> DoubleSupport {
        DoubleSupport::Imposed
    }

    /// The index in the design of the pre-emptive push-off impulse (MODEL.md section 11), a
    /// variable in units of `M sqrt(g L)` (N s); `None` when the closure has no such impulse.
    fn pre_emptive_impulse(&self) -> Option<usize> {
        None
    }
}
