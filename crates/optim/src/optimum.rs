//! The energy-optimal gait at one speed: screen a grid of gaits, polish the best with the SQP,
//! and report everything a researcher needs to judge the answer.
//!
//! What is tried, in order, and why:
//! 1. The 5 x 4 screening grid and any extra starts are evaluated at the screening tolerance
//!    ([`crate::gait::SCREENING_TOLERANCE`]: ranking needs no more), and the `keep` best by l1
//!    merit (plus every extra start) are polished by the SQP at the problem's own. A sweep's
//!    first pass uses the grid alone; its second pass only the neighbouring speeds' gaits (optimal or max-iterations), with
//!    their swings' rates as the shooting's warm start, since a neighbour is usually on the right
//!    branch of the swing's boundary problem already (the sweep keeps the better pass).
//! 2. If a search with exact derivatives ran out of iterations, it is finished with central
//!    differences from where it stopped (exact derivatives through double support are held to
//!    its dense output's accuracy, which can keep the KKT residual above its tolerance), and the
//!    result kept if it is optimal or a cheaper feasible gait.
//! 3. If the polished optimum's path constraints dip below `-DIP_TOLERANCE` between samples,
//!    the SQP is rerun with a sample added at each dip's refined minimum, until none dips (at
//!    most [`REFINEMENT_ROUNDS`] rounds).
//! 4. If no feasible point was reached, a 7 x 5 evidence grid of the design space is evaluated.
//!    Its feasible design of lowest cost, if any, is polished from that design's own swing (a
//!    feasibility restoration that picks the branch the grid proved feasible). Otherwise the
//!    grid's least violation is reported with the status: `no walking gait` when the most
//!    violated constraint is a foot that would have to pull on the ground, else `infeasible`;
//!    `failed` if the grid holds a feasible design the search still did not reach.
//!
//! Every step is deterministic, so results do not depend on the thread count.

use crate::cost::CostTerm;
use crate::gait::{Evaluation, GaitProblem, GaitState, Margin, TOE_REACH};
use crate::sqp::{multistart_from, ConstrainedProblem, SqpSettings, Status};
use crate::status::OptimumStatus;
use nalgebra::{DVector, Vector3};
use std::collections::BTreeMap;

pub use crate::evidence::InfeasibilityEvidence;
use crate::evidence::{restore, tightest};
use crate::polish::{feasible, finish_with_differences, sample_where_dipping, worst_dip};

/// Settings of one optimisation. Defaults: a 5 x 4 screening grid (step length x share of the
/// double-support range), the 2 best polished, default SQP settings.
#[derive(Clone, Debug, PartialEq)]
pub struct OptimizeSettings {
    /// Screening step lengths, as fractions of the leg length.
    pub step_fractions: Vec<f64>,
    /// Screening stance angles at toe-off, as fractions of `asin(S / 2L)` (1: no double support).
    pub stance_fractions: Vec<f64>,
    /// Screened points polished by the SQP.
    pub keep: usize,
    /// The SQP's settings.
    pub sqp: SqpSettings,
    /// Wall-clock limit of the whole optimisation, s (`None`, the default: no limit, and
    /// results independent of the machine's speed).
    pub time_limit_s: Option<f64>,
}

impl Default for OptimizeSettings {
    fn default() -> Self {
        OptimizeSettings {
            step_fractions: vec![0.45, 0.6, 0.75, 0.9, 1.05],
            stance_fractions: vec![0.3, 0.6, 0.8, 0.95],
            keep: 2,
            sqp: SqpSettings::default(),
            time_limit_s: None,
        }
    }
}

