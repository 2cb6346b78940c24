//! Screening evaluations shared by optimisations whose problems differ only in their cost: a
//! calibration's trials, and a sweep's variants with the same model, closure and speed. A
//! screening design's swing, double support and sampled constraints do not depend on the cost,
//! and the screening grid is evaluated from the same state in the same order each time, so all
//! but the first re-cost the first's evaluations instead of solving them again, with the same
//! numbers bit for bit.

use super::evaluation::{Evaluation, Measure};
use super::problem::GaitProblem;
use super::state::{Accuracy, Costable, GaitState, Screening};
use crate::error::OptimError;
use crate::sqp::{screen, Point};
use nalgebra::DVector;
use std::sync::Arc;

impl GaitProblem {
    /// The screening of `candidates` in `state` ([`crate::sqp::screen`]). Where `state` shares
    /// a [`super::ScreeningMemo`] (and has no time limit, which would make evaluations depend on the
    /// clock), a screening of the same candidates kept under its key is re-costed with this
    /// problem's cost and `state` set to the state after it; otherwise the candidates are
    /// evaluated and, with a memo, kept.
    pub(crate) fn screen_candidates(
        &self,
        state: &mut GaitState,
        candidates: &[DVector<f64>],
    ) -> Vec<Result<Point, OptimError>> {
        let Some((memo, key)) = state.screening().filter(|_| !state.has_time_limit()) else {
            return screen(self, state, candidates);
        };
        let kept = memo.entries.lock().ok().and_then(|m| m.get(&key).cloned());
        if let Some(kept) = kept.filter(|k| k.candidates == candidates) {
            *state = kept.after.clone();
            state.share_screening(memo, key);
            return kept
                .candidates
                .iter()
                .zip(&kept.evaluations)
                .map(|(x, e)| self.recost(x, e.as_ref().map_err(Clone::clone)?))
                .collect();
        }
        let evaluations: Vec<Result<Evaluation, OptimError>> = candidates
            .iter()
            .map(|x| self.evaluate_measuring(state, x, Accuracy::Screening, Measure::Search))
            .collect();
        let points = evaluations
            .iter()
            .map(|e| e.as_ref().map_err(Clone::clone).map(Evaluation::point))
            .collect();
        let screening = Screening {
            candidates: candidates.to_vec(),
            evaluations: evaluations
                .iter()
                .map(|e| e.as_ref().map(Costable::of).map_err(Clone::clone))
                .collect(),
            // Without the memo's own link: an entry holding its memo would never be freed.
            after: state.without_screening(),
        };
        if let Ok(mut m) = memo.entries.lock() {
            m.insert(key, Arc::new(screening));
        }
        points
    }

    /// The point of the kept evaluation `e` of design `x` under this problem's cost.
    fn recost(&self, x: &DVector<f64>, e: &Costable) -> Result<Point, OptimError> {
        let (_, objective) = self
            .at_design(x.as_slice())?
            .cost_of(&e.gait, &e.ledger, e.periodic.as_ref());
        Ok(Point {
            objective,
            constraints: e.path.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::{CostModel, CostTerm};
    use crate::gait::{test_problem, FixedFraction, Periodic, ScreeningMemo, Timing};
    use crate::optimum::{candidates, OptimizeSettings};

    /// Problems that differ only in Kuo's coefficient screen the same grid: with a memo, the
    /// second re-costs the first's evaluations, and its points and the state after them are
    /// those of a screening without the memo, bit for bit (the periodic closure's warm starts
    /// included); a different grid is evaluated afresh.
    #[test]
    fn a_memo_rescreens_another_coefficient_exactly_as_a_fresh_screening() {
        let timings = [
            Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 }),
            Timing::Periodic(Periodic::default()),
        ];
        for timing in timings {
            let problem = |c: f64| {
                let mut terms = CostModel::thesis().terms;
                terms.push(CostTerm::KuoSwing);
                test_problem(timing, CostModel::new(terms, Some(c)).unwrap())
            };
            let (first, second) = (problem(0.0), problem(0.3));
            let grid = candidates(&first, &OptimizeSettings::default());
            let memo = Arc::new(ScreeningMemo::default());
            let shared = |key: &str| {
                let mut s = GaitState::default();
                s.share_screening(Arc::clone(&memo), key.into());
                s
            };
            let mut filled = shared("point");
            let by_first = first.screen_candidates(&mut filled, &grid);
            let mut recosted = shared("point");
            let by_memo = second.screen_candidates(&mut recosted, &grid);
            let mut fresh = GaitState::default();
            let by_itself = second.screen_candidates(&mut fresh, &grid);
            let evaluated = by_itself.iter().filter(|p| p.is_ok()).count();
            assert!(evaluated >= grid.len() / 2, "{evaluated} of {} evaluated", grid.len());
            assert_eq!(by_memo, by_itself);
            assert_ne!(by_first, by_itself, "the coefficient changes the objective");
            assert_eq!(recosted.warm, fresh.warm);
            assert_eq!(recosted.warm_periodic, fresh.warm_periodic);
            // Another grid under the same key is not the kept one.
            let mut other = shared("point");
            let fewer = &grid[..grid.len() - 1];
            assert_eq!(
                second.screen_candidates(&mut other, fewer),
                second.screen_candidates(&mut GaitState::default(), fewer)
            );
        }
    }
}
