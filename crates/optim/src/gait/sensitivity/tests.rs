//! The sensitivities' local maps against the evaluation they start from.

use super::*;
use crate::cost::CostModel;
use crate::gait::{FixedFraction, GaitState, Periodic, Timing};
use gait_model::body::Body;
use gait_model::shooting::ShootingSettings;
use gait_model::walker::{SwingParameters, Walker};

#[test]
fn the_local_maps_reproduce_the_evaluation_exactly() {
    let walker = Walker::new(Body::example_adult().unwrap(), SwingParameters::thesis_improved()).unwrap();
    let p = GaitProblem::new(
        walker,
        1.3,
        Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 }),
        HeelStrike::Transfer,
        CostModel::thesis(),
        ShootingSettings::default(),
    )
    .unwrap();
    let x = DVector::from_vec(vec![0.7, 0.2]);
    let state = &mut GaitState::default();
    let e = p.evaluate_gait(state, &x).unwrap();
    // The replay with the state's sensitivities takes the shot's own steps: the same swing.
    let replay = replay_with_tangents(&p.walker.swing, &e.step.shot, &p.shooting.integrator).unwrap();
    assert_eq!(
        (replay.end.swing.q, replay.end.swing.v),
        (e.step.shot.end.q, e.step.shot.end.v)
    );
    let shared = p.shared(&e, &replay, state.sampling()).unwrap();
    // The samples the derivatives start from are the evaluation's own, from either trajectory.
    let times = state.sampling().swing_times(e.gait.swing_time);
    for (s, &t) in shared.samples.iter().zip(&times) {
        let (q, v, _) = e.step.shot.trajectory.at(t).unwrap();
        assert_eq!((s.0, s.1), (q, v));
    }
    let values = p
        .local_values(&p.local(&x, &e, &shared), None, state.sampling())
        .unwrap();
    assert_eq!(values[0], e.cost_per_m);
    assert_eq!(values.rows(1, e.path.len()).into_owned(), e.path);
}

#[test]
fn the_periodic_local_map_replays_double_support_and_closes_the_period() {
    let terms = vec![CostTerm::PushOff, CostTerm::ToeOffLaunch, CostTerm::Friction];
    let p = crate::gait::test_problem(
        Timing::Periodic(Periodic::default()),
        CostModel::new(terms, None).unwrap(),
    );
    let x = DVector::from_vec(vec![0.7, 0.15]);
    let state = &mut GaitState::default();
    let e = p.evaluate_gait(state, &x).unwrap();
    let replay = replay_with_tangents(&p.walker.swing, &e.step.shot, &p.shooting.integrator).unwrap();
    let shared = p.shared(&e, &replay, state.sampling()).unwrap();
    let phase = &e.step.periodic().unwrap().phase;
    let base = DoubleSupportBase {
        mesh: phase.mesh(),
        friction: phase.friction,
    };
    let values = p
        .local_values(&p.local(&x, &e, &shared), Some(&base), state.sampling())
        .unwrap();
    let n = e.path.len();
    // Double support on its own steps is the evaluation's (to rounding: the mesh is stored
    // as fractions of the span), and the period's residual is the root solve's.
    assert!((values[0] - e.cost_per_m).abs() <= 1e-12 * e.cost_per_m.abs());
    let worst = (values.rows(1, n) - &e.path).amax();
    assert!(worst <= 1e-9, "{worst}");
    let period = x[0] / p.speed;
    assert!(
        values[1 + n].abs() <= 2.0 * p.shooting.tolerance * period,
        "{}",
        values[1 + n]
    );
}
