//! The hip spring as a design variable (MODEL.md section 12): the exact design derivatives, the
//! stiffness's included, against Richardson-extrapolated central differences of whole
//! evaluations, under an imposed timing and under the split periodic step, with the hip
//! spring's force-rate cost and the positive part of its work in the cost.

use gait_model::body::Body;
use gait_model::impact::HeelStrike;
use gait_model::integrate::{IntegratorSettings, Method};
use gait_model::shooting::ShootingSettings;
use gait_model::walker::{SwingParameters, Walker};
use gait_optim::cost::{CostModel, CostTerm};
use gait_optim::gait::{GaitProblem, GaitState, HipTravel, Periodic, PushOff, SwingActuation, Timing};
use nalgebra::DVector;

fn tight() -> ShootingSettings {
    ShootingSettings {
        tolerance: 1e-14,
        integrator: IntegratorSettings {
            method: Method::Adaptive { tolerance: 1e-14 },
            ..Default::default()
        },
        ..Default::default()
    }
}

/// The problem at 1.3 m/s under `timing` with the hip spring a design variable.
fn problem(timing: Timing, cost: CostModel) -> GaitProblem {
    let body = Body::example_adult().unwrap().with_stance_leg_from_thigh_and_shank();
    let walker = Walker::new(body, SwingParameters::thesis_improved()).unwrap();
    GaitProblem::new(walker, 1.3, timing, HeelStrike::Transfer, cost, tight())
        .unwrap()
        .with_actuation(SwingActuation::HipSpring)
}

/// `(cost, constraints)` at `x`, the swing warm-started from `rates`.
fn values(p: &GaitProblem, x: &DVector<f64>, rates: nalgebra::Vector3<f64>) -> Option<DVector<f64>> {
    let mut state = GaitState::default();
    state.warm_start(rates);
    let e = p.evaluate_gait(&mut state, x).ok()?;
    let mut v = vec![e.cost_per_m];
    v.extend(e.path.iter());
    Some(DVector::from_vec(v))
}

/// Checks every exact derivative of `p` at `x` against differences: the cost's to `cost_bound`
/// of itself, each constraint's to `bound` of the largest of the column's constraints and of 1e-3
/// (a scale free of rows that barely move). Returns the worst relative errors `(cost, rows)`.
fn check(p: &GaitProblem, x: &DVector<f64>, cost_bound: f64, bound: f64) -> (f64, f64) {
    let mut state = GaitState::default();
    let e = p.evaluate_gait(&mut state, x).unwrap();
    let rates = e.step.shot.initial_rates;
    let exact = p.design_derivatives(&mut state, x, &e).unwrap();
    let kappa = p.hip_spring_index().unwrap();
    assert!(e.step.ledger.hip_spring_work.abs() > 1e-3, "the spring must work");
    let (mut worst_cost, mut worst_rows) = (0.0f64, 0.0f64);
    for j in 0..x.len() {
        let h = 1e-3 * x[j].abs().max(0.1);
        let d = |h: f64| {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += h;
            xm[j] -= h;
            Some((values(p, &xp, rates)? - values(p, &xm, rates)?) / (2.0 * h))
        };
        let fd = (4.0 * d(0.5 * h).unwrap() - d(h).unwrap()) / 3.0;
        let cost_err = (exact.gradient[j] - fd[0]).abs() / fd[0].abs().max(1e-6);
        assert!(
            cost_err <= cost_bound,
            "d cost/dx{j}: exact {} vs differences {} ({cost_err:.2e})",
            exact.gradient[j],
            fd[0]
        );
        worst_cost = worst_cost.max(cost_err);
        let scale = fd.rows(1, fd.len() - 1).amax().max(1e-3);
        for i in 1..fd.len() {
            let err = (exact.jacobian[(i - 1, j)] - fd[i]).abs() / scale;
            assert!(
                err <= bound,
                "row {i}, d/dx{j}: exact {} vs differences {} ({err:.2e})",
                exact.jacobian[(i - 1, j)],
                fd[i]
            );
            worst_rows = worst_rows.max(err);
        }
        if j == kappa {
            assert!(exact.gradient[j].abs() > 1e-6, "the stiffness must move the cost");
        }
    }
    (worst_cost, worst_rows)
}

#[test]
fn the_stiffness_derivatives_match_differences_under_an_imposed_timing() {
    let cost = CostModel::with_coefficients(
        vec![
            CostTerm::HeelStrike,
            CostTerm::KneeLock,
            CostTerm::Friction,
            CostTerm::HipSpring,
            CostTerm::HipSpringWork,
        ],
        None,
        Some(0.3),
    )
    .unwrap();
    let p = problem(Timing::HipTravel(HipTravel), cost);
    for kappa in [0.05, 0.15, 0.3] {
        let x = DVector::from_vec(vec![0.75, 0.2, kappa]);
        let (c, r) = check(&p, &x, 1e-6, 1e-6);
        println!("hip-travel, kappa {kappa}: cost {c:.2e}, constraints {r:.2e}");
    }
}

#[test]
fn the_stiffness_derivatives_match_differences_under_the_split_periodic_step() {
    let cost = CostModel::with_coefficients(
        vec![
            CostTerm::PushOff,
            CostTerm::ToeOffLaunch,
            CostTerm::HipSpring,
            CostTerm::HipSpringWork,
        ],
        None,
        Some(0.3),
    )
    .unwrap();
    let p = problem(
        Timing::Periodic(Periodic {
            push_off: PushOff::Split,
        }),
        cost,
    );
    for kappa in [0.1, 0.5] {
        let mut x = p.design_at(0.8, 0.2);
        x[2] = 0.12;
        x[3] = kappa;
        // Double support's samples come from its cubic Hermite dense output (see the periodic
        // sensitivity tests): held to 1e-4 here, the cost to 1e-5.
        let (c, r) = check(&p, &x, 1e-5, 1e-4);
        println!("split, kappa {kappa}: cost {c:.2e}, constraints {r:.2e}");
    }
}

#[test]
fn a_hip_spring_design_variable_follows_the_closures() {
    let p = problem(Timing::HipTravel(HipTravel), CostModel::thesis());
    let names: Vec<&str> = p.design_variables().iter().map(|d| d.name).collect();
    assert_eq!(names, ["step_length", "stance_angle", "hip_spring"]);
    assert_eq!(p.hip_spring_index(), Some(2));
    assert!(
        p.walker_at(&[0.7, 0.5]).is_err(),
        "a design of the wrong dimension is refused"
    );
    let x = [0.7, 0.2, 0.5];
    let expected = 0.5 * p.walker.hip_spring_scale();
    assert_eq!(p.hip_spring(&x), expected);
    assert_eq!(p.walker_at(&x).unwrap().swing.spring.unwrap().stiffness, expected);
}