/// The optimum at one speed: how the optimisation ended, what it spent, and the gait it found
/// (`None` when it found none; `status` then says why). Output files hold it in the form the
/// experiments crate's `record` module gives.
#[derive(Clone, Debug, PartialEq)]
pub struct Optimum {
    /// Walking speed, m/s.
    pub speed: f64,
    /// How the optimisation ended (the evidence of an infeasible one in `infeasibility`).
    pub status: OptimumStatus,
    /// The names of the terms the cost sums.
    pub cost_terms: Vec<String>,
    /// Step evaluations (swing solves) spent, screening and finite differences included (the
    /// replay of a swing with its tangents for an exact derivative is not one).
    pub evaluations: usize,
    /// SQP iterations of the polished run that won.
    pub sqp_iterations: u64,
    /// KKT residual of the final point.
    pub kkt_residual: Option<f64>,
    /// The design point: `[step length m]`, `[step length m, stance angle at toe-off rad]`, or
    /// for the split push-off also the impulse in units of `M sqrt(g L)`.
    pub design: Option<Vec<f64>>,
    /// Constraints at their bound, and `step_length_min/max`, `stance_angle_min/max` bounds.
    pub active_constraints: Vec<String>,
    /// Every constraint's tightest margin.
    pub margins: Vec<Margin>,
    /// For a speed without a feasible gait: what a coarse grid of the design space found.
    pub infeasibility: Option<InfeasibilityEvidence>,
    /// The gait, when the optimisation ended at one.
    pub gait: Option<OptimalGait>,
}

/// The gait an optimisation ended at, in SI units and radians.
#[derive(Clone, Debug, PartialEq)]
pub struct OptimalGait {
    /// Step length, m.
    pub step_length: f64,
    /// `60 v / S`, steps/min.
    pub cadence: f64,
    /// Swing time, s.
    pub swing_time: f64,
    /// Double-support time, s.
    pub double_support_time: f64,
    /// The hip's mean forward speed during the swing, `(S - D_ds) / T`, over the walking speed:
    /// 1 by construction for `mochon-mcmahon` and `hip-travel`; with `fixed-fraction`, whose
    /// stance angle at toe-off is free, how far the gait is from the hip advancing at the walking
    /// speed (a consistency check the closure does not impose).
    pub swing_hip_speed_ratio: f64,
    /// Selected terms summed per metre, J/m.
    pub cost_per_m: f64,
    /// `cost_per_m / (MT g)`, dimensionless.
    pub cost_of_transport: f64,
    /// Every term (selected or not), J per step, by name.
    pub terms: BTreeMap<String, f64>,
    /// Every term per metre, J/m, by name.
    pub terms_per_m: BTreeMap<String, f64>,
    /// `[theta, phi, sigma]` at toe-off, rad.
    pub toe_off: Vector3<f64>,
    /// `[theta, phi, sigma]` at heel strike, rad.
    pub heel_strike: Vector3<f64>,
    /// Initial swing rates, rad/s.
    pub initial_rates: Vector3<f64>,
    /// The lowest foot height in mid-swing (the lowest interior minimum of the sole's and toe's
    /// heights), m: refined between the samples, so that a foot on the ground reads 0 to within
    /// [`DIP_TOLERANCE`].
    pub min_foot_height: f64,
    /// Vertical velocity of the released foot after heel strike, m/s (>= 0 for `transfer`;
    /// `None` for the periodic step, which lands onto double support).
    pub released_foot_vertical_velocity: Option<f64>,
    /// The step's energy ledger (the swing's; for the periodic step its `heel_strike_J` is the
    /// heel strike onto double support).
    pub ledger: gait_model::energy::Ledger,
    /// The periodic step's own quantities (`timing.closure = "periodic"` only).
    pub periodic: Option<PeriodicReport>,
    /// The hip spring's stiffness, N m/rad (`None` for a swing without one).
    pub hip_spring: Option<f64>,
}

impl Optimum {
    /// A point at `speed` (m/s) that could not be optimised at all (the problem could not be
    /// set up): status `failed: {reason}`, no gait, no evaluations.
    pub fn failed(speed: f64, reason: &str) -> Optimum {
        Optimum {
            speed,
            status: OptimumStatus::failed(reason),
            cost_terms: Vec::new(),
            evaluations: 0,
            sqp_iterations: 0,
            kkt_residual: None,
            design: None,
            active_constraints: Vec::new(),
            margins: Vec::new(),
            infeasibility: None,
            gait: None,
        }
    }

    /// Whether the status is `optimal`.
    pub fn is_optimal(&self) -> bool {
        self.status == OptimumStatus::Optimal
    }
}

