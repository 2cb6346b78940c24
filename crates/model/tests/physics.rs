//! The model against independent truths: conservation laws, analytic limits, finite
//! differences and hand-worked impacts.

use gait_model::body::Body;
use gait_model::chain::{Chain, Link};
use gait_model::dynamics::{Flow, Swing, SwingState, TangentFlow, TangentState};
use gait_model::error::ModelError;
use gait_model::impact::{plastic_impact, HeelStrike};
use gait_model::integrate::{integrate, IntegratorSettings, Method};
use gait_model::shooting::{creep, replay_with_tangents, shoot, Boundary, CreepSettings, ShootingSettings, Trajectory};
use gait_model::step::solve_step;
use gait_model::walker::{SwingParameters, Walker};
use nalgebra::{Matrix3, SMatrix, SVector, Vector1, Vector3, Vector5};

mod common;

const DEG: f64 = std::f64::consts::PI / 180.0;

fn walker(params: SwingParameters) -> Walker {
    Walker::new(Body::example_adult().unwrap(), params).unwrap()
}

fn thesis_boundary(duration: f64) -> Boundary<3> {
    Boundary {
        start: Vector3::new(10.0, -9.4, -55.0) * DEG,
        target: Vector3::new(-22.02, 22.02, 22.02) * DEG,
        duration,
    }
}

fn tight(tolerance: f64) -> IntegratorSettings {
    IntegratorSettings {
        method: Method::Adaptive { tolerance },
        ..Default::default()
    }
}

/// The step of `boundary` with the default settings, from the straight guess.
/// The whole body's angular momentum (kg m^2/s, counter-clockwise) about the point `about`, at
/// angles `q` and floating-base velocities `v` (hip velocity, then angular rates).
fn angular_momentum(w: &Walker, q: &Vector3<f64>, v: &Vector5<f64>, about: nalgebra::Vector2<f64>) -> f64 {
    let hip = w.hip_point();
    let hip_position = gait_model::chain::position(&hip, q);
    let mut h = 0.0;
    for m in w.chain.masses() {
        let rel = m.coefficients - hip;
        let r = hip_position + gait_model::chain::position(&rel, q) - about;
        let mut vel = nalgebra::Vector2::new(v[0], v[1]);
        for j in 0..3 {
            vel += rel[j] * v[2 + j] * gait_model::chain::link_direction_rate(q[j]);
        }
        h += m.mass * (r.x * vel.y - r.y * vel.x) + m.inertia * v[2 + m.link];
    }
    h
}

/// The step of `boundary` with the default settings, from the straight guess.
fn thesis_step(w: &Walker, boundary: &Boundary<3>) -> gait_model::step::Step {
    solve_step(
        w,
        boundary,
        HeelStrike::Transfer,
        &boundary.straight_guess(),
        &ShootingSettings::default(),
        &CreepSettings::default(),
    )
    .unwrap()
}

#[test]
fn frictionless_swing_conserves_energy() {
    let w = walker(SwingParameters::free());
    let q0 = Vector3::new(10.0, -9.4, -55.0) * DEG;
    let v0 = Vector3::new(-80.0, 180.0, 40.0) * DEG;
    let flow = Flow {
        swing: &w.swing,
        variational: false,
    };
    let end = integrate(&flow, &tight(1e-12), 0.0, SwingState::start(q0, v0), 0.4, None)
        .unwrap()
        .x;
    let (e0, e1) = (
        w.swing.mechanical_energy(&q0, &v0),
        w.swing.mechanical_energy(&end.q, &end.v),
    );
    assert!(
        ((e1 - e0) / e0).abs() < 1e-9,
        "relative energy drift {}",
        (e1 - e0) / e0
    );
    assert_eq!(end.friction, 0.0);
}

