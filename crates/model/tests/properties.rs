//! Property tests over wide, partly absurd ranges of bodies, parameters, boundary angles and
//! swing times: the model returns a finite, physically consistent step or a typed error, never a
//! panic, NaN or infinity.

use gait_model::body::Body;
use gait_model::impact::HeelStrike;
use gait_model::shooting::{Boundary, CreepSettings, ShootingSettings};
use gait_model::step::solve_step;
use gait_model::walker::{SwingParameters, Walker};
use nalgebra::Vector3;
use proptest::prelude::*;

const DEG: f64 = std::f64::consts::PI / 180.0;

fn cases() -> u32 {
    std::env::var("GAIT_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(48)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn a_step_is_consistent_or_an_error(
        // Mostly valid inputs, so most cases reach the physics; one in five is absurd.
        height in prop_oneof![4 => 1.0f64..2.2, 1 => 0.2f64..3.5],
        mass in prop_oneof![4 => 30.0f64..150.0, 1 => 0.5f64..400.0],
        k in prop_oneof![4 => prop::array::uniform3(0.0f64..0.95), 1 => prop::array::uniform3(0.0f64..1.2)],
        b in prop_oneof![4 => 0.0f64..3.0, 1 => -0.1f64..3.0],
        c in prop_oneof![4 => 0.0f64..3.0, 1 => -0.1f64..3.0],
        start in prop_oneof![3 => prop::array::uniform3(-25.0f64..25.0).prop_map(|d| [10.0 + d[0] * 0.4, -9.4 + d[1], -55.0 + d[2]]),
                             1 => prop::array::uniform3(-120.0f64..120.0)],
        target in prop_oneof![3 => prop::array::uniform3(-10.0f64..10.0).prop_map(|d| [-22.0 + d[0], 22.0 + d[1], 22.0 + d[2]]),
                              1 => prop::array::uniform3(-120.0f64..120.0)],
        duration in prop_oneof![3 => 0.2f64..0.6, 1 => -0.1f64..1.5],
        model in 0usize..3,
    ) {
        let Ok(body) = Body::from_height_mass(height, mass) else { return Ok(()) };
        let params = SwingParameters { anti_gravity: k, hip_friction: b, knee_friction: c, gravity: 9.81, hip_spring: 0.0 };
        let Ok(walker) = Walker::new(body, params) else {
            // Rejected only for a parameter out of range.
            prop_assert!(k.iter().any(|x| *x >= 1.0) || b < 0.0 || c < 0.0);
            return Ok(());
        };
        let boundary = Boundary {
            start: Vector3::from(start) * DEG,
            target: Vector3::from(target) * DEG,
            duration,
        };
        let model = [HeelStrike::Transfer, HeelStrike::DoubleSupport, HeelStrike::ThesisEuclidean][model];
        let creep = CreepSettings { min_step_s: 5e-3, ..Default::default() };
        let settings = ShootingSettings { max_iterations: 20, ..Default::default() };
        let guess = if duration > 0.0 { boundary.straight_guess() } else { Vector3::zeros() };
        let solved = solve_step(&walker, &boundary, model, &guess, &settings, &creep);
        if std::env::var_os("GAIT_SHARE").is_some() {
            eprintln!("SHARE reached {}", solved.is_ok());
        }
        if let Ok(step) = solved {
            let l = step.ledger;
            let all = [l.friction, l.knee_lock, l.heel_strike, l.muscle_work, l.closure, l.initial_energy,
                l.initial_kinetic, l.final_energy, l.swing_leg_initial_kinetic, l.swing_launch, l.total_loss,
                l.anti_gravity_positive_work];
            prop_assert!(all.iter().all(|x| x.is_finite()), "{l:?}");
            prop_assert!((step.shot.end.q - boundary.target).amax() < settings.tolerance);
            prop_assert!(l.friction >= 0.0 && l.knee_lock >= -1e-9 * l.initial_energy.abs().max(1.0));
            if model != HeelStrike::ThesisEuclidean {
                prop_assert!(l.heel_strike >= -1e-9 * l.initial_energy.abs().max(1.0), "{model:?} created energy: {l:?}");
            }
            // The ledger closes to the integrator's tolerance, relative to the energies involved.
            let scale = 1.0 + l.initial_energy.abs() + l.initial_kinetic;
            prop_assert!(l.closure < 1e-7 * scale, "closure {} of {scale}", l.closure);
            // Each link's positive part bounds its net work, so their sum bounds the net muscle work.
            prop_assert!(l.anti_gravity_positive_work >= l.muscle_work.max(0.0) - 1e-6 * scale, "{l:?}");
            for x in step.heel_strike().expect("a section-5 heel strike").after.iter().chain(step.knee_lock.after.iter()) {
                prop_assert!(x.is_finite());
            }
        }
    }
}
