//! The periodic step's physics (MODEL.md sections 9 and 11) against independent truths: the
//! path's end configurations, its derivatives against finite differences, the point-mass
//! collision limit of the heel strike onto double support, energy conservation without friction
//! or push-off, static equilibrium of the ground reactions, and the energy balance of whole
//! steps; for the pre-emptive push-off both point-mass limits (Kuo 2002), converging as the legs
//! lose mass, the impulse's work equal to the kinetic energy it adds, the energy balance of steps
//! with an impulse, and no impulse, no change.

use gait_model::body::Body;
use gait_model::double_support::{land, simulate, solve, PathMemo, PushOffSolve, RearLegPath};
use gait_model::energy::PositiveWork;
use gait_model::integrate::IntegratorSettings;
use gait_model::shooting::{solve as shoot, Boundary, CreepSettings, CreepStep, ShootingSettings, Shot};
use gait_model::step::{complete_periodic_step, Step};
use gait_model::walker::{SwingParameters, Walker, SHANK, STANCE, THIGH};
use nalgebra::{Vector3, Vector5};

fn walker(parameters: SwingParameters) -> Walker {
    let body = Body::wbds_young_adult().unwrap().with_stance_leg_from_thigh_and_shank();
    Walker::new(body, parameters).unwrap()
}

/// A step of length 0.7 m with toe-off stance angle 0.12 rad, and its path.
fn path(w: &Walker) -> (RearLegPath, Vector3<f64>, f64) {
    let step = 0.7;
    let toe_off = w.toe_off_angles(0.12, step).unwrap();
    (RearLegPath::new(&w.body, step, &toe_off).unwrap(), toe_off, step)
}

/// The swing of a step of length `step` (m), toe-off stance angle `theta` (rad) and duration
/// `duration` (s), solved by shooting.
/// The periodic step of the converged swing `(shot, creep)` of design `(step, impulse)` (m, N s):
/// the push-off solved adaptively with `integrator`, the whole ledger.
fn complete(
    w: &Walker,
    (shot, creep): (Shot<3>, Vec<CreepStep<3>>),
    design: (f64, f64),
    integrator: &IntegratorSettings,
) -> Result<Step, gait_model::error::ModelError> {
    let how = PushOffSolve::adaptive(0.0, integrator);
    complete_periodic_step(w, shot, creep, design, &how, PositiveWork::Integrated)
}

fn swing(w: &Walker, step: f64, theta: f64, duration: f64) -> (Shot<3>, Vec<CreepStep<3>>) {
    let boundary = Boundary {
        start: w.toe_off_angles(theta, step).unwrap(),
        target: w.heel_strike_angles(step).unwrap(),
        duration,
    };
    shoot(
        &w.swing,
        &boundary,
        &boundary.straight_guess(),
        &ShootingSettings::default(),
        &CreepSettings::default(),
    )
    .unwrap()
}

#[test]
fn the_path_starts_with_the_flat_foot_and_ends_at_the_toe_off_configuration() {
    let w = walker(SwingParameters::thesis_improved());
    let (p, toe_off, step) = path(&w);
    let start = p.at(p.landing_angle).unwrap();
    let s = (step / (2.0 * w.body.leg_length())).asin();
    // Heel strike: the rear leg is the old stance leg, straight at -s+, its foot flat.
    assert!((start.q - Vector3::new(s, -s, -s)).amax() < 1e-12, "{:?}", start.q);
    assert!(start.foot_angle.abs() < 1e-12 && start.rear_heel_height.abs() < 1e-12);
    // Toe-off: the configuration of MODEL.md section 6, the foot perpendicular to the shank.
    let end = p.at(p.toe_off_angle).unwrap();
    assert!((end.q - toe_off).amax() < 1e-12, "{:?} vs {toe_off:?}", end.q);
    assert!((end.foot_angle - toe_off[SHANK]).abs() < 1e-12);
    // In between the heel is off the ground and the knee flexes monotonically.
    for k in 1..20 {
        let a = p
            .at(p.landing_angle - (p.landing_angle - p.toe_off_angle) * k as f64 / 20.0)
            .unwrap();
        assert!(a.rear_heel_height > 0.0 && a.q[THIGH] - a.q[SHANK] > 0.0, "{a:?}");
        assert!(a.closure_margin > 0.0);
    }
}

