//! Integrators: the thesis's fixed-step fourth-order Runge-Kutta, and two adaptive embedded
//! Runge-Kutta methods with error control: Dormand-Prince 8(5,3) (DOP853, the default: at the
//! tight tolerances shooting needs it takes a fraction of the steps) and Dormand-Prince 5(4).
//! All have dense output (quintic Hermite interpolation of the angles from angles, rates and
//! accelerations at every step) and right-hand-side counters.

mod dop853;
mod dopri5;
mod ode;

pub use ode::{OdeState, OdeSystem};

use crate::error::ModelError;
use dop853::dop853_step;
use dopri5::dopri_step;
use ode::stage;
use serde::{Deserialize, Serialize};

/// The integration method, as a run file's `integrator` states it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Method {
    /// Classical fourth-order Runge-Kutta with steps of at most `step_s` seconds, shortened
    /// evenly so that the swing ends on a step (the thesis's method).
    Rk4 {
        /// Largest step, s.
        step_s: f64,
    },
    /// Dormand-Prince 8(5,3) with the local error per step held below `tolerance` (rad on the
    /// angles, rad/s on the rates, mixed absolute/relative).
    Adaptive {
        /// Local error tolerance, rad.
        tolerance: f64,
    },
    /// Dormand-Prince 5(4), the same error control at fifth order.
    Dopri5 {
        /// Local error tolerance, rad.
        tolerance: f64,
    },
}

impl Method {
    /// The local error tolerance of an adaptive method (`None` for RK4).
    pub fn tolerance(&self) -> Option<f64> {
        match *self {
            Method::Rk4 { .. } => None,
            Method::Adaptive { tolerance } | Method::Dopri5 { tolerance } => Some(tolerance),
        }
    }

    /// The same method with tolerance `tolerance` (RK4 is returned unchanged).
    pub fn with_tolerance(self, tolerance: f64) -> Self {
        match self {
            Method::Rk4 { .. } => self,
            Method::Adaptive { .. } => Method::Adaptive { tolerance },
            Method::Dopri5 { .. } => Method::Dopri5 { tolerance },
        }
    }
}

/// Integrator settings. Defaults: adaptive with tolerance 1e-11 rad (tight enough for shooting
/// residuals of 1e-10 rad), at most 100 000 steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorSettings {
    /// The method.
    pub method: Method,
    /// Step budget before the integration is abandoned.
    pub max_steps: usize,
}

impl Default for IntegratorSettings {
    fn default() -> Self {
        IntegratorSettings {
            method: Method::Adaptive { tolerance: 1e-11 },
            max_steps: 100_000,
        }
    }
}

impl IntegratorSettings {
    /// Checks the settings, naming the run-file field at fault.
    pub fn validate(&self) -> Result<(), ModelError> {
        let (field, value, ok) = match self.method {
            Method::Rk4 { step_s } => ("integrator.step_s", step_s, step_s > 1e-7 && step_s <= 1.0),
            Method::Adaptive { tolerance } | Method::Dopri5 { tolerance } => {
                ("integrator.tolerance", tolerance, (1e-14..=1e-2).contains(&tolerance))
            }
        };
        if !(value.is_finite() && ok) {
            let reason = match self.method {
                Method::Rk4 { .. } => "the RK4 step must lie in (1e-7, 1] s",
                Method::Adaptive { .. } | Method::Dopri5 { .. } => "the tolerance must lie in [1e-14, 1e-2] rad",
            };
            return Err(ModelError::InvalidInput {
                field,
                value,
                reason: reason.into(),
            });
        }
        Ok(())
    }
}

/// One accepted step's end point: time (s), state and its derivative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Knot<S> {
    /// s.
    pub t: f64,
    /// The state.
    pub x: S,
    /// Its time derivative.
    pub dx: S,
}

/// The result of one integration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Integration<S> {
    /// State at the end time.
    pub x: S,
    /// Right-hand-side evaluations used.
    pub rhs_evaluations: usize,
    /// Accepted steps.
    pub steps: usize,
}

/// Integrates `system` from `(t0, x0)` to `t1 > t0`. If `knots` is given, the start and every
/// accepted step's end point are pushed to it for dense output.
pub fn integrate<S: OdeSystem>(
    system: &S,
    settings: &IntegratorSettings,
    t0: f64,
    x0: S::State,
    t1: f64,
    mut knots: Option<&mut Vec<Knot<S::State>>>,
) -> Result<Integration<S::State>, ModelError> {
    let (f0, mut out) = begin(system, t0, x0, knots.as_deref_mut())?;
    match settings.method {
        Method::Rk4 { step_s } => rk4(system, settings, (t0, t1), step_s, f0, &mut out, knots)?,
        Method::Adaptive { tolerance } | Method::Dopri5 { tolerance } => {
            let high_order = matches!(settings.method, Method::Adaptive { .. });
            adaptive(system, settings, (t0, t1), (tolerance, high_order), f0, &mut out, knots)?
        }
    }
    Ok(out)
}

