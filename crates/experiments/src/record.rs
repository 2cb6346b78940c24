//! The file schema of one optimum: what `gait optimize --json` prints and each point of a
//! sweep's `summary.json` holds. The optimiser's [`Optimum`] knows nothing of files; this module
//! names its fields as the files do (units in the names, angles in degrees).

use gait_optim::gait::Margin;
use gait_optim::optimum::{InfeasibilityEvidence, Optimum, PeriodicReport};
use gait_optim::status::OptimumStatus;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// One optimum as output files hold it (`gait optimize --json`, each point of `summary.json`):
/// the optimiser's [`Optimum`] flattened, with unit-suffixed field names and angles in degrees.
/// Gait fields are `None` when no feasible gait was found; `status` then says why.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OptimumRecord {
    /// m/s.
    pub speed_m_s: f64,
    /// How the optimisation ended (the evidence of an infeasible one in `infeasibility`).
    pub status: OptimumStatus,
    /// m.
    pub step_length_m: Option<f64>,
    /// `60 v / S`, steps/min.
    pub cadence_steps_min: Option<f64>,
    /// s.
    pub swing_time_s: Option<f64>,
    /// s.
    pub double_support_s: Option<f64>,
    /// The hip's mean forward speed during the swing, `(S - D_ds) / T`, over the walking speed:
    /// 1 by construction for `mochon-mcmahon` and `hip-travel`; with `fixed-fraction`, whose
    /// stance angle at toe-off is free, how far the gait is from the hip advancing at the walking
    /// speed (a consistency check the closure does not impose).
    pub swing_hip_speed_ratio: Option<f64>,
    /// Selected terms summed per metre, J/m.
    #[allow(non_snake_case)]
    #[serde(rename = "cost_J_per_m")]
    pub cost_per_m: Option<f64>,
    /// `cost_per_m / (MT g)`, dimensionless.
    pub cost_of_transport: Option<f64>,
    /// Every term (selected or not), J per step.
    pub terms: BTreeMap<String, f64>,
    /// Every term per metre, J/m.
    #[allow(non_snake_case)]
    #[serde(rename = "terms_J_per_m")]
    pub terms_per_m: BTreeMap<String, f64>,
    /// The terms the cost sums.
    pub cost_terms: Vec<String>,
    /// `[theta, phi, sigma]` at toe-off, deg.
    pub toe_off_deg: Option<[f64; 3]>,
    /// `[theta, phi, sigma]` at heel strike, deg.
    pub heel_strike_deg: Option<[f64; 3]>,
    /// Initial swing rates, deg/s.
    pub initial_rates_deg_s: Option<[f64; 3]>,
    /// Constraints at their bound, and `step_length_min/max`, `stance_angle_min/max` bounds.
    pub active_constraints: Vec<String>,
    /// Every constraint's tightest margin.
    pub margins: Vec<Margin>,
    /// KKT residual of the final point.
    pub kkt_residual: Option<f64>,
    /// The design point: `[step length m]`, or `[step length m, stance angle at toe-off rad]`.
    pub design: Option<Vec<f64>>,
    /// Step evaluations (swing solves) spent, screening and finite differences included (the
    /// replay of a swing with its tangents for an exact derivative is not one).
    pub evaluations: usize,
    /// SQP iterations of the polished run that won.
    pub sqp_iterations: u64,
    /// Lowest foot height in mid-swing, m.
    pub min_foot_height_m: Option<f64>,
    /// Vertical velocity of the released foot after heel strike, m/s (>= 0 for `transfer`).
    pub released_foot_vertical_velocity_m_s: Option<f64>,
    /// The step's energy ledger (the swing's; for the periodic step its `heel_strike_J` is the
    /// heel strike onto double support).
    pub ledger: Option<gait_model::energy::Ledger>,
    /// For a speed without a feasible gait: what a coarse grid of the design space found.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub infeasibility: Option<InfeasibilityEvidence>,
    /// The periodic step's own quantities (`timing.closure = "periodic"` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub periodic: Option<PeriodicRecord>,
    /// The hip spring's stiffness `kappa`, N m/rad (MODEL.md section 12; only for a swing with
    /// a hip spring).
    #[serde(default, rename = "hip_spring_N_m_per_rad", skip_serializing_if = "Option::is_none")]
    pub hip_spring_n_m_per_rad: Option<f64>,
}

impl OptimumRecord {
    /// A point at `speed_m_s` (m/s) that could not be optimised at all (the problem could not be
    /// set up): status `failed: {reason}`, every gait field empty, no evaluations.
    pub fn failed(speed_m_s: f64, reason: &str) -> OptimumRecord {
        OptimumRecord::from(&Optimum::failed(speed_m_s, reason))
    }

    /// Whether the status is `optimal`.
    pub fn is_optimal(&self) -> bool {
        self.status == OptimumStatus::Optimal
    }
}

