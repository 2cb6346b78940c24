//! A second opinion on stationarity: the KKT residual with least-squares multipliers.
//!
//! The QP's multipliers certify a point only while the trust-region box does not bind: after a
//! rejected step the radius is tiny, the box's own multipliers absorb the gradient, and the
//! residual taken with the constraints' multipliers alone looks large at a point that may be a
//! KKT point. The smallest residual over all nonnegative multipliers of the near-active
//! constraints and bounds does not depend on the radius; it is found by non-negative least
//! squares (Lawson and Hanson, *Solving Least Squares Problems*, 1974, chapter 23).

use super::*;

/// Columns of `e` (n x p) with `lambda >= 0` minimising `|e lambda - f|_2` (Lawson-Hanson
/// active set). `None` if the least-squares solves fail.
fn nonnegative_least_squares(e: &DMatrix<f64>, f: &DVector<f64>) -> Option<DVector<f64>> {
    let p = e.ncols();
    let mut lambda = DVector::zeros(p);
    let mut passive = vec![false; p];
    let scale = e.amax().max(1e-300) * f.amax().max(1e-300);
    for _ in 0..3 * p + 10 {
        let w = e.tr_mul(&(f - e * &lambda));
        let Some(j) = (0..p)
            .filter(|&j| !passive[j] && w[j] > 1e-12 * scale)
            .max_by(|&a, &b| w[a].total_cmp(&w[b]))
        else {
            return Some(lambda);
        };
        passive[j] = true;
        loop {
            let cols: Vec<usize> = (0..p).filter(|&i| passive[i]).collect();
            let sub = DMatrix::from_fn(e.nrows(), cols.len(), |r, c| e[(r, cols[c])]);
            let z = sub.svd(true, true).solve(f, 1e-12 * scale.sqrt()).ok()?;
            if z.iter().all(|&zi| zi > 0.0) {
                for (c, &i) in cols.iter().enumerate() {
                    lambda[i] = z[c];
                }
                break;
            }
            // Move toward z until the first passive multiplier reaches zero; drop it.
            let alpha = cols
                .iter()
                .enumerate()
                .filter(|&(c, _)| z[c] <= 0.0)
                .map(|(c, &i)| lambda[i] / (lambda[i] - z[c]))
                .fold(1.0, f64::min);
            for (c, &i) in cols.iter().enumerate() {
                lambda[i] += alpha * (z[c] - lambda[i]);
                if lambda[i] <= 1e-15 * scale.sqrt() {
                    lambda[i] = 0.0;
                    passive[i] = false;
                }
            }
            if !passive.iter().any(|&b| b) {
                break;
            }
        }
    }
    Some(lambda)
}

impl<S> Sqp<'_, S> {
    /// The KKT residual at the current point (as [`Sqp::kkt_residual`] measures it) with the
    /// multipliers of the near-active constraints (within `active_tolerance` of zero or violated)
    /// and of the bounds the design sits on chosen by least squares, with those multipliers
    /// (zero elsewhere). `None` if the least-squares solve fails.
    pub(super) fn least_squares_kkt(&self) -> Option<(f64, DVector<f64>)> {
        let n = self.x.len();
        let c = &self.point.constraints;
        let tol = self.settings.active_tolerance;
        let near: Vec<usize> = (0..c.len()).filter(|&i| c[i] <= tol).collect();
        // Bound columns: +e_j at a lower bound, -e_j at an upper one.
        let mut bounds: Vec<(usize, f64)> = Vec::new();
        for j in 0..n {
            let span = (self.upper[j] - self.lower[j]).max(1.0);
            if self.x[j] - self.lower[j] <= 1e-9 * span {
                bounds.push((j, 1.0));
            }
            if self.upper[j] - self.x[j] <= 1e-9 * span {
                bounds.push((j, -1.0));
            }
        }
        let e = DMatrix::from_fn(n, near.len() + bounds.len(), |r, k| match near.get(k) {
            Some(&i) => self.jacobian[(i, r)],
            None => {
                let (j, sign) = bounds[k - near.len()];
                if j == r {
                    sign
                } else {
                    0.0
                }
            }
        });
        let lambda = nonnegative_least_squares(&e, &self.gradient)?;
        let lg = &self.gradient - &e * &lambda;
        let mut multipliers = DVector::zeros(c.len());
        for (k, &i) in near.iter().enumerate() {
            multipliers[i] = lambda[k];
        }
        let complementarity = near
            .iter()
            .enumerate()
            .map(|(k, &i)| (lambda[k] * c[i]).abs())
            .fold(0.0, f64::max);
        let residual = self.residual_of(&lg, &self.point, complementarity);
        residual.is_finite().then_some((residual, multipliers))
    }
}