/// Integrates `system` from `x0` at `mesh[0]` through the increasing times `mesh`, one step of
/// `method` from each time to the next and no error control; `knots` as for [`integrate`].
///
/// Replaying an adaptive integration's accepted steps (its knots' times, or the same times
/// rescaled) gives the same solution, but as a smooth function of the system's parameters: the
/// step-size control no longer switches with them. Difference quotients of such replays are the
/// derivatives of the discrete solution itself ("internal numerical differentiation", Bock
/// 1981), free of the tolerance-level noise that differences of independent adaptive runs carry.
pub fn integrate_on_mesh<S: OdeSystem>(
    system: &S,
    method: &Method,
    mesh: &[f64],
    x0: S::State,
    knots: Option<&mut Vec<Knot<S::State>>>,
) -> Result<Integration<S::State>, ModelError> {
    on_mesh(system, method, mesh, x0, knots, false).map(|(run, _)| run)
}

/// [`integrate_on_mesh`] with the error control of the adaptive methods: `None` as soon as one
/// step's local error estimate exceeds `method`'s tolerance (the mesh, made for a neighbouring
/// solution, does not fit this one; RK4 has no estimate and is never refused).
pub fn integrate_on_mesh_checked<S: OdeSystem>(
    system: &S,
    method: &Method,
    mesh: &[f64],
    x0: S::State,
    knots: Option<&mut Vec<Knot<S::State>>>,
) -> Result<Option<Integration<S::State>>, ModelError> {
    on_mesh(system, method, mesh, x0, knots, true).map(|(run, fits)| fits.then_some(run))
}

/// The steps of [`integrate_on_mesh`], and whether every step met the error tolerance; with
/// `control`, the integration stops at the first that does not.
fn on_mesh<S: OdeSystem>(
    system: &S,
    method: &Method,
    mesh: &[f64],
    x0: S::State,
    mut knots: Option<&mut Vec<Knot<S::State>>>,
    control: bool,
) -> Result<(Integration<S::State>, bool), ModelError> {
    let t0 = *mesh.first().ok_or_else(|| ModelError::InvalidInput {
        field: "mesh",
        value: 0.0,
        reason: "a replay needs at least its start time".into(),
    })?;
    let (mut f0, mut out) = begin(system, t0, x0, knots.as_deref_mut())?;
    for pair in mesh.windows(2) {
        let (t, t1) = (pair[0], pair[1]);
        let h = t1 - t;
        if h.is_nan() || h <= 0.0 {
            return Err(ModelError::InvalidInput {
                field: "mesh",
                value: t1,
                reason: format!("the replay's times must increase (after {t})"),
            });
        }
        let (x1, f1, e, rhs) = match *method {
            Method::Rk4 { .. } => {
                let x1 = rk4_step(system, t, &out.x, &f0, h);
                (x1, system.derivative(t1, &x1), 0.0, 4)
            }
            Method::Adaptive { tolerance } => embedded_step(system, t, &out.x, &f0, h, tolerance, true),
            Method::Dopri5 { tolerance } => embedded_step(system, t, &out.x, &f0, h, tolerance, false),
        };
        // A NaN estimate does not fit either.
        if control && (e.is_nan() || e > 1.0) {
            return Ok((out, false));
        }
        system
            .check(&x1)
            .map_err(|reason| ModelError::BlowUp { time_s: t1, reason })?;
        out.x = x1;
        f0 = f1;
        out.rhs_evaluations += rhs;
        out.steps += 1;
        if let Some(k) = knots.as_deref_mut() {
            k.push(Knot { t: t1, x: x1, dx: f1 });
        }
    }
    Ok((out, true))
}

/// One step of size `h` from `(t, x)` (`f0` the derivative there) by DOP853 if `high_order`,
/// else Dormand-Prince 5(4): the new state, its derivative, the error estimate in units of
/// `tolerance` (<= 1 accepts) and the right-hand-side evaluations it took.
fn embedded_step<S: OdeSystem>(
    system: &S,
    t: f64,
    x: &S::State,
    f0: &S::State,
    h: f64,
    tolerance: f64,
    high_order: bool,
) -> (S::State, S::State, f64, usize) {
    if high_order {
        let (x1, f1, err5, err3) = dop853_step(system, t, x, f0, h);
        // Hairer's combined estimate: |err5|^2 / sqrt(|err5|^2 + 0.01 |err3|^2).
        let e5 = system.error_norm(&err5, x, &x1, tolerance);
        let e3 = system.error_norm(&err3, x, &x1, tolerance);
        let d = (e5 * e5 + 0.01 * e3 * e3).sqrt();
        (x1, f1, if d > 0.0 { e5 * e5 / d } else { 0.0 }, 12)
    } else {
        let (x1, f1, err) = dopri_step(system, t, x, f0, h);
        let e = system.error_norm(&err, x, &x1, tolerance);
        (x1, f1, e, 6)
    }
}

