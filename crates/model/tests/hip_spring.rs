//! The hip spring of MODEL.md section 12 against independent truths: the small-swing period of
//! a leg on a spring, the ledger closing with the spring's work (which equals the work its
//! torque does along the path), its sensitivities against differences, and a spring of
//! stiffness 0 that changes nothing.

use gait_model::body::Body;
use gait_model::chain::{Chain, Link};
use gait_model::dynamics::{Spring, Swing};
use gait_model::energy::PositiveWork;
use gait_model::integrate::{IntegratorSettings, Method};
use gait_model::shooting::{shoot, Boundary, ShootingSettings};
use gait_model::step::complete_step;
use gait_model::walker::{SwingParameters, Walker, STANCE, THIGH};
use nalgebra::{Vector2, Vector3};

mod common;

const DEG: f64 = std::f64::consts::PI / 180.0;

fn tight(tolerance: f64) -> IntegratorSettings {
    IntegratorSettings {
        method: Method::Adaptive { tolerance },
        ..Default::default()
    }
}

fn walker(params: SwingParameters) -> Walker {
    Walker::new(Body::example_adult().unwrap(), params).unwrap()
}

#[test]
fn a_leg_on_a_hip_spring_swings_with_the_springs_period() {
    // The walker's own leg with the knee held straight (thigh and shank one rigid link), hung
    // from a stance leg a million times heavier, with gravity nearly off and no friction.
    let b = Body::example_adult().unwrap();
    let leg_mass = b.thigh_mass + b.shank_mass;
    let knee_com = b.thigh_length + b.shank_com_from_knee;
    let com = (b.thigh_mass * b.thigh_com_from_hip + b.shank_mass * knee_com) / leg_mass;
    let inertia_hip = b.thigh_inertia
        + b.thigh_mass * b.thigh_com_from_hip.powi(2)
        + b.shank_inertia
        + b.shank_mass * knee_com.powi(2);
    let l = b.leg_length();
    let chain = Chain::<2>::new(
        vec![
            Link {
                parent: None,
                upward: true,
                length: l,
                mass: 1.0,
                com: 0.5 * l,
                inertia: 1e6 * inertia_hip,
            },
            Link {
                parent: Some(0),
                upward: false,
                length: l,
                mass: leg_mass,
                com,
                inertia: inertia_hip - leg_mass * com * com,
            },
        ],
        &[],
    );
    let g = 0.1;
    let kappa = 100.0;
    let swing = Swing::new(&chain, g, Vector2::zeros(), vec![])
        .unwrap()
        .with_spring(Spring {
            from: 0,
            to: 1,
            stiffness: kappa,
        })
        .unwrap();
    // Gravity's own small restoring stiffness on the hanging leg, `M_leg g com`, is 0.4 % of
    // the spring's; the exact small-swing period counts it.
    let period = 2.0 * std::f64::consts::PI * (inertia_hip / (kappa + leg_mass * g * com)).sqrt();
    let spring_only = 2.0 * std::f64::consts::PI * (inertia_hip / kappa).sqrt();
    assert!((period / spring_only - 1.0).abs() < 3e-3);
    let measured = common::small_swing_period(&swing, &Vector2::new(0.0, 1e-4), 1, period);
    assert!(
        ((measured - period) / period).abs() < 1e-5,
        "period {measured} s vs {period} s"
    );
}

/// A frictionless, muscle-free swing with a hip spring of `kappa` N m/rad through the thesis's
/// boundary in 0.35 s, with its walker.
fn sprung_step(kappa: f64) -> (Walker, gait_model::step::Step) {
    let w = walker(SwingParameters {
        hip_spring: kappa,
        ..SwingParameters::free()
    });
    let b = Boundary {
        start: Vector3::new(10.0, -9.4, -55.0) * DEG,
        target: Vector3::new(-22.02, 22.02, 22.02) * DEG,
        duration: 0.35,
    };
    let settings = ShootingSettings {
        integrator: tight(1e-12),
        ..Default::default()
    };
    let shot = shoot(&w.swing, &b, &b.straight_guess(), &settings).unwrap();
    let step = complete_step(
        &w,
        shot,
        Vec::new(),
        gait_model::impact::HeelStrike::Transfer,
        PositiveWork::Integrated,
    )
    .unwrap();
    (w, step)
}

