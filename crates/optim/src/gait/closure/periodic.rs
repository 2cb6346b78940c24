//! The periodic closure (MODEL.md sections 9 and 11): nothing about the timing is imposed.

use super::hip_travel::hip_travel_swing_time;
use super::interface::{Closure, DesignVariable, DoubleSupport, Kinematics, SwingTime};
use crate::error::OptimError;
use gait_model::body::Body;
use gait_model::scalar::Scalar;
use serde::{Deserialize, Serialize};

/// Where the periodic step's push-off acts (run-file `timing.push_off`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PushOff {
    /// All of it in double support, after heel strike: the constant force `tau` (section 9).
    #[default]
    AfterHeelStrike,
    /// An impulse `Pi` at the rear ankle along the rear leg just before heel strike, chosen by
    /// the optimiser, plus double support's `tau` (section 11; Kuo 2002).
    Split,
}

/// The stance angle at toe-off is free; the swing time `T` and the push-off force `tau` follow
/// from the step's two equalities, the speed `v = S / (T + T_ds)` (a root solve in `T`,
/// `crate::gait::periodic`) and the stance rate's continuity at toe-off (a root solve in `tau`
/// inside double support). Under `push_off = "split"` the pre-emptive impulse is a third design
/// variable.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Periodic {
    /// Where the push-off acts (default `after-heel-strike`).
    #[serde(default)]
    pub push_off: PushOff,
}

/// The split push-off's design variable: `Pi / (M sqrt(g L))`, dimensionless. Kuo's (2002)
/// point-mass impulse `M v tan(alpha)` is about 0.15 of the unit at 1.3 m/s; the bound 0.6 lies
/// far beyond any walking step.
const IMPULSE: DesignVariable = DesignVariable {
    name: "push_off_impulse",
    lower: 0.0,
    upper: 0.6,
    start: Some(0.1),
};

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

    /// `periodic-split` under the split push-off (MODEL.md section 11), else `periodic`.
    fn kind(&self) -> &'static str {
        match self.push_off {
            PushOff::Split => "periodic-split",
            PushOff::AfterHeelStrike => "periodic",
        }
    }

    fn fields(&self) -> &'static [&'static str] {
        &["push_off"]
    }

    fn design_variables(&self, leg_length: f64) -> Vec<DesignVariable> {
        let mut design = super::design::step_and_stance(leg_length);
        if self.push_off == PushOff::Split {
            design.push(IMPULSE);
        }
        design
    }

    /// The rest of the period: a first value, replaced by double support's integrated duration.
    fn double_support_time(&self, speed: f64, step: f64, swing_time: f64, _travel: f64) -> f64 {
        step / speed - swing_time
    }

    fn double_support(&self) -> DoubleSupport {
        DoubleSupport::Dynamic
    }

    fn pre_emptive_impulse(&self) -> Option<usize> {
        (self.push_off == PushOff::Split).then_some(2)
    }
}
