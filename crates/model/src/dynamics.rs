//! Swing-phase equations of motion (MODEL.md section 2) for any planar chain in absolute angles:
//!
//! `M(q) q'' + C(q) (q')^2 = (1 - k) .* w .* sin q + Q_f(q')`, with
//! `M_ij = cb_ij cos(q_i - q_j)`, `C_ij = cb_ij sin(q_i - q_j)`, per-link anti-gravity factors `k`
//! (muscle activity), viscous joint dampers `Q_f` and, when the swing is actuated, a torsional
//! spring between two links (MODEL.md section 12's hip spring). Also the exact Jacobian of the
//! right-hand side, for the variational equations that give the shooting method its exact
//! Jacobian.

use crate::chain::Chain;
use crate::error::{check_range, ModelError};
use crate::integrate::{OdeState, OdeSystem};
use nalgebra::{SMatrix, SVector};

/// A viscous damper between two links: torque `-coefficient * (v_to - v_from)` on link `to`
/// and its reaction on link `from` (`None`: a frame that does not rotate, e.g. the upright trunk).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Damper {
    /// The link the joint's reaction acts on, or `None` for a non-rotating frame.
    pub from: Option<usize>,
    /// The link whose rate relative to `from` is damped.
    pub to: usize,
    /// Viscous coefficient, N m s/rad (>= 0).
    pub coefficient: f64,
}

/// A torsional spring between two links: torque `-stiffness * (q_to - q_from)` on link `to` and
/// its reaction on link `from` (an internal torque). Its potential is
/// `1/2 stiffness (q_to - q_from)^2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spring {
    /// The link the reaction acts on.
    pub from: usize,
    /// The link the torque acts on.
    pub to: usize,
    /// Stiffness, N m/rad (>= 0; 0 is no spring, bit for bit).
    pub stiffness: f64,
}

impl Spring {
    /// The spring's deflection `q_to - q_from`, rad.
    pub fn deflection<const N: usize>(&self, q: &SVector<f64, N>) -> f64 {
        q[self.to] - q[self.from]
    }

    /// The generalised forces per unit stiffness at angles `q`, N m per (N m/rad): `-deflection`
    /// on `to`, `+deflection` on `from`. The forces are this times the stiffness.
    pub fn unit_forces<const N: usize>(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        let mut f = SVector::zeros();
        let d = self.deflection(q);
        f[self.to] -= d;
        f[self.from] += d;
        f
    }

    /// The spring's potential energy at angles `q`, J.
    pub fn energy<const N: usize>(&self, q: &SVector<f64, N>) -> f64 {
        0.5 * self.stiffness * self.deflection(q).powi(2)
    }
}

/// The swing phase of a chain: its mass and gravity coefficients, anti-gravity factors,
/// dampers and spring. Built once; evaluating it allocates nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct Swing<const N: usize> {
    /// Mass-matrix coefficients `cb`, kg m^2.
    pub cb: SMatrix<f64, N, N>,
    /// Gravity coefficients `w` (N m) of `V = sum w_i cos q_i`, true gravity.
    pub w: SVector<f64, N>,
    /// Anti-gravity factors `k` per link, each in [0, 1): the muscles carry `k_i` of link i's
    /// gravity torque.
    pub k: SVector<f64, N>,
    /// Joint dampers.
    pub dampers: Vec<Damper>,
    /// The torsional spring, if the swing has one (its stiffness may be 0: the design
    /// sensitivities in the stiffness still need its geometry).
    pub spring: Option<Spring>,
    /// Rate bound (rad/s) above which a trajectory is declared blown up.
    pub rate_limit: f64,
}

/// The state integrated along a swing: angles, rates, the friction integral and, when wanted,
/// the sensitivities of angles and rates to the initial rates (variational equations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingState<const N: usize> {
    /// Absolute link angles from the downward vertical, rad (positive forward).
    pub q: SVector<f64, N>,
    /// Angular rates, rad/s.
    pub v: SVector<f64, N>,
    /// Energy dissipated by the dampers since the start, J.
    pub friction: f64,
    /// `d q / d v(0)`, s.
    pub dq: SMatrix<f64, N, N>,
    /// `d v / d v(0)`, dimensionless.
    pub dv: SMatrix<f64, N, N>,
}