impl From<&Optimum> for OptimumRecord {
    fn from(o: &Optimum) -> Self {
        let g = o.gait.as_ref();
        let deg = |v: &nalgebra::Vector3<f64>| [v[0] * DEG, v[1] * DEG, v[2] * DEG];
        OptimumRecord {
            speed_m_s: o.speed,
            status: o.status.clone(),
            step_length_m: g.map(|g| g.step_length),
            cadence_steps_min: g.map(|g| g.cadence),
            swing_time_s: g.map(|g| g.swing_time),
            double_support_s: g.map(|g| g.double_support_time),
            swing_hip_speed_ratio: g.map(|g| g.swing_hip_speed_ratio),
            cost_per_m: g.map(|g| g.cost_per_m),
            cost_of_transport: g.map(|g| g.cost_of_transport),
            terms: g.map_or_else(BTreeMap::new, |g| g.terms.clone()),
            terms_per_m: g.map_or_else(BTreeMap::new, |g| g.terms_per_m.clone()),
            cost_terms: o.cost_terms.clone(),
            toe_off_deg: g.map(|g| deg(&g.toe_off)),
            heel_strike_deg: g.map(|g| deg(&g.heel_strike)),
            initial_rates_deg_s: g.map(|g| deg(&g.initial_rates)),
            active_constraints: o.active_constraints.clone(),
            margins: o.margins.clone(),
            kkt_residual: o.kkt_residual,
            design: o.design.clone(),
            evaluations: o.evaluations,
            sqp_iterations: o.sqp_iterations,
            min_foot_height_m: g.map(|g| g.min_foot_height),
            released_foot_vertical_velocity_m_s: g.and_then(|g| g.released_foot_vertical_velocity),
            ledger: g.map(|g| g.ledger),
            infeasibility: o.infeasibility.clone(),
            periodic: g.and_then(|g| g.periodic.as_ref()).map(PeriodicRecord::from),
            hip_spring_n_m_per_rad: g.and_then(|g| g.hip_spring),
        }
    }
}

/// The file form of [`PeriodicReport`], what the periodic step (MODEL.md section 9) adds to an
/// optimum: its timing, push-off, both feet's reactions in double support and the energy
/// balance of the whole step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PeriodicRecord {
    /// The step's period `T + T_ds`, s (equal to `S / v`).
    pub step_period_s: f64,
    /// The share of the stride a foot is on the ground, `(T + 2 T_ds) / (2 (T + T_ds))`.
    pub duty_factor: f64,
    /// `S / (T + T_ds) / v - 1`: the speed equality's relative residual.
    pub speed_residual: f64,
    /// The push-off generalised force `tau` along the stance angle, N m (negative pushes the hip
    /// forward).
    #[serde(rename = "push_off_force_N_m")]
    pub push_off_force: f64,
    /// The stance rate just after heel strike, `s'+`, deg/s.
    pub landing_stance_rate_deg_s: f64,
    /// The stance rate at toe-off, deg/s: the end of double support and the start of the swing.
    pub toe_off_stance_rate_deg_s: f64,
    /// `|s'(theta_i) - theta'_i|`, deg/s: the continuity equality's residual.
    pub continuity_residual_deg_s: f64,
    /// The smallest vertical ground reaction on the new stance foot in double support, body
    /// weights (a constraint: >= 0).
    pub front_reaction_min_body_weights: f64,
    /// The smallest vertical ground reaction on the rear toe in double support, body weights
    /// (a constraint: >= 0).
    pub rear_reaction_min_body_weights: f64,
    /// The pre-emptive push-off impulse `Pi` just before heel strike, N s (0 unless
    /// `timing.push_off = "split"`; its work is `energy.pre_emptive_push_off_J`).
    #[serde(rename = "push_off_impulse_N_s")]
    pub push_off_impulse: f64,
    /// The heel strike's vertical ground impulses on the front sole and the rear toe, N s (>= 0).
    #[serde(rename = "heel_strike_impulses_N_s")]
    pub heel_strike_impulses: [f64; 2],
    /// Newton iterations of the push-off force.
    pub push_off_iterations: usize,
    /// The energies of the whole step and their balance.
    pub energy: gait_model::energy::PeriodicLedger,
}

impl From<&PeriodicReport> for PeriodicRecord {
    fn from(p: &PeriodicReport) -> Self {
        PeriodicRecord {
            step_period_s: p.step_period,
            duty_factor: p.duty_factor,
            speed_residual: p.speed_residual,
            push_off_force: p.push_off_force,
            landing_stance_rate_deg_s: p.landing_stance_rate * DEG,
            toe_off_stance_rate_deg_s: p.toe_off_stance_rate * DEG,
            continuity_residual_deg_s: p.continuity_residual * DEG,
            front_reaction_min_body_weights: p.front_reaction_min,
            rear_reaction_min_body_weights: p.rear_reaction_min,
            push_off_impulse: p.push_off_impulse,
            heel_strike_impulses: [p.heel_strike_impulses.0, p.heel_strike_impulses.1],
            push_off_iterations: p.push_off_iterations,
            energy: p.energy,
        }
    }
}
