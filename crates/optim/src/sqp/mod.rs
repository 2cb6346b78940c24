//! A small sequential quadratic programming method for `min f(x)` subject to `c(x) >= 0` and
//! bounds, kept apart from any gait: it sees only the [`ConstrainedProblem`] trait.
//!
//! Fletcher's Sl1QP: each step solves an elastic QP (clarabel, see [`crate::qp`]) inside a box
//! trust region, is judged on the l1 merit `f + mu sum max(0, -c_i)` (with a second-order
//! correction where curved constraints undo what their linearisation promised), and updates a
//! damped BFGS model of the Lagrangian's Hessian. Where the steps stall, the KKT residual is also
//! taken with least-squares multipliers, which do not depend on the trust region's size. Gradients are the problem's own where it has them
//! ([`ConstrainedProblem::derivatives`]), else central finite differences (one-sided at a bound). A failed evaluation is an infeasible trial point: the step is rejected and the trust
//! region shrinks. The iteration is driven by argmin's `Executor`, and [`multistart`] runs it from
//! several screened starting points.

mod drivers;
mod problem;
mod settings;
mod solver;

pub use drivers::{multistart, multistart_from, run, screen};
pub use problem::{ConstrainedProblem, Derivatives, Point};
pub use settings::SqpSettings;
pub use solver::{Solution, Sqp, Status};

#[cfg(test)]
mod tests;
