//! Helpers the model's test files share.

use gait_model::dynamics::{Flow, Swing, SwingState, TangentFlow, TangentState};
use gait_model::integrate::{integrate, IntegratorSettings, Method};
use gait_model::shooting::Trajectory;
use nalgebra::SVector;

/// The period (s) of a small swing of `swing` released at rest from `start`, measured on link
/// `link`: its rate is negative over the first half swing and changes sign at half a period,
/// found by bisection within `[0.25, 0.75]` of the expected period `expected` (s).
pub fn small_swing_period<const N: usize>(
    swing: &Swing<N>,
    start: &SVector<f64, N>,
    link: usize,
    expected: f64,
) -> f64 {
    let integrator = IntegratorSettings {
        method: Method::Adaptive { tolerance: 1e-13 },
        ..Default::default()
    };
    let traj = Trajectory::simulate(swing, start, &SVector::zeros(), 0.75 * expected, &integrator).unwrap();
    let (mut lo, mut hi) = (0.25 * expected, 0.75 * expected);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if traj.at(mid).unwrap().1[link] < 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    lo + hi
}

/// The swing of `swing` from `(q, v)` after `duration` s under `integrator`, with the rates'
/// sensitivities if `variational`.
pub fn flow_end<const N: usize>(
    swing: &Swing<N>,
    (q, v): (SVector<f64, N>, SVector<f64, N>),
    duration: f64,
    variational: bool,
    integrator: &IntegratorSettings,
) -> SwingState<N> {
    let flow = Flow { swing, variational };
    integrate(&flow, integrator, 0.0, SwingState::start(q, v), duration, None)
        .unwrap()
        .x
}

/// The same with the sensitivities to the whole initial state and the spring's stiffness.
pub fn tangent_end<const N: usize>(
    swing: &Swing<N>,
    (q, v): (SVector<f64, N>, SVector<f64, N>),
    duration: f64,
    integrator: &IntegratorSettings,
) -> TangentState<N> {
    integrate(
        &TangentFlow { swing },
        integrator,
        0.0,
        TangentState::start(q, v),
        duration,
        None,
    )
    .unwrap()
    .x
}