impl<const N: usize> SwingState<N> {
    /// The state at angles `q` and rates `v`, with zero friction and identity sensitivities.
    pub fn start(q: SVector<f64, N>, v: SVector<f64, N>) -> Self {
        SwingState {
            q,
            v,
            friction: 0.0,
            dq: SMatrix::zeros(),
            dv: SMatrix::identity(),
        }
    }
}

impl<const N: usize> OdeState for SwingState<N> {
    fn axpy(&mut self, a: f64, x: &Self) {
        self.q += a * x.q;
        self.v += a * x.v;
        self.friction += a * x.friction;
        self.dq += a * x.dq;
        self.dv += a * x.dv;
    }
    fn zero() -> Self {
        SwingState {
            q: SVector::zeros(),
            v: SVector::zeros(),
            friction: 0.0,
            dq: SMatrix::zeros(),
            dv: SMatrix::zeros(),
        }
    }
}

impl<const N: usize> AsRef<SwingState<N>> for SwingState<N> {
    fn as_ref(&self) -> &SwingState<N> {
        self
    }
}

/// The swing state with the sensitivities to the whole initial state `(q(0), v(0))`, for design
/// sensitivities: the [`SwingState`] (whose blocks are `d/dv(0)`), the angle blocks and the
/// friction integral's sensitivities. Integrated by [`TangentFlow`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TangentState<const N: usize> {
    /// Angles, rates, friction and their sensitivities to the initial rates.
    pub swing: SwingState<N>,
    /// `d q / d q(0)`, dimensionless.
    pub dq_q0: SMatrix<f64, N, N>,
    /// `d v / d q(0)`, 1/s.
    pub dv_q0: SMatrix<f64, N, N>,
    /// `d friction / d q(0)`, J/rad.
    pub dfriction_q0: SVector<f64, N>,
    /// `d friction / d v(0)`, J s/rad.
    pub dfriction_v0: SVector<f64, N>,
    /// `d q / d stiffness` of the swing's spring, rad per (N m/rad) (zero without a spring).
    pub dq_k: SVector<f64, N>,
    /// `d v / d stiffness`, rad/s per (N m/rad).
    pub dv_k: SVector<f64, N>,
    /// `d friction / d stiffness`, J per (N m/rad).
    pub dfriction_k: f64,
}

impl<const N: usize> TangentState<N> {
    /// The state at angles `q` and rates `v`, with zero friction and identity sensitivities.
    pub fn start(q: SVector<f64, N>, v: SVector<f64, N>) -> Self {
        TangentState {
            swing: SwingState::start(q, v),
            dq_q0: SMatrix::identity(),
            dv_q0: SMatrix::zeros(),
            dfriction_q0: SVector::zeros(),
            dfriction_v0: SVector::zeros(),
            dq_k: SVector::zeros(),
            dv_k: SVector::zeros(),
            dfriction_k: 0.0,
        }
    }

    /// The sensitivities of angles and rates to the initial state and the spring's stiffness.
    pub fn tangent(&self) -> Tangent<N> {
        Tangent {
            q_q0: self.dq_q0,
            q_v0: self.swing.dq,
            v_q0: self.dv_q0,
            v_v0: self.swing.dv,
            q_k: self.dq_k,
            v_k: self.dv_k,
        }
    }
}

impl<const N: usize> AsRef<SwingState<N>> for TangentState<N> {
    fn as_ref(&self) -> &SwingState<N> {
        &self.swing
    }
}

impl<const N: usize> OdeState for TangentState<N> {
    fn axpy(&mut self, a: f64, x: &Self) {
        self.swing.axpy(a, &x.swing);
        self.dq_q0 += a * x.dq_q0;
        self.dv_q0 += a * x.dv_q0;
        self.dfriction_q0 += a * x.dfriction_q0;
        self.dfriction_v0 += a * x.dfriction_v0;
        self.dq_k += a * x.dq_k;
        self.dv_k += a * x.dv_k;
        self.dfriction_k += a * x.dfriction_k;
    }
    fn zero() -> Self {
        TangentState {
            swing: SwingState::zero(),
            dq_q0: SMatrix::zeros(),
            dv_q0: SMatrix::zeros(),
            dfriction_q0: SVector::zeros(),
            dfriction_v0: SVector::zeros(),
            dq_k: SVector::zeros(),
            dv_k: SVector::zeros(),
            dfriction_k: 0.0,
        }
    }
}