#[test]
fn path_derivatives_match_finite_differences() {
    let w = walker(SwingParameters::thesis_improved());
    let (p, _, _) = path(&w);
    let h = 1e-5;
    for k in 1..10 {
        let s = p.landing_angle - (p.landing_angle - p.toe_off_angle) * k as f64 / 10.0;
        let (a, lo, hi) = (p.at(s).unwrap(), p.at(s - h).unwrap(), p.at(s + h).unwrap());
        let g = (hi.q - lo.q) / (2.0 * h);
        let hh = (hi.q - 2.0 * a.q + lo.q) / (h * h);
        assert!((a.g - g).amax() < 1e-8, "G {:?} vs {g:?}", a.g);
        assert!((a.h - hh).amax() < 1e-4, "H {:?} vs {hh:?}", a.h);
        assert_eq!(a.g[STANCE], 1.0);
    }
}

/// A body whose legs weigh 1 g per segment (the smallest mass a body may have) and whose upper
/// body weighs `upper_kg` at the hip.
fn point_mass_body(upper_kg: f64) -> Body {
    let mut b = Body::wbds_young_adult().unwrap();
    b.thigh_mass = 1e-3;
    b.shank_mass = 1e-3;
    b.thigh_inertia = 0.0;
    b.shank_inertia = 0.0;
    b.upper_body_mass = upper_kg;
    b.with_stance_leg_from_thigh_and_shank()
}

#[test]
fn heel_strike_onto_double_support_tends_to_the_point_mass_collision_as_the_legs_lose_mass() {
    // Leg mass / total mass 8e-5, then 8e-6: the relative error falls with it.
    for (upper, tolerance) in [(50.0, 1e-3), (500.0, 1e-4)] {
        heel_strike_matches_the_point_mass_collision(upper, tolerance);
    }
}

fn heel_strike_matches_the_point_mass_collision(upper: f64, tolerance: f64) {
    let w = Walker::new(point_mass_body(upper), SwingParameters::free()).unwrap();
    for (step, rate) in [(0.5, -1.2), (0.7, -1.6), (0.9, -2.1)] {
        let toe_off = w
            .toe_off_angles(0.6 * (step / (2.0 * w.body.leg_length())).asin(), step)
            .unwrap();
        let p = RearLegPath::new(&w.body, step, &toe_off).unwrap();
        let alpha = p.landing_angle;
        let l = w.body.leg_length();
        // The old stance leg at -alpha turning at `rate`: the hip moves perpendicular to it.
        let theta = -alpha;
        let before = Vector5::new(-l * theta.cos() * rate, -l * theta.sin() * rate, rate, 3.0, 3.0);
        let landing = land(&w, &p, &before, 0.0).unwrap();
        let v = l * rate.abs();
        let expected = 0.5 * w.body.total_mass() * v * v * (2.0 * alpha).sin().powi(2);
        assert!(
            (landing.loss - expected).abs() < tolerance * expected,
            "S = {step}: loss {} vs point-mass collision {expected}",
            landing.loss
        );
        // The hip keeps the part of its velocity perpendicular to the new stance leg.
        assert!((landing.hip_velocity_after.norm() - v * (2.0 * alpha).cos()).abs() < tolerance * v);
    }
}

#[test]
fn heel_strike_onto_double_support_never_creates_energy_and_lands_on_the_reduced_motion() {
    let w = walker(SwingParameters::thesis_improved());
    let (p, _, _) = path(&w);
    let s = p.landing_angle;
    let q = Vector3::new(-s, s, s);
    // Pre-impact states of the locked walker with arbitrary rates.
    for (i, rates) in [(-1.5, 2.0, 2.0), (-0.4, -1.0, -1.0), (0.8, 5.0, 5.0), (-2.5, 0.3, 0.3)]
        .into_iter()
        .enumerate()
    {
        let v = Vector3::new(rates.0, rates.1, rates.2);
        let before = w.floating_velocity(&q, &v);
        let landing = land(&w, &p, &before, 0.0).unwrap();
        assert!(landing.loss >= -1e-12, "case {i}: loss {}", landing.loss);
        let kinetic = w.swing.kinetic_energy(&q, &v);
        assert!((landing.kinetic_before - kinetic).abs() < 1e-9 * kinetic, "case {i}");
        // The energy left is the reduced motion's kinetic energy 1/2 m(s+) s'^2 in the 3-link
        // metric with B as the stance leg: the two mass matrices agree on the path.
        let start = p.at(s).unwrap();
        let after = w.swing.kinetic_energy(&start.q, &(start.g * landing.rate));
        assert!((kinetic - landing.loss - after).abs() < 1e-9 * kinetic, "case {i}");
    }
}

