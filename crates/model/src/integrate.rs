//! Integrators: the thesis's fixed-step fourth-order Runge-Kutta, and two adaptive embedded
//! Runge-Kutta methods with error control: Dormand-Prince 8(5,3) (DOP853, the default: at the
//! tight tolerances shooting needs it takes a fraction of the steps) and Dormand-Prince 5(4).
//! All have dense output (quintic Hermite interpolation of the angles from angles, rates and
//! accelerations at every step) and right-hand-side counters.

use crate::error::ModelError;
use serde::{Deserialize, Serialize};

/// A state that Runge-Kutta stages can be formed from.
pub trait OdeState: Copy {
    /// `self += a * x`.
    fn axpy(&mut self, a: f64, x: &Self);
    /// The zero state.
    fn zero() -> Self;
}

/// An autonomous or time-dependent ODE `x' = f(t, x)`.
pub trait OdeSystem {
    /// The integrated state.
    type State: OdeState;
    /// `f(t, x)`.
    fn derivative(&self, t: f64, x: &Self::State) -> Self::State;
    /// Scaled error norm of the local error estimate `err` between `y0` and `y1` for tolerance
    /// `tol`; a step is accepted when it is <= 1.
    fn error_norm(&self, err: &Self::State, y0: &Self::State, y1: &Self::State, tol: f64) -> f64;
    /// Physical sanity of a state; `Err(reason)` stops the integration as a blow-up.
    fn check(&self, x: &Self::State) -> Result<(), String>;
}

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
    system.check(&x0).map_err(|reason| ModelError::BlowUp {
        time_s: t0,
        reason: format!("at the start: {reason}"),
    })?;
    let mut f0 = system.derivative(t0, &x0);
    if !system.error_norm(&f0, &x0, &x0, 1.0).is_finite() {
        return Err(ModelError::BlowUp {
            time_s: t0,
            reason: "the initial derivative is non-finite (singular mass matrix?)".into(),
        });
    }
    if let Some(k) = knots.as_deref_mut() {
        k.push(Knot { t: t0, x: x0, dx: f0 });
    }
    let mut out = Integration {
        x: x0,
        rhs_evaluations: 1,
        steps: 0,
    };
    let span = t1 - t0;
    match settings.method {
        Method::Rk4 { step_s } => {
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
                let x = out.x;
                let k1 = f0;
                let k2 = system.derivative(t + 0.5 * h, &stage(&x, &[(0.5 * h, &k1)]));
                let k3 = system.derivative(t + 0.5 * h, &stage(&x, &[(0.5 * h, &k2)]));
                let k4 = system.derivative(t + h, &stage(&x, &[(h, &k3)]));
                out.x = stage(&x, &[(h / 6.0, &k1), (h / 3.0, &k2), (h / 3.0, &k3), (h / 6.0, &k4)]);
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
        }
        Method::Adaptive { tolerance } | Method::Dopri5 { tolerance } => {
            let high_order = matches!(settings.method, Method::Adaptive { .. });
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
                let (x1, f1, e) = if high_order {
                    let (x1, f1, err5, err3) = dop853_step(system, t, &out.x, &f0, h);
                    out.rhs_evaluations += 12;
                    // Hairer's combined estimate: |err5|^2 / sqrt(|err5|^2 + 0.01 |err3|^2).
                    let e5 = system.error_norm(&err5, &out.x, &x1, tolerance);
                    let e3 = system.error_norm(&err3, &out.x, &x1, tolerance);
                    let d = (e5 * e5 + 0.01 * e3 * e3).sqrt();
                    (x1, f1, if d > 0.0 { e5 * e5 / d } else { 0.0 })
                } else {
                    let (x1, f1, err) = dopri_step(system, t, &out.x, &f0, h);
                    out.rhs_evaluations += 6;
                    let e = system.error_norm(&err, &out.x, &x1, tolerance);
                    (x1, f1, e)
                };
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
        }
    }
    Ok(out)
}

fn stage<S: OdeState>(x: &S, terms: &[(f64, &S)]) -> S {
    let mut y = *x;
    for (a, k) in terms {
        y.axpy(*a, k);
    }
    y
}

// Dormand & Prince (1980) 5(4) tableau.
const C: [f64; 6] = [1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A2: [f64; 1] = [1.0 / 5.0];
const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
const A5: [f64; 4] = [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0];
const A6: [f64; 5] = [
    9017.0 / 3168.0,
    -355.0 / 33.0,
    46732.0 / 5247.0,
    49.0 / 176.0,
    -5103.0 / 18656.0,
];
const B: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];
/// 5th- minus 4th-order weights (the 7th weight, on the FSAL stage, is -1/40).
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

