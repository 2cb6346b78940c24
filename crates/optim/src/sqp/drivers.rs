//! Drivers of the SQP: one run through argmin's executor, and the multistart that keeps the
//! best of several.

use super::problem::{ConstrainedProblem, Point};
use super::settings::SqpSettings;
use super::solver::{Solution, Sqp};
use crate::error::OptimError;
use argmin::core::{Executor, State};
use nalgebra::DVector;

/// Runs the SQP from `start` through argmin's executor, evaluating `problem` in `state`.
pub fn run<O: ConstrainedProblem>(
    problem: O,
    state: &mut O::State,
    start: DVector<f64>,
    settings: &SqpSettings,
) -> Result<Solution, OptimError> {
    let dimension = problem.bounds().0.len();
    if start.len() != dimension {
        return Err(OptimError::InvalidInput {
            field: "start",
            value: start.len() as f64,
            reason: format!("the problem has {dimension} variables"),
        });
    }
    let result = Executor::new(problem, Sqp::new(*settings, state))
        .configure(|s| s.param(start).max_iters(settings.max_iterations))
        .timer(false)
        .run()
        .map_err(|e| OptimError::Qp(format!("the SQP could not start: {e}")))?;
    let iterations = result.state().get_iter();
    let mut sol = result
        .solver()
        .solution()
        .ok_or_else(|| OptimError::Qp("no point was evaluated".into()))?;
    sol.iterations = iterations;
    Ok(sol)
}

/// The screening of `candidates` ([`ConstrainedProblem::screen`]), evaluated in `state` in
/// their order: each candidate's point, or why it could not be evaluated.
pub fn screen<O: ConstrainedProblem>(
    problem: &O,
    state: &mut O::State,
    candidates: &[DVector<f64>],
) -> Vec<Result<Point, OptimError>> {
    candidates.iter().map(|c| problem.screen(state, c)).collect()
}

/// Multistart, evaluating `problem` in `state`: screens every candidate ([`screen`]) and runs
/// [`multistart_from`] on the result.
pub fn multistart<O: ConstrainedProblem>(
    problem: &O,
    state: &mut O::State,
    candidates: &[DVector<f64>],
    keep: usize,
    penalty: f64,
    settings: &SqpSettings,
) -> Result<Solution, OptimError> {
    let screened = screen(problem, state, candidates);
    multistart_from(problem, state, candidates, screened, keep, penalty, settings)
}

/// Multistart from `candidates` whose screening gave `screened` (in their order): keeps the
/// `keep` best by l1 merit (penalty `penalty`) and runs the SQP from each in order, evaluating
/// `problem` in `state`; returns the best feasible solution (lowest objective), else the least
/// infeasible one. Candidates that failed to evaluate are skipped. The evaluation count covers
/// the screening too.
pub fn multistart_from<O: ConstrainedProblem>(
    problem: &O,
    state: &mut O::State,
    candidates: &[DVector<f64>],
    screened: Vec<Result<Point, OptimError>>,
    keep: usize,
    penalty: f64,
    settings: &SqpSettings,
) -> Result<Solution, OptimError> {
    let mut ranked: Vec<(f64, usize)> = Vec::new();
    let mut last_error = None;
    for (i, p) in screened.into_iter().enumerate() {
        match p {
            Ok(p) if p.objective.is_finite() => ranked.push((p.objective + penalty * p.violation(), i)),
            Ok(_) => {}
            Err(e) => last_error = Some(e),
        }
    }
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut best: Option<Solution> = None;
    let mut evaluations = candidates.len();
    for &(_, i) in ranked.iter().take(keep.max(1)) {
        match run(problem, state, candidates[i].clone(), settings) {
            Ok(sol) => {
                evaluations += sol.evaluations;
                if best
                    .as_ref()
                    .is_none_or(|b| better(&sol, b, settings.feasibility_tolerance))
                {
                    best = Some(sol);
                }
            }
            Err(e) => last_error = Some(e),
        }
    }
    match best {
        Some(mut b) => {
            b.evaluations = evaluations;
            Ok(b)
        }
        None => Err(last_error.unwrap_or_else(|| OptimError::Qp("no candidate could be evaluated".into()))),
    }
}

fn better(a: &Solution, b: &Solution, tol: f64) -> bool {
    let (fa, fb) = (a.point.violation() <= tol, b.point.violation() <= tol);
    match (fa, fb) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => a.point.objective < b.point.objective,
        (false, false) => a.point.violation() < b.point.violation(),
    }
}