#[test]
fn without_friction_or_push_off_double_support_conserves_energy() {
    let w = walker(SwingParameters {
        hip_friction: 0.0,
        knee_friction: 0.0,
        ..SwingParameters::thesis_improved()
    });
    let (p, _, _) = path(&w);
    let integrator = IntegratorSettings::default();
    let mut knots = Vec::new();
    let rate = -1.4;
    let run = simulate(&w, &p, rate, 0.0, &integrator, None, Some(&mut knots)).unwrap();
    let (a, b) = (p.at(p.landing_angle).unwrap(), p.at(p.toe_off_angle).unwrap());
    let e0 = w.swing.effective_energy(&a.q, &(a.g * rate));
    let e1 = w.swing.effective_energy(&b.q, &(b.g * run.x.rate()));
    assert!((e1 - e0).abs() < 1e-9 * e0.abs(), "effective energy {e0} -> {e1}");
    assert_eq!(run.x.friction, 0.0);
    // Along the way too.
    for k in knots.iter().step_by(3) {
        let q = p.at(p.landing_angle - k.t).unwrap();
        let e = w.swing.effective_energy(&q.q, &(q.g * k.x.rate()));
        assert!((e - e0).abs() < 1e-9 * e0.abs(), "at u = {}: {e} vs {e0}", k.t);
    }
    // With the push-off solved for a target rate, its work is the effective energy's change.
    let landing = land(
        &w,
        &p,
        &w.floating_velocity(
            &Vector3::new(-p.landing_angle, p.landing_angle, p.landing_angle),
            &Vector3::new(-1.6, 1.0, 1.0),
        ),
        0.0,
    )
    .unwrap();
    let ds = solve(&w, &p, landing, -1.2, &PushOffSolve::adaptive(0.0, &integrator)).unwrap();
    assert!((ds.end_rate + 1.2).abs() < 1e-10);
    let change =
        w.swing.effective_energy(&b.q, &(b.g * ds.end_rate)) - w.swing.effective_energy(&a.q, &(a.g * landing.rate));
    assert!(
        (ds.push_off_work - change).abs() < 1e-8 * change.abs().max(1.0),
        "{} vs {change}",
        ds.push_off_work
    );
}

#[test]
fn periodic_steps_balance_their_energy() {
    let integrator = IntegratorSettings::default();
    for parameters in [SwingParameters::free(), SwingParameters::thesis_improved()] {
        let w = walker(parameters);
        for (step, theta, duration) in [(0.65, 0.1, 0.4), (0.75, 0.15, 0.38), (0.55, 0.05, 0.42)] {
            let (shot, creep) = swing(&w, step, theta, duration);
            let s = complete(&w, (shot, creep), (step, 0.0), &integrator).unwrap();
            let end = s.periodic().unwrap();
            let l = &end.ledger;
            let scale = l.supplied.abs() + l.dissipated.abs() + s.ledger.initial_energy.abs();
            assert!(l.balance_residual.abs() < 1e-8 * scale, "{parameters:?} {step}: {l:?}");
            assert!(l.double_support_closure < 1e-8 * scale);
            assert!(s.ledger.heel_strike >= 0.0 && l.friction_double_support >= 0.0);
            assert!((end.phase.end_rate - s.shot.initial_rates[STANCE]).abs() < 1e-9);
            assert!(end.phase.duration > 0.0);
            // Equal k on every link: no net muscle work over the step (the configuration repeats).
            if parameters.anti_gravity.iter().all(|&k| k == parameters.anti_gravity[0]) {
                assert!(l.anti_gravity_step.abs() < 1e-9 * scale);
            }
            // Mid-way through double support the hip moves forward, part of the way in time.
            let span = end.phase.path.landing_angle - end.phase.path.toe_off_angle;
            let mid = end.phase.sample(&w, 0.5 * span).unwrap();
            assert!(
                mid.rate < 0.0 && mid.time > 0.0 && mid.time < end.phase.duration,
                "{mid:?}"
            );
        }
    }
}