#[test]
fn ledger_closes_with_friction_and_muscles() {
    let w = walker(SwingParameters::thesis_improved());
    let b = thesis_boundary(0.40);
    let step = thesis_step(&w, &b);
    let l = step.ledger;
    assert!(l.friction > 0.0);
    assert!(l.closure < 1e-8, "closure {} J", l.closure);
    // Muscle work is the anti-gravity potential change: an independent formula.
    let (q0, q1) = (b.start, step.shot.end.q);
    let expected: f64 = (0..3)
        .map(|i| w.swing.k[i] * w.swing.w[i] * (q1[i].cos() - q0[i].cos()))
        .sum();
    assert!(
        (l.muscle_work - expected).abs() < 1e-8,
        "{} vs {expected}",
        l.muscle_work
    );
    assert!(l.knee_lock >= 0.0 && l.heel_strike >= 0.0);
}

#[test]
fn anti_gravity_positive_work_matches_a_quadrature_of_the_dense_swing() {
    let w = walker(SwingParameters::thesis_improved());
    let b = thesis_boundary(0.40);
    let step = thesis_step(&w, &b);
    // Trapezoid rule on the interpolated swing, a method independent of the integrated
    // quadrature state: per link, the positive and the negative parts of the muscle power.
    let n = 40_000;
    let h = b.duration / n as f64;
    let (mut positive, mut net) = (0.0, 0.0);
    for j in 0..=n {
        let (q, v, _) = step.shot.trajectory.at(j as f64 * h).unwrap();
        let p = w.swing.anti_gravity_powers(&q, &v);
        let weight = if j == 0 || j == n { 0.5 * h } else { h };
        positive += weight * p.iter().map(|x| x.max(0.0)).sum::<f64>();
        net += weight * p.sum();
    }
    let l = step.ledger;
    assert!(
        (l.anti_gravity_positive_work - positive).abs() < 1e-8 * positive.max(1.0),
        "integrated {} J vs quadrature {positive} J",
        l.anti_gravity_positive_work
    );
    // The net power integrates to the ledger's muscle work (an energy identity).
    assert!((net - l.muscle_work).abs() < 1e-5, "{net} vs {}", l.muscle_work);
    assert!(l.anti_gravity_positive_work > l.muscle_work.max(0.0));
    // Without muscles there is no muscle work at all.
    let free = walker(SwingParameters::free());
    let step = thesis_step(&free, &b);
    assert_eq!(step.ledger.anti_gravity_positive_work, 0.0);
}

/// A single compound pendulum: the generic chain reduced to one link.
fn pendulum() -> (Chain<1>, f64, f64) {
    let (m, a, inertia, g) = (3.0, 0.4, 0.05, 9.81);
    let chain = Chain::<1>::new(
        vec![Link {
            parent: None,
            upward: false,
            length: 0.9,
            mass: m,
            com: a,
            inertia,
        }],
        &[],
    );
    let period = 2.0 * std::f64::consts::PI * ((inertia + m * a * a) / (m * g * a)).sqrt();
    (chain, g, period)
}

#[test]
fn small_angle_pendulum_period() {
    let (chain, g, period) = pendulum();
    let swing = Swing::new(&chain, g, Vector1::new(0.0), vec![]).unwrap();
    let measured = common::small_swing_period(&swing, &Vector1::new(1e-4), 0, period);
    assert!(
        ((measured - period) / period).abs() < 1e-6,
        "period {measured} vs {period}"
    );
}

