//! Taking a step: the trust-region test of the merit reduction, the second-order correction
//! where curved constraints undo the linearisation's promise, and the BFGS update.

use super::*;

impl<S> Sqp<'_, S> {
    /// Tries the step `d` whose merit reduction the model predicts as `predicted`: accepted (with
    /// a BFGS update, and a larger radius after a very good step) if it achieves a tenth of it,
    /// otherwise the radius shrinks. A trial point that violates the constraints more than their
    /// linearisation did (`linear_violation`, their sum of violations) shows their curvature:
    /// the step is corrected to second order within the step bounds `lower`, `upper`, and the
    /// corrected step is taken instead if it does better.
    pub(super) fn try_step<O: ConstrainedProblem<State = S>>(
        &mut self,
        problem: &mut Problem<O>,
        d: &DVector<f64>,
        predicted: f64,
        (lower, upper): (&DVector<f64>, &DVector<f64>),
        linear_violation: f64,
    ) {
        let trial_x = &self.x + d;
        let merit_now = self.merit(&self.point);
        let Ok(trial) = self.evaluate(problem, &trial_x) else {
            self.radius = 0.25 * d.amax();
            return;
        };
        let mut ratio = (merit_now - self.merit(&trial)) / predicted;
        let mut step = (d.clone(), trial_x, trial);
        if ratio < 0.75 && step.2.violation() > linear_violation + 1e-12 {
            if let Some(corrected) = self.second_order_correction(problem, d, &step.2, (lower, upper)) {
                let r = (merit_now - self.merit(&corrected.2)) / predicted;
                if r > ratio {
                    (step, ratio) = (corrected, r);
                }
            }
        }
        if ratio < 0.1 {
            // The radius shrinks from the model's own step, not from its correction.
            self.radius = 0.25 * d.amax();
            return;
        }
        let (d, trial_x, trial) = step;
        let old_gradient = self.lagrangian_gradient(&self.gradient, &self.jacobian);
        let old = (
            self.x.clone(),
            self.point.clone(),
            self.gradient.clone(),
            self.jacobian.clone(),
        );
        self.x = trial_x;
        self.point = trial;
        if self.differentiate(problem).is_err() {
            // No derivatives at the new point: stay at the old one, with a smaller step.
            (self.x, self.point, self.gradient, self.jacobian) = old;
            self.radius = 0.25 * d.amax();
        } else {
            let y0 = self.lagrangian_gradient(&self.gradient, &self.jacobian) - old_gradient;
            self.bfgs_update(&d, &y0);
            if ratio > 0.75 && d.amax() > 0.9 * self.radius {
                self.radius *= 2.0;
            }
        }
    }

    /// A second-order correction of the step `d` whose trial point `trial` violates the
    /// constraints more than their linearisation predicted (their curvature): the QP again, its
    /// linearised constraints shifted by what the trial point showed, `c(x + d) - A d`, so that
    /// the corrected step meets them to second order (Fletcher 1982; Nocedal and Wright, section
    /// 18.3). The corrected step, its point and evaluation, or `None`.
    fn second_order_correction<O: ConstrainedProblem<State = S>>(
        &mut self,
        problem: &mut Problem<O>,
        d: &DVector<f64>,
        trial: &Point,
        (lower, upper): (&DVector<f64>, &DVector<f64>),
    ) -> Option<(DVector<f64>, DVector<f64>, Point)> {
        let shifted = &trial.constraints - &self.jacobian * d;
        let sub = qp::Subproblem {
            hessian: &self.hessian,
            gradient: &self.gradient,
            constraints: &shifted,
            jacobian: &self.jacobian,
            penalty: self.penalty,
            lower,
            upper,
        };
        let corrected = qp::solve(&sub).ok()?.step;
        let x = &self.x + &corrected;
        let point = self.evaluate(problem, &x).ok()?;
        Some((corrected, x, point))
    }

    /// Powell-damped BFGS update of the Lagrangian Hessian model with step `s` and gradient change `y`.
    fn bfgs_update(&mut self, s: &DVector<f64>, y: &DVector<f64>) {
        let bs = &self.hessian * s;
        let sbs = s.dot(&bs);
        if sbs <= 1e-300 {
            return;
        }
        let sy = s.dot(y);
        let theta = if sy >= 0.2 * sbs { 1.0 } else { 0.8 * sbs / (sbs - sy) };
        let r = theta * y + (1.0 - theta) * &bs;
        let sr = s.dot(&r);
        if sr <= 1e-300 {
            return;
        }
        let updated = &self.hessian + (&r * r.transpose() / sr - &bs * bs.transpose() / sbs);
        // Powell's damping keeps the model positive definite in exact arithmetic, but a gradient
        // that jumps across a tiny step (a kink of a sampled minimum) can push it, through
        // rounding, to a huge indefinite matrix no QP solver accepts: such an update is skipped.
        let eigenvalues = updated.clone().symmetric_eigenvalues();
        let (lowest, highest) = (eigenvalues.min(), eigenvalues.max());
        if lowest > 0.0 && highest <= MAX_CONDITION * lowest && highest <= MAX_CONDITION * self.hessian_scale {
            self.hessian = updated;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sqp::tests::Rosenbrock;

    #[test]
    fn the_second_order_correction_meets_a_curved_constraint_to_higher_order() {
        // The disc x^2 + y^2 <= 1.5 of the constrained Rosenbrock problem: every step along its
        // circle leaves it by the square of its length, which the linearisation cannot see.
        let r = 1.5_f64.sqrt();
        let mut none = ();
        let mut problem = Problem::new(Rosenbrock);
        for h in [1e-1, 1e-2, 1e-3] {
            let mut sqp = Sqp::new(SqpSettings::default(), &mut none);
            // On the circle at (r, 0), with a model that pulls along it (up).
            sqp.x = DVector::from_vec(vec![r, 0.0]);
            sqp.gradient = DVector::from_vec(vec![0.0, -1.0]);
            sqp.jacobian = DMatrix::from_row_slice(1, 2, &[-2.0 * r, 0.0]);
            sqp.hessian = DMatrix::identity(2, 2);
            sqp.penalty = 10.0;
            // The tangent step of length h: the linearisation holds, the circle does not.
            let d = DVector::from_vec(vec![0.0, h]);
            let trial = Rosenbrock.evaluate(&mut (), &(&sqp.x + &d)).unwrap();
            assert!((trial.violation() - h * h).abs() < 1e-12 * h, "{}", trial.violation());
            let bounds = (DVector::from_element(2, -h), DVector::from_element(2, h));
            let (corrected, x, point) = sqp
                .second_order_correction(&mut problem, &d, &trial, (&bounds.0, &bounds.1))
                .unwrap();
            assert_eq!(x, &sqp.x + &corrected);
            // Back onto the circle to the order of h^4 (the correction moves x inwards by about
            // h^2 / 2r), keeping the step along it.
            assert!(
                point.violation() <= 2.0 * h.powi(4),
                "h = {h}: violation {}",
                point.violation()
            );
            assert!(
                corrected[0] < 0.0 && (corrected[1] - h).abs() < 1e-3 * h,
                "h = {h}: {corrected}"
            );
        }
    }

    #[test]
    fn a_gradient_jump_across_a_tiny_step_leaves_the_hessian_model_positive_definite() {
        let mut none = ();
        let mut sqp = Sqp::new(SqpSettings::default(), &mut none);
        sqp.hessian_scale = 10.0;
        sqp.hessian = DMatrix::identity(2, 2) * 10.0;
        // A smooth step: the update is taken, and stays positive definite.
        let (s, y) = (DVector::from_vec(vec![1e-2, 0.0]), DVector::from_vec(vec![0.3, 0.05]));
        sqp.bfgs_update(&s, &y);
        assert!(sqp.hessian != DMatrix::identity(2, 2) * 10.0);
        // A kink: the gradient jumps by O(1) over a step of 1e-13, a curvature of 1e13 that no
        // smooth function has. The model stays positive definite and bounded.
        for _ in 0..20 {
            let (s, y) = (
                DVector::from_vec(vec![1e-13, -7e-14]),
                DVector::from_vec(vec![2.0, -3.0]),
            );
            sqp.bfgs_update(&s, &y);
            let e = sqp.hessian.clone().symmetric_eigenvalues();
            assert!(e.min() > 0.0 && e.max() <= MAX_CONDITION * e.min(), "{e}");
        }
    }
}