/// The improved walker's periodic step of 0.7 m from 0.12 rad in 0.4 s, with its walker.
fn reference_step(integrator: &IntegratorSettings) -> (Walker, Step) {
    let w = walker(SwingParameters::thesis_improved());
    let (step, theta, duration) = (0.7, 0.12, 0.4);
    let (shot, creep) = swing(&w, step, theta, duration);
    let s = complete(&w, (shot, creep), (step, 0.0), integrator).unwrap();
    (w, s)
}

#[test]
fn double_support_replayed_on_its_own_mesh_is_the_same_phase_and_smooth_nearby() {
    let integrator = IntegratorSettings::default();
    let (w, s) = reference_step(&integrator);
    let phase = &s.periodic().unwrap().phase;
    let mesh = phase.mesh();
    assert!(mesh[0] == 0.0 && mesh[mesh.len() - 1] == 1.0 && mesh.windows(2).all(|m| m[1] > m[0]));
    let rate = s.shot.initial_rates[STANCE];
    let replay = |landing_rate: f64| {
        let landing = gait_model::double_support::Landing {
            rate: landing_rate,
            ..phase.landing
        };
        solve(
            &w,
            &phase.path,
            landing,
            rate,
            &PushOffSolve {
                mesh: Some(&mesh),
                ..PushOffSolve::adaptive(phase.friction, &integrator)
            },
        )
        .unwrap()
    };
    let same = replay(phase.landing.rate);
    for (a, b) in [
        (same.duration, phase.duration),
        (same.push_off_force, phase.push_off_force),
        (same.friction, phase.friction),
    ] {
        assert!((a - b).abs() <= 1e-13 * b.abs().max(1.0), "{a} vs {b}");
    }
    // On a frozen mesh the push-off force is a smooth function of the landing rate: central
    // differences at two steps agree to second order, where differences of adaptive solves
    // would carry the tolerance's noise divided by the step.
    let d = |h: f64| {
        (replay(phase.landing.rate + h).push_off_force - replay(phase.landing.rate - h).push_off_force) / (2.0 * h)
    };
    let (coarse, fine) = (d(1e-4), d(5e-5));
    assert!((coarse - fine).abs() <= 1e-6 * fine.abs(), "{coarse} vs {fine}");
}

#[test]
fn double_support_solved_through_a_shared_memo_is_the_phase_solved_afresh() {
    // The memo replays the first integration's mesh and path samples for every later solve of
    // the same design; its error control must send a solution the mesh does not fit back to
    // adaptive steps, so each solve still meets the tolerance on its own.
    let integrator = IntegratorSettings::default();
    let (w, s) = reference_step(&integrator);
    let phase = &s.periodic().unwrap().phase;
    let base_rate = s.shot.initial_rates[STANCE];
    let memo = PathMemo::default();
    // Nearby rates first (the mesh fits), then far ones (it must be refused and remade).
    for (landing_shift, rate_shift) in [(0.0, 0.0), (1e-3, -2e-3), (-0.05, 0.04), (0.2, -0.3), (0.0, 0.0)] {
        let landing = gait_model::double_support::Landing {
            rate: phase.landing.rate + landing_shift,
            ..phase.landing
        };
        let rate = base_rate + rate_shift;
        let fresh = solve(
            &w,
            &phase.path,
            landing,
            rate,
            &PushOffSolve::adaptive(phase.friction, &integrator),
        )
        .unwrap();
        let shared = PushOffSolve {
            memo: Some(&memo),
            ..PushOffSolve::adaptive(phase.friction, &integrator)
        };
        let remembered = solve(&w, &phase.path, landing, rate, &shared).unwrap();
        for (a, b) in [
            (remembered.duration, fresh.duration),
            (remembered.push_off_force, fresh.push_off_force),
            (remembered.friction, fresh.friction),
            (remembered.end_rate, fresh.end_rate),
        ] {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "shift {landing_shift}, {rate_shift}: {a} vs {b}"
            );
        }
        assert!((remembered.end_rate - rate).abs() < 1e-9);
    }
}

