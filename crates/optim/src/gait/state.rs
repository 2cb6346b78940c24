//! What one solve carries from one evaluation of a [`super::GaitProblem`] to the next. The problem
//! never changes while it is solved (it is `Sync`, and one problem may be solved by several
//! drivers at once); each driver owns a [`GaitState`] and passes it to every evaluation, as
//! pinocchio keeps a `Model` apart from its `Data`.

use super::evaluation::{Evaluation, Gait};
use super::sampling::{SamplePoint, Sampling};
use super::warm_start::{PeriodicWarmStart, MAX_DESIGN};
use crate::error::OptimError;
use gait_model::energy::{Ledger, PeriodicLedger};
use gait_model::integrate::Method;
use gait_model::shooting::ShootingSettings;
use nalgebra::{DVector, Vector3};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The default samples of the swing per path constraint.
pub const DEFAULT_SAMPLES: usize = 32;

/// The shooting and integration tolerance of screening evaluations, rad (the integrator's a
/// tenth of it): ranking the screening grid by merit needs no more.
pub const SCREENING_TOLERANCE: f64 = 1e-6;

/// How accurately an evaluation solves the step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Accuracy {
    /// The problem's own shooting and integrator tolerances: every evaluation the SQP judges
    /// and every one reported.
    Problem,
    /// The problem's tolerances loosened to [`SCREENING_TOLERANCE`]: enough to rank starts.
    Screening,
}

impl Accuracy {
    /// The shooting settings `shooting` at this accuracy.
    pub fn shooting(self, shooting: &ShootingSettings) -> ShootingSettings {
        let mut s = *shooting;
        if self == Accuracy::Screening {
            s.tolerance = s.tolerance.max(SCREENING_TOLERANCE);
            if let Method::Adaptive { tolerance } | Method::Dopri5 { tolerance } = &mut s.integrator.method {
                *tolerance = tolerance.max(0.1 * SCREENING_TOLERANCE);
            }
        }
        s
    }
}

/// The evaluations' state: the warm starts, the samples per path constraint, the deadline and
/// the last evaluation (kept for its derivatives).
#[derive(Clone, Debug)]
pub struct GaitState {
    /// The next swing's Newton guess, rad/s: the last swing's initial rates.
    pub(super) warm: Option<Vector3<f64>>,
    /// What the last periodic root solve leaves for the next.
    pub(super) warm_periodic: Option<PeriodicWarmStart>,
    /// Where the path constraints are sampled.
    sampling: Sampling,
    /// Evaluations after this instant fail with [`OptimError::TimeLimit`] (the limit, s).
    deadline: Option<(Instant, f64)>,
    /// The last evaluation the SQP asked for, at its design and samples.
    pub(super) last: Option<(DVector<f64>, Sampling, Evaluation)>,
    /// The screening memo this point shares with problems that differ only in their cost, and
    /// the point's key in it.
    screening: Option<(Arc<ScreeningMemo>, String)>,
}

impl Default for GaitState {
    /// No warm start, [`DEFAULT_SAMPLES`] samples, no time limit.
    fn default() -> Self {
        GaitState {
            warm: None,
            warm_periodic: None,
            sampling: Sampling::even(DEFAULT_SAMPLES),
            deadline: None,
            last: None,
            screening: None,
        }
    }
}

impl GaitState {
    /// Seeds the next swing's Newton guess (rad/s), e.g. from a neighbouring speed's optimum.
    pub fn warm_start(&mut self, rates: Vector3<f64>) {
        self.warm = Some(rates);
    }

    /// Shares `memo` for this point's screening under `key`, which must name everything but the
    /// cost's coefficients that decides the point's dynamics (see [`ScreeningMemo`]).
    pub fn share_screening(&mut self, memo: Arc<ScreeningMemo>, key: String) {
        self.screening = Some((memo, key));
    }

    /// The screening memo shared and this point's key in it.
    pub(super) fn screening(&self) -> Option<(Arc<ScreeningMemo>, String)> {
        self.screening.clone()
    }

