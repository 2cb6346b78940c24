//! The optimiser on the gait problem, checked against an exhaustive grid over the same variables.

use gait_model::body::Body;
use gait_model::impact::HeelStrike;
use gait_model::shooting::ShootingSettings;
use gait_model::walker::{SwingParameters, Walker};
use gait_optim::cost::{CostModel, CostTerm};
use gait_optim::gait::{FixedFraction, GaitProblem, GaitState, HipTravel, MochonMcmahon, Timing};
use gait_optim::optimum::{optimize, OptimizeSettings};
use gait_optim::sqp::ConstrainedProblem;
use nalgebra::DVector;

fn problem(speed: f64, timing: Timing) -> GaitProblem {
    problem_with(speed, timing, CostModel::thesis())
}

fn problem_with(speed: f64, timing: Timing, cost: CostModel) -> GaitProblem {
    let walker = Walker::new(Body::wbds_young_adult().unwrap(), SwingParameters::thesis_improved()).unwrap();
    GaitProblem::new(
        walker,
        speed,
        timing,
        HeelStrike::Transfer,
        cost,
        ShootingSettings::default(),
    )
    .unwrap()
}

/// The best feasible point of a grid over step length and stance angle.
fn grid_best(p: &GaitProblem) -> (f64, DVector<f64>) {
    let l = p.walker.body.leg_length();
    let mut best = (f64::INFINITY, DVector::zeros(2));
    let mut state = GaitState::default();
    for i in 0..36 {
        let s = (0.3 + 0.8 * i as f64 / 35.0) * l;
        for j in 0..16 {
            let theta = (-0.3 + 1.3 * j as f64 / 15.0) * (s / (2.0 * l)).asin();
            let x = DVector::from_vec(vec![s, theta]);
            if let Ok(pt) = p.evaluate(&mut state, &x) {
                if pt.violation() <= 1e-9 && pt.objective < best.0 {
                    best = (pt.objective, x);
                }
            }
        }
    }
    best
}

/// The step of a reported gait solved again by the model crate alone: shooting from the
/// reported angles, swing time and initial rates, then the transfer heel strike.
fn solved_again(p: &GaitProblem, g: &gait_optim::optimum::OptimalGait) -> gait_model::step::Step {
    let boundary = gait_model::shooting::Boundary {
        start: g.toe_off,
        target: g.heel_strike,
        duration: g.swing_time,
    };
    gait_model::step::solve_step(
        &p.walker,
        &boundary,
        HeelStrike::Transfer,
        &g.initial_rates,
        &ShootingSettings::default(),
        &Default::default(),
    )
    .unwrap()
}

#[test]
fn the_optimum_beats_an_exhaustive_grid_at_two_speeds() {
    for speed in [1.0, 1.4] {
        let p = problem(speed, Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 }));
        let o = optimize(&p, &mut GaitState::default(), &OptimizeSettings::default(), &[]);
        assert_eq!(o.status.to_string(), "optimal", "{speed} m/s: {}", o.status);
        let cost = o.gait.as_ref().unwrap().cost_per_m;
        let (grid, at) = grid_best(&problem(
            speed,
            Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 }),
        ));
        assert!(grid.is_finite(), "the grid found no feasible gait");
        assert!(
            cost <= grid * (1.0 + 1e-9),
            "{speed} m/s: optimum {cost} J/m worse than grid {grid} J/m at {at}"
        );
        assert!(o.kkt_residual.unwrap() < 1e-4, "KKT residual {:?}", o.kkt_residual);
        // The reported gait, solved again by the model crate alone (shooting from the reported
        // angles and swing time, the transfer heel strike, the ledger): the optimiser's cost is
        // that step's heel-strike, knee-lock and friction losses per metre, and the swing time
        // the closure's 0.8 S / v.
        let s = o.gait.as_ref().unwrap().step_length;
        let step = solved_again(&p, o.gait.as_ref().unwrap());
        let l = &step.ledger;
        let again = (l.heel_strike + l.knee_lock + l.friction) / s;
        assert!((again - cost).abs() < 1e-7 * cost, "{again} vs {cost} J/m");
        assert!((o.gait.as_ref().unwrap().swing_time - 0.8 * s / speed).abs() < 1e-12);
        // Every path constraint holds at the optimum, between the samples too (to the dip
        // tolerance of the refined path check).
        for m in &o.margins {
            assert!(
                m.value > -gait_optim::optimum::DIP_TOLERANCE,
                "{} margin {}",
                m.name,
                m.value
            );
        }
    }
}

/// The optimum of `p`, checked to be optimal with the foot clearance active.
fn optimal_on_the_clearance(p: &GaitProblem) -> gait_optim::optimum::Optimum {
    let o = optimize(p, &mut GaitState::default(), &OptimizeSettings::default(), &[]);
    assert_eq!(o.status.to_string(), "optimal", "{}", o.status);
    assert!(
        o.active_constraints.iter().any(|c| c == "foot_clearance"),
        "{:?}",
        o.active_constraints
    );
    o
}