#[cfg(test)]
mod tests {
    use super::nonnegative_least_squares;
    use crate::sqp::problem::Point;
    use crate::sqp::{Sqp, SqpSettings, Status};
    use nalgebra::{DMatrix, DVector};

    /// `min x + y` subject to `x >= 0` and `y - 1e-6 >= 0`, stalled at `(0, 1.1e-6)`, 1e-7 from
    /// the second constraint, with a trust region of 1e-9: the QP's step stops on the box, whose
    /// multiplier takes the gradient's `y` component, so the QP's multipliers leave a residual
    /// of at least 0.5 (more where the interior point splits `x`'s multiplier with the box 1e-9
    /// away). The exact multipliers are (1, 1), and the least-squares ones find them: the
    /// residual is then the complementarity, `1e-7 / (1 + 1)`, and the stall is a KKT point.
    #[test]
    fn a_stall_the_box_hides_is_certified() {
        let settings = SqpSettings::default();
        let mut state = ();
        let mut sqp = Sqp::new(settings, &mut state);
        sqp.names = vec!["x".into(), "y".into()];
        sqp.lower = DVector::from_element(2, -1.0);
        sqp.upper = DVector::from_element(2, 1.0);
        sqp.x = DVector::from_vec(vec![0.0, 1.1e-6]);
        sqp.point = Point {
            objective: 1.1e-6,
            constraints: DVector::from_vec(vec![0.0, 1e-7]),
        };
        sqp.gradient = DVector::from_element(2, 1.0);
        sqp.jacobian = DMatrix::identity(2, 2);
        sqp.hessian = DMatrix::identity(2, 2);
        sqp.radius = 1e-9;
        let bound = DVector::from_element(2, sqp.radius);
        let s = sqp.subproblem(&sqp.point.clone(), &-&bound, &bound).unwrap();
        sqp.multipliers = s.multipliers.clone();
        sqp.kkt = sqp.kkt_residual(&s, &sqp.point.clone());
        assert!(sqp.kkt >= 0.5 - 1e-6, "the QP's residual {}", sqp.kkt);
        sqp.certify(true);
        assert!((sqp.kkt - 0.5e-7).abs() < 1e-12, "certified residual {}", sqp.kkt);
        assert!((sqp.multipliers[0] - 1.0).abs() < 1e-12 && (sqp.multipliers[1] - 1.0).abs() < 1e-12);
        let point = sqp.point.clone();
        assert_eq!(sqp.stalled_status(true, &point), Status::Optimal);
    }

    /// Against the exact answers of small problems: an interior solution, one where a
    /// multiplier's unconstrained value is negative, and redundant (parallel) columns.
    #[test]
    fn nonnegative_least_squares_matches_hand_solutions() {
        // f in the cone of e's columns: exact fit, lambda = (1, 2).
        let e = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.0]);
        let l = nonnegative_least_squares(&e, &DVector::from_vec(vec![1.0, 2.0])).unwrap();
        assert!((l[0] - 1.0).abs() < 1e-14 && (l[1] - 2.0).abs() < 1e-14);
        // f = (1, -2): the second multiplier would be negative, so it is zero and the residual
        // is the second component.
        let l = nonnegative_least_squares(&e, &DVector::from_vec(vec![1.0, -2.0])).unwrap();
        assert!((l[0] - 1.0).abs() < 1e-14 && l[1] == 0.0);
        // Columns (1, 1) and (1, -1) with f = (3, 1): lambda = (2, 1), fit exact; a third,
        // parallel column (2, 2) leaves the fit exact with any split between the parallel pair.
        let e = DMatrix::from_row_slice(2, 3, &[1.0, 1.0, 2.0, 1.0, -1.0, 2.0]);
        let f = DVector::from_vec(vec![3.0, 1.0]);
        let l = nonnegative_least_squares(&e, &f).unwrap();
        assert!(l.iter().all(|&x| x >= 0.0));
        assert!((&e * &l - &f).amax() < 1e-12, "{l}");
    }
}