#[test]
fn state_sensitivities_match_finite_differences() {
    // The variational equations against central differences of the flow itself, for every
    // block: angles, rates and the friction integral, with respect to initial rates and angles.
    let w = walker(SwingParameters::thesis_improved());
    let q0 = Vector3::new(10.0, -9.4, -55.0) * DEG;
    let v0 = Vector3::new(-78.0, 184.0, 30.0) * DEG;
    let s = tight(1e-13);
    let run = |q: Vector3<f64>, v: Vector3<f64>, variational| common::flow_end(&w.swing, (q, v), 0.4, variational, &s);
    let exact = common::tangent_end(&w.swing, (q0, v0), 0.4, &s);
    // The shooting's own flow integrates the same rate blocks, and the same swing bit for bit.
    let rates = run(q0, v0, true);
    assert_eq!(
        (rates.q, rates.v, rates.friction),
        (exact.swing.q, exact.swing.v, exact.swing.friction)
    );
    assert!((rates.dq - exact.swing.dq).amax() < 1e-12 && (rates.dv - exact.swing.dv).amax() < 1e-12);
    // And without any sensitivities (the shooting's shortened line-search trials), the same
    // swing bit for bit again.
    let plain = run(q0, v0, false);
    assert_eq!((plain.q, plain.v, plain.friction), (rates.q, rates.v, rates.friction));
    assert_eq!(
        (plain.dq, plain.dv),
        (Matrix3::zeros(), Matrix3::identity()),
        "left at their start"
    );
    assert!(exact.dfriction_q0.amax() > 0.0 && exact.dfriction_v0.amax() > 0.0);
    let h = 1e-5;
    let close = |what: &str, fd: f64, ex: f64| {
        assert!((fd - ex).abs() < 1e-6 * (1.0 + ex.abs()), "{what}: {ex} vs {fd}");
    };
    for j in 0..3 {
        let mut e = Vector3::zeros();
        e[j] = h;
        for (wrt, plus, minus) in [
            ("v0", run(q0, v0 + e, false), run(q0, v0 - e, false)),
            ("q0", run(q0 + e, v0, false), run(q0 - e, v0, false)),
        ] {
            let (dq, dv, df) = if wrt == "v0" {
                (exact.swing.dq, exact.swing.dv, exact.dfriction_v0)
            } else {
                (exact.dq_q0, exact.dv_q0, exact.dfriction_q0)
            };
            for i in 0..3 {
                close(
                    &format!("dq{i}/d{wrt}{j}"),
                    (plus.q[i] - minus.q[i]) / (2.0 * h),
                    dq[(i, j)],
                );
                close(
                    &format!("dv{i}/d{wrt}{j}"),
                    (plus.v[i] - minus.v[i]) / (2.0 * h),
                    dv[(i, j)],
                );
            }
            close(
                &format!("dF/d{wrt}{j}"),
                (plus.friction - minus.friction) / (2.0 * h),
                df[j],
            );
        }
    }
}

#[test]
fn rigid_rod_impact_matches_the_hand_worked_loss() {
    // A rod (mass m, COM at a from its end, inertia I) falling straight down at speed u with no
    // spin, its end pinned by the ground: angular momentum about the end is conserved, so
    // omega+ = -m a u sin q / (I + m a^2) and the loss is 1/2 m u^2 (1 - m a^2 sin^2 q / (I + m a^2)).
    let (m, a, inertia, u, q) = (2.0, 0.3, 0.04, 1.5, 0.7f64);
    let chain = Chain::<1>::new(
        vec![Link {
            parent: None,
            upward: false,
            length: 1.0,
            mass: m,
            com: a,
            inertia,
        }],
        &[],
    );
    let base = SVector::<f64, 1>::zeros();
    let qv = Vector1::new(q);
    let w = chain.floating_mass_matrix::<_, 3>(&base, &qv);
    let j = Chain::<1>::floating_point_jacobian::<_, 3>(&base, &base, &qv);
    let before = SVector::<f64, 3>::new(0.0, -u, 0.0);
    let p = plastic_impact(&w, &w, &j, &before, "test").unwrap();
    let expected = 0.5 * m * u * u * (1.0 - m * a * a * q.sin().powi(2) / (inertia + m * a * a));
    assert!((p.loss - expected).abs() < 1e-12, "{} vs {expected}", p.loss);
    let omega = -m * a * u * q.sin() / (inertia + m * a * a);
    assert!((p.after[2] - omega).abs() < 1e-12 && p.after[0].abs() < 1e-12 && p.after[1].abs() < 1e-12);
}