#[test]
fn a_body_whose_stance_leg_is_not_its_thigh_and_shank_is_refused() {
    let w = Walker::new(Body::wbds_young_adult().unwrap(), SwingParameters::free()).unwrap();
    assert!(w.body.stance_leg_mismatch().is_some());
    let step = 0.7;
    let (shot, creep) = swing(&w, step, 0.1, 0.4);
    let e = complete(&w, (shot, creep), (step, 0.0), &IntegratorSettings::default()).unwrap_err();
    assert!(e.to_string().contains("body.stance_leg"), "{e}");
}

/// The path of a step of `step` m (toe-off at 0.6 of the landing angle) and the floating-base
/// velocity of the old stance leg at `-alpha` turning at `rate` rad/s, its ankle at rest.
fn heel_strike_state(w: &Walker, step: f64, rate: f64) -> (RearLegPath, Vector5<f64>) {
    let l = w.body.leg_length();
    let toe_off = w.toe_off_angles(0.6 * (step / (2.0 * l)).asin(), step).unwrap();
    let p = RearLegPath::new(&w.body, step, &toe_off).unwrap();
    let theta = -p.landing_angle;
    let before = Vector5::new(-l * theta.cos() * rate, -l * theta.sin() * rate, rate, 3.0, 3.0);
    (p, before)
}

/// The largest relative errors over three steps of `W_pre` against `1/2 M v^2 tan^2 alpha` (the
/// impulse that keeps the hip's speed through heel strike, Kuo's condition, found by bisection)
/// and of `W_push` (no impulse, double support restoring the pendulum's energy) against
/// `1/2 M v^2 sin^2 2 alpha`, of their ratio against `1 / (4 cos^4 alpha)`, and the rear toe's
/// ground impulse at heel strike after Kuo's impulse over `M v` (0 for a point mass).
fn point_mass_errors(upper: f64) -> (f64, f64, f64, f64) {
    let w = Walker::new(point_mass_body(upper), SwingParameters::free()).unwrap();
    let (m, l, g) = (w.body.total_mass(), w.body.leg_length(), w.parameters.gravity);
    let mut worst: (f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.0);
    for (step, rate) in [(0.5, -1.2), (0.7, -1.6), (0.9, -2.1)] {
        let (p, before) = heel_strike_state(&w, step, rate);
        let alpha = p.landing_angle;
        let v = l * rate.abs();
        let speed_after = |impulse: f64| land(&w, &p, &before, impulse).unwrap().hip_velocity_after.norm();
        let (mut lo, mut hi) = (0.0, m * v);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if speed_after(mid) < v {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let kuo = land(&w, &p, &before, 0.5 * (lo + hi)).unwrap();
        let pre = 0.5 * m * v * v * alpha.tan().powi(2);
        // Pi = 0: double support with tau restores the energy the pendulum had before the
        // collision at the toe-off angle (massless legs: no launch, no knee-lock loss).
        let landing = land(&w, &p, &before, 0.0).unwrap();
        let energy_before = 0.5 * m * v * v + m * g * l * alpha.cos();
        let toe_off_rate = -(2.0 * (energy_before - m * g * l * p.toe_off_angle.cos()) / (m * l * l)).sqrt();
        let ds = solve(
            &w,
            &p,
            landing,
            toe_off_rate,
            &PushOffSolve::adaptive(0.0, &IntegratorSettings::default()),
        )
        .unwrap();
        let push = 0.5 * m * v * v * (2.0 * alpha).sin().powi(2);
        let ratio = 1.0 / (4.0 * alpha.cos().powi(4));
        worst.0 = worst.0.max((kuo.impulse_work - pre).abs() / pre);
        worst.1 = worst.1.max((ds.push_off_work - push).abs() / push);
        worst.2 = worst.2.max((kuo.impulse_work / ds.push_off_work - ratio).abs() / ratio);
        // The impulse lifts the ankle and the ground pushes the front sole at heel strike, and
        // the rear toe's share vanishes with the legs' mass.
        assert!(kuo.rear_ankle_vertical_velocity > 0.0, "{kuo:?}");
        assert!(kuo.front_impulse > 0.0, "{kuo:?}");
        worst.3 = worst.3.max(kuo.rear_impulse.abs() / (m * v));
    }
    worst
}

#[test]
fn both_point_mass_limits_hold_and_converge_as_the_legs_lose_mass() {
    // Leg mass / total mass 8e-5, then 8e-6: every error falls tenfold with it.
    let heavy = point_mass_errors(50.0);
    let light = point_mass_errors(500.0);
    for (name, a, b) in [
        ("W_pre", heavy.0, light.0),
        ("W_push", heavy.1, light.1),
        ("ratio", heavy.2, light.2),
        ("rear impulse", heavy.3, light.3),
    ] {
        assert!(a < 2e-3 && b < 2e-4, "{name}: {a:e} then {b:e}");
        assert!(b < 0.5 * a.max(1e-12), "{name} does not converge: {a:e} then {b:e}");
    }
}

#[test]
fn the_impulses_work_is_the_kinetic_energy_it_adds_and_never_negative() {
    let w = walker(SwingParameters::thesis_improved());
    for (step, rate, impulse) in [(0.6, -1.3, 5.0), (0.75, -1.8, 20.0), (0.9, -2.2, 40.0)] {
        let (p, before) = heel_strike_state(&w, step, rate);
        let none = land(&w, &p, &before, 0.0).unwrap();
        let pushed = land(&w, &p, &before, impulse).unwrap();
        // `kinetic_before` is the energy just before heel strike, after the impulse.
        let added = pushed.kinetic_before - none.kinetic_before;
        assert!(pushed.impulse_work > 0.0);
        assert!(
            (added - pushed.impulse_work).abs() < 1e-10 * none.kinetic_before,
            "{added} vs {}",
            pushed.impulse_work
        );
        // Quadratic in the impulse: twice the impulse, four times the work.
        let twice = land(&w, &p, &before, 2.0 * impulse).unwrap();
        assert!((twice.impulse_work - 4.0 * pushed.impulse_work).abs() < 1e-10 * twice.impulse_work);
        assert!(pushed.loss >= 0.0);
    }
    let (p, before) = heel_strike_state(&w, 0.7, -1.5);
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let e = land(&w, &p, &before, bad).unwrap_err();
        assert!(e.to_string().contains("push_off_impulse"), "{e}");
    }
}