/// The start of an integration from `(t0, x0)`: the state checked, its derivative (which must be
/// finite), the first knot recorded; returns the derivative and the integration so far.
fn begin<S: OdeSystem>(
    system: &S,
    t0: f64,
    x0: S::State,
    knots: Option<&mut Vec<Knot<S::State>>>,
) -> Result<(S::State, Integration<S::State>), ModelError> {
    system.check(&x0).map_err(|reason| ModelError::BlowUp {
        time_s: t0,
        reason: format!("at the start: {reason}"),
    })?;
    let f0 = system.derivative(t0, &x0);
    if !system.error_norm(&f0, &x0, &x0, 1.0).is_finite() {
        return Err(ModelError::BlowUp {
            time_s: t0,
            reason: "the initial derivative is non-finite (singular mass matrix?)".into(),
        });
    }
    if let Some(k) = knots {
        k.push(Knot { t: t0, x: x0, dx: f0 });
    }
    let out = Integration {
        x: x0,
        rhs_evaluations: 1,
        steps: 0,
    };
    Ok((f0, out))
}

/// One classical RK4 step of size `h` from `(t, x)`, `f0` the derivative there.
fn rk4_step<S: OdeSystem>(system: &S, t: f64, x: &S::State, f0: &S::State, h: f64) -> S::State {
    let k2 = system.derivative(t + 0.5 * h, &stage(x, &[(0.5 * h, f0)]));
    let k3 = system.derivative(t + 0.5 * h, &stage(x, &[(0.5 * h, &k2)]));
    let k4 = system.derivative(t + h, &stage(x, &[(h, &k3)]));
    stage(x, &[(h / 6.0, f0), (h / 3.0, &k2), (h / 3.0, &k3), (h / 6.0, &k4)])
}

/// The fixed-step RK4 integration of `out.x` over `span` with a step near `step_s` (s),
/// `f0` the derivative at the start.
fn rk4<S: OdeSystem>(
    system: &S,
    settings: &IntegratorSettings,
    (t0, t1): (f64, f64),
    step_s: f64,
    mut f0: S::State,
    out: &mut Integration<S::State>,
    mut knots: Option<&mut Vec<Knot<S::State>>>,
) -> Result<(), ModelError> {
    let span = t1 - t0;
    let n = (span / step_s).ceil().max(1.0) as usize;
    if n > settings.max_steps {
        return Err(ModelError::IntegratorFailed {
            time_s: t0,
            reason: format!("{n} RK4 steps exceed the budget of {}", settings.max_steps),
        });
    }
    let h = span / n as f64;
    for i in 0..n {
        let t = t0 + i as f64 * h;
        out.x = rk4_step(system, t, &out.x, &f0, h);
        let tn = if i + 1 == n { t1 } else { t0 + (i + 1) as f64 * h };
        system
            .check(&out.x)
            .map_err(|reason| ModelError::BlowUp { time_s: tn, reason })?;
        f0 = system.derivative(tn, &out.x);
        out.rhs_evaluations += 4;
        out.steps += 1;
        if let Some(k) = knots.as_deref_mut() {
            k.push(Knot {
                t: tn,
                x: out.x,
                dx: f0,
            });
        }
    }
    Ok(())
}