/// A small deterministic generator, so the sampled cases are the same on every run.
fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn transfer_heel_strike_is_the_compass_gait_collision_for_massless_legs() {
    // All the mass at the hip (legs of 1 g per segment): the hip keeps the part of its velocity
    // perpendicular to the new stance leg and loses 1/2 M v^2 sin^2(2 alpha), 2 alpha the angle
    // between the legs (Garcia et al. 1998).
    let mut body = Body::example_adult().unwrap();
    body.thigh_mass = 1e-3;
    body.shank_mass = 1e-3;
    body.stance_leg_mass = 2e-3;
    body.thigh_inertia = 0.0;
    body.shank_inertia = 0.0;
    body.stance_leg_inertia = 0.0;
    body.upper_body_mass = 500.0;
    let w = Walker::new(body, SwingParameters::free()).unwrap();
    let l = w.body.leg_length();
    for step in [0.5, 0.7, 0.9] {
        let q = w.heel_strike_angles(step).unwrap();
        let alpha = (step / (2.0 * l)).asin();
        let rate = -1.7;
        let before = w.floating_velocity(&q, &Vector3::new(rate, 2.5, 2.5));
        let hs = w.heel_strike(HeelStrike::Transfer, &q, &before).unwrap();
        let v2 = before[0].powi(2) + before[1].powi(2);
        let expected = 0.5 * w.body.total_mass() * v2 * (2.0 * alpha).sin().powi(2);
        assert!(
            (hs.loss - expected).abs() < 1e-4 * expected,
            "S = {step}: {} vs {expected}",
            hs.loss
        );
        let hip_after = (hs.after[0].powi(2) + hs.after[1].powi(2)).sqrt();
        assert!((hip_after - v2.sqrt() * (2.0 * alpha).cos()).abs() < 1e-4 * v2.sqrt());
    }
}

#[test]
fn physical_impacts_lose_energy_and_the_euclidean_one_can_create_it() {
    let w = walker(SwingParameters::free());
    let q = thesis_boundary(0.4).target;
    let mut seed = 7u64;
    for _ in 0..500 {
        let v = Vector3::new(lcg(&mut seed), 4.0 * lcg(&mut seed), 4.0 * lcg(&mut seed));
        let kl = w.knee_lock(&q, &v).unwrap();
        assert!(kl.loss >= -1e-12);
        // Any floating-base velocity, not only those a swing produces.
        let before = Vector5::from_fn(|_, _| 2.0 * lcg(&mut seed));
        for model in [HeelStrike::Transfer, HeelStrike::DoubleSupport] {
            let hs = w.heel_strike(model, &q, &before).unwrap();
            assert!(hs.loss >= -1e-12, "{model:?} created {} J", -hs.loss);
        }
        // Momentum balance, independent of the projection: the transfer impulse acts at the new
        // contact (the swing sole) only, the knee lock is internal, so the whole body's angular
        // momentum about the sole is conserved, and its linear momentum changes by the impulse
        // alone (the new stance foot then does not move).
        let hs = w.heel_strike(HeelStrike::Transfer, &q, &before).unwrap();
        let sole = gait_model::chain::position(&w.sole_point(), &q);
        let (h0, h1) = (
            angular_momentum(&w, &q, &before, sole),
            angular_momentum(&w, &q, &hs.after, sole),
        );
        assert!((h0 - h1).abs() < 1e-10 * (1.0 + h0.abs()), "{h0} vs {h1}");
        let sole_velocity = Chain::<3>::floating_point_jacobian::<_, 5>(&w.sole_point(), &w.hip_point(), &q) * hs.after;
        assert!(sole_velocity.amax() < 1e-12 && (hs.after[4] - hs.after[3]).abs() < 1e-12);
        {}
    }
    // The worst case is constructive: with n spanning the null space of the double-support
    // constraints, the Euclidean projection maps W^-1 n to a multiple of n, and by Cauchy-Schwarz
    // (n^T n)^2 <= (n^T W n)(n^T W^-1 n) its kinetic energy grows unless n is an eigenvector of W.
    let wm = w.floating_mass_matrix(&q);
    let ankle = w.chain.point(0, 0.0);
    let mut j = SMatrix::<f64, 4, 5>::zeros();
    j.fixed_view_mut::<2, 5>(0, 0)
        .copy_from(&Chain::<3>::floating_point_jacobian::<_, 5>(&ankle, &w.hip_point(), &q));
    j.fixed_view_mut::<2, 5>(2, 0)
        .copy_from(&Chain::<3>::floating_point_jacobian::<_, 5>(
            &w.sole_point(),
            &w.hip_point(),
            &q,
        ));
    let mut square = SMatrix::<f64, 5, 5>::zeros();
    square.fixed_view_mut::<4, 5>(0, 0).copy_from(&j);
    let v_t = square.svd(false, true).v_t.unwrap();
    let n: Vector5<f64> = (0..5)
        .map(|r| v_t.row(r).transpose())
        .find(|c| (j * c).amax() < 1e-12)
        .expect("a one-dimensional null space");
    let worst = wm.cholesky().unwrap().solve(&n);
    let hs = w.heel_strike(HeelStrike::ThesisEuclidean, &q, &worst).unwrap();
    let gain = n.dot(&(wm * n)) * n.dot(&worst) / n.norm_squared().powi(2);
    assert!(gain > 1.0 + 1e-6, "n is an eigenvector here (gain {gain})");
    assert!(
        hs.loss < 0.0,
        "the Euclidean projection should create energy: loss {}",
        hs.loss
    );
    let ke = 0.5 * worst.dot(&(wm * worst));
    assert!(
        (-hs.loss / ke - (gain - 1.0)).abs() < 1e-9,
        "created {} of {ke} J, gain {gain}",
        -hs.loss
    );
}