#[test]
fn an_optimum_on_a_constraint_names_it() {
    // With hip-travel timing the thesis's cost favours the shortest step that clears the
    // ground: the optimum sits on the foot clearance and the double-support bound.
    let o = optimal_on_the_clearance(&problem(1.3, Timing::HipTravel(HipTravel)));
    let clearance = o.margins.iter().find(|m| m.name == "foot_clearance").unwrap();
    assert!(
        clearance.value.abs() < gait_optim::optimum::DIP_TOLERANCE,
        "the active clearance sits at zero: {}",
        clearance.value
    );
}

#[test]
fn an_optimum_on_the_clearance_holds_it_between_samples_and_reports_its_refined_minimum() {
    // At 0.95 m/s with hip-travel timing the thesis's optimum presses the foot onto the ground
    // in mid-swing; with the even samples alone its sole dipped 6.8e-5 m below the ground between
    // two of them. The independent check: the step solved again by the model crate alone,
    // its foot height sampled at 20,001 times.
    let p = problem(0.95, Timing::HipTravel(HipTravel));
    let o = optimal_on_the_clearance(&p);
    let g = o.gait.as_ref().unwrap();
    let step = solved_again(&p, g);
    let height = |k: usize| {
        let t = g.swing_time * k as f64 / 20_000.0;
        let lm = p.walker.landmarks(&step.shot.trajectory.at(t).unwrap().0);
        lm.sole.y.min(lm.toe.y)
    };
    // Mid-swing: away from the toe's lift-off and the sole's landing, which touch the ground.
    let lowest = (2_000..18_000).map(height).fold(f64::INFINITY, f64::min);
    let tolerance = gait_optim::optimum::DIP_TOLERANCE;
    assert!(lowest >= -tolerance, "the sole dips to {lowest} m between samples");
    assert!(
        (g.min_foot_height - lowest).abs() <= 1e-8,
        "min_foot_height {} m against the densely sampled {lowest} m",
        g.min_foot_height
    );
    for m in o.margins.iter().filter(|m| m.time_s.is_some()) {
        assert!(m.value >= -tolerance, "{} = {} {}", m.name, m.value, m.units);
    }
}

/// Kuo's per-distance cost `c M g L (v/S sqrt(L/g))^3 / S` falls with the step length S alone,
/// so raising its coefficient can only lengthen the optimal step (monotone comparative
/// statics: for c1 < c2 and minimisers S1, S2, adding the two optimality inequalities gives
/// (c2 - c1)(h(S2) - h(S1)) <= 0). The optimiser must reproduce that ordering.
#[test]
fn a_larger_kuo_coefficient_never_shortens_the_optimal_step() {
    let timing = Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 });
    let mut terms = CostTerm::THESIS.to_vec();
    terms.push(CostTerm::KuoSwing);
    let steps: Vec<f64> = [0.0, 0.1, 0.3]
        .iter()
        .map(|&c| {
            let p = problem_with(1.3, timing, CostModel::new(terms.clone(), Some(c)).unwrap());
            let o = optimize(&p, &mut GaitState::default(), &OptimizeSettings::default(), &[]);
            assert_eq!(o.status.to_string(), "optimal", "c = {c}");
            o.gait.as_ref().unwrap().step_length
        })
        .collect();
    assert!(steps.windows(2).all(|w| w[1] >= w[0] - 1e-6), "{steps:?}");
    assert!(
        steps[2] > 1.05 * steps[0],
        "the calibrated-size term must matter: {steps:?}"
    );
}

/// The closures that derive the swing time from the hip's travel make its mean swing speed the
/// walking speed exactly; `fixed-fraction` reports how far it is from that. For the first two
/// this is an identity of the closure, so a regression check of the reported formula is all that
/// fits; for `fixed-fraction` the ratio is recomputed from the reported angles and times.
#[test]
fn the_swing_hip_speed_ratio_is_one_where_the_closure_imposes_it() {
    for timing in [Timing::MochonMcmahon(MochonMcmahon), Timing::HipTravel(HipTravel)] {
        let o = optimize(
            &problem(1.0, timing),
            &mut GaitState::default(),
            &OptimizeSettings::default(),
            &[],
        );
        assert_eq!(o.status.to_string(), "optimal", "{timing:?}");
        let r = o.gait.as_ref().unwrap().swing_hip_speed_ratio;
        assert!((r - 1.0).abs() < 1e-12, "{timing:?}: {r}");
    }
    let o = optimize(
        &problem(1.0, Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 })),
        &mut GaitState::default(),
        &OptimizeSettings::default(),
        &[],
    );
    let r = o.gait.as_ref().unwrap().swing_hip_speed_ratio;
    // The hip travels S - D_ds during the swing, D_ds = S/2 - L sin(theta_i) (MODEL.md section 6).
    let (s, t) = (
        o.gait.as_ref().unwrap().step_length,
        o.gait.as_ref().unwrap().swing_time,
    );
    let l = problem(1.0, Timing::HipTravel(HipTravel)).walker.body.leg_length();
    let travel = s / 2.0 - l * o.gait.as_ref().unwrap().toe_off[0].sin();
    assert!((r - (s - travel) / (1.0 * t)).abs() < 1e-9, "{r}");
    assert!(
        (r - 1.0).abs() > 1e-3,
        "fixed-fraction does not impose the hip speed: {r}"
    );
}