    /// A copy of this state that shares no screening memo.
    pub(super) fn without_screening(&self) -> GaitState {
        GaitState {
            screening: None,
            ..self.clone()
        }
    }

    /// Whether evaluations have a deadline.
    pub(super) fn has_time_limit(&self) -> bool {
        self.deadline.is_some()
    }

    /// Evenly spaced samples of the swing per path constraint.
    pub fn samples(&self) -> usize {
        self.sampling.per_constraint()
    }

    /// Where the path constraints are sampled.
    pub fn sampling(&self) -> &Sampling {
        &self.sampling
    }

    /// Sets the samples to `n` evenly spaced ones per path constraint (at least 8), removing
    /// any added ones.
    pub fn set_samples(&mut self, n: usize) {
        self.sampling = Sampling::even(n);
    }

    /// Adds samples of the path constraints at and around `point` (see
    /// [`Sampling::add_around`]); returns how many.
    pub fn add_samples_around(&mut self, point: SamplePoint) -> usize {
        self.sampling.add_around(point)
    }

    /// Starts a time limit of `seconds` for the evaluations from now on (`None`: no limit).
    /// Results then depend on the machine's speed; sweeps set none unless asked.
    pub fn set_time_limit(&mut self, seconds: Option<f64>) {
        self.deadline = seconds.and_then(|s| {
            // A limit too long to represent is no limit.
            let d = Duration::try_from_secs_f64(s.max(0.0)).ok()?;
            Some((Instant::now().checked_add(d)?, s))
        });
    }

    /// Whether the time limit has passed.
    pub fn timed_out(&self) -> bool {
        self.deadline.is_some_and(|(d, _)| Instant::now() >= d)
    }

    /// Hands the exact `dT/dx` and `d(T + T_ds)/dT` of the periodic solve at `x` (swing time
    /// `time` s) to the next root solve's warm start, if it is still the one that solve left.
    pub(super) fn learn_periodic(&mut self, x: &DVector<f64>, time: f64, gradient: [f64; MAX_DESIGN], slope: f64) {
        if let Some(w) = self.warm_periodic {
            if w.x == PeriodicWarmStart::design_of(x) && w.time == time {
                self.warm_periodic = Some(w.with_derivatives(gradient, slope));
            }
        }
    }

    /// An error if the time limit has passed.
    pub(super) fn check_deadline(&self) -> Result<(), OptimError> {
        match self.deadline {
            Some((deadline, seconds)) if Instant::now() >= deadline => Err(OptimError::TimeLimit { seconds }),
            _ => Ok(()),
        }
    }
}

/// Screenings shared by optimisations whose problems differ only in their cost (see
/// [`super::screening`]), kept by the key the caller gives each point (it must name everything that
/// decides the dynamics: the run without its cost coefficients, the variant and the speed).
#[derive(Default)]
pub struct ScreeningMemo {
    pub(super) entries: Mutex<HashMap<String, Arc<Screening>>>,
}

impl std::fmt::Debug for ScreeningMemo {
    /// The number of points kept, not their evaluations.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.entries.lock().map_or(0, |m| m.len());
        write!(f, "ScreeningMemo({n} points)")
    }
}

/// One point's screening: the candidates, what their evaluations give a cost (in order), and
/// the state after them (the warm starts the searches that follow begin from).
#[derive(Debug)]
pub(super) struct Screening {
    pub(super) candidates: Vec<DVector<f64>>,
    pub(super) evaluations: Vec<Result<Costable, OptimError>>,
    pub(super) after: GaitState,
}

/// What a cost and the SQP read of an evaluation: a few hundred numbers, not its trajectories.
#[derive(Debug)]
pub(super) struct Costable {
    pub(super) gait: Gait,
    pub(super) ledger: Ledger,
    pub(super) periodic: Option<PeriodicLedger>,
    pub(super) path: DVector<f64>,
}

impl Costable {
    pub(super) fn of(e: &Evaluation) -> Self {
        Costable {
            gait: e.gait,
            ledger: e.step.ledger,
            periodic: e.step.periodic().map(|p| p.ledger),
            path: e.path.clone(),
        }
    }
}
