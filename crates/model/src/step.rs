//! One complete step of the walker: the swing solved by shooting, then the knee lock and the
//! heel strike (MODEL.md section 5), or, for the periodic step, the heel strike onto double
//! support and the double-support phase up to the next toe-off (section 9), with the energy
//! ledger.

use crate::double_support::{self, DoubleSupportPhase, PushOffSolve, RearLegPath};
use crate::energy::{anti_gravity_positive_work, hip_angle_peak, Ledger, PeriodicLedger, PositiveWork, SwingIntegrals};
use crate::error::ModelError;
use crate::impact::{HeelStrike, ImpactEvent};
use crate::shooting::{solve, Boundary, CreepSettings, CreepStep, ShootingSettings, Shot};
use crate::walker::{Walker, STANCE, SWING_LINKS};
use nalgebra::Vector3;

/// How a step ends after the knee lock.
#[derive(Clone, Debug, PartialEq)]
pub enum Landing {
    /// A heel strike of MODEL.md section 5 (the timing closures).
    Impact(ImpactEvent),
    /// The heel strike onto double support and the double-support phase to the next toe-off
    /// (the periodic step, section 9), with the energy balance of the whole step.
    DoubleSupport(Box<PeriodicEnd>),
}

/// The end of a periodic step: double support and the step's energy balance.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicEnd {
    /// The double-support phase (its heel strike included).
    pub phase: DoubleSupportPhase,
    /// The energies of the whole step.
    pub ledger: PeriodicLedger,
}

/// A solved step.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The converged swing (initial rates, Newton log, end state, dense trajectory, right-hand-
    /// side evaluations).
    pub shot: Shot<SWING_LINKS>,
    /// Creeping steps, empty if plain Newton converged.
    pub creep: Vec<CreepStep<SWING_LINKS>>,
    /// The knee-lock impact at the end of the swing.
    pub knee_lock: ImpactEvent,
    /// What follows it: a heel strike, or double support for the periodic step.
    pub landing: Landing,
    /// The energies of the step.
    pub ledger: Ledger,
}

/// Solves the swing of `boundary` from `guess` (rad/s; creeping if Newton fails) and applies the
/// knee lock and the heel strike of `model`.
pub fn solve_step(
    walker: &Walker,
    boundary: &Boundary<SWING_LINKS>,
    model: HeelStrike,
    guess: &Vector3<f64>,
    shooting: &ShootingSettings,
    creep: &CreepSettings,
) -> Result<Step, ModelError> {
    let (shot, creep_steps) = solve(&walker.swing, boundary, guess, shooting, creep)?;
    complete_step(walker, shot, creep_steps, model, PositiveWork::Integrated)
}

/// Completes a converged swing into a step: the knee lock, the heel strike of `model` and the
/// ledger, with or without the swing's positive anti-gravity work as `work` says.
pub fn complete_step(
    walker: &Walker,
    shot: Shot<SWING_LINKS>,
    creep: Vec<CreepStep<SWING_LINKS>>,
    model: HeelStrike,
    work: PositiveWork,
) -> Result<Step, ModelError> {
    let integrals = swing_integrals(walker, &shot, work);
    let (q1, v1) = (&shot.end.q, &shot.end.v);
    let knee_lock = walker.knee_lock(q1, v1)?;
    let heel_strike = walker.heel_strike(model, q1, &knee_lock.after)?;
    let start = (&shot.boundary.start, &shot.initial_rates);
    let ledger = Ledger::of_step(walker, start, (q1, v1), integrals, &knee_lock, heel_strike.loss);
    Ok(Step {
        shot,
        creep,
        knee_lock,
        landing: Landing::Impact(heel_strike),
        ledger,
    })
}

/// What the ledger takes from the shot's path: the swing's friction and, as `work` says, its
/// anti-gravity muscles' positive work (J), the hip angle's peak (rad) and the swing time (s).
fn swing_integrals(walker: &Walker, shot: &Shot<SWING_LINKS>, work: PositiveWork) -> SwingIntegrals {
    SwingIntegrals {
        friction: shot.end.friction,
        anti_gravity_positive_work: match work {
            PositiveWork::Integrated => anti_gravity_positive_work(&walker.swing, &shot.trajectory),
            PositiveWork::Skipped => f64::NAN,
        },
        hip_angle_peak: hip_angle_peak(&shot.trajectory, &shot.boundary.start, &shot.end.q),
        duration: shot.boundary.duration,
    }
}