#[test]
fn a_transfer_optimum_never_drives_the_released_foot_into_the_ground() {
    // The fitted swing (Winter's k, b, c scaled to this body) with hip-travel timing: without the
    // constraint its optima at 1.8-2.0 m/s released the old stance foot downwards (0.006 m/s at
    // 1.8, 0.47 m/s at 2.0).
    let mut optimal = 0;
    for speed in [1.8, 1.9, 2.0] {
        let walker = Walker::new(
            Body::wbds_young_adult().unwrap(),
            SwingParameters {
                anti_gravity: [0.0; 3],
                hip_friction: 7.0606,
                knee_friction: 1.5955,
                gravity: 9.81,
                hip_spring: 0.0,
            },
        )
        .unwrap();
        let p = GaitProblem::new(
            walker,
            speed,
            Timing::HipTravel(HipTravel),
            HeelStrike::Transfer,
            CostModel::thesis(),
            ShootingSettings::default(),
        )
        .unwrap();
        let o = optimize(&p, &mut GaitState::default(), &OptimizeSettings::default(), &[]);
        if o.status.to_string() != "optimal" {
            assert!(
                o.status.to_string().starts_with("infeasible: "),
                "{speed} m/s: {}",
                o.status
            );
            continue;
        }
        optimal += 1;
        let released = o.gait.as_ref().unwrap().released_foot_vertical_velocity.unwrap();
        assert!(
            released >= -1e-7,
            "{speed} m/s: the released foot moves down at {released} m/s"
        );
        assert!(o.margins.iter().any(|m| m.name == "released_foot"));
    }
    assert!(optimal > 0, "no optimum to check");
}

#[test]
fn a_design_of_the_wrong_length_is_an_error_not_a_panic() {
    // E.g. a cached or merged point of another closure: one variable where hip-travel has two.
    let p = problem(1.2, Timing::HipTravel(HipTravel));
    let state = &mut GaitState::default();
    let e = p.evaluate_gait(state, &DVector::from_element(1, 0.6)).unwrap_err();
    assert!(e.to_string().contains("design"), "{e}");
    let e = gait_optim::sqp::run(&p, state, DVector::from_vec(vec![0.6, 0.1, 0.3]), &Default::default()).unwrap_err();
    assert!(e.to_string().contains("start"), "{e}");
    let o = optimize(
        &p,
        &mut GaitState::default(),
        &OptimizeSettings::default(),
        &[DVector::from_element(1, 0.6)],
    );
    assert_eq!(
        o.status.to_string(),
        "optimal",
        "a bad extra start is skipped: {}",
        o.status
    );
}

/// Screening evaluations run at the looser `SCREENING_TOLERANCE` (1e-6 rad): they agree with
/// the full evaluation to that order, cost and every constraint, for each closure, and they
/// leave nothing the exact derivatives could mistake for a full evaluation.
#[test]
fn a_screening_evaluation_agrees_with_the_full_one_to_its_tolerance() {
    let closures = [
        Timing::MochonMcmahon(MochonMcmahon),
        Timing::HipTravel(HipTravel),
        Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 }),
    ];
    for timing in closures {
        let p = problem(1.3, timing);
        let x = match timing {
            Timing::MochonMcmahon(_) => DVector::from_vec(vec![0.75]),
            _ => DVector::from_vec(vec![0.72, 0.18]),
        };
        let state = &mut GaitState::default();
        let screened = p.screen(state, &x).unwrap();
        let full = p.evaluate(state, &x).unwrap();
        let scale = full.constraints.amax().max(1.0);
        let worst = (&screened.constraints - &full.constraints).amax() / scale;
        let cost = (screened.objective - full.objective).abs() / full.objective;
        assert!(
            worst < 1e-4 && cost < 1e-5,
            "{timing:?}: constraints {worst:e}, cost {cost:e}"
        );
        // The derivatives after a screening come from a full evaluation, equal to one made
        // without the screening.
        p.screen(state, &x).unwrap();
        let after_screening = p.derivatives(state, &x).unwrap().unwrap();
        let fresh = &mut GaitState::default();
        p.evaluate(fresh, &x).unwrap();
        let reference = p.derivatives(fresh, &x).unwrap().unwrap();
        assert!(
            (&after_screening.gradient - &reference.gradient).amax() <= 1e-6 * reference.gradient.amax(),
            "{timing:?}"
        );
    }
}
