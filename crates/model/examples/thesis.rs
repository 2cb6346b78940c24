use gait_model::body::Body;
use gait_model::impact::HeelStrike;
use gait_model::shooting::*;
use gait_model::step::solve_step;
use gait_model::walker::*;
use nalgebra::Vector3;
fn main() {
    let d = std::f64::consts::PI / 180.0;
    for params in [SwingParameters::free(), SwingParameters::thesis_improved()] {
        let w = Walker::new(Body::from_height_mass(1.75, 70.0).unwrap(), params).unwrap();
        for t in [0.25, 0.3, 0.35, 0.4] {
            let b = Boundary {
                start: Vector3::new(10.0, -9.4, -55.0) * d,
                target: Vector3::new(-22.02, 22.02, 22.02) * d,
                duration: t,
            };
            let st = std::time::Instant::now();
            let r = shoot(&w.swing, &b, &b.straight_guess(), &ShootingSettings::default());
            let el = st.elapsed();
            match r {
                Ok(s) => println!(
                    "T={t} ok iters {} evals {} rates {:?} {:?}",
                    s.newton_iterations(),
                    s.rhs_evaluations,
                    (s.initial_rates / d).as_slice(),
                    el
                ),
                Err(e) => println!("T={t} err {e}"),
            }
            for hs in [
                HeelStrike::Transfer,
                HeelStrike::DoubleSupport,
                HeelStrike::ThesisEuclidean,
            ] {
                if let Ok(st) = solve_step(
                    &w,
                    &b,
                    hs,
                    &b.straight_guess(),
                    &ShootingSettings::default(),
                    &CreepSettings::default(),
                ) {
                    println!("  {:?} creep {} ledger {:?}", hs, st.creep.len(), st.ledger);
                }
            }
        }
    }
}