#[test]
fn knee_lock_equalises_knee_rates_and_keeps_the_ankle() {
    let w = walker(SwingParameters::free());
    let q = thesis_boundary(0.4).target;
    let ev = w.knee_lock(&q, &Vector3::new(-1.2, 0.5, 3.0)).unwrap();
    assert!((ev.after[3] - ev.after[4]).abs() < 1e-12);
    assert!(
        ev.released_foot_vertical_velocity.abs() < 1e-12,
        "the stance ankle stays pinned"
    );
}

#[test]
fn shooting_solution_replays_to_its_target() {
    let w = walker(SwingParameters::thesis_improved());
    let b = thesis_boundary(0.40);
    let settings = ShootingSettings::default();
    let shot = shoot(&w.swing, &b, &b.straight_guess(), &settings).unwrap();
    let traj = Trajectory::simulate(
        &w.swing,
        &b.start,
        &shot.initial_rates,
        b.duration,
        &settings.integrator,
    )
    .unwrap();
    let (q, _, _) = traj.at(b.duration).unwrap();
    assert!(
        (q - b.target).amax() < 1e-9,
        "replay misses by {}",
        (q - b.target).amax()
    );
    assert!((traj.at(0.0).unwrap().0 - b.start).amax() < 1e-15);
    // A time outside the swing is refused, not clamped to its ends.
    assert!(traj.at(-1e-3).is_none() && traj.at(b.duration + 1e-3).is_none() && traj.at(f64::NAN).is_none());
}

#[test]
fn creeping_reaches_the_thesis_swing_time_where_newton_fails() {
    let w = walker(SwingParameters::free());
    let b = thesis_boundary(0.40);
    let guess = b.straight_guess();
    let settings = ShootingSettings::default();
    assert!(
        shoot(&w.swing, &b, &guess, &settings).is_err(),
        "plain Newton was expected to fail here"
    );
    let (shot, steps) = creep(&w.swing, &b, &guess, &settings, &CreepSettings::default()).unwrap();
    assert!((shot.end.q - b.target).amax() < settings.tolerance);
    assert!((steps.last().unwrap().duration - 0.40).abs() < 1e-15 && steps.len() >= 3);
    assert!((steps[0].duration - 0.25).abs() < 1e-15);
}

