//! The problem the SQP sees: bounds, named constraints, and the objective and constraints at a point.

use crate::error::OptimError;
use nalgebra::{DMatrix, DVector};

/// An optimisation problem: objective and inequality constraints `c(x) >= 0` within bounds.
/// The problem itself never changes while it is solved: whatever its evaluations carry from one
/// to the next (warm starts, caches) is its [`ConstrainedProblem::State`], which the driver owns
/// and passes in, as argmin keeps a solver's state in its `IterState`.
pub trait ConstrainedProblem {
    /// What evaluations carry from one to the next (`()` for a problem with none).
    type State;
    /// Lower and upper bounds of the design variables (their length is the dimension).
    fn bounds(&self) -> (DVector<f64>, DVector<f64>);
    /// A name for each constraint, in the order of [`Point::constraints`], as evaluations in
    /// `state` give them.
    fn constraint_names(&self, state: &Self::State) -> Vec<String>;
    /// The objective and constraints at `x`; an error marks `x` as an infeasible point.
    fn evaluate(&self, state: &mut Self::State, x: &DVector<f64>) -> Result<Point, OptimError>;
    /// The objective and constraints at `x` as accurately as ranking starting points needs
    /// (the multistart's screening); the default is [`ConstrainedProblem::evaluate`].
    fn screen(&self, state: &mut Self::State, x: &DVector<f64>) -> Result<Point, OptimError> {
        self.evaluate(state, x)
    }
    /// Exact first derivatives at `x`, a point just evaluated. `None` (the default) when the
    /// problem has none: the SQP then takes central differences.
    fn derivatives(&self, _state: &mut Self::State, _x: &DVector<f64>) -> Option<Result<Derivatives, OptimError>> {
        None
    }
}

/// First derivatives at one design point.
#[derive(Clone, Debug, PartialEq)]
pub struct Derivatives {
    /// `d f / d x`.
    pub gradient: DVector<f64>,
    /// `d c / d x`, one row per constraint in the order of [`Point::constraints`].
    pub jacobian: DMatrix<f64>,
}

impl<T: ConstrainedProblem + ?Sized> ConstrainedProblem for &T {
    type State = T::State;
    fn bounds(&self) -> (DVector<f64>, DVector<f64>) {
        (**self).bounds()
    }
    fn constraint_names(&self, state: &Self::State) -> Vec<String> {
        (**self).constraint_names(state)
    }
    fn evaluate(&self, state: &mut Self::State, x: &DVector<f64>) -> Result<Point, OptimError> {
        (**self).evaluate(state, x)
    }
    fn screen(&self, state: &mut Self::State, x: &DVector<f64>) -> Result<Point, OptimError> {
        (**self).screen(state, x)
    }
    fn derivatives(&self, state: &mut Self::State, x: &DVector<f64>) -> Option<Result<Derivatives, OptimError>> {
        (**self).derivatives(state, x)
    }
}

/// Objective and constraint values at one design point.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// `f(x)`.
    pub objective: f64,
    /// `c(x)`, feasible where every entry is >= 0.
    pub constraints: DVector<f64>,
}

impl Point {
    /// `sum max(0, -c_i)`.
    pub fn violation(&self) -> f64 {
        self.constraints.iter().map(|c| (-c).max(0.0)).sum()
    }
}