/// What the periodic step (MODEL.md section 9) adds to an optimum: its timing, push-off, both
/// feet's reactions in double support and the energy balance of the whole step (SI units,
/// radians).
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicReport {
    /// The step's period `T + T_ds`, s (equal to `S / v`).
    pub step_period: f64,
    /// The share of the stride a foot is on the ground, `(T + 2 T_ds) / (2 (T + T_ds))`.
    pub duty_factor: f64,
    /// `S / (T + T_ds) / v - 1`: the speed equality's relative residual.
    pub speed_residual: f64,
    /// The push-off generalised force `tau` along the stance angle, N m (negative pushes the hip
    /// forward).
    pub push_off_force: f64,
    /// The stance rate just after heel strike, `s'+`, rad/s.
    pub landing_stance_rate: f64,
    /// The stance rate at toe-off, rad/s: the end of double support and the start of the swing.
    pub toe_off_stance_rate: f64,
    /// `|s'(theta_i) - theta'_i|`, rad/s: the continuity equality's residual.
    pub continuity_residual: f64,
    /// The smallest vertical ground reaction on the new stance foot in double support, body
    /// weights (a constraint: >= 0).
    pub front_reaction_min: f64,
    /// The smallest vertical ground reaction on the rear toe in double support, body weights
    /// (a constraint: >= 0, MODEL.md section 11).
    pub rear_reaction_min: f64,
    /// The pre-emptive push-off impulse `Pi` at the rear ankle just before heel strike, N s (0
    /// unless `push_off = "split"`; its work is `energy.pre_emptive_push_off`).
    pub push_off_impulse: f64,
    /// The heel strike's vertical ground impulses on the front sole and the rear toe, N s (>= 0:
    /// compressive).
    pub heel_strike_impulses: (f64, f64),
    /// Newton iterations of the push-off force.
    pub push_off_iterations: usize,
    /// The energies of the whole step and their balance.
    pub energy: gait_model::energy::PeriodicLedger,
}

/// The active constraints by name: sampled path constraints once each, an active bound of the
/// design (the SQP's `lower:i`, `upper:i`) by its variable's name (`step_length_min`).
fn active_names(problem: &GaitProblem, active: &[String]) -> Vec<String> {
    let design = problem.design_variables();
    let mut out: Vec<String> = Vec::new();
    for a in active {
        let bound = a.split_once(':').and_then(|(side, i)| {
            let end = match side {
                "lower" => "min",
                "upper" => "max",
                _ => return None,
            };
            Some(format!("{}_{end}", design.get(i.parse::<usize>().ok()?)?.name))
        });
        let name = bound.unwrap_or_else(|| a.split('@').next().unwrap_or(a).to_string());
        if !out.contains(&name) {
            out.push(name);
        }
    }
    out
}

/// Screening candidates of `problem` (step length, and stance angle unless the closure fixes it).
pub fn candidates(problem: &GaitProblem, settings: &OptimizeSettings) -> Vec<DVector<f64>> {
    let l = problem.walker.body.leg_length();
    let mut out = Vec::new();
    for &sf in &settings.step_fractions {
        let s = sf * l;
        if problem.dimension() == 1 {
            out.push(DVector::from_element(1, s));
            continue;
        }
        for &af in &settings.stance_fractions {
            out.push(problem.design_at(s, af * (s / (2.0 * l)).min(1.0).asin()));
        }
    }
    out
}

pub use crate::polish::{DIP_TOLERANCE, REFINEMENT_ROUNDS};

/// Finds the optimal gait of `problem`, screening [`candidates`] plus `extra_starts` (e.g. a
/// neighbouring speed's optimum), its evaluations in `state` (warm-started, or
/// `GaitState::default()`). Never fails for a gait that does not exist: that is a status.
///
/// The path constraints are enforced at samples of the swing; if at the optimum one of them dips
/// below `-DIP_TOLERANCE` between samples, the SQP is run again from there with a sample added
/// at the dip (up to [`REFINEMENT_ROUNDS`] times), and the status says by how
/// much if the dip remains.
pub fn optimize(
    problem: &GaitProblem,
    state: &mut GaitState,
    settings: &OptimizeSettings,
    extra_starts: &[DVector<f64>],
) -> Optimum {
    state.set_time_limit(settings.time_limit_s);
    let o = optimize_within(problem, state, settings, extra_starts);
    let timed_out = state.timed_out();
    state.set_time_limit(None);
    match (timed_out, settings.time_limit_s) {
        (true, Some(limit)) => {
            let mut failed = report(
                problem,
                None,
                OptimumStatus::TimeLimit { seconds: limit },
                o.evaluations,
            );
            failed.margins = o.margins;
            failed
        }
        _ => o,
    }
}