#[test]
fn the_ledger_closes_with_the_springs_work_and_that_work_is_its_torque_along_the_path() {
    let kappa = 60.0;
    let (w, step) = sprung_step(kappa);
    let l = &step.ledger;
    assert_eq!(l.friction, 0.0);
    assert!(l.closure < 1e-8, "closure {}", l.closure);
    // The work of tau_h = -kappa (phi - theta) on phi' - theta', integrated along the dense
    // swing by the trapezoidal rule on a fine grid: independent of the closed form.
    let traj = &step.shot.trajectory;
    let t_end = traj.duration();
    let n = 20_000;
    let power = |t: f64| {
        let (q, v, _) = traj.at(t).unwrap();
        -kappa * (q[THIGH] - q[STANCE]) * (v[THIGH] - v[STANCE])
    };
    let h = t_end / n as f64;
    let integral: f64 = (0..=n)
        .map(|k| power(k as f64 * h) * if k == 0 || k == n { 0.5 } else { 1.0 })
        .sum::<f64>()
        * h;
    assert!(
        (integral - l.hip_spring_work).abs() < 1e-6 * (1.0 + l.hip_spring_work.abs()),
        "{integral} J integrated vs {} J",
        l.hip_spring_work
    );
    assert!(
        l.hip_spring_work.abs() > 0.1,
        "a spring that does no work tests nothing"
    );
    // With no muscle, the mechanical energy's change is the spring's work alone.
    let s = &w.swing;
    let (q0, v0) = (step.shot.boundary.start, step.shot.initial_rates);
    let (q1, v1) = (step.shot.end.q, step.shot.end.v);
    let de = s.mechanical_energy(&q1, &v1) - s.mechanical_energy(&q0, &v0);
    assert!((de - l.hip_spring_work).abs() < 1e-8, "{de} vs {}", l.hip_spring_work);
    assert!(l.muscle_work.abs() < 1e-8, "{}", l.muscle_work);
    // The peak torque is kappa times the largest hip angle, at least the ends'.
    let ends = (q0[THIGH] - q0[STANCE]).abs().max((q1[THIGH] - q1[STANCE]).abs());
    assert!(l.hip_spring_peak_torque >= kappa * ends - 1e-12);
    assert!(l.hip_spring_peak_torque <= kappa * 1.2 * ends);
}

#[test]
fn a_spring_of_stiffness_zero_changes_nothing() {
    let with = walker(SwingParameters::thesis_improved());
    assert_eq!(with.swing.spring.map(|s| s.stiffness), Some(0.0));
    let mut without = with.clone();
    without.swing.spring = None;
    let q0 = Vector3::new(10.0, -9.4, -55.0) * DEG;
    let v0 = Vector3::new(-78.0, 184.0, 30.0) * DEG;
    let run = |w: &Walker| common::flow_end(&w.swing, (q0, v0), 0.4, true, &tight(1e-10));
    assert_eq!(run(&with), run(&without));
}

#[test]
fn the_stiffness_sensitivities_match_differences() {
    // The variational equations in the stiffness (and the rate Jacobian with a spring in it)
    // against central differences of the flow itself.
    let kappa = 40.0;
    let w = walker(SwingParameters {
        hip_spring: kappa,
        ..SwingParameters::thesis_improved()
    });
    let q0 = Vector3::new(10.0, -9.4, -55.0) * DEG;
    let v0 = Vector3::new(-78.0, 184.0, 30.0) * DEG;
    let s = tight(1e-13);
    let flow = |swing: &Swing<3>, v: Vector3<f64>| common::flow_end(swing, (q0, v), 0.4, false, &s);
    let exact = common::tangent_end(&w.swing, (q0, v0), 0.4, &s);
    let at = |k: f64| w.with_hip_spring(k).unwrap().swing;
    let h = 1e-3;
    let (plus, minus) = (flow(&at(kappa + h), v0), flow(&at(kappa - h), v0));
    let close = |what: &str, fd: f64, ex: f64, scale: f64| {
        assert!((fd - ex).abs() < 1e-6 * scale, "{what}: {ex} vs {fd}");
    };
    let scale = exact.dq_k.amax().max(exact.dv_k.amax());
    assert!(scale > 1e-4, "the stiffness must move the swing");
    for i in 0..3 {
        close(
            &format!("dq{i}/dk"),
            (plus.q[i] - minus.q[i]) / (2.0 * h),
            exact.dq_k[i],
            scale,
        );
        close(
            &format!("dv{i}/dk"),
            (plus.v[i] - minus.v[i]) / (2.0 * h),
            exact.dv_k[i],
            scale,
        );
    }
    close(
        "dfriction/dk",
        (plus.friction - minus.friction) / (2.0 * h),
        exact.dfriction_k,
        exact.dfriction_k.abs().max(1e-6),
    );
    // The shooting's Jacobian d q(T)/d v(0), with the spring, against differences.
    let e = 1e-5;
    for j in 0..3 {
        let mut d = Vector3::zeros();
        d[j] = e;
        let (p, m) = (flow(&w.swing, v0 + d), flow(&w.swing, v0 - d));
        for i in 0..3 {
            let fd = (p.q[i] - m.q[i]) / (2.0 * e);
            close(&format!("dq{i}/dv{j}"), fd, exact.swing.dq[(i, j)], 1.0 + fd.abs());
        }
    }
}
