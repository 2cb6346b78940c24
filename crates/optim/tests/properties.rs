//! Property tests: the optimiser on random bodies, parameters, speeds and closures returns a
//! status, and an optimal point is finite, feasible and self-consistent.

use gait_model::body::Body;
use gait_model::impact::HeelStrike;
use gait_model::shooting::ShootingSettings;
use gait_model::walker::{SwingParameters, Walker};
use gait_optim::cost::{CostModel, CostTerm};
use gait_optim::gait::{FixedFraction, GaitProblem, GaitState, HipTravel, MochonMcmahon, Timing};
use gait_optim::optimum::{optimize, OptimizeSettings};
use proptest::prelude::*;

fn cases() -> u32 {
    std::env::var("GAIT_CASES")
        .ok()
        .and_then(|c| c.parse::<u32>().ok())
        .map_or(12, |c| (c / 8).max(1))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn an_optimum_is_finite_and_feasible_or_a_status(
        height in 1.0f64..2.2,
        mass in 30.0f64..150.0,
        k_thigh in 0.0f64..0.9,
        k_shank in 0.0f64..0.9,
        friction in 0.0f64..0.5,
        speed in 0.1f64..3.5,
        closure in 0usize..3,
        extra in 0usize..4,
        kuo in 0.0f64..2.0,
    ) {
        let body = Body::from_height_mass(height, mass).unwrap();
        let params = SwingParameters { anti_gravity: [0.0, k_thigh, k_shank], hip_friction: friction, knee_friction: friction, gravity: 9.81, hip_spring: 0.0 };
        let walker = Walker::new(body, params).unwrap();
        let timing = [Timing::MochonMcmahon(MochonMcmahon), Timing::HipTravel(HipTravel), Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 })][closure];
        // The thesis's cost, alone or with one further term of the library.
        let mut terms = CostTerm::THESIS.to_vec();
        terms.extend([None, Some(CostTerm::SwingLaunch), Some(CostTerm::AntiGravityWork), Some(CostTerm::KuoSwing)][extra]);
        let cost = CostModel::new(terms, Some(kuo)).unwrap();
        let p = GaitProblem::new(walker, speed, timing, HeelStrike::Transfer, cost, ShootingSettings::default()).unwrap();
        let o = optimize(&p, &mut GaitState::default(), &OptimizeSettings::default(), &[]);
        prop_assert!(!o.status.to_string().is_empty());
        if o.status.to_string() == "optimal" {
            let numbers = { let g = o.gait.as_ref(); [g.map(|g| g.step_length), g.map(|g| g.cadence), g.map(|g| g.swing_time), g.map(|g| g.double_support_time), g.map(|g| g.cost_per_m), g.map(|g| g.cost_of_transport), o.kkt_residual] };
            prop_assert!(numbers.iter().all(|x| x.is_some_and(f64::is_finite)), "{o:?}");
            prop_assert!(o.gait.as_ref().unwrap().cost_per_m >= 0.0);
            for m in &o.margins {
                prop_assert!(m.value.is_finite() && m.value > -gait_optim::optimum::DIP_TOLERANCE, "{} = {}", m.name, m.value);
            }
            prop_assert!(o.gait.as_ref().unwrap().terms.values().all(|t| t.is_finite()));
        } else {
            // A status a user can act on: its kind, then a reason of some substance; an
            // infeasible point has no gait to report.
            let label = o.status.to_string();
            let reason = ["infeasible: ", "no walking gait: ", "failed: ", "max-iterations: "]
                .iter()
                .find_map(|k| label.strip_prefix(k));
            prop_assert!(o.status.to_string() == "max-iterations" || reason.is_some_and(|r| r.len() >= 10), "a reason: {}", o.status);
            if o.status.to_string().starts_with("infeasible") || o.status.to_string().starts_with("no walking gait") {
                prop_assert!(o.gait.is_none(), "{o:?}");
                let evidence = o.infeasibility.as_ref();
                prop_assert!(evidence.is_some_and(|g| g.designs_tried > 0 && g.least_violation.is_none_or(|v| v > 0.0)), "{o:?}");
            }
        }
    }
}