/// The sensitivities of angles and rates at one time to the initial angles and rates and to the
/// spring's stiffness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tangent<const N: usize> {
    /// `d q / d q(0)`, dimensionless.
    pub q_q0: SMatrix<f64, N, N>,
    /// `d q / d v(0)`, s.
    pub q_v0: SMatrix<f64, N, N>,
    /// `d v / d q(0)`, 1/s.
    pub v_q0: SMatrix<f64, N, N>,
    /// `d v / d v(0)`, dimensionless.
    pub v_v0: SMatrix<f64, N, N>,
    /// `d q / d stiffness`, rad per (N m/rad).
    pub q_k: SVector<f64, N>,
    /// `d v / d stiffness`, rad/s per (N m/rad).
    pub v_k: SVector<f64, N>,
}

impl<const N: usize> Tangent<N> {
    /// The change of `(q, v)` (rad, rad/s) caused by a change `(dq0, dv0)` of the initial state
    /// and `dk` (N m/rad) of the spring's stiffness.
    pub fn apply(&self, dq0: &SVector<f64, N>, dv0: &SVector<f64, N>, dk: f64) -> (SVector<f64, N>, SVector<f64, N>) {
        (
            self.q_q0 * dq0 + self.q_v0 * dv0 + self.q_k * dk,
            self.v_q0 * dq0 + self.v_v0 * dv0 + self.v_k * dk,
        )
    }
}

/// `(d q''/d q, d q''/d v)`, 1/s^2 and 1/s.
type AccelerationJacobians<const N: usize> = (SMatrix<f64, N, N>, SMatrix<f64, N, N>);

/// `sin(q_i - q_j)`, `cos(q_i - q_j)` of all pairs from one `sin_cos` per angle (at `q`, rad).
pub(crate) struct Differences<const N: usize> {
    pub(crate) sin: SMatrix<f64, N, N>,
    pub(crate) cos: SMatrix<f64, N, N>,
    /// `(sin q_i, cos q_i)`.
    pub(crate) angle: [(f64, f64); N],
}

impl<const N: usize> Differences<N> {
    pub(crate) fn of(q: &SVector<f64, N>) -> Self {
        let sc: [(f64, f64); N] = std::array::from_fn(|i| crate::scalar::sin_cos(q[i]));
        Differences {
            sin: SMatrix::from_fn(|i, j| sc[i].0 * sc[j].1 - sc[i].1 * sc[j].0),
            cos: SMatrix::from_fn(|i, j| sc[i].1 * sc[j].1 + sc[i].0 * sc[j].0),
            angle: sc,
        }
    }
}

/// The largest joint friction coefficient accepted, N m s/rad (a hundred times a heavily damped
/// human knee's: beyond it the swing cannot move in a step's time).
pub const MAX_FRICTION: f64 = 100.0;
/// The smallest gravity accepted, m/s^2: without gravity nothing swings.
pub const MIN_GRAVITY: f64 = 0.1;
/// The largest gravity accepted, m/s^2.
pub const MAX_GRAVITY: f64 = 100.0;
/// The largest spring stiffness accepted, N m/rad: a hundred times the stiffness that swings a
/// human leg in a tenth of a second (about 4e3 N m/rad).
pub const MAX_STIFFNESS: f64 = 1e5;

impl<const N: usize> Swing<N> {
    /// The swing of `chain` under gravity `gravity` (m/s^2), anti-gravity factors `k` (each in
    /// [0, 1)) and `dampers` (coefficients in [0, `MAX_FRICTION`]), with the bounds of
    /// [`crate::walker::SwingParameters::validate`] (which names each parameter; this guards a
    /// chain built without a walker), and no spring ([`Swing::with_spring`] adds one).
    pub fn new(chain: &Chain<N>, gravity: f64, k: SVector<f64, N>, dampers: Vec<Damper>) -> Result<Self, ModelError> {
        check_range("gravity_m_s2", gravity, MIN_GRAVITY, MAX_GRAVITY)?;
        for &ki in k.iter() {
            if !(ki.is_finite() && (0.0..1.0).contains(&ki)) {
                return Err(ModelError::InvalidInput {
                    field: "anti_gravity",
                    value: ki,
                    reason: "each anti-gravity factor must lie in [0, 1)".into(),
                });
            }
        }
        for d in &dampers {
            check_range("friction", d.coefficient, 0.0, MAX_FRICTION)?;
        }
        Ok(Swing {
            cb: chain.mass_coefficients(),
            w: chain.gravity_coefficients(gravity),
            k,
            dampers,
            spring: None,
            rate_limit: 1e3,
        })
    }