#[test]
fn steps_with_an_impulse_balance_their_energy_and_without_one_are_unchanged() {
    let integrator = IntegratorSettings::default();
    // Pseudo-random steps: a fixed linear congruential sequence, so the test is reproducible.
    let mut seed: u64 = 20261217;
    let mut next = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for parameters in [SwingParameters::free(), SwingParameters::thesis_improved()] {
        let w = walker(parameters);
        for _ in 0..4 {
            let (step, theta, duration) = (0.55 + 0.2 * next(), 0.05 + 0.1 * next(), 0.38 + 0.05 * next());
            let impulse = 30.0 * next();
            let solved = || swing(&w, step, theta, duration);
            let (shot, creep) = solved();
            let s = complete(&w, (shot, creep), (step, impulse), &integrator).unwrap();
            let end = s.periodic().unwrap();
            let l = &end.ledger;
            let scale = l.supplied.abs() + l.dissipated.abs() + s.ledger.initial_energy.abs();
            // W_pre + W_push + W_launch + W_k = E_kneelock + E_heelstrike + friction.
            assert!(l.balance_residual.abs() < 1e-8 * scale, "{parameters:?} {step}: {l:?}");
            assert!(l.pre_emptive_push_off > 0.0 && l.pre_emptive_push_off == end.phase.landing.impulse_work);
            assert!((end.phase.end_rate - s.shot.initial_rates[STANCE]).abs() < 1e-9);
            // No impulse: the after-heel-strike step, bit for bit.
            let (shot, creep) = solved();
            let zero = complete(&w, (shot, creep), (step, 0.0), &integrator).unwrap();
            let (shot, creep) = solved();
            let same = complete(&w, (shot, creep), (step, 0.0), &integrator).unwrap();
            assert_eq!(zero, same);
            let z = zero.periodic().unwrap();
            assert_eq!(z.ledger.pre_emptive_push_off, 0.0);
            assert_eq!(z.phase.landing.rear_ankle_vertical_velocity, 0.0);
        }
    }
}