fn optimize_within(
    problem: &GaitProblem,
    state: &mut GaitState,
    settings: &OptimizeSettings,
    extra_starts: &[DVector<f64>],
) -> Optimum {
    let mut starts: Vec<DVector<f64>> = extra_starts.to_vec();
    starts.extend(candidates(problem, settings));
    let keep = settings.keep + extra_starts.len();
    let penalty = 1e3;
    let screened = problem.screen_candidates(state, &starts);
    let mut sol = match multistart_from(problem, state, &starts, screened, keep, penalty, &settings.sqp) {
        Ok(sol) => sol,
        Err(e) => {
            // No start could even be evaluated: the grid is the evidence, or the way in.
            let (grid, restored) = restore(problem, state, &settings.sqp);
            match restored {
                Some(sol) => sol,
                None => {
                    let mut o = report(
                        problem,
                        None,
                        OptimumStatus::Infeasible {
                            reason: format!("no gait could be evaluated ({e})"),
                        },
                        starts.len() + grid.designs_tried,
                    );
                    o.infeasibility = Some(grid);
                    return o;
                }
            }
        }
    };
    let mut evaluations = sol.evaluations;
    let base_samples = state.samples();
    let mut evaluated = problem.evaluate_gait(state, &sol.x);
    evaluations += 1;
    // No feasible gait from the screened starts: search a coarse grid of the design space, and
    // if it holds a feasible design, polish the best of them from that design's own swing (the
    // swing's boundary problem has several solutions, and a start can land on the wrong
    // branch); if not, the grid's least violation is the evidence reported with the status.
    let mut evidence = None;
    if !feasible(&sol) {
        let (grid, restored) = restore(problem, state, &settings.sqp);
        evaluations += grid.designs_tried;
        if let Some(restored) = restored {
            evaluations += restored.evaluations;
            if feasible(&restored) {
                sol = restored;
                evaluated = problem.evaluate_gait(state, &sol.x);
                evaluations += 1;
            }
        }
        evidence = Some(grid);
    }
    evaluations += finish_with_differences(problem, state, &mut sol, &mut evaluated, &settings.sqp);
    evaluations += sample_where_dipping(problem, state, &mut sol, &mut evaluated, &settings.sqp);
    state.set_samples(base_samples);
    sol.evaluations = evaluations;
    match evaluated {
        Ok(e) if feasible(&sol) => {
            let status = match worst_dip(&e) {
                Some(m) => OptimumStatus::failed(format!(
                    "{} dips to {:.3e} {} between samples at t = {:.4} s even with samples added at its dips",
                    m.name,
                    m.value,
                    m.units,
                    m.time_s.unwrap_or(f64::NAN)
                )),
                None => at_reach_edge(&sol.status, &e).unwrap_or_else(|| of_solution(&sol.status)),
            };
            let mut o = report(problem, Some(&e), status, evaluations);
            o.active_constraints = active_names(problem, &sol.active);
            o.kkt_residual = Some(sol.kkt_residual);
            o.design = Some(sol.x.iter().copied().collect());
            o.sqp_iterations = sol.iterations;
            o
        }
        Ok(e) => {
            let grid_feasible = evidence.as_ref().and_then(|g| g.least_violation) == Some(0.0);
            let status = match (&sol.status, no_walking_gait(problem, state, &e)) {
                // A feasible design exists: not infeasible, a failure of the search.
                (Status::Infeasible(_), _) if grid_feasible => OptimumStatus::failed(format!(
                    "no feasible optimum reached although the evidence grid has a feasible design ({:?}); the swing's boundary problem has several solutions and the search crossed between them",
                    evidence.as_ref().and_then(|g| g.at_design.clone()).unwrap_or_default()
                )),
                (Status::Infeasible(_), Some(reason)) => OptimumStatus::NoWalkingGait { reason },
                _ => of_solution(&sol.status),
            };
            let mut o = report(problem, None, status, evaluations);
            o.margins = finite(&e.margins);
            o.infeasibility = evidence;
            o
        }
        Err(err) => report(
            problem,
            None,
            OptimumStatus::failed(format!("the optimum could not be re-evaluated: {err}")),
            evaluations,
        ),
    }
}