    /// The swing with `spring` (its stiffness in [0, [`MAX_STIFFNESS`]] N m/rad, its links in
    /// the chain).
    pub fn with_spring(mut self, spring: Spring) -> Result<Self, ModelError> {
        check_range("hip_spring_N_m_per_rad", spring.stiffness, 0.0, MAX_STIFFNESS)?;
        if spring.from >= N || spring.to >= N || spring.from == spring.to {
            return Err(ModelError::InvalidInput {
                field: "spring",
                value: spring.to as f64,
                reason: format!("a spring joins two different links of the {N}-link chain"),
            });
        }
        self.spring = Some(spring);
        Ok(self)
    }

    /// The spring's generalised forces at angles `q`, N m (zero without a spring).
    pub fn spring_forces(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        match self.spring {
            Some(s) => s.unit_forces(q) * s.stiffness,
            None => SVector::zeros(),
        }
    }

    /// The spring's potential energy at angles `q`, J (0 without a spring).
    pub fn spring_energy(&self, q: &SVector<f64, N>) -> f64 {
        self.spring.map_or(0.0, |s| s.energy(q))
    }

    /// `M(q)`, kg m^2.
    pub fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.cb.component_mul(&Differences::of(q).cos)
    }

    /// Gradient of [`Swing::dissipated_power`] with respect to the rates, W s/rad.
    pub fn dissipated_power_gradient(&self, v: &SVector<f64, N>) -> SVector<f64, N> {
        let mut g = SVector::zeros();
        for d in &self.dampers {
            let slip = 2.0 * d.coefficient * (v[d.to] - d.from.map_or(0.0, |a| v[a]));
            g[d.to] += slip;
            if let Some(a) = d.from {
                g[a] -= slip;
            }
        }
        g
    }

    /// Generalised friction forces `Q_f(v)`, N m.
    pub fn friction_forces(&self, v: &SVector<f64, N>) -> SVector<f64, N> {
        let mut f = SVector::zeros();
        for d in &self.dampers {
            let torque = d.coefficient * (v[d.to] - d.from.map_or(0.0, |a| v[a]));
            f[d.to] -= torque;
            if let Some(a) = d.from {
                f[a] += torque;
            }
        }
        f
    }

    /// Power dissipated by the dampers, `sum c (v_to - v_from)^2 >= 0`, W.
    pub fn dissipated_power(&self, v: &SVector<f64, N>) -> f64 {
        self.dampers
            .iter()
            .map(|d| d.coefficient * (v[d.to] - d.from.map_or(0.0, |a| v[a])).powi(2))
            .sum()
    }

    /// Power of each link's anti-gravity (muscle) force, W: the muscles carry `k_i` of the
    /// gravity torque `w_i sin q_i`, so they apply `-k_i w_i sin q_i` and deliver
    /// `P_i = -k_i w_i sin q_i q_i'` (positive when they lift the link). Their sum is the rate of
    /// the net muscle work of the ledger, `d/dt (E - E_k)`.
    pub fn anti_gravity_powers(&self, q: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|i, _| -self.k[i] * self.w[i] * q[i].sin() * v[i])
    }

    /// Kinetic energy `1/2 v^T M v`, J.
    pub fn kinetic_energy(&self, q: &SVector<f64, N>, v: &SVector<f64, N>) -> f64 {
        0.5 * v.dot(&(self.mass_matrix(q) * v))
    }

    /// Energy under the effective gravity, `E_k = T + sum (1 - k_i) w_i cos q_i` (J); it falls by
    /// exactly the friction loss over a swing.
    pub fn effective_energy(&self, q: &SVector<f64, N>, v: &SVector<f64, N>) -> f64 {
        self.kinetic_energy(q, v) + (0..N).map(|i| (1.0 - self.k[i]) * self.w[i] * q[i].cos()).sum::<f64>()
    }

    /// Mechanical energy under true gravity, `E = T + sum w_i cos q_i` (J), potential zero at
    /// the pivot's height.
    pub fn mechanical_energy(&self, q: &SVector<f64, N>, v: &SVector<f64, N>) -> f64 {
        self.kinetic_energy(q, v) + (0..N).map(|i| self.w[i] * q[i].cos()).sum::<f64>()
    }

    /// Angular accelerations `q''` (rad/s^2), or `None` if the mass matrix is singular.
    pub fn accelerations(&self, q: &SVector<f64, N>, v: &SVector<f64, N>) -> Option<SVector<f64, N>> {
        let d = Differences::of(q);
        let chol = self.cb.component_mul(&d.cos).cholesky()?;
        Some(chol.solve(&self.forces(q, &d, v)))
    }

    /// Right-hand side of `M q'' = forces`: gravity, friction, the spring and the centripetal
    /// terms, N m. A spring of stiffness 0 adds nothing, so that the passive swing is the same
    /// bit for bit.
    fn forces(&self, q: &SVector<f64, N>, d: &Differences<N>, v: &SVector<f64, N>) -> SVector<f64, N> {
        let centripetal = self.cb.component_mul(&d.sin) * v.component_mul(v);
        let mut f = self.friction_forces(v);
        if let Some(s) = self.spring.filter(|s| s.stiffness != 0.0) {
            f += s.unit_forces(q) * s.stiffness;
        }
        SVector::from_fn(|i, _| (1.0 - self.k[i]) * self.w[i] * d.angle[i].0 + f[i] - centripetal[i])
    }

    /// Exact Jacobians `(d q''/d q, d q''/d v)` at `(q, v)` with accelerations `a`, given
    /// `M(q)^-1`.
    fn acceleration_jacobians(
        &self,
        inverse: &SMatrix<f64, N, N>,
        d: &Differences<N>,
        v: &SVector<f64, N>,
        a: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SMatrix<f64, N, N>) {
        // d/dq of (forces - M a) with a held fixed, then premultiplied by M^-1.
        let mut gq = SMatrix::<f64, N, N>::zeros();
        let mut gv = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            gq[(i, i)] = (1.0 - self.k[i]) * self.w[i] * d.angle[i].1;
            for j in 0..N {
                if j == i {
                    continue;
                }
                let (s, c) = (d.sin[(i, j)], d.cos[(i, j)]);
                let cb = self.cb[(i, j)];
                // centripetal term -cb s v_j^2 and inertial term -cb c a_j
                let d_dqi = -cb * c * v[j] * v[j] + cb * s * a[j];
                gq[(i, i)] += d_dqi;
                gq[(i, j)] -= d_dqi;
                gv[(i, j)] = -2.0 * cb * s * v[j];
            }
        }
        for d in &self.dampers {
            gv[(d.to, d.to)] -= d.coefficient;
            if let Some(f) = d.from {
                gv[(d.to, f)] += d.coefficient;
                gv[(f, d.to)] += d.coefficient;
                gv[(f, f)] -= d.coefficient;
            }
        }
        if let Some(s) = self.spring.filter(|s| s.stiffness != 0.0) {
            let k = s.stiffness;
            gq[(s.to, s.to)] -= k;
            gq[(s.to, s.from)] += k;
            gq[(s.from, s.to)] += k;
            gq[(s.from, s.from)] -= k;
        }
        (inverse * gq, inverse * gv)
    }

    /// Time derivative of the swing state; with `variational` the sensitivity blocks too.
    /// A singular mass matrix yields a non-finite derivative, which the integrator reports.
    pub fn derivative(&self, x: &SwingState<N>, variational: bool) -> SwingState<N> {
        self.derivative_and_jacobians(x, variational).0
    }

    /// The derivative and, with `variational`, the acceleration Jacobians `(d q''/d q, d q''/d v)`
    /// and `d q''/d stiffness` at fixed state (zero without a spring).
    fn derivative_and_jacobians(
        &self,
        x: &SwingState<N>,
        variational: bool,
    ) -> (SwingState<N>, Option<(AccelerationJacobians<N>, SVector<f64, N>)>) {
        let d = Differences::of(&x.q);
        // The explicit inverse (closed form for small N) is cheaper than a factorisation here,
        // where it multiplies the forces and both Jacobian blocks.
        let Some(inverse) = self.cb.component_mul(&d.cos).try_inverse() else {
            let mut bad = SwingState::zero();
            bad.friction = f64::NAN;
            return (bad, None);
        };
        let a = inverse * self.forces(&x.q, &d, &x.v);
        let mut dx = SwingState {
            q: x.v,
            v: a,
            friction: self.dissipated_power(&x.v),
            dq: SMatrix::zeros(),
            dv: SMatrix::zeros(),
        };
        if !variational {
            return (dx, None);
        }
        let (aq, av) = self.acceleration_jacobians(&inverse, &d, &x.v, &a);
        dx.dq = x.dv;
        dx.dv = aq * x.dq + av * x.dv;
        let ak = match self.spring {
            Some(s) => inverse * s.unit_forces(&x.q),
            None => SVector::zeros(),
        };
        (dx, Some(((aq, av), ak)))
    }

    /// Time derivative of the state with the whole initial state's sensitivities.
    pub fn tangent_derivative(&self, x: &TangentState<N>) -> TangentState<N> {
        let (swing, jacobians) = self.derivative_and_jacobians(&x.swing, true);
        let mut dx = TangentState::zero();
        dx.swing = swing;
        if let Some(((aq, av), ak)) = jacobians {
            dx.dq_q0 = x.dv_q0;
            dx.dv_q0 = aq * x.dq_q0 + av * x.dv_q0;
            let g = self.dissipated_power_gradient(&x.swing.v);
            dx.dfriction_q0 = x.dv_q0.tr_mul(&g);
            dx.dfriction_v0 = x.swing.dv.tr_mul(&g);
            dx.dq_k = x.dv_k;
            dx.dv_k = aq * x.dq_k + av * x.dv_k + ak;
            dx.dfriction_k = g.dot(&x.dv_k);
        }
        dx
    }
}

