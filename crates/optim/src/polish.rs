//! The searches after the first polish of [`crate::optimum::optimize`]: a search with exact
//! derivatives that ran out of iterations finished with central differences, and an optimum
//! whose path constraints dip between samples solved again with denser samples.

use crate::error::OptimError;
use crate::gait::{Evaluation, GaitProblem, GaitState, Gradients, Margin};
use crate::sqp::{run, Solution, SqpSettings, Status};

/// How far a path constraint may dip below zero between its samples (m of clearance, rad of
/// knee flexion, body weights of reaction) before the optimisation is repeated with denser
/// sampling.
pub const DIP_TOLERANCE: f64 = 1e-4;

/// The path constraint that dips furthest below `-DIP_TOLERANCE`, if any.
pub(crate) fn worst_dip(e: &Evaluation) -> Option<&Margin> {
    e.margins
        .iter()
        .filter(|m| m.time_s.is_some() && m.value < -DIP_TOLERANCE)
        .min_by(|a, b| a.value.total_cmp(&b.value))
}

/// Whether a search ended at a feasible gait: optimal, or out of iterations.
pub(crate) fn feasible(s: &Solution) -> bool {
    matches!(s.status, Status::Optimal | Status::MaxIterations)
}

/// Finishes `sol` with central differences from where it stopped if it is a search with exact
/// derivatives that ran out of iterations: at the split periodic step's vertices the exact
/// derivatives through double support are held to its dense output's accuracy (MODEL.md section
/// 10), which can keep the KKT residual above its tolerance, while differences of the same
/// evaluations are consistent with them to rounding. The finished search replaces `sol` (and
/// `evaluated` its evaluation) if it is optimal or a cheaper feasible gait. Returns the
/// evaluations spent.
pub(crate) fn finish_with_differences(
    problem: &GaitProblem,
    state: &mut GaitState,
    sol: &mut Solution,
    evaluated: &mut Result<Evaluation, OptimError>,
    settings: &SqpSettings,
) -> usize {
    if !(problem.has_exact_derivatives() && sol.status == Status::MaxIterations) {
        return 0;
    }
    let differences = problem.clone().with_gradients(Gradients::CentralDifferences);
    let Ok(finished) = run(&differences, state, sol.x.clone(), settings) else {
        return 0;
    };
    let mut evaluations = finished.evaluations;
    let kept =
        finished.status == Status::Optimal || (feasible(&finished) && finished.point.objective < sol.point.objective);
    if kept {
        *sol = finished;
        *evaluated = problem.evaluate_gait(state, &sol.x);
        evaluations += 1;
    }
    evaluations
}

/// Solves a feasible `sol` again with 4x, then 16x, the samples while its evaluation
/// `evaluated` has a path constraint dipping between samples (the state's sample count is left
/// raised; the caller restores it). Returns the evaluations spent.
pub(crate) fn resample_while_dipping(
    problem: &GaitProblem,
    state: &mut GaitState,
    sol: &mut Solution,
    evaluated: &mut Result<Evaluation, OptimError>,
    settings: &SqpSettings,
) -> usize {
    let mut evaluations = 0;
    for _ in 0..2 {
        let dips = matches!(&*evaluated, Ok(e) if worst_dip(e).is_some());
        if !(feasible(sol) && dips) {
            break;
        }
        state.set_samples(4 * state.samples());
        if let Ok(denser) = run(problem, state, sol.x.clone(), settings) {
            evaluations += denser.evaluations;
            if feasible(&denser) {
                *sol = denser;
            }
        }
        *evaluated = problem.evaluate_gait(state, &sol.x);
        evaluations += 1;
    }
    evaluations
}