/// The status of a search that ran out of iterations on the edge of the toe-off geometry's
/// reach (`toe_reach` within [`REACH_EDGE`]): there the toe-off angles are an `acos` of the
/// reach, so their derivative in the design, and the cost's, grows without bound, and no KKT
/// point exists in `(S, theta_i)`. The gait reported is feasible and the best the search found.
fn at_reach_edge(status: &Status, e: &Evaluation) -> Option<OptimumStatus> {
    let reach = e.margins.iter().find(|m| m.name == TOE_REACH)?;
    // The label keeps two digits: hold the margin as the label reads back.
    let toe_reach_m = format!("{:.1e}", reach.value).parse().unwrap_or(reach.value);
    (*status == Status::MaxIterations && reach.value < REACH_EDGE).then_some(OptimumStatus::OnReachEdge { toe_reach_m })
}

/// The optimum's status when the SQP's own is the last word.
fn of_solution(status: &Status) -> OptimumStatus {
    match status {
        Status::Optimal => OptimumStatus::Optimal,
        Status::MaxIterations => OptimumStatus::MaxIterations,
        Status::Infeasible(reason) => OptimumStatus::Infeasible { reason: reason.clone() },
        Status::Failed(reason) => OptimumStatus::failed(reason.clone()),
    }
}

/// How close to the toe-off reach limit (m) a search's end counts as on it.
const REACH_EDGE: f64 = 1e-4;

/// Why no walking gait exists, when the most violated constraint of the least-violating point
/// is a foot that would have to pull on the ground: the stance foot in the swing
/// (`stance_reaction`) or the new stance foot in double support (`double_support_front_reaction`),
/// the walk-to-run transition of this model.
fn no_walking_gait(problem: &GaitProblem, state: &GaitState, e: &Evaluation) -> Option<String> {
    let names = problem.constraint_names(state);
    let k = tightest(&e.path)?;
    if e.path[k].is_nan() || e.path[k] >= 0.0 {
        return None;
    }
    let name = names.get(k)?.split('@').next()?.to_string();
    let foot = match name.as_str() {
        "stance_reaction" => "the stance foot would leave the ground during the swing",
        "double_support_front_reaction" => "the new stance foot would leave the ground in double support",
        _ => return None,
    };
    Some(format!("{foot} ({name} = {:.4} body weights)", e.path[k]))
}

/// The margins that could be computed: a margin is NaN only where the model could not evaluate
/// it (a singular mass matrix), and JSON would print that as `null` without saying so.
fn finite(margins: &[Margin]) -> Vec<Margin> {
    margins.iter().filter(|m| m.value.is_finite()).cloned().collect()
}

/// The report of an evaluation (`None`: no feasible gait).
pub fn report(problem: &GaitProblem, e: Option<&Evaluation>, status: OptimumStatus, evaluations: usize) -> Optimum {
    let mut o = Optimum {
        status,
        cost_terms: problem.cost.terms.iter().map(|t| t.name().to_string()).collect(),
        evaluations,
        ..Optimum::failed(problem.speed, "")
    };
    let Some(e) = e else { return o };
    o.margins = finite(&e.margins);
    o.gait = Some(optimal_gait(problem, e));
    o
}

