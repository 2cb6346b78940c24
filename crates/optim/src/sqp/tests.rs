//! The SQP on problems with known solutions.

use super::*;
use crate::error::OptimError;
use nalgebra::DVector;

/// [`run`] on a problem without state.
fn run_fresh<O: ConstrainedProblem<State = ()>>(
    problem: O,
    start: DVector<f64>,
    settings: &SqpSettings,
) -> Result<Solution, OptimError> {
    run(problem, &mut (), start, settings)
}

struct Quadratic;
impl ConstrainedProblem for Quadratic {
    type State = ();
    fn bounds(&self) -> (DVector<f64>, DVector<f64>) {
        (DVector::from_element(2, -5.0), DVector::from_element(2, 5.0))
    }
    fn constraint_names(&self, _: &()) -> Vec<String> {
        vec!["sum".into()]
    }
    // min (x-2)^2 + (y-1)^2 s.t. x + y <= 1: optimum (1, 0), multiplier 2.
    fn evaluate(&self, _: &mut (), x: &DVector<f64>) -> Result<Point, OptimError> {
        Ok(Point {
            objective: (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2),
            constraints: DVector::from_vec(vec![1.0 - x[0] - x[1]]),
        })
    }
}

#[test]
fn convex_problem_reaches_its_kkt_point() {
    let s = run_fresh(&Quadratic, DVector::from_vec(vec![-3.0, 4.0]), &SqpSettings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal, "{s:?}");
    assert!((s.x[0] - 1.0).abs() < 1e-5 && s.x[1].abs() < 1e-5, "{}", s.x);
    assert!((s.multipliers[0] - 2.0).abs() < 1e-3 && s.kkt_residual < 1e-5);
    assert_eq!(s.active, vec!["sum".to_string()]);
}

/// Rosenbrock inside the disc x^2 + y^2 <= 1.5: optimum near (0.9072, 0.8228) on the circle.
pub(crate) struct Rosenbrock;
impl ConstrainedProblem for Rosenbrock {
    type State = ();
    fn bounds(&self) -> (DVector<f64>, DVector<f64>) {
        (DVector::from_element(2, -2.0), DVector::from_element(2, 2.0))
    }
    fn constraint_names(&self, _: &()) -> Vec<String> {
        vec!["disc".into()]
    }
    fn evaluate(&self, _: &mut (), x: &DVector<f64>) -> Result<Point, OptimError> {
        Ok(Point {
            objective: (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2),
            constraints: DVector::from_vec(vec![1.5 - x[0] * x[0] - x[1] * x[1]]),
        })
    }
}