/// The swing flow as an ODE system: the state and, if `variational`, its sensitivities.
#[derive(Clone, Copy, Debug)]
pub struct Flow<'a, const N: usize> {
    /// The dynamics.
    pub swing: &'a Swing<N>,
    /// Integrate the variational equations alongside the state.
    pub variational: bool,
}

impl<const N: usize> OdeSystem for Flow<'_, N> {
    type State = SwingState<N>;

    fn derivative(&self, _t: f64, x: &SwingState<N>) -> SwingState<N> {
        self.swing.derivative(x, self.variational)
    }

    fn error_norm(&self, err: &SwingState<N>, y0: &SwingState<N>, y1: &SwingState<N>, tol: f64) -> f64 {
        // RMS over angles and rates, mixed absolute/relative scale: the tolerance is on the angles.
        let mut sum = 0.0;
        for i in 0..N {
            let sq = tol * (1.0 + y0.q[i].abs().max(y1.q[i].abs()));
            let sv = tol * (1.0 + y0.v[i].abs().max(y1.v[i].abs()));
            sum += (err.q[i] / sq).powi(2) + (err.v[i] / sv).powi(2);
        }
        (sum / (2 * N) as f64).sqrt()
    }

    fn check(&self, x: &SwingState<N>) -> Result<(), String> {
        let finite = x.q.iter().chain(x.v.iter()).all(|z| z.is_finite()) && x.friction.is_finite();
        if !finite {
            return Err("the state became non-finite".into());
        }
        let peak = x.v.amax();
        if peak > self.swing.rate_limit {
            return Err(format!(
                "an angular rate reached {peak:.3e} rad/s, above the bound {:.0} rad/s",
                self.swing.rate_limit
            ));
        }
        Ok(())
    }
}

/// The swing flow with the sensitivities to the whole initial state ([`TangentState`]). Its
/// step-size control and checks read only the [`SwingState`] part (without its sensitivities,
/// as [`Flow`]'s), so it takes the same steps as [`Flow`] and gives the same swing bit for bit.
#[derive(Clone, Copy, Debug)]
pub struct TangentFlow<'a, const N: usize> {
    /// The dynamics.
    pub swing: &'a Swing<N>,
}

impl<const N: usize> OdeSystem for TangentFlow<'_, N> {
    type State = TangentState<N>;

    fn derivative(&self, _t: f64, x: &TangentState<N>) -> TangentState<N> {
        self.swing.tangent_derivative(x)
    }

    fn error_norm(&self, err: &TangentState<N>, y0: &TangentState<N>, y1: &TangentState<N>, tol: f64) -> f64 {
        let flow = Flow {
            swing: self.swing,
            variational: true,
        };
        flow.error_norm(&err.swing, &y0.swing, &y1.swing, tol)
    }

    fn check(&self, x: &TangentState<N>) -> Result<(), String> {
        let flow = Flow {
            swing: self.swing,
            variational: true,
        };
        flow.check(&x.swing)
    }
}
