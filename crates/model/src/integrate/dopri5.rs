//! The Dormand-Prince 5(4) method's tableau and step.

use super::ode::{stage, OdeState, OdeSystem};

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

pub(super) fn dopri_step<S: OdeSystem>(
    sys: &S,
    t: f64,
    x: &S::State,
    k1: &S::State,
    h: f64,
) -> (S::State, S::State, S::State) {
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
