//! Impacts (MODEL.md section 5): one perfectly plastic projection in floating-base coordinates
//! `Q = (x_hip, y_hip, theta, phi, sigma)` for every event.
//!
//! `Q'+ = Q'- - W^-1 J^T (J W^-1 J^T)^-1 J Q'-`, and the kinetic energy lost,
//! `1/2 Q'-^T J^T (J W^-1 J^T)^-1 J Q'-`, is never negative. The thesis's Euclidean projection
//! (`W` replaced by the identity) is kept for comparison; it can create energy.

use crate::chain::Chain;
use crate::error::ModelError;
use crate::scalar::{Dual64, Scalar};
use crate::walker::{Angles, Walker, FLOATING_BASE_DOF, SHANK, SWING_LINKS, THIGH};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// The heel-strike model (run-file field `heel_strike`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum HeelStrike {
    /// Support transfers to the new foot (McGeer 1990; Garcia et al. 1998): swing sole pinned,
    /// knee kept locked, old stance foot released. The default.
    #[default]
    Transfer,
    /// Both feet stay down (the thesis's idea); the swing knee is free.
    DoubleSupport,
    /// The thesis's Appendix D: the double-support constraints projected in the Euclidean metric
    /// (`W = I`); not coordinate invariant and may create energy.
    ThesisEuclidean,
}

impl HeelStrike {
    /// The run-file name.
    pub fn name(self) -> &'static str {
        match self {
            HeelStrike::Transfer => "transfer",
            HeelStrike::DoubleSupport => "double-support",
            HeelStrike::ThesisEuclidean => "thesis-euclidean",
        }
    }
}

/// The outcome of one plastic impact with `C` constraints on `M` coordinates, in scalar `T`
/// (`f64`, or a dual number carrying the outcome's derivative).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection<T: Scalar, const M: usize, const C: usize> {
    /// Velocities after the impact.
    pub after: SVector<T, M>,
    /// Constraint impulses (N s, or N m s for an angular constraint) in the projection's
    /// metric: `metric (Q'+ - Q'-) = J^T impulse` (physical only when the metric is `W`).
    pub impulse: SVector<T, C>,
    /// Kinetic energy lost, `T(Q'-) - T(Q'+)` with the true `W`, J (negative: energy created).
    pub loss: T,
}

/// The perfectly plastic impact in metric `metric` (the mass matrix for a physical impact, the
/// identity for the thesis's Euclidean projection); the energy loss is always measured with the
/// true mass matrix `w`.
pub fn plastic_impact<T: Scalar, const M: usize, const C: usize>(
    w: &SMatrix<T, M, M>,
    metric: &SMatrix<T, M, M>,
    j: &SMatrix<T, C, M>,
    before: &SVector<T, M>,
    stage: &'static str,
) -> Result<Projection<T, M, C>, ModelError> {
    let chol = metric.cholesky().ok_or(ModelError::Singular { stage })?;
    let winv_jt = chol.solve(&j.transpose());
    let gram = j * winv_jt;
    let gram_inv = gram.try_inverse().ok_or(ModelError::Singular { stage })?;
    let lambda = -gram_inv * (j * before);
    let after = before + winv_jt * lambda;
    let half = T::of(0.5);
    let energy = |x: &SVector<T, M>| half * x.dot(&(w * x));
    Ok(Projection {
        after,
        impulse: lambda,
        loss: energy(before) - energy(&after),
    })
}

/// One impact event of the walker, in scalar `T` (`f64` unless its derivative is wanted).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactEvent<T: Scalar = f64> {
    /// Floating-base velocities before, `(x_hip', y_hip', theta', phi', sigma')`, m/s and rad/s.
    pub before: SVector<T, FLOATING_BASE_DOF>,
    /// Floating-base velocities after.
    pub after: SVector<T, FLOATING_BASE_DOF>,
    /// Kinetic energy lost, J (negative: created).
    pub loss: T,
    /// Vertical velocity of the old stance foot after the impact, m/s (>= 0 for a foot that
    /// leaves the ground; reported for `transfer`).
    pub released_foot_vertical_velocity: T,
}

