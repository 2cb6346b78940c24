//! The evidence for a speed without a feasible gait: a coarse grid of the design space, its
//! least violation, and the feasibility restoration from its best feasible design.

use crate::gait::{GaitProblem, GaitState};
use crate::sqp::{run, ConstrainedProblem, Solution, SqpSettings};
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// What a coarse grid of the design space found at a speed without a feasible gait.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InfeasibilityEvidence {
    /// The grid: step lengths as fractions of the leg length, and stance angles at toe-off as
    /// fractions of `asin(S / 2L)` (unless the closure fixes the stance angle).
    pub grid: String,
    /// Designs tried, and those whose step could be solved at all.
    pub designs_tried: usize,
    /// Designs whose step could be solved.
    pub designs_evaluated: usize,
    /// The least total violation `sum max(0, -c_i)` over the evaluated designs (each constraint
    /// in its own units), `null` if none could be evaluated.
    pub least_violation: Option<f64>,
    /// Where: the design (step length m, stance angle rad).
    pub at_design: Option<Vec<f64>>,
    /// The most violated constraint there, `name = value`.
    pub most_violated_there: Option<String>,
}

/// Step-length fractions of the leg length on the evidence grid.
const GRID_STEPS: [f64; 7] = [0.3, 0.45, 0.6, 0.75, 0.9, 1.05, 1.2];
/// Stance-angle fractions of `asin(S / 2L)` on the evidence grid.
const GRID_STANCE: [f64; 5] = [0.1, 0.3, 0.5, 0.7, 0.9];

/// A feasible design and its swing's initial rates, rad/s.
type FeasibleDesign = (DVector<f64>, nalgebra::Vector3<f64>);

/// Feasibility restoration: the evidence grid, and the SQP run from its feasible design of lowest
/// cost, starting from that design's own swing, if the grid has one (evaluations in `state`).
pub(crate) fn restore(
    problem: &GaitProblem,
    state: &mut GaitState,
    settings: &SqpSettings,
) -> (InfeasibilityEvidence, Option<Solution>) {
    let (grid, best_feasible) = grid_search(problem, state);
    let restored = best_feasible.and_then(|(x, rates)| {
        state.warm_start(rates);
        run(problem, state, x, settings).ok()
    });
    (grid, restored)
}

/// The index of the tightest (most violated) entry of `constraints`.
pub(crate) fn tightest(constraints: &DVector<f64>) -> Option<usize> {
    (0..constraints.len()).min_by(|&a, &b| constraints[a].total_cmp(&constraints[b]))
}

/// The evidence grid, and its feasible design of lowest cost with that design's initial swing
/// rates (rad/s), if it has one.
fn grid_search(problem: &GaitProblem, state: &mut GaitState) -> (InfeasibilityEvidence, Option<FeasibleDesign>) {
    let l = problem.walker.body.leg_length();
    let mut designs = Vec::new();
    for &sf in &GRID_STEPS {
        let s = sf * l;
        if problem.dimension() == 1 {
            designs.push(DVector::from_element(1, s));
        } else {
            for &af in &GRID_STANCE {
                designs.push(problem.design_at(s, af * (s / (2.0 * l)).min(1.0).asin()));
            }
        }
    }
    let names = problem.constraint_names(state);
    let mut evaluated = 0;
    let mut least: Option<(f64, usize, String)> = None;
    let mut best: Option<(f64, usize, nalgebra::Vector3<f64>)> = None;
    for (i, x) in designs.iter().enumerate() {
        // The grid reads the cost and the sampled constraints only, which a search's evaluation
        // has bit for bit.
        let Ok(e) = problem.evaluate_for_search(state, x) else {
            continue;
        };
        evaluated += 1;
        let p = e.point();
        let v = p.violation();
        if least.as_ref().is_none_or(|l| v < l.0) {
            let worst = tightest(&p.constraints)
                .map(|k| {
                    format!(
                        "{} = {:.4e}",
                        names.get(k).map_or("?", |n| n.as_str()),
                        p.constraints[k]
                    )
                })
                .unwrap_or_default();
            least = Some((v, i, worst));
        }
        if v == 0.0 && best.as_ref().is_none_or(|b| p.objective < b.0) {
            best = Some((p.objective, i, e.step.shot.initial_rates));
        }
    }
    let grid = if problem.dimension() == 1 {
        format!("S/L in {GRID_STEPS:?}")
    } else {
        format!("S/L in {GRID_STEPS:?} x theta_i / asin(S/2L) in {GRID_STANCE:?}")
    };
    (
        InfeasibilityEvidence {
            grid,
            designs_tried: designs.len(),
            designs_evaluated: evaluated,
            least_violation: least.as_ref().map(|l| l.0),
            at_design: least.as_ref().map(|l| designs[l.1].iter().copied().collect()),
            most_violated_there: least.map(|l| l.2),
        },
        best.map(|b| (designs[b.1].clone(), b.2)),
    )
}