fn dopri_step<S: OdeSystem>(sys: &S, t: f64, x: &S::State, k1: &S::State, h: f64) -> (S::State, S::State, S::State) {
    let k2 = sys.derivative(t + C[0] * h, &stage(x, &[(h * A2[0], k1)]));
    let k3 = sys.derivative(t + C[1] * h, &stage(x, &[(h * A3[0], k1), (h * A3[1], &k2)]));
    let k4 = sys.derivative(
        t + C[2] * h,
        &stage(x, &[(h * A4[0], k1), (h * A4[1], &k2), (h * A4[2], &k3)]),
    );
    let k5 = sys.derivative(
        t + C[3] * h,
        &stage(
            x,
            &[(h * A5[0], k1), (h * A5[1], &k2), (h * A5[2], &k3), (h * A5[3], &k4)],
        ),
    );
    let k6 = sys.derivative(
        t + C[4] * h,
        &stage(
            x,
            &[
                (h * A6[0], k1),
                (h * A6[1], &k2),
                (h * A6[2], &k3),
                (h * A6[3], &k4),
                (h * A6[4], &k5),
            ],
        ),
    );
    let x1 = stage(
        x,
        &[
            (h * B[0], k1),
            (h * B[2], &k3),
            (h * B[3], &k4),
            (h * B[4], &k5),
            (h * B[5], &k6),
        ],
    );
    let k7 = sys.derivative(t + h, &x1);
    let mut err = S::State::zero();
    for (e, k) in E.iter().zip([k1, &k2, &k3, &k4, &k5, &k6, &k7]) {
        err.axpy(h * e, k);
    }
    (x1, k7, err)
}

// Dormand & Prince 8(5,3) tableau (DOP853; Hairer, Norsett & Wanner, Solving Ordinary
// Differential Equations I, 2nd ed., Springer 1993, section II.10): nodes, stage weights,
// 8th-order weights B and the 5th- and 3rd-order error weights.
#[allow(clippy::excessive_precision)] // the published digits, kept as published
mod dop853 {
    pub(super) const C8: [f64; 12] = [
        0.0,
        0.05260015195876773,
        0.0789002279381516,
        0.1183503419072274,
        0.2816496580927726,
        0.3333333333333333,
        0.25,
        0.3076923076923077,
        0.6512820512820513,
        0.6,
        0.8571428571428571,
        1.0,
    ];
    pub(super) const A8: [&[f64]; 11] = [
        &[5.26001519587677318785587544488e-2],
        &[1.97250569845378994544595329183e-2, 5.91751709536136983633785987549e-2],
        &[
            2.95875854768068491816892993775e-2,
            0.0,
            8.87627564304205475450678981324e-2,
        ],
        &[
            2.41365134159266685502369798665e-1,
            0.0,
            -8.84549479328286085344864962717e-1,
            9.24834003261792003115737966543e-1,
        ],
        &[
            3.7037037037037037037037037037e-2,
            0.0,
            0.0,
            1.70828608729473871279604482173e-1,
            1.25467687566822425016691814123e-1,
        ],
        &[
            3.7109375e-2,
            0.0,
            0.0,
            1.70252211019544039314978060272e-1,
            6.02165389804559606850219397283e-2,
            -1.7578125e-2,
        ],
        &[
            3.70920001185047927108779319836e-2,
            0.0,
            0.0,
            1.70383925712239993810214054705e-1,
            1.07262030446373284651809199168e-1,
            -1.53194377486244017527936158236e-2,
            8.27378916381402288758473766002e-3,
        ],
        &[
            6.24110958716075717114429577812e-1,
            0.0,
            0.0,
            -3.36089262944694129406857109825,
            -8.68219346841726006818189891453e-1,
            2.75920996994467083049415600797e1,
            2.01540675504778934086186788979e1,
            -4.34898841810699588477366255144e1,
        ],
        &[
            4.77662536438264365890433908527e-1,
            0.0,
            0.0,
            -2.48811461997166764192642586468,
            -5.90290826836842996371446475743e-1,
            2.12300514481811942347288949897e1,
            1.52792336328824235832596922938e1,
            -3.32882109689848629194453265587e1,
            -2.03312017085086261358222928593e-2,
        ],
        &[
            -9.3714243008598732571704021658e-1,
            0.0,
            0.0,
            5.18637242884406370830023853209,
            1.09143734899672957818500254654,
            -8.14978701074692612513997267357,
            -1.85200656599969598641566180701e1,
            2.27394870993505042818970056734e1,
            2.49360555267965238987089396762,
            -3.0467644718982195003823669022,
        ],
        &[
            2.27331014751653820792359768449,
            0.0,
            0.0,
            -1.05344954667372501984066689879e1,
            -2.00087205822486249909675718444,
            -1.79589318631187989172765950534e1,
            2.79488845294199600508499808837e1,
            -2.85899827713502369474065508674,
            -8.87285693353062954433549289258,
            1.23605671757943030647266201528e1,
            6.43392746015763530355970484046e-1,
        ],
    ];
    pub(super) const B8: [f64; 12] = [
        5.42937341165687622380535766363e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        4.45031289275240888144113950566,
        1.89151789931450038304281599044,
        -5.8012039600105847814672114227,
        3.1116436695781989440891606237e-1,
        -1.52160949662516078556178806805e-1,
        2.01365400804030348374776537501e-1,
        4.47106157277725905176885569043e-2,
    ];
    pub(super) const E5: [f64; 12] = [
        0.1312004499419488073250102996e-1,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.1225156446376204440720569753e1,
        -0.4957589496572501915214079952,
        0.1664377182454986536961530415e1,
        -0.3503288487499736816886487290,
        0.3341791187130174790297318841,
        0.8192320648511571246570742613e-1,
        -0.2235530786388629525884427845e-1,
    ];
    pub(super) const E3: [f64; 12] = [
        -0.18980075407240762,
        0.0,
        0.0,
        0.0,
        0.0,
        4.45031289275240888144113950566,
        1.89151789931450038304281599044,
        -5.8012039600105847814672114227,
        -0.4226823213237919,
        -1.52160949662516078556178806805e-1,
        2.01365400804030348374776537501e-1,
        0.02265179219836082,
    ];
}
use dop853::{A8, B8, C8, E3, E5};

