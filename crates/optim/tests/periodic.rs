//! The periodic closure (MODEL.md section 9): every optimum is a step that repeats at the target
//! speed, balances its energy, and is no worse than an exhaustive grid over the same variables.

use gait_model::body::Body;
use gait_model::impact::HeelStrike;
use gait_model::shooting::ShootingSettings;
use gait_model::walker::{SwingParameters, Walker};
use gait_optim::cost::{CostModel, CostTerm};
use gait_optim::gait::{GaitProblem, GaitState, HipTravel, Periodic, Timing};
use gait_optim::optimum::{optimize, OptimizeSettings, Optimum, DIP_TOLERANCE};
use gait_optim::sqp::ConstrainedProblem;
use nalgebra::DVector;
use proptest::prelude::*;

fn problem(body: Body, parameters: SwingParameters, speed: f64, terms: Vec<CostTerm>) -> GaitProblem {
    let walker = Walker::new(body.with_stance_leg_from_thigh_and_shank(), parameters).unwrap();
    GaitProblem::new(
        walker,
        speed,
        Timing::Periodic(Periodic::default()),
        HeelStrike::Transfer,
        CostModel::new(terms, None).unwrap(),
        ShootingSettings::default(),
    )
    .unwrap()
}

fn positive_work() -> Vec<CostTerm> {
    vec![CostTerm::PushOff, CostTerm::ToeOffLaunch]
}

/// The checks every periodic optimum must pass: the speed and continuity equalities, the energy
/// balance, the timing identities and every constraint.
fn check_periodic(o: &Optimum, speed: f64) -> Result<(), String> {
    let p = o
        .gait
        .as_ref()
        .and_then(|g| g.periodic.as_ref())
        .ok_or("no periodic block")?;
    let (s, t, t_ds) = (
        o.gait.as_ref().unwrap().step_length,
        o.gait.as_ref().unwrap().swing_time,
        o.gait.as_ref().unwrap().double_support_time,
    );
    let v = s / (t + t_ds);
    if (v / speed - 1.0).abs() > 1e-9 {
        return Err(format!("S / (T + T_ds) = {v} m/s, not {speed}"));
    }
    if p.continuity_residual.to_degrees() > 1e-6 {
        return Err(format!("continuity residual {} rad/s", p.continuity_residual));
    }
    let e = &p.energy;
    let scale = e.supplied.abs() + e.dissipated.abs() + o.gait.as_ref().unwrap().ledger.initial_energy.abs();
    if e.balance_residual.abs() > 1e-7 * scale {
        return Err(format!("energy balance residual {} J of {scale} J", e.balance_residual));
    }
    let duty = (t + 2.0 * t_ds) / (2.0 * (t + t_ds));
    if (p.duty_factor - duty).abs() > 1e-12 || !(0.5..1.0).contains(&p.duty_factor) {
        return Err(format!("duty factor {}", p.duty_factor));
    }
    if !(t_ds > 0.0 && t > 0.0) {
        return Err(format!("T = {t}, T_ds = {t_ds}"));
    }
    for m in &o.margins {
        if !(m.value.is_finite() && m.value > -DIP_TOLERANCE) {
            return Err(format!("{} margin {}", m.name, m.value));
        }
    }
    Ok(())
}

#[test]
fn periodic_optima_repeat_at_the_target_speed_and_balance_their_energy() {
    let body = Body::wbds_young_adult().unwrap();
    for (terms, speeds) in [
        (CostTerm::THESIS.to_vec(), [0.8, 1.1, 1.3]),
        (positive_work(), [0.7, 1.0, 1.2]),
    ] {
        for speed in speeds {
            let p = problem(body.clone(), SwingParameters::thesis_improved(), speed, terms.clone());
            let o = optimize(&p, &mut GaitState::default(), &OptimizeSettings::default(), &[]);
            assert_eq!(o.status.to_string(), "optimal", "{terms:?} at {speed} m/s");
            check_periodic(&o, speed).unwrap_or_else(|e| panic!("{terms:?} at {speed} m/s: {e}"));
            // The positive-work cost sums the positive parts of the supplied work.
            if terms == positive_work() {
                let e = &o.gait.as_ref().and_then(|g| g.periodic.as_ref()).unwrap().energy;
                let supplied = e.push_off.max(0.0) + e.toe_off_launch.max(0.0);
                let cost = o.gait.as_ref().unwrap().cost_per_m * o.gait.as_ref().unwrap().step_length;
                assert!((cost - supplied).abs() < 0.08, "{cost} J vs {supplied} J");
            }
        }
    }
}