/// The gait of evaluation `e`.
fn optimal_gait(problem: &GaitProblem, e: &Evaluation) -> OptimalGait {
    let s = e.gait.step_length;
    let weight = problem.walker.chain.total_mass() * problem.walker.parameters.gravity;
    let (mut terms, mut terms_per_m) = (BTreeMap::new(), BTreeMap::new());
    let sprung = problem.hip_spring_index().is_some() || problem.walker.hip_spring() > 0.0;
    // A swing without a spring has no spring terms to report.
    for t in CostTerm::ALL.into_iter().filter(|t| sprung || !t.needs_hip_spring()) {
        if let Some(v) = problem.cost.term(
            t,
            &problem.walker,
            problem.speed,
            s,
            &e.step.ledger,
            e.step.periodic().map(|p| &p.ledger),
        ) {
            terms.insert(t.name().to_string(), v);
            terms_per_m.insert(t.name().to_string(), v / s);
        }
    }
    OptimalGait {
        step_length: s,
        cadence: 60.0 * problem.speed / s,
        swing_time: e.gait.swing_time,
        double_support_time: e.gait.double_support_time,
        swing_hip_speed_ratio: (s - e.gait.double_support_travel) / (problem.speed * e.gait.swing_time),
        cost_per_m: e.cost_per_m,
        cost_of_transport: e.cost_per_m / weight,
        terms,
        terms_per_m,
        toe_off: e.gait.boundary.start,
        heel_strike: e.gait.boundary.target,
        initial_rates: e.step.shot.initial_rates,
        min_foot_height: e.min_foot_height.0,
        released_foot_vertical_velocity: e.step.heel_strike().map(|h| h.released_foot_vertical_velocity),
        ledger: e.step.ledger,
        periodic: e.step.periodic().map(|p| periodic_report(problem, e, p)),
        hip_spring: sprung.then_some(e.gait.hip_spring),
    }
}

fn periodic_report(problem: &GaitProblem, e: &Evaluation, end: &gait_model::step::PeriodicEnd) -> PeriodicReport {
    let w = &problem.walker;
    let weight = w.chain.total_mass() * w.parameters.gravity;
    let phase = &end.phase;
    let (t, t_ds) = (e.gait.swing_time, e.gait.double_support_time);
    let period = t + t_ds;
    let span = phase.path.landing_angle - phase.path.toe_off_angle;
    let (mut front, mut rear) = (f64::INFINITY, f64::INFINITY);
    let n = 64;
    for k in 0..=n {
        if let Ok(s) = phase.sample(w, span * k as f64 / n as f64) {
            front = front.min(s.front_reaction / weight);
            rear = rear.min(s.rear_reaction / weight);
        }
    }
    let theta_rate = e.step.shot.initial_rates[gait_model::walker::STANCE];
    PeriodicReport {
        step_period: period,
        duty_factor: gait_model::double_support::duty_factor(t, t_ds),
        speed_residual: e.gait.step_length / period / problem.speed - 1.0,
        push_off_force: phase.push_off_force,
        landing_stance_rate: phase.landing.rate,
        toe_off_stance_rate: phase.end_rate,
        continuity_residual: (phase.end_rate - theta_rate).abs(),
        front_reaction_min: front,
        rear_reaction_min: rear,
        push_off_impulse: phase.landing.impulse,
        heel_strike_impulses: (phase.landing.front_impulse, phase.landing.rear_impulse),
        push_off_iterations: phase.iterations,
        energy: end.ledger,
    }
}

#[cfg(test)]
mod tests {
    use super::active_names;
    use crate::cost::CostModel;
    use crate::gait::{GaitProblem, HipTravel, MochonMcmahon, Timing};
    use gait_model::body::Body;
    use gait_model::impact::HeelStrike;
    use gait_model::shooting::ShootingSettings;
    use gait_model::walker::{SwingParameters, Walker};

    #[test]
    fn active_bounds_are_named_by_the_closures_design_variables() {
        let problem = |timing| {
            let walker = Walker::new(Body::wbds_young_adult().unwrap(), SwingParameters::free()).unwrap();
            let (cost, shooting) = (CostModel::thesis(), ShootingSettings::default());
            GaitProblem::new(walker, 1.2, timing, HeelStrike::Transfer, cost, shooting).unwrap()
        };
        let active: Vec<String> = ["lower:0", "clearance@3", "upper:1", "clearance@5"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(
            active_names(&problem(Timing::HipTravel(HipTravel)), &active),
            ["step_length_min", "clearance", "stance_angle_max"]
        );
        // A bound of no design variable keeps the SQP's label rather than borrowing a name.
        assert_eq!(
            active_names(&problem(Timing::MochonMcmahon(MochonMcmahon)), &active),
            ["step_length_min", "clearance", "upper:1"]
        );
    }
}