impl ImpactEvent<Dual64> {
    /// The event's value and its derivative along the dual numbers' direction (each field's
    /// rate of change per unit of that direction).
    pub fn split(&self) -> (ImpactEvent, ImpactEvent) {
        let part = |f: fn(Dual64) -> f64| ImpactEvent {
            before: self.before.map(f),
            after: self.after.map(f),
            loss: f(self.loss),
            released_foot_vertical_velocity: f(self.released_foot_vertical_velocity),
        };
        (part(Dual64::value), part(Dual64::slope))
    }
}

impl Walker {
    /// Floating-base mass matrix at angles `q` (rad), base at the hip.
    pub fn floating_mass_matrix<T: Scalar>(&self, q: &Angles<T>) -> SMatrix<T, FLOATING_BASE_DOF, FLOATING_BASE_DOF> {
        self.chain
            .floating_mass_matrix::<_, FLOATING_BASE_DOF>(&self.hip_point(), q)
    }

    /// Floating-base velocity of a motion pinned at the stance ankle, at angles `q` (rad) and
    /// rates `v` (rad/s).
    pub fn floating_velocity<T: Scalar>(&self, q: &Angles<T>, v: &Angles<T>) -> SVector<T, FLOATING_BASE_DOF> {
        Chain::<SWING_LINKS>::floating_velocity::<_, FLOATING_BASE_DOF>(&self.hip_point(), q, v)
    }

    fn point_jacobian<T: Scalar>(&self, a: &Angles<f64>, q: &Angles<T>) -> SMatrix<T, 2, FLOATING_BASE_DOF> {
        Chain::<SWING_LINKS>::floating_point_jacobian::<_, FLOATING_BASE_DOF>(a, &self.hip_point(), q)
    }

    /// The knee's constraint row: the thigh's and shank's rates equal, `sigma' - phi' = 0`.
    fn knee_row<T: Scalar>() -> SMatrix<T, 1, FLOATING_BASE_DOF> {
        let mut row = SMatrix::<T, 1, FLOATING_BASE_DOF>::zeros();
        row[2 + THIGH] = -T::one();
        row[2 + SHANK] = T::one();
        row
    }

    /// Knee lock at angles `q` (rad) with pinned-stance rates `v` (rad/s): constraints
    /// `[J_ankle; J_knee]`, the stance ankle's ground impulse included.
    pub fn knee_lock<T: Scalar>(&self, q: &Angles<T>, v: &Angles<T>) -> Result<ImpactEvent<T>, ModelError> {
        let w = self.floating_mass_matrix(q);
        let mut j = SMatrix::<T, 3, FLOATING_BASE_DOF>::zeros();
        j.fixed_view_mut::<2, FLOATING_BASE_DOF>(0, 0)
            .copy_from(&self.point_jacobian(&Angles::zeros(), q));
        j.fixed_view_mut::<1, FLOATING_BASE_DOF>(2, 0)
            .copy_from(&Self::knee_row());
        let before = self.floating_velocity(q, v);
        let p = plastic_impact(&w, &w, &j, &before, "knee-lock impact")?;
        Ok(self.event(q, before, p.after, p.loss))
    }