#[test]
fn newton_far_from_every_solution_stagnates_early_and_a_converging_one_is_untouched() {
    let off = ShootingSettings {
        stagnation_iterations: 0,
        ..Default::default()
    };
    let on = ShootingSettings::default();
    // A Newton that converges halves its residual at every iteration: the test never bites.
    let improved = walker(SwingParameters::thesis_improved());
    let b = thesis_boundary(0.40);
    let converged = shoot(&improved.swing, &b, &b.straight_guess(), &off).unwrap();
    assert_eq!(shoot(&improved.swing, &b, &b.straight_guess(), &on).unwrap(), converged);
    // Far from every solution (the free model's swing stretched to 0.80 s, from the constant
    // rates), damped Newton creeps: without the test it spends its whole budget; with it, it
    // stops once 5 iterations fail to halve the residual.
    let free = walker(SwingParameters::free());
    let b = thesis_boundary(0.80);
    let guess = b.straight_guess();
    let iterations = |e: ModelError| match e {
        ModelError::ShootingFailed { iterations, reason, .. } => (iterations, reason),
        other => panic!("expected a shooting failure, got {other}"),
    };
    let (long, why_long) = iterations(shoot(&free.swing, &b, &guess, &off).unwrap_err());
    let (short, why_short) = iterations(shoot(&free.swing, &b, &guess, &on).unwrap_err());
    assert!(
        why_short.starts_with("stagnated") && short < long,
        "{short} {why_short} / {long} {why_long}"
    );
    assert!(why_long.starts_with("iteration budget") && long == off.max_iterations);
}

#[test]
fn a_blow_up_is_an_error_value() {
    let w = walker(SwingParameters::free());
    let q0 = thesis_boundary(0.4).start;
    let flow = Flow {
        swing: &w.swing,
        variational: true,
    };
    let r = integrate(
        &flow,
        &IntegratorSettings::default(),
        0.0,
        SwingState::start(q0, Vector3::new(0.0, 900.0, -900.0)),
        2.0,
        None,
    );
    assert!(matches!(r, Err(ModelError::BlowUp { .. })), "{r:?}");
    // Shooting from an absurd guess ends in an error, never a panic or a NaN.
    let b = thesis_boundary(0.4);
    let bad = shoot(
        &w.swing,
        &b,
        &Vector3::new(1e4, -1e4, 1e4),
        &ShootingSettings::default(),
    );
    assert!(bad.is_err());
    let zero_time = shoot(
        &w.swing,
        &Boundary { duration: 0.0, ..b },
        &Vector3::zeros(),
        &ShootingSettings::default(),
    );
    assert!(matches!(
        zero_time,
        Err(ModelError::InvalidInput {
            field: "swing_time_s",
            ..
        })
    ));
}

#[test]
fn rk4_agrees_with_the_adaptive_integrator() {
    let w = walker(SwingParameters::thesis_improved());
    let b = thesis_boundary(0.40);
    let adaptive = shoot(&w.swing, &b, &b.straight_guess(), &ShootingSettings::default()).unwrap();
    let rk4 = ShootingSettings {
        integrator: IntegratorSettings {
            method: Method::Rk4 { step_s: 1e-3 },
            ..Default::default()
        },
        ..Default::default()
    };
    let fixed = shoot(&w.swing, &b, &b.straight_guess(), &rk4).unwrap();
    assert!((adaptive.initial_rates - fixed.initial_rates).amax() < 1e-6);
}