fn dop853_step<S: OdeSystem>(
    sys: &S,
    t: f64,
    x: &S::State,
    k1: &S::State,
    h: f64,
) -> (S::State, S::State, S::State, S::State) {
    let mut k = [*k1; 12];
    for i in 1..12 {
        let mut y = *x;
        for (j, a) in A8[i - 1].iter().enumerate() {
            if *a != 0.0 {
                y.axpy(h * a, &k[j]);
            }
        }
        k[i] = sys.derivative(t + C8[i] * h, &y);
    }
    let mut x1 = *x;
    let mut err5 = S::State::zero();
    let mut err3 = S::State::zero();
    for j in 0..12 {
        x1.axpy(h * B8[j], &k[j]);
        err5.axpy(h * E5[j], &k[j]);
        err3.axpy(h * E3[j], &k[j]);
    }
    let f1 = sys.derivative(t + h, &x1);
    (x1, f1, err5, err3)
}

/// Quintic Hermite interpolation on `[t0, t1]` of a coordinate with values `p`, first
/// derivatives `d` and second derivatives `a` at both ends; returns value and first derivative.
pub fn hermite5(t0: f64, t1: f64, p: [f64; 2], d: [f64; 2], a: [f64; 2], t: f64) -> (f64, f64) {
    let h = t1 - t0;
    let s = (t - t0) / h;
    let (s2, s3) = (s * s, s * s * s);
    let (s4, s5) = (s3 * s, s3 * s2);
    let h00 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5;
    let h10 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5;
    let h20 = 0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5);
    let h01 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5;
    let h11 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5;
    let h21 = 0.5 * (s3 - 2.0 * s4 + s5);
    let dh00 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4;
    let dh10 = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4;
    let dh20 = 0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4);
    let dh01 = -dh00;
    let dh11 = -12.0 * s2 + 28.0 * s3 - 15.0 * s4;
    let dh21 = 0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4);
    let value = h00 * p[0] + h * h10 * d[0] + h * h * h20 * a[0] + h01 * p[1] + h * h11 * d[1] + h * h * h21 * a[1];
    let rate = dh00 * p[0] / h + dh10 * d[0] + h * dh20 * a[0] + dh01 * p[1] / h + dh11 * d[1] + h * dh21 * a[1];
    (value, rate)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Copy)]
    struct Scalar(f64);
    impl OdeState for Scalar {
        fn axpy(&mut self, a: f64, x: &Self) {
            self.0 += a * x.0;
        }
        fn zero() -> Self {
            Scalar(0.0)
        }
    }
    /// x' = cos(t) x: x = exp(sin t).
    struct Growth;
    impl OdeSystem for Growth {
        type State = Scalar;
        fn derivative(&self, t: f64, x: &Scalar) -> Scalar {
            Scalar(t.cos() * x.0)
        }
        fn error_norm(&self, e: &Scalar, a: &Scalar, b: &Scalar, tol: f64) -> f64 {
            e.0.abs() / (tol * (1.0 + a.0.abs().max(b.0.abs())))
        }
        fn check(&self, x: &Scalar) -> Result<(), String> {
            if x.0.is_finite() {
                Ok(())
            } else {
                Err("nan".into())
            }
        }
    }

    #[test]
    fn adaptive_meets_tolerance_on_an_analytic_solution() {
        for tol in [1e-6, 1e-9, 1e-12] {
            let s = IntegratorSettings {
                method: Method::Adaptive { tolerance: tol },
                max_steps: 100_000,
            };
            let r = integrate(&Growth, &s, 0.0, Scalar(1.0), 3.0, None).unwrap();
            let exact = 3.0f64.sin().exp();
            assert!((r.x.0 - exact).abs() < 50.0 * tol, "tol {tol}: error {}", r.x.0 - exact);
        }
    }

    #[test]
    fn both_adaptive_methods_meet_tolerance_and_dop853_takes_fewer_steps() {
        let exact = 3.0f64.sin().exp();
        let mut steps = Vec::new();
        for method in [
            Method::Adaptive { tolerance: 1e-11 },
            Method::Dopri5 { tolerance: 1e-11 },
        ] {
            let s = IntegratorSettings {
                method,
                max_steps: 100_000,
            };
            let r = integrate(&Growth, &s, 0.0, Scalar(1.0), 3.0, None).unwrap();
            assert!((r.x.0 - exact).abs() < 1e-9, "{method:?}: error {}", r.x.0 - exact);
            steps.push(r.steps);
        }
        assert!(
            steps[0] * 3 < steps[1],
            "DOP853 {} steps, DOPRI5 {}",
            steps[0],
            steps[1]
        );
    }

    #[test]
    fn dop853_is_eighth_order() {
        // Fixed steps: run the adaptive method with a huge tolerance and compare step halvings
        // through the tableau directly.
        let run = |n: usize| {
            let h = 2.0 / n as f64;
            let mut x = Scalar(1.0);
            for i in 0..n {
                let t = i as f64 * h;
                let f = Growth.derivative(t, &x);
                x = dop853_step(&Growth, t, &x, &f, h).0;
            }
            (x.0 - 2.0f64.sin().exp()).abs()
        };
        let ratio = run(10) / run(20);
        assert!(ratio > 150.0 && ratio < 600.0, "error ratio {ratio}, 256 expected");
    }

    #[test]
    fn rk4_is_fourth_order() {
        let err = |h: f64| {
            let s = IntegratorSettings {
                method: Method::Rk4 { step_s: h },
                max_steps: 100_000,
            };
            (integrate(&Growth, &s, 0.0, Scalar(1.0), 2.0, None).unwrap().x.0 - 2.0f64.sin().exp()).abs()
        };
        let ratio = err(0.02) / err(0.01);
        assert!((ratio - 16.0).abs() < 1.0, "error ratio {ratio}");
    }

    #[test]
    fn hermite_reproduces_quintics() {
        let p = |t: f64| 1.0 + 2.0 * t - t * t + 0.5 * t.powi(3) - 0.3 * t.powi(4) + 0.1 * t.powi(5);
        let d = |t: f64| 2.0 - 2.0 * t + 1.5 * t * t - 1.2 * t.powi(3) + 0.5 * t.powi(4);
        let a = |t: f64| -2.0 + 3.0 * t - 3.6 * t * t + 2.0 * t.powi(3);
        let (t0, t1) = (0.3, 1.7);
        for t in [0.3, 0.5, 1.0, 1.6, 1.7] {
            let (v, r) = hermite5(t0, t1, [p(t0), p(t1)], [d(t0), d(t1)], [a(t0), a(t1)], t);
            assert!((v - p(t)).abs() < 1e-12 && (r - d(t)).abs() < 1e-11, "t = {t}");
        }
    }
}
