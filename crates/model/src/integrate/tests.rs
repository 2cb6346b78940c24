//! Tests of the integrators against analytic solutions and of the mesh replay.

use super::*;

#[test]
fn hermite5_weights_give_hermite5() {
    let (p, d, a) = ([0.3, -1.2], [2.0, 0.7], [-4.0, 9.0]);
    for t in [0.1, 0.13, 0.17, 0.2] {
        let (value, rate) = hermite5(0.1, 0.2, p, d, a, t);
        let (w, dw) = hermite5_weights(0.1, 0.2, t);
        let c = [p[0], d[0], a[0], p[1], d[1], a[1]];
        let wv: f64 = w.iter().zip(&c).map(|(w, c)| w * c).sum();
        let wr: f64 = dw.iter().zip(&c).map(|(w, c)| w * c).sum();
        assert!(
            (wv - value).abs() < 1e-12 && (wr - rate).abs() < 1e-10,
            "{t}: {wv} {value} {wr} {rate}"
        );
    }
}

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
fn a_replay_on_the_adaptive_mesh_is_the_adaptive_solution() {
    for method in [
        Method::Adaptive { tolerance: 1e-9 },
        Method::Dopri5 { tolerance: 1e-9 },
        Method::Rk4 { step_s: 0.1 },
    ] {
        let s = IntegratorSettings {
            method,
            max_steps: 100_000,
        };
        let mut knots = Vec::new();
        let r = integrate(&Growth, &s, 0.0, Scalar(1.0), 3.0, Some(&mut knots)).unwrap();
        let mesh: Vec<f64> = knots.iter().map(|k| k.t).collect();
        let mut replayed = Vec::new();
        let p = integrate_on_mesh(&Growth, &method, &mesh, Scalar(1.0), Some(&mut replayed)).unwrap();
        assert_eq!(p.steps, r.steps);
        assert!((p.x.0 - r.x.0).abs() < 1e-14, "{method:?}: {} vs {}", p.x.0, r.x.0);
        for (a, b) in replayed.iter().zip(&knots) {
            assert!(a.t == b.t && (a.x.0 - b.x.0).abs() < 1e-14);
        }
    }
    // Times that do not increase are refused, naming the mesh.
    let bad = integrate_on_mesh(
        &Growth,
        &Method::Rk4 { step_s: 0.1 },
        &[0.0, 0.5, 0.5],
        Scalar(1.0),
        None,
    );
    assert!(matches!(bad, Err(ModelError::InvalidInput { field: "mesh", .. })));
}

#[test]
fn a_checked_replay_refuses_a_mesh_too_coarse_for_its_tolerance() {
    for (loose, tight) in [
        (
            Method::Adaptive { tolerance: 1e-5 },
            Method::Adaptive { tolerance: 1e-12 },
        ),
        (Method::Dopri5 { tolerance: 1e-5 }, Method::Dopri5 { tolerance: 1e-12 }),
    ] {
        let s = IntegratorSettings {
            method: loose,
            max_steps: 100_000,
        };
        let mut knots = Vec::new();
        let r = integrate(&Growth, &s, 0.0, Scalar(1.0), 3.0, Some(&mut knots)).unwrap();
        let mesh: Vec<f64> = knots.iter().map(|k| k.t).collect();
        // On its own tolerance the mesh is accepted and gives the adaptive solution...
        let same = integrate_on_mesh_checked(&Growth, &loose, &mesh, Scalar(1.0), None).unwrap();
        assert_eq!(same.map(|p| p.x.0.to_bits()), Some(r.x.0.to_bits()), "{loose:?}");
        // ...on a far tighter one the first step's error estimate refuses it.
        let refused = integrate_on_mesh_checked(&Growth, &tight, &mesh, Scalar(1.0), None).unwrap();
        assert!(refused.is_none(), "{tight:?} accepted a mesh made for {loose:?}");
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