#[test]
fn acceleration_jacobian_matches_finite_differences() {
    let w = walker(SwingParameters::thesis_improved());
    let x = SwingState::start(Vector3::new(0.1, -0.3, -0.8), Vector3::new(-1.3, 3.1, 1.7));
    let d = w.swing.derivative(&x, true);
    // With dq = 0 and dv = I at the start, dv' is exactly d(accel)/dv.
    let h = 1e-6;
    let mut fd = SMatrix::<f64, 3, 3>::zeros();
    for j in 0..3 {
        let mut e = Vector3::zeros();
        e[j] = h;
        let ap = w.swing.accelerations(&x.q, &(x.v + e)).unwrap();
        let am = w.swing.accelerations(&x.q, &(x.v - e)).unwrap();
        fd.set_column(j, &((ap - am) / (2.0 * h)));
    }
    assert!((fd - d.dv).amax() < 1e-6, "{fd} vs {}", d.dv);
    // And d(accel)/dq through a state whose sensitivities pick out the angles.
    let mut y = x;
    y.dq = SMatrix::identity();
    y.dv = SMatrix::zeros();
    let dy = w.swing.derivative(&y, true);
    for j in 0..3 {
        let mut e = Vector3::zeros();
        e[j] = h;
        let ap = w.swing.accelerations(&(x.q + e), &x.v).unwrap();
        let am = w.swing.accelerations(&(x.q - e), &x.v).unwrap();
        fd.set_column(j, &((ap - am) / (2.0 * h)));
    }
    assert!((fd - dy.dv).amax() < 1e-5, "{fd} vs {}", dy.dv);
    // The angle block of the state sensitivities starts at the identity: the same Jacobian.
    let t = w.swing.tangent_derivative(&TangentState::start(x.q, x.v));
    assert!((t.dv_q0 - dy.dv).amax() < 1e-12 && (t.swing.dv - d.dv).amax() < 1e-12);
}

#[test]
fn interpolated_tangents_match_the_variational_solution_between_knots() {
    // A converged shot's dense sensitivities at times between the integrator's knots, against
    // the variational equations integrated straight to that time (whose end values the test
    // above checks against finite differences of the flow).
    let w = walker(SwingParameters::thesis_improved());
    let b = Boundary {
        start: Vector3::new(10.0, -9.4, -55.0) * DEG,
        target: Vector3::new(-20.0, 20.0, 20.0) * DEG,
        duration: 0.4,
    };
    let settings = ShootingSettings {
        integrator: tight(1e-12),
        ..Default::default()
    };
    let shot = shoot(&w.swing, &b, &b.straight_guess(), &settings).unwrap();
    let replay = replay_with_tangents(&w.swing, &shot, &settings.integrator).unwrap();
    // The replay takes the shot's own steps: the same swing, bit for bit.
    assert_eq!(replay.trajectory.knots().len(), shot.trajectory.knots().len());
    for (r, k) in replay.trajectory.knots().iter().zip(shot.trajectory.knots()) {
        assert_eq!(
            (r.t, r.x.swing.q, r.x.swing.v, r.dx.swing.v),
            (k.t, k.x.q, k.x.v, k.dx.v)
        );
    }
    let flow = TangentFlow { swing: &w.swing };
    for t in [0.013, 0.1234, 0.2718, 0.39] {
        let direct = integrate(
            &flow,
            &tight(1e-13),
            0.0,
            TangentState::start(b.start, shot.initial_rates),
            t,
            None,
        )
        .unwrap()
        .x;
        let tangent = replay.trajectory.tangent_at(t).unwrap();
        let truth = direct.tangent();
        // Quintic Hermite between DOP853 steps: the rate blocks (its derivative) are one order
        // less accurate than the angle blocks, as the rates are.
        for (what, got, want, tol) in [
            ("q_q0", tangent.q_q0, truth.q_q0, 1e-8),
            ("q_v0", tangent.q_v0, truth.q_v0, 1e-8),
            ("v_q0", tangent.v_q0, truth.v_q0, 1e-6),
            ("v_v0", tangent.v_v0, truth.v_v0, 1e-6),
        ] {
            let err = (got - want).amax() / (1.0 + want.amax());
            assert!(err < tol, "t {t} {what}: relative error {err:.2e}");
        }
    }
    // At the end the dense tangent is the integrated one.
    let end = replay.trajectory.tangent_at(0.4).unwrap();
    assert!((end.q_q0 - replay.end.dq_q0).amax() < 1e-12 && (end.v_v0 - replay.end.swing.dv).amax() < 1e-12);
}
