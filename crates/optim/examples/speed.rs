use gait_model::body::Body;
use gait_model::impact::HeelStrike;
use gait_model::shooting::ShootingSettings;
use gait_model::walker::{SwingParameters, Walker};
use gait_optim::cost::CostTerm;
use gait_optim::gait::{GaitProblem, Timing};
use gait_optim::optimum::{optimize, OptimizeSettings};
fn main() {
    let v: f64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(1.3);
    for timing in [
        Timing::MochonMcmahon,
        Timing::HipTravel,
        Timing::FixedFraction { swing_fraction: 0.8 },
    ] {
        for params in [SwingParameters::free(), SwingParameters::thesis_improved()] {
            let w = Walker::new(Body::from_height_mass(1.75, 70.0).unwrap(), params).unwrap();
            let p = GaitProblem::new(
                w,
                v,
                timing,
                HeelStrike::Transfer,
                CostTerm::THESIS.to_vec(),
                ShootingSettings::default(),
            )
            .unwrap();
            let t = std::time::Instant::now();
            let o = optimize(&p, &OptimizeSettings::default(), &[]);
            println!(
                "{:?} {:?}: {} S={:?} T={:?} cost={:?} active={:?} kkt={:?} evals={} it={} {:?}",
                timing.name(),
                params.anti_gravity,
                o.status,
                o.step_length_m,
                o.swing_time_s,
                o.cost_per_m,
                o.active_constraints,
                o.kkt_residual,
                o.evaluations,
                o.sqp_iterations,
                t.elapsed()
            );
            println!(
                "   margins {:?}",
                o.margins
                    .iter()
                    .map(|m| (m.name, m.value, m.time_s))
                    .collect::<Vec<_>>()
            );
            if timing == Timing::MochonMcmahon {
                for s in [0.4, 0.6, 0.8] {
                    match p.evaluate_gait(&nalgebra::DVector::from_element(1, s)) {
                        Ok(e) => println!(
                            "   S={s} T={} margins {:?} minh {:?}",
                            e.gait.swing_time,
                            e.margins
                                .iter()
                                .map(|m| (m.name, m.value, m.time_s))
                                .collect::<Vec<_>>(),
                            e.min_foot_height
                        ),
                        Err(err) => println!("   S={s} err {err}"),
                    }
                }
            }
        }
    }
}
#[allow(dead_code)]
fn probe() {}
