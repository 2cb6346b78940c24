//! A gait at a given speed (MODEL.md section 6): design variables to boundary conditions and
//! swing time, the step's evaluation, and its constraints along the dense swing trajectory.
//!
//! [`closure`] holds the timing closures, [`problem`] the design-to-gait evaluation, [`periodic`] solves
//! the periodic closure's swing time and push-off; [`constraints`] samples the constraints along
//! the swing and double support; [`sensitivity`] differentiates cost and constraints exactly.

pub mod actuation;
pub mod closure;
pub mod constraints;
pub mod evaluation;
pub mod gradients;
pub mod names;
pub mod periodic;
pub mod problem;
pub mod sampling;
pub mod screening;
pub mod sensitivity;
pub mod state;
pub mod warm_start;

pub use actuation::{SwingActuation, HIP_SPRING};
pub use closure::{Closure, DoubleSupport, FixedFraction, HipTravel, MochonMcmahon, Periodic, PushOff, Timing};
pub use evaluation::{Evaluation, Gait, Margin};
pub use gradients::Gradients;
pub use names::{
    DOUBLE_SUPPORT_CONSTRAINTS, DOUBLE_SUPPORT_SCALARS, END_CONSTRAINTS, PATH_CONSTRAINTS, PRE_EMPTIVE_ANKLE,
    RELEASED_FOOT, TOE_REACH,
};
pub use problem::{check_speed, GaitProblem};
pub use sampling::{SamplePoint, Sampling};
pub use state::{Accuracy, GaitState, ScreeningMemo, DEFAULT_SAMPLES, SCREENING_TOLERANCE};

/// The problem the module's tests share: the thesis's improved swing on the example adult with
/// the straight stance leg the periodic closure needs, at 1.2 m/s, the transfer heel strike,
/// default shooting, with `timing` and `cost`.
#[cfg(test)]
pub(crate) fn test_problem(timing: Timing, cost: crate::cost::CostModel) -> GaitProblem {
    use gait_model::walker::{SwingParameters, Walker};
    let body = gait_model::body::Body::example_adult()
        .unwrap()
        .with_stance_leg_from_thigh_and_shank();
    let walker = Walker::new(body, SwingParameters::thesis_improved()).unwrap();
    let shooting = gait_model::shooting::ShootingSettings::default();
    GaitProblem::new(
        walker,
        1.2,
        timing,
        gait_model::impact::HeelStrike::Transfer,
        cost,
        shooting,
    )
    .unwrap()
}
