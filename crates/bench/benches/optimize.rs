//! One full optimisation at 1.3 m/s (improved model, fixed-fraction timing, thesis cost), with
//! exact gradients and with central differences (before issue 15) in the same run.

use criterion::{criterion_group, criterion_main, Criterion};
use gait_model::body::Body;
use gait_model::impact::HeelStrike;
use gait_model::shooting::ShootingSettings;
use gait_model::walker::{SwingParameters, Walker};
use gait_optim::cost::CostModel;
use gait_optim::gait::{FixedFraction, GaitProblem, GaitState, Gradients, Timing};
use gait_optim::optimum::{optimize, OptimizeSettings};

fn optimisation(c: &mut Criterion) {
    let make = |gradients: Gradients| {
        let walker = Walker::new(Body::wbds_young_adult().unwrap(), SwingParameters::thesis_improved()).unwrap();
        let timing = Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 });
        GaitProblem::new(
            walker,
            1.3,
            timing,
            HeelStrike::Transfer,
            CostModel::thesis(),
            ShootingSettings::default(),
        )
        .unwrap()
        .with_gradients(gradients)
    };
    let mut group = c.benchmark_group("optimize");
    group.sample_size(20);
    for gradients in [Gradients::Exact, Gradients::CentralDifferences] {
        let o = optimize(
            &make(gradients),
            &mut GaitState::default(),
            &OptimizeSettings::default(),
            &[],
        );
        eprintln!(
            "{}: status {}, cost {:.9} J/m, {} step evaluations (shooting solves), {} SQP iterations",
            gradients.name(),
            o.status,
            o.gait.as_ref().map_or(f64::NAN, |g| g.cost_per_m),
            o.evaluations,
            o.sqp_iterations
        );
        group.bench_function(format!("gait at 1.3 m/s, {} gradients", gradients.name()), |b| {
            b.iter(|| {
                optimize(
                    &make(gradients),
                    &mut GaitState::default(),
                    &OptimizeSettings::default(),
                    &[],
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, optimisation);
criterion_main!(benches);
