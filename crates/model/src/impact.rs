//! Impacts (MODEL.md section 5): one perfectly plastic projection in floating-base coordinates
//! `Q = (x_hip, y_hip, theta, phi, sigma)` for every event.
//!
//! `Q'+ = Q'- - W^-1 J^T (J W^-1 J^T)^-1 J Q'-`, and the kinetic energy lost,
//! `1/2 Q'-^T J^T (J W^-1 J^T)^-1 J Q'-`, is never negative. The thesis's Euclidean projection
//! (`W` replaced by the identity) is kept for comparison; it can create energy.

use crate::chain::Chain;
use crate::error::ModelError;
use crate::walker::{Walker, SHANK, THIGH};
use nalgebra::{SMatrix, SVector, Vector3, Vector5};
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

/// The outcome of one plastic impact with `C` constraints on `M` coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection<const M: usize, const C: usize> {
    /// Velocities after the impact.
    pub after: SVector<f64, M>,
    /// Constraint impulses (N s, or N m s for an angular constraint) in the projection's
    /// metric: `metric (Q'+ - Q'-) = J^T impulse` (physical only when the metric is `W`).
    pub impulse: SVector<f64, C>,
    /// Kinetic energy lost, `T(Q'-) - T(Q'+)` with the true `W`, J (negative: energy created).
    pub loss: f64,
}

/// The perfectly plastic impact in metric `metric` (the mass matrix for a physical impact, the
/// identity for the thesis's Euclidean projection); the energy loss is always measured with the
/// true mass matrix `w`.
pub fn plastic_impact<const M: usize, const C: usize>(
    w: &SMatrix<f64, M, M>,
    metric: &SMatrix<f64, M, M>,
    j: &SMatrix<f64, C, M>,
    before: &SVector<f64, M>,
    stage: &'static str,
) -> Result<Projection<M, C>, ModelError> {
    let chol = metric.cholesky().ok_or(ModelError::Singular { stage })?;
    let winv_jt = chol.solve(&j.transpose());
    let gram = j * winv_jt;
    let gram_inv = gram.try_inverse().ok_or(ModelError::Singular { stage })?;
    let lambda = -gram_inv * (j * before);
    let after = before + winv_jt * lambda;
    let energy = |x: &SVector<f64, M>| 0.5 * x.dot(&(w * x));
    Ok(Projection {
        after,
        impulse: lambda,
        loss: energy(before) - energy(&after),
    })
}

/// One impact event of the walker.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactEvent {
    /// Floating-base velocities before, `(x_hip', y_hip', theta', phi', sigma')`, m/s and rad/s.
    pub before: Vector5<f64>,
    /// Floating-base velocities after.
    pub after: Vector5<f64>,
    /// Kinetic energy lost, J (negative: created).
    pub loss: f64,
    /// Vertical velocity of the old stance foot after the impact, m/s (>= 0 for a foot that
    /// leaves the ground; reported for `transfer`).
    pub released_foot_vertical_velocity: f64,
}

impl Walker {
    /// Floating-base mass matrix at angles `q`, base at the hip.
    pub fn floating_mass_matrix(&self, q: &Vector3<f64>) -> SMatrix<f64, 5, 5> {
        self.chain.floating_mass_matrix::<5>(&self.hip_point(), q)
    }

    /// Floating-base velocity of a motion pinned at the stance ankle.
    pub fn floating_velocity(&self, q: &Vector3<f64>, v: &Vector3<f64>) -> Vector5<f64> {
        Chain::<3>::floating_velocity::<5>(&self.hip_point(), q, v)
    }

    fn point_jacobian(&self, a: &Vector3<f64>, q: &Vector3<f64>) -> SMatrix<f64, 2, 5> {
        Chain::<3>::floating_point_jacobian::<5>(a, &self.hip_point(), q)
    }

    /// Knee lock at angles `q` (rad) with pinned-stance rates `v` (rad/s): constraints
    /// `[J_ankle; J_knee]`, the stance ankle's ground impulse included.
    pub fn knee_lock(&self, q: &Vector3<f64>, v: &Vector3<f64>) -> Result<ImpactEvent, ModelError> {
        let w = self.floating_mass_matrix(q);
        let mut j = SMatrix::<f64, 3, 5>::zeros();
        j.fixed_view_mut::<2, 5>(0, 0)
            .copy_from(&self.point_jacobian(&Vector3::zeros(), q));
        j[(2, 2 + THIGH)] = -1.0;
        j[(2, 2 + SHANK)] = 1.0;
        let before = self.floating_velocity(q, v);
        let p = plastic_impact(&w, &w, &j, &before, "knee-lock impact")?;
        Ok(self.event(q, before, p.after, p.loss))
    }

    /// Heel strike at angles `q` with floating-base velocities `before`, by `model`.
    pub fn heel_strike(
        &self,
        model: HeelStrike,
        q: &Vector3<f64>,
        before: &Vector5<f64>,
    ) -> Result<ImpactEvent, ModelError> {
        let w = self.floating_mass_matrix(q);
        let sole = self.point_jacobian(&self.sole_point(), q);
        let ankle = self.point_jacobian(&Vector3::zeros(), q);
        let (after, loss) = match model {
            HeelStrike::Transfer => {
                let mut j = SMatrix::<f64, 3, 5>::zeros();
                j.fixed_view_mut::<2, 5>(0, 0).copy_from(&sole);
                j[(2, 2 + THIGH)] = -1.0;
                j[(2, 2 + SHANK)] = 1.0;
                let p = plastic_impact(&w, &w, &j, before, "transfer heel strike")?;
                (p.after, p.loss)
            }
            HeelStrike::DoubleSupport | HeelStrike::ThesisEuclidean => {
                let mut j = SMatrix::<f64, 4, 5>::zeros();
                j.fixed_view_mut::<2, 5>(0, 0).copy_from(&ankle);
                j.fixed_view_mut::<2, 5>(2, 0).copy_from(&sole);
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

    fn event(&self, q: &Vector3<f64>, before: Vector5<f64>, after: Vector5<f64>, loss: f64) -> ImpactEvent {
        let ankle = self.point_jacobian(&Vector3::zeros(), q) * after;
        ImpactEvent {
            before,
            after,
            loss,
            released_foot_vertical_velocity: ankle.y,
        }
    }
}
