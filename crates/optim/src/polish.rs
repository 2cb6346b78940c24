//! The searches after the first polish of [`crate::optimum::optimize`]: a search with exact
//! derivatives that ran out of iterations finished with central differences, and an optimum
//! whose path constraints dip between samples solved again with samples added at the dips.

use crate::error::OptimError;
use crate::gait::{Evaluation, GaitProblem, GaitState, Gradients, Margin};
use crate::sqp::{run, Solution, SqpSettings, Status};

/// How far a path constraint may dip below zero between its samples (m of clearance, rad of
/// knee flexion, body weights of reaction) before the optimisation is repeated with a sample
/// added at the dip: the tolerance to which an optimum's path constraints hold everywhere.
pub const DIP_TOLERANCE: f64 = 1e-6;

/// The path constraints of `e` that dip below `-DIP_TOLERANCE` between samples.
fn dips(e: &Evaluation) -> impl Iterator<Item = &Margin> {
    e.margins
        .iter()
        .filter(|m| m.sample.is_some() && m.value < -DIP_TOLERANCE)
}

/// The path constraint that dips furthest below `-DIP_TOLERANCE`, if any.
pub(crate) fn worst_dip(e: &Evaluation) -> Option<&Margin> {
    dips(e).min_by(|a, b| a.value.total_cmp(&b.value))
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

/// Rounds of the refined path check at most: each adds a sample wherever a path constraint
/// dips between samples and solves again.
pub const REFINEMENT_ROUNDS: usize = 4;

/// Solves a feasible `sol` again while its evaluation `evaluated` has a path constraint dipping
/// below `-DIP_TOLERANCE` between samples, each time with samples added at every such
/// constraint's refined minimum and splitting the interval around it (the exchange method of
/// semi-infinite programming, with the interval split because an optimum pressed against a path
/// constraint tends to slide its dip into the widest gap left), [`REFINEMENT_ROUNDS`] times at
/// most. The state's samples are left with the additions; the caller restores them. Returns
/// the evaluations spent.
pub(crate) fn sample_where_dipping(
    problem: &GaitProblem,
    state: &mut GaitState,
    sol: &mut Solution,
    evaluated: &mut Result<Evaluation, OptimError>,
    settings: &SqpSettings,
) -> usize {
    let mut evaluations = 0;
    for _ in 0..REFINEMENT_ROUNDS {
        let Ok(e) = &*evaluated else { break };
        if !feasible(sol) {
            break;
        }
        let dipping: Vec<_> = dips(e).filter_map(|m| m.sample).collect();
        let added: usize = dipping.into_iter().map(|p| state.add_samples_around(p)).sum();
        if added == 0 {
            break;
        }
        if let Ok(resolved) = run(problem, state, sol.x.clone(), settings) {
            evaluations += resolved.evaluations;
            if feasible(&resolved) {
                *sol = resolved;
            }
        }
        *evaluated = problem.evaluate_gait(state, &sol.x);
        evaluations += 1;
    }
    evaluations
}
