//! The periodic closure's warm start from one design to the next.

use nalgebra::DVector;

/// What the last periodic root solve leaves for the next: the swing time near the last solved
/// design as `T(x) = T0 + g . (x - x0)`, with the gradient learnt by Broyden's rank-one update
/// from one solve to the next (the optimiser's finite differences step one coordinate at a time,
/// so the update learns each partial derivative in turn and the opposite step of a central
/// difference starts next to its root) or set exactly by the design sensitivities; the slope
/// `d(T + T_ds)/dT`; and the double-support friction (J, the push-off solve's guess).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct PeriodicWarmStart {
    /// Design `(S m, theta_i rad)` of the last solve.
    pub(super) x: [f64; 2],
    /// Its swing time, s.
    pub(super) time: f64,
    /// `dT/dx` estimate, s per design unit.
    pub(super) gradient: [f64; 2],
    /// The last secant slope of `T + T_ds - S/v` in `T`.
    pub(super) slope: f64,
    /// The last double support's friction, J.
    pub(super) friction: f64,
}

/// Designs further apart than this (design units) teach the model nothing: a jump between
/// screening candidates is not a derivative.
const LOCAL: f64 = 0.02;

impl PeriodicWarmStart {
    /// The swing time the model predicts at design `x`, s.
    pub(super) fn predict(&self, x: &DVector<f64>) -> f64 {
        self.time + self.gradient[0] * (x[0] - self.x[0]) + self.gradient[1] * (x[1] - self.x[1])
    }

    /// The same solve with its exact `dT/dx` (s per design unit) and `d(T + T_ds)/dT` (from the
    /// design sensitivities) in place of the learnt ones.
    pub(super) fn with_derivatives(self, gradient: [f64; 2], slope: f64) -> Self {
        PeriodicWarmStart {
            gradient,
            slope,
            ..self
        }
    }

    /// The state after a solve at `x` that found swing time `time`.
    pub(super) fn after(self, x: [f64; 2], time: f64, slope: f64, friction: f64) -> Self {
        let dx = [x[0] - self.x[0], x[1] - self.x[1]];
        let n2 = dx[0] * dx[0] + dx[1] * dx[1];
        let mut gradient = self.gradient;
        if n2 > LOCAL * LOCAL {
            gradient = [0.0; 2];
        } else if n2 > 0.0 {
            let miss = time - (self.time + gradient[0] * dx[0] + gradient[1] * dx[1]);
            gradient[0] += miss * dx[0] / n2;
            gradient[1] += miss * dx[1] / n2;
        }
        PeriodicWarmStart {
            x,
            time,
            gradient,
            slope,
            friction,
        }
    }
}