#[test]
fn the_periodic_optimum_beats_an_exhaustive_grid() {
    let body = Body::wbds_young_adult().unwrap();
    let speed = 1.1;
    let p = problem(
        body.clone(),
        SwingParameters::thesis_improved(),
        speed,
        CostTerm::THESIS.to_vec(),
    );
    let o = optimize(&p, &mut GaitState::default(), &OptimizeSettings::default(), &[]);
    assert_eq!(o.status.to_string(), "optimal");
    let grid = problem(
        body,
        SwingParameters::thesis_improved(),
        speed,
        CostTerm::THESIS.to_vec(),
    );
    let l = grid.walker.body.leg_length();
    let mut best = f64::INFINITY;
    let mut state = GaitState::default();
    for i in 0..24 {
        let s = (0.4 + 0.6 * i as f64 / 23.0) * l;
        for j in 0..12 {
            let theta = (0.05 + 0.9 * j as f64 / 11.0) * (s / (2.0 * l)).asin();
            if let Ok(pt) = grid.evaluate(&mut state, &DVector::from_vec(vec![s, theta])) {
                if pt.violation() <= 1e-9 {
                    best = best.min(pt.objective);
                }
            }
        }
    }
    assert!(best.is_finite(), "the grid found no feasible periodic gait");
    let cost = o.gait.as_ref().unwrap().cost_per_m;
    assert!(
        cost <= best * (1.0 + 1e-9),
        "optimum {cost} J/m worse than the grid's {best} J/m"
    );
}

#[test]
fn double_support_terms_need_the_periodic_closure_and_a_symmetric_body() {
    let walker = Walker::new(Body::wbds_young_adult().unwrap(), SwingParameters::free()).unwrap();
    let cost = CostModel::new(positive_work(), None).unwrap();
    let e = GaitProblem::new(
        walker.clone(),
        1.0,
        Timing::HipTravel(HipTravel),
        HeelStrike::Transfer,
        cost,
        ShootingSettings::default(),
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("cost") && e.to_string().contains("push_off"),
        "{e}"
    );
    // Dempster's whole leg is not the sum of its thigh and shank: the periodic closure refuses it.
    let e = GaitProblem::new(
        walker,
        1.0,
        Timing::Periodic(Periodic::default()),
        HeelStrike::Transfer,
        CostModel::thesis(),
        ShootingSettings::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("body.stance_leg"), "{e}");
}

fn cases() -> u32 {
    std::env::var("GAIT_CASES")
        .ok()
        .and_then(|c| c.parse::<u32>().ok())
        .map_or(6, |c| (c / 20).max(1))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    /// Random bodies, muscle activity, friction and speeds: every periodic optimum (and every
    /// feasible point a search stopped at) passes [`check_periodic`]; anything else is a status
    /// with a reason.
    #[test]
    fn every_periodic_optimum_balances_its_energy(
        height in 1.4f64..2.0,
        mass in 45.0f64..110.0,
        k_thigh in 0.0f64..0.6,
        k_shank in 0.0f64..0.9,
        hip in 0.0f64..0.1,
        knee in 0.0f64..0.1,
        speed in 0.6f64..1.3,
        work in proptest::bool::ANY,
    ) {
        let parameters = SwingParameters { anti_gravity: [0.0, k_thigh, k_shank], hip_friction: hip, knee_friction: knee, gravity: 9.81, hip_spring: 0.0 };
        let terms = if work { positive_work() } else { CostTerm::THESIS.to_vec() };
        let p = problem(Body::from_height_mass(height, mass).unwrap(), parameters, speed, terms);
        let o = optimize(&p, &mut GaitState::default(), &OptimizeSettings::default(), &[]);
        // `max-iterations` is a feasible periodic step whose search ran out of budget: it must
        // repeat and balance its energy as an optimum does.
        if o.status.to_string() == "optimal" || o.status.to_string().starts_with("max-iterations") {
            prop_assert!(check_periodic(&o, speed).is_ok(), "{}: {:?}", o.status, check_periodic(&o, speed));
        } else {
            let label = o.status.to_string();
            let reason = ["infeasible: ", "no walking gait: ", "failed: "]
                .iter()
                .find_map(|k| label.strip_prefix(k));
            prop_assert!(reason.is_some_and(|r| r.len() >= 10), "a status with its reason: {}", o.status);
        }
    }
}

#[test]
fn above_its_top_speed_the_periodic_step_says_why_and_shows_the_evidence() {
    let p = problem(
        Body::wbds_young_adult().unwrap(),
        SwingParameters::thesis_improved(),
        1.7,
        CostTerm::THESIS.to_vec(),
    );
    let o = optimize(&p, &mut GaitState::default(), &OptimizeSettings::default(), &[]);
    assert!(
        o.status.to_string().starts_with("infeasible: ") || o.status.to_string().starts_with("no walking gait: "),
        "{}",
        o.status
    );
    let g = o.infeasibility.expect("evidence");
    assert_eq!(g.designs_tried, 35);
    assert!(g.designs_evaluated > 0 && g.least_violation.unwrap() > 0.0, "{g:?}");
    assert!(g.most_violated_there.is_some() && g.at_design.is_some_and(|x| x.len() == 2));
}