/// Completes a converged swing of a step of length and pre-emptive impulse
/// `(step_m, impulse_n_s)` (m, N s; 0: none, MODEL.md section 11) into a periodic step: the knee
/// lock, the impulse, the heel strike onto double support, and double support with the push-off
/// force that makes it end at the swing's own stance rate at toe-off, solved as `how` says (its
/// Newton iteration starts from the energy balance with `how.friction_guess` J of
/// double-support friction, e.g. a neighbouring step's, or 0). The walker's stance leg must be
/// its straight thigh + shank (MODEL.md section 9). The ledger has the swing's positive
/// anti-gravity work as `work` says.
pub fn complete_periodic_step(
    walker: &Walker,
    shot: Shot<SWING_LINKS>,
    creep: Vec<CreepStep<SWING_LINKS>>,
    (step_m, impulse_n_s): (f64, f64),
    how: &PushOffSolve,
    work: PositiveWork,
) -> Result<Step, ModelError> {
    if let Some((field, value, expected)) = walker.body.stance_leg_mismatch() {
        return Err(ModelError::InvalidInput {
            field,
            value,
            reason: format!(
                "the periodic step needs the stance leg to be the straight thigh + shank ({expected:.6}): both legs are the same leg"
            ),
        });
    }
    let integrals = swing_integrals(walker, &shot, work);
    let knee_lock = walker.knee_lock(&shot.end.q, &shot.end.v)?;
    let (end, ledger) = periodic_end(
        walker,
        (step_m, impulse_n_s),
        (&shot.boundary.start, &shot.initial_rates),
        (&shot.end.q, &shot.end.v),
        &knee_lock,
        integrals,
        how,
    )?;
    Ok(Step {
        shot,
        creep,
        knee_lock,
        landing: Landing::DoubleSupport(Box::new(end)),
        ledger,
    })
}

/// The pre-emptive impulse, the heel strike onto double support, double support and the ledgers
/// of a periodic step of length and impulse `(step_m, impulse_n_s)` (m, N s) whose swing runs from `start` to `end` (each `(q, v)`, rad and rad/s),
/// ends in the knee lock `knee_lock`, and has the path's `integrals`: the end of [`complete_periodic_step`] after the knee lock, also evaluated
/// on its own along the design sensitivities' tangents. Returns the periodic end and the
/// swing's ledger.
pub fn periodic_end(
    walker: &Walker,
    (step_m, impulse_n_s): (f64, f64),
    start: (&Vector3<f64>, &Vector3<f64>),
    end: (&Vector3<f64>, &Vector3<f64>),
    knee_lock: &ImpactEvent,
    integrals: SwingIntegrals,
    how: &PushOffSolve,
) -> Result<(PeriodicEnd, Ledger), ModelError> {
    let (q0, v0) = start;
    let path = RearLegPath::new(&walker.body, step_m, q0)?;
    let landing = double_support::land(walker, &path, &knee_lock.after, impulse_n_s)?;
    let phase = double_support::solve(walker, &path, landing, v0[STANCE], how)?;
    let ledger = Ledger::of_step(walker, start, end, integrals, knee_lock, landing.loss);
    let launch = phase.launch_work(walker, q0, v0)?;
    let periodic = PeriodicLedger::of_step(&ledger, &phase, launch);
    Ok((
        PeriodicEnd {
            phase,
            ledger: periodic,
        },
        ledger,
    ))
}

impl Step {
    /// The section-5 heel strike, if the step ends with one.
    pub fn heel_strike(&self) -> Option<&ImpactEvent> {
        match &self.landing {
            Landing::Impact(e) => Some(e),
            Landing::DoubleSupport(_) => None,
        }
    }

    /// The double-support end of a periodic step, if it is one.
    pub fn periodic(&self) -> Option<&PeriodicEnd> {
        match &self.landing {
            Landing::Impact(_) => None,
            Landing::DoubleSupport(p) => Some(p),
        }
    }
}