    /// Heel strike at angles `q` (rad) with floating-base velocities `before`, by `model`.
    pub fn heel_strike<T: Scalar>(
        &self,
        model: HeelStrike,
        q: &Angles<T>,
        before: &SVector<T, FLOATING_BASE_DOF>,
    ) -> Result<ImpactEvent<T>, ModelError> {
        let w = self.floating_mass_matrix(q);
        let sole = self.point_jacobian(&self.sole_point(), q);
        let ankle = self.point_jacobian(&Angles::zeros(), q);
        let (after, loss) = match model {
            HeelStrike::Transfer => {
                let mut j = SMatrix::<T, 3, FLOATING_BASE_DOF>::zeros();
                j.fixed_view_mut::<2, FLOATING_BASE_DOF>(0, 0).copy_from(&sole);
                j.fixed_view_mut::<1, FLOATING_BASE_DOF>(2, 0)
                    .copy_from(&Self::knee_row());
                let p = plastic_impact(&w, &w, &j, before, "transfer heel strike")?;
                (p.after, p.loss)
            }
            HeelStrike::DoubleSupport | HeelStrike::ThesisEuclidean => {
                let mut j = SMatrix::<T, 4, FLOATING_BASE_DOF>::zeros();
                j.fixed_view_mut::<2, FLOATING_BASE_DOF>(0, 0).copy_from(&ankle);
                j.fixed_view_mut::<2, FLOATING_BASE_DOF>(2, 0).copy_from(&sole);
                let metric = if model == HeelStrike::DoubleSupport {
                    w
                } else {
                    SMatrix::identity()
                };
                let p = plastic_impact(&w, &metric, &j, before, "double-support heel strike")?;
                (p.after, p.loss)
            }
        };
        Ok(self.event(q, *before, after, loss))
    }

    fn event<T: Scalar>(
        &self,
        q: &Angles<T>,
        before: SVector<T, FLOATING_BASE_DOF>,
        after: SVector<T, FLOATING_BASE_DOF>,
        loss: T,
    ) -> ImpactEvent<T> {
        let ankle = self.point_jacobian(&Angles::zeros(), q) * after;
        ImpactEvent {
            before,
            after,
            loss,
            released_foot_vertical_velocity: ankle.y,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::Body;
    use crate::walker::SwingParameters;
    use nalgebra::Vector3;

    /// The knee lock and each heel strike on dual numbers: their value is the `f64` one (to
    /// rounding: the dual numbers' own arithmetic rounds differently), and their derivative along a direction of `(q, v)` matches Richardson-
    /// extrapolated central differences of the `f64` impact.
    #[test]
    fn dual_numbers_give_the_impacts_exact_derivatives() {
        let w = Walker::new(
            Body::from_height_mass(1.8, 75.0).unwrap(),
            SwingParameters::thesis_improved(),
        )
        .unwrap();
        let (q, v) = (Vector3::new(-0.35, 0.42, 0.31), Vector3::new(-1.1, 2.3, 5.2));
        let (dq, dv) = (Vector3::new(0.3, -0.7, 0.2), Vector3::new(1.5, 0.4, -2.0));
        let flat = |e: &ImpactEvent| {
            let mut out: Vec<f64> = e.after.iter().copied().collect();
            out.extend([e.loss, e.released_foot_vertical_velocity]);
            nalgebra::DVector::from_vec(out)
        };
        for model in [
            HeelStrike::Transfer,
            HeelStrike::DoubleSupport,
            HeelStrike::ThesisEuclidean,
        ] {
            let at = |s: f64| {
                let (qs, vs) = (q + s * dq, v + s * dv);
                let k = w.knee_lock(&qs, &vs).unwrap();
                flat(&w.heel_strike(model, &qs, &k.after).unwrap())
            };
            let qd = Vector3::from_fn(|i, _| Dual64::new(q[i], dq[i]));
            let vd = Vector3::from_fn(|i, _| Dual64::new(v[i], dv[i]));
            let k = w.knee_lock(&qd, &vd).unwrap();
            let (value, slope) = w.heel_strike(model, &qd, &k.after).unwrap().split();
            let base = at(0.0);
            assert!((flat(&value) - &base).amax() <= 1e-13 * base.amax());
            let central = |h: f64| (at(h) - at(-h)) / (2.0 * h);
            let reference = (4.0 * central(5e-4) - central(1e-3)) / 3.0;
            let scale = reference.amax();
            let err = (flat(&slope) - &reference).amax() / scale;
            assert!(err < 1e-8, "{model:?}: relative error {err:e}");
        }
    }
}