#[test]
fn constrained_rosenbrock() {
    let s = run_fresh(
        &Rosenbrock,
        DVector::from_vec(vec![-1.2, 1.0]),
        &SqpSettings {
            max_iterations: 200,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.status, Status::Optimal, "{s:?}");
    // On the circle, the tangential derivative of f vanishes: check it independently.
    let (x, y) = (s.x[0], s.x[1]);
    assert!((x * x + y * y - 1.5).abs() < 1e-6);
    let gx = -2.0 * (1.0 - x) - 400.0 * x * (y - x * x);
    let gy = 200.0 * (y - x * x);
    assert!(
        (gx * (-y) + gy * x).abs() < 1e-4,
        "tangential gradient {}",
        gx * (-y) + gy * x
    );
    assert!((x - 0.9072).abs() < 1e-3 && (y - 0.8228).abs() < 1e-3, "{x} {y}");
}

/// min -x - y on the box [0, 1]^2 with a failure region: the optimum sits on both bounds.
struct OnBound;
impl ConstrainedProblem for OnBound {
    type State = ();
    fn bounds(&self) -> (DVector<f64>, DVector<f64>) {
        (DVector::zeros(2), DVector::from_element(2, 1.0))
    }
    fn constraint_names(&self, _: &()) -> Vec<String> {
        vec!["y_below_x_plus_half".into()]
    }
    fn evaluate(&self, _: &mut (), x: &DVector<f64>) -> Result<Point, OptimError> {
        if x[0] < 0.1 && x[1] > 0.9 {
            return Err(OptimError::Qp("a hole in the domain".into()));
        }
        Ok(Point {
            objective: -2.0 * x[0] - x[1],
            constraints: DVector::from_vec(vec![x[0] + 0.5 - x[1]]),
        })
    }
}

#[test]
fn optimum_on_a_bound_names_it() {
    let s = multistart(
        &OnBound,
        &mut (),
        &[DVector::from_vec(vec![0.2, 0.1]), DVector::from_vec(vec![0.05, 0.95])],
        2,
        10.0,
        &SqpSettings::default(),
    )
    .unwrap();
    assert_eq!(s.status, Status::Optimal, "{s:?}");
    assert!((s.x[0] - 1.0).abs() < 1e-7 && (s.x[1] - 1.0).abs() < 1e-7, "{}", s.x);
    assert!(
        s.active.contains(&"upper:0".to_string()) && s.active.contains(&"upper:1".to_string()),
        "{:?}",
        s.active
    );
    assert!(s.kkt_residual < 1e-5);
}

/// min -100 x + y^2 s.t. x <= 0.5 on the box [0, 1] x [-1, 1]: optimum (0.5, 0), multiplier 100,
/// ten times the initial penalty.
struct SteepToTheEdge;
impl ConstrainedProblem for SteepToTheEdge {
    type State = ();
    fn bounds(&self) -> (DVector<f64>, DVector<f64>) {
        (DVector::from_vec(vec![0.0, -1.0]), DVector::from_vec(vec![1.0, 1.0]))
    }
    fn constraint_names(&self, _: &()) -> Vec<String> {
        vec!["edge".into()]
    }
    fn evaluate(&self, _: &mut (), x: &DVector<f64>) -> Result<Point, OptimError> {
        Ok(Point {
            objective: -100.0 * x[0] + x[1] * x[1],
            constraints: DVector::from_vec(vec![0.5 - x[0]]),
        })
    }
}

#[test]
fn a_penalty_below_the_multiplier_is_raised_even_when_the_step_is_held_by_a_bound() {
    // With the initial penalty (10) violating the edge pays, and once the trust region has
    // grown the step is held by the box: the penalty must still be raised past the multiplier,
    // or the SQP ends infeasible at the bound x = 1.
    let s = run_fresh(
        &SteepToTheEdge,
        DVector::from_vec(vec![0.3, 0.5]),
        &SqpSettings::default(),
    )
    .unwrap();
    assert_eq!(s.status, Status::Optimal, "{s:?}");
    assert!((s.x[0] - 0.5).abs() < 1e-6 && s.x[1].abs() < 1e-5, "{}", s.x);
    assert!((s.multipliers[0] - 100.0).abs() < 1e-3, "{}", s.multipliers);
}

/// min -100 x s.t. 1 - x >= 0 on [0, 10], whose derivatives claim the constraint is flat: the
/// linearisation never sees the edge, so the search walks past it and ends infeasible at the
/// bound x = 10, after feasible iterates.
struct BlindToTheEdge;
impl ConstrainedProblem for BlindToTheEdge {
    type State = ();
    fn bounds(&self) -> (DVector<f64>, DVector<f64>) {
        (DVector::from_vec(vec![0.0]), DVector::from_vec(vec![10.0]))
    }
    fn constraint_names(&self, _: &()) -> Vec<String> {
        vec!["edge".into()]
    }
    fn evaluate(&self, _: &mut (), x: &DVector<f64>) -> Result<Point, OptimError> {
        Ok(Point {
            objective: -100.0 * x[0],
            constraints: DVector::from_vec(vec![1.0 - x[0]]),
        })
    }
    fn derivatives(&self, _: &mut (), _x: &DVector<f64>) -> Option<Result<Derivatives, OptimError>> {
        Some(Ok(Derivatives {
            gradient: DVector::from_vec(vec![-100.0]),
            jacobian: nalgebra::DMatrix::zeros(1, 1),
        }))
    }
}

#[test]
fn a_search_that_ends_infeasible_returns_its_best_feasible_iterate() {
    let s = run_fresh(&BlindToTheEdge, DVector::from_vec(vec![0.0]), &SqpSettings::default()).unwrap();
    // Without the best feasible iterate the status is `infeasible` at x = 10.
    assert_eq!(s.status, Status::MaxIterations, "{s:?}");
    assert!(s.x[0] > 0.0 && s.x[0] <= 1.0, "{}", s.x);
    assert_eq!(s.point.objective, -100.0 * s.x[0]);
    assert!(s.point.constraints[0] >= 0.0);
}
