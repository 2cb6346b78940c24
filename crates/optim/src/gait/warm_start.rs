//! The periodic closure's warm start from one design to the next.

use nalgebra::DVector;

/// The most design variables a periodic problem has: `(S, theta_i)`, the pre-emptive impulse
/// under the split push-off, and the hip spring.
pub(super) const MAX_DESIGN: usize = 4;

/// What the last periodic root solve leaves for the next: the swing time near the last solved
/// design as `T(x) = T0 + g . (x - x0)`, with the gradient learnt by Broyden's rank-one update
/// from one solve to the next (the optimiser's finite differences step one coordinate at a time,
/// so the update learns each partial derivative in turn and the opposite step of a central
/// difference starts next to its root) or set exactly by the design sensitivities; the slope
/// `d(T + T_ds)/dT`; and the double-support friction (J, the push-off solve's guess).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct PeriodicWarmStart {
    /// Design of the last solve (design units; unused trailing entries 0).
    pub(super) x: [f64; MAX_DESIGN],
    /// Its swing time, s.
    pub(super) time: f64,
    /// `dT/dx` estimate, s per design unit.
    pub(super) gradient: [f64; MAX_DESIGN],
    /// The last secant slope of `T + T_ds - S/v` in `T`.
    pub(super) slope: f64,
    /// The last double support's friction, J.
    pub(super) friction: f64,
}

/// Designs further apart than this (design units) teach the model nothing: a jump between
/// screening candidates is not a derivative.
const LOCAL: f64 = 0.02;

impl PeriodicWarmStart {
    /// Design `x` as the fixed-size array the warm start keeps (trailing entries 0).
    pub(super) fn design_of(x: &DVector<f64>) -> [f64; MAX_DESIGN] {
        std::array::from_fn(|i| x.get(i).copied().unwrap_or(0.0))
    }

    /// The swing time the model predicts at design `x`, s.
    pub(super) fn predict(&self, x: &DVector<f64>) -> f64 {
        let x = Self::design_of(x);
        (0..MAX_DESIGN).fold(self.time, |t, i| t + self.gradient[i] * (x[i] - self.x[i]))
    }

    /// The same solve with its exact `dT/dx` (s per design unit) and `d(T + T_ds)/dT` (from the
    /// design sensitivities) in place of the learnt ones.
    pub(super) fn with_derivatives(self, gradient: [f64; MAX_DESIGN], slope: f64) -> Self {
        PeriodicWarmStart {
            gradient,
            slope,
            ..self
        }
    }

    /// The state after a solve at `x` that found swing time `time`.
    pub(super) fn after(self, x: [f64; MAX_DESIGN], time: f64, slope: f64, friction: f64) -> Self {
        let dx: [f64; MAX_DESIGN] = std::array::from_fn(|i| x[i] - self.x[i]);
        let n2: f64 = dx.iter().map(|d| d * d).sum();
        let mut gradient = self.gradient;
        if n2 > LOCAL * LOCAL {
            gradient = [0.0; MAX_DESIGN];
        } else if n2 > 0.0 {
            let predicted = (0..MAX_DESIGN).fold(self.time, |t, i| t + gradient[i] * dx[i]);
            let miss = time - predicted;
            for i in 0..MAX_DESIGN {
                gradient[i] += miss * dx[i] / n2;
            }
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
