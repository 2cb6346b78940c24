//! What the integrators integrate: an ODE system and its state.

/// A state that Runge-Kutta stages can be formed from.
pub trait OdeState: Copy {
    /// `self += a * x`.
    fn axpy(&mut self, a: f64, x: &Self);
    /// The zero state.
    fn zero() -> Self;
}

/// An autonomous or time-dependent ODE `x' = f(t, x)`.
pub trait OdeSystem {
    /// The integrated state.
    type State: OdeState;
    /// `f(t, x)`.
    fn derivative(&self, t: f64, x: &Self::State) -> Self::State;
    /// Scaled error norm of the local error estimate `err` between `y0` and `y1` for tolerance
    /// `tol`; a step is accepted when it is <= 1.
    fn error_norm(&self, err: &Self::State, y0: &Self::State, y1: &Self::State, tol: f64) -> f64;
    /// Physical sanity of a state; `Err(reason)` stops the integration as a blow-up.
    fn check(&self, x: &Self::State) -> Result<(), String>;
}

/// `x + sum of a_i k_i`: a Runge-Kutta stage.
pub(super) fn stage<S: OdeState>(x: &S, terms: &[(f64, &S)]) -> S {
    let mut y = *x;
    for (a, k) in terms {
        y.axpy(*a, k);
    }
    y
}