/// The adaptive integration of `out.x` over `span` to `tolerance`, by DOP853 if `high_order`
/// else Dormand-Prince 5(4); `f0` the derivative at the start.
fn adaptive<S: OdeSystem>(
    system: &S,
    settings: &IntegratorSettings,
    (t0, t1): (f64, f64),
    (tolerance, high_order): (f64, bool),
    mut f0: S::State,
    out: &mut Integration<S::State>,
    mut knots: Option<&mut Vec<Knot<S::State>>>,
) -> Result<(), ModelError> {
    let span = t1 - t0;
    let exponent = if high_order { 1.0 / 8.0 } else { 1.0 / 5.0 };
    let mut t = t0;
    let mut h = (0.01 * span).min(span);
    let mut attempts = 0usize;
    while t < t1 {
        attempts += 1;
        if attempts > settings.max_steps {
            return Err(ModelError::IntegratorFailed {
                time_s: t,
                reason: format!("step budget of {} exhausted", settings.max_steps),
            });
        }
        let last = t + h >= t1 - 1e-14 * span;
        if last {
            h = t1 - t;
        }
        let (x1, f1, e, rhs) = embedded_step(system, t, &out.x, &f0, h, tolerance, high_order);
        out.rhs_evaluations += rhs;
        if !e.is_finite() {
            // A non-finite stage: shrink hard; if it persists the step underflows below.
            h *= 0.1;
        } else if e <= 1.0 {
            t = if last { t1 } else { t + h };
            system
                .check(&x1)
                .map_err(|reason| ModelError::BlowUp { time_s: t, reason })?;
            out.x = x1;
            f0 = f1;
            out.steps += 1;
            if let Some(k) = knots.as_deref_mut() {
                k.push(Knot { t, x: x1, dx: f1 });
            }
            h *= (0.9 * e.powf(-exponent)).clamp(0.2, 5.0);
        } else {
            h *= (0.9 * e.powf(-exponent)).clamp(0.1, 0.9);
        }
        if h < 1e-13 * span.max(1.0) && t < t1 {
            return Err(ModelError::BlowUp {
                time_s: t,
                reason: format!("step size underflow ({h:.2e} s): the trajectory is singular"),
            });
        }
    }
    Ok(())
}

/// Quintic Hermite interpolation on `[t0, t1]` of a coordinate with values `p`, first
/// derivatives `d` and second derivatives `a` at both ends; returns value and first derivative.
pub fn hermite5(t0: f64, t1: f64, p: [f64; 2], d: [f64; 2], a: [f64; 2], t: f64) -> (f64, f64) {
    Hermite5::at(t0, t1, t).apply(p, d, a)
}

/// The basis of [`hermite5`] at one time: computed once, applied to every coordinate of a
/// state (the basis is most of the work, and it is the same for all of them).
#[derive(Clone, Copy, Debug)]
pub struct Hermite5 {
    h: f64,
    value: [f64; 6],
    rate: [f64; 6],
}

impl Hermite5 {
    /// The basis at `t` on `[t0, t1]` (s).
    pub fn at(t0: f64, t1: f64, t: f64) -> Self {
        let h = t1 - t0;
        let s = (t - t0) / h;
        let (s2, s3) = (s * s, s * s * s);
        let (s4, s5) = (s3 * s, s3 * s2);
        let dh00 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4;
        Hermite5 {
            h,
            value: [
                1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5,
                s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5,
                0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5),
                10.0 * s3 - 15.0 * s4 + 6.0 * s5,
                -4.0 * s3 + 7.0 * s4 - 3.0 * s5,
                0.5 * (s3 - 2.0 * s4 + s5),
            ],
            rate: [
                dh00,
                1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4,
                0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4),
                -dh00,
                -12.0 * s2 + 28.0 * s3 - 15.0 * s4,
                0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4),
            ],
        }
    }

    /// Value and first derivative of the coordinate with end values `p`, first derivatives `d`
    /// and second derivatives `a`.
    pub fn apply(&self, p: [f64; 2], d: [f64; 2], a: [f64; 2]) -> (f64, f64) {
        let (h, [h00, h10, h20, h01, h11, h21], [dh00, dh10, dh20, dh01, dh11, dh21]) = (self.h, self.value, self.rate);
        let value = h00 * p[0] + h * h10 * d[0] + h * h * h20 * a[0] + h01 * p[1] + h * h11 * d[1] + h * h * h21 * a[1];
        let rate = dh00 * p[0] / h + dh10 * d[0] + h * dh20 * a[0] + dh01 * p[1] / h + dh11 * d[1] + h * dh21 * a[1];
        (value, rate)
    }
}

/// The weights of [`hermite5`] at `t` on `[t0, t1]`: value and first derivative are
/// `sum w_k c_k` and `sum dw_k c_k` over `c = (p0, d0, a0, p1, d1, a1)`. For interpolating many
/// coordinates (a matrix of sensitivities) at one time.
pub fn hermite5_weights(t0: f64, t1: f64, t: f64) -> ([f64; 6], [f64; 6]) {
    let h = t1 - t0;
    let s = (t - t0) / h;
    let (s2, s3) = (s * s, s * s * s);
    let (s4, s5) = (s3 * s, s3 * s2);
    let dh00 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4;
    (
        [
            1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5,
            h * (s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5),
            h * h * 0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5),
            10.0 * s3 - 15.0 * s4 + 6.0 * s5,
            h * (-4.0 * s3 + 7.0 * s4 - 3.0 * s5),
            h * h * 0.5 * (s3 - 2.0 * s4 + s5),
        ],
        [
            dh00 / h,
            1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4,
            h * 0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4),
            -dh00 / h,
            -12.0 * s2 + 28.0 * s3 - 15.0 * s4,
            h * 0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4),
        ],
    )
}

#[cfg(test)]
mod tests;
