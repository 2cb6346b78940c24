//! The thesis example (toe-off (10, -9.4, -55) deg, heel strike (-22.02, 22.02, 22.02) deg,
//! T = 0.40 s, tolerance 1e-10 rad): one shooting solve of the improved model from the constant-
//! rate guess, the free model's solve with creeping (plain Newton fails there), and one
//! variational integration of the swing.

use criterion::{criterion_group, criterion_main, Criterion};
use gait_model::body::Body;
use gait_model::dynamics::{Flow, SwingState};
use gait_model::integrate::{integrate, IntegratorSettings, Method};
use gait_model::shooting::{shoot, solve, Boundary, CreepSettings, ShootingSettings};
use gait_model::walker::{SwingParameters, Walker};
use nalgebra::Vector3;
use std::hint::black_box;

fn thesis(c: &mut Criterion) {
    let deg = std::f64::consts::PI / 180.0;
    let b = Boundary {
        start: Vector3::new(10.0, -9.4, -55.0) * deg,
        target: Vector3::new(-22.02, 22.02, 22.02) * deg,
        duration: 0.40,
    };
    // The run files' convention: shooting tolerance 1e-10 rad, integrator at a tenth of it.
    let settings = ShootingSettings {
        tolerance: 1e-10,
        integrator: IntegratorSettings {
            method: Method::Adaptive { tolerance: 1e-11 },
            ..Default::default()
        },
        ..Default::default()
    };
    let body = Body::example_adult().unwrap();
    let improved = Walker::new(body.clone(), SwingParameters::thesis_improved()).unwrap();
    let free = Walker::new(body, SwingParameters::free()).unwrap();
    let shot = shoot(&improved.swing, &b, &b.straight_guess(), &settings).unwrap();
    eprintln!(
        "improved model: {} Newton iterations, {} right-hand-side evaluations per solve",
        shot.newton_iterations(),
        shot.rhs_evaluations
    );
    let (crept, steps) = solve(
        &free.swing,
        &b,
        &b.straight_guess(),
        &settings,
        &CreepSettings::default(),
    )
    .unwrap();
    eprintln!(
        "free model: {} creeping steps, {} right-hand-side evaluations per solve",
        steps.len(),
        crept.rhs_evaluations
    );
    c.bench_function("shoot thesis example, improved model", |bench| {
        bench.iter(|| shoot(&improved.swing, black_box(&b), &b.straight_guess(), &settings).unwrap())
    });
    c.bench_function("solve thesis example, free model (creeping)", |bench| {
        bench.iter(|| {
            solve(
                &free.swing,
                black_box(&b),
                &b.straight_guess(),
                &settings,
                &CreepSettings::default(),
            )
            .unwrap()
        })
    });
    let flow = Flow {
        swing: &improved.swing,
        variational: true,
    };
    c.bench_function("one variational integration, 0.40 s, DOP853 1e-11", |bench| {
        bench.iter(|| {
            integrate(
                &flow,
                &settings.integrator,
                0.0,
                SwingState::start(b.start, shot.initial_rates),
                0.4,
                None,
            )
            .unwrap()
        })
    });
}

criterion_group!(benches, thesis);
criterion_main!(benches);
