//! The gait problem: a design point to its gait, step, cost and constraints, for the SQP.

use super::closure::{Closure, DoubleSupport, Kinematics, SwingTime, Timing};
use super::gradients::Gradients;
use super::names::{
    DOUBLE_SUPPORT_CONSTRAINTS, DOUBLE_SUPPORT_SCALARS, END_CONSTRAINTS, PATH_CONSTRAINTS, RELEASED_FOOT, TOE_REACH,
};
use super::warm_start::PeriodicWarmStart;
use crate::cost::{CostModel, CostTerm};
use crate::error::OptimError;
use crate::sqp::{ConstrainedProblem, Derivatives, Point};
use gait_model::impact::HeelStrike;
use gait_model::integrate::Method;
use gait_model::scalar::Scalar;
use gait_model::shooting::{shoot, solve, Boundary, CreepSettings, CreepStep, ShootingSettings, Shot};
use gait_model::step::{complete_step, Step};
use gait_model::walker::Walker;
use nalgebra::{DVector, Vector3};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::cell::{Cell, RefCell};
use std::time::{Duration, Instant};

/// The gait a design point describes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gait {
    /// Step length `S`, m.
    pub step_length: f64,
    /// Swing time `T`, s.
    pub swing_time: f64,
    /// Double-support time, s.
    pub double_support_time: f64,
    /// Hip travel in double support `D_ds = S/2 - L sin theta_i`, m.
    pub double_support_travel: f64,
    /// Toe-off and heel-strike angles and the swing time.
    pub boundary: Boundary<3>,
}

/// One constraint's tightest margin along the swing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Margin {
    /// The constraint's name.
    pub name: Cow<'static, str>,
    /// Its value (>= 0 when satisfied), in `units`.
    pub value: f64,
    /// Where it is tightest: s from toe-off along the swing, s from heel strike for the
    /// `double_support_*` constraints (`null` for a scalar constraint).
    pub time_s: Option<f64>,
    /// Units of `value`.
    pub units: Cow<'static, str>,
}

/// A design point evaluated: the gait, its step, the cost and the constraint margins.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// The gait.
    pub gait: Gait,
    /// The solved step (swing, impacts, ledger).
    pub step: Step,
    /// Cost terms selected, J per step.
    pub terms: Vec<(CostTerm, f64)>,
    /// Their sum divided by the step length, J/m.
    pub cost_per_m: f64,
    /// Every constraint's tightest margin: the path constraints, `double_support`, the end rates.
    pub margins: Vec<Margin>,
    /// Lowest foot height in mid-swing, m, and when (s).
    pub min_foot_height: (f64, f64),
    /// The constraints the SQP sees: each path constraint at every sample, `double_support`,
    /// `toe_reach`, then the end rates ([`END_CONSTRAINTS`]).
    pub path: DVector<f64>,
}

/// The problem of the best gait at one speed.
#[derive(Debug)]
pub struct GaitProblem {
    /// The walker.
    pub walker: Walker,
    /// Walking speed, m/s.
    pub speed: f64,
    /// Timing closure.
    pub timing: Timing,
    /// Heel-strike model (the periodic closure always lands onto double support instead).
    pub heel_strike: HeelStrike,
    /// The cost model: terms summed (J per step) and their coefficients.
    pub cost: CostModel,
    /// Shooting settings for every swing.
    pub shooting: ShootingSettings,
    /// Creeping settings when Newton fails from the guess.
    pub creep: CreepSettings,
    /// Samples of the swing for each path constraint (refined at the tightest one), default 32;
    /// the optimiser raises it when a constraint dips between samples.
    pub(super) samples: Cell<usize>,
    /// When set, evaluations after this instant fail with [`OptimError::TimeLimit`].
    deadline: Cell<Option<(Instant, f64)>>,
    warm: RefCell<Option<Vector3<f64>>>,
    /// What the last periodic root solve leaves for the next.
    pub(super) warm_periodic: Cell<Option<PeriodicWarmStart>>,
    /// Whether evaluations are screening ones, at [`SCREENING_TOLERANCE`].
    screening: Cell<bool>,
    gradients: Gradients,
    /// The last evaluation the SQP asked for, with its samples per path constraint, kept for
    /// its derivatives.
    last: RefCell<Option<(DVector<f64>, usize, Evaluation)>>,
}

impl GaitProblem {
    /// The problem at `speed` (m/s, positive and finite) with the given models and cost.
    pub fn new(
        walker: Walker,
        speed: f64,
        timing: Timing,
        heel_strike: HeelStrike,
        cost: CostModel,
        shooting: ShootingSettings,
    ) -> Result<Self, OptimError> {
        if !(speed.is_finite() && speed > 0.0 && speed < 10.0) {
            return Err(OptimError::InvalidInput {
                field: "speed_m_s",
                value: speed,
                reason: "must lie in (0, 10) m/s".into(),
            });
        }
        timing.check(&walker.body, &cost)?;
        Ok(GaitProblem {
            walker,
            speed,
            timing,
            heel_strike,
            cost,
            shooting,
            creep: CreepSettings::default(),
            samples: Cell::new(32),
            deadline: Cell::new(None),
            warm: RefCell::new(None),
            warm_periodic: Cell::new(None),
            screening: Cell::new(false),
            gradients: Gradients::Exact,
            last: RefCell::new(None),
        })
    }

    /// The problem with derivatives by `gradients` (default [`Gradients::Exact`]).
    pub fn with_gradients(mut self, gradients: Gradients) -> Self {
        self.gradients = gradients;
        self
    }

    /// How the SQP gets this problem's first derivatives.
    pub fn gradients(&self) -> Gradients {
        self.gradients
    }

    /// Number of design variables (the closure's; the step length first).
    pub fn dimension(&self) -> usize {
        self.timing.closure().design_variables(1.0).len()
    }

    /// What follows the swing under this problem's closure.
    pub fn double_support(&self) -> DoubleSupport {
        self.timing.closure().double_support()
    }

    /// Starts a time limit of `seconds` for the evaluations from now on (`None`: no limit).
    /// Results then depend on the machine's speed; sweeps set none unless asked.
    pub fn set_time_limit(&self, seconds: Option<f64>) {
        self.deadline.set(seconds.and_then(|s| {
            // A limit too long to represent is no limit.
            let d = Duration::try_from_secs_f64(s.max(0.0)).ok()?;
            Some((Instant::now().checked_add(d)?, s))
        }));
    }

    /// Whether the time limit has passed.
    pub fn timed_out(&self) -> bool {
        self.deadline.get().is_some_and(|(d, _)| Instant::now() >= d)
    }

    /// Samples per path constraint.
    pub fn samples(&self) -> usize {
        self.samples.get()
    }

    /// Sets the samples per path constraint (at least 8).
    pub fn set_samples(&self, n: usize) {
        self.samples.set(n.max(8));
    }

    /// Seeds the next swing's Newton guess (rad/s), e.g. from a neighbouring speed's optimum.
    pub fn warm_start(&self, rates: Vector3<f64>) {
        *self.warm.borrow_mut() = Some(rates);
    }

    /// The stance angle at toe-off (rad) and the hip's travel in double support (m) at design
    /// `x`: the closure's closed form (MODEL.md section 6), in `f64` or in dual numbers for
    /// their derivatives.
    pub(crate) fn stance_and_travel<T: Scalar>(&self, x: &[T]) -> Result<(T, T), OptimError>
    where
        dyn Closure: Kinematics<T>,
    {
        Kinematics::<T>::stance_and_travel(self.timing.closure(), &self.walker.body, x)
    }

    /// The swing time of a step of `step` m with stance angle `theta` rad and double-support
    /// travel `travel` m under this problem's closure.
    pub(crate) fn swing_time<T: Scalar>(&self, step: T, theta: T, travel: T) -> SwingTime<T>
    where
        dyn Closure: Kinematics<T>,
    {
        let l = self.walker.body.leg_length();
        Kinematics::<T>::swing_time(self.timing.closure(), self.speed, l, step, theta, travel)
    }

    /// The shooting settings of the evaluations now: the problem's own, or while screening the
    /// same with the shooting and integrator tolerances loosened to [`SCREENING_TOLERANCE`].
    pub(super) fn evaluation_shooting(&self) -> ShootingSettings {
        let mut s = self.shooting;
        if self.screening.get() {
            s.tolerance = s.tolerance.max(SCREENING_TOLERANCE);
            if let Method::Adaptive { tolerance } | Method::Dopri5 { tolerance } = &mut s.integrator.method {
                *tolerance = tolerance.max(0.1 * SCREENING_TOLERANCE);
            }
        }
        s
    }

    /// The gait of design point `x`.
    pub fn gait(&self, x: &DVector<f64>) -> Result<Gait, OptimError> {
        if x.len() != self.dimension() {
            return Err(OptimError::InvalidInput {
                field: "design",
                value: x.len() as f64,
                reason: format!(
                    "the `{}` closure has {} design variables",
                    self.timing.closure().name(),
                    self.dimension()
                ),
            });
        }
        let v = self.speed;
        let step = x[0];
        let (theta, travel) = self.stance_and_travel(x.as_slice())?;
        let swing_time = match self.swing_time(step, theta, travel) {
            SwingTime::Closed(t) => t,
            // A first guess only: `evaluate_gait` solves for it.
            SwingTime::Solved { guess } => self
                .warm_periodic
                .get()
                .map(|m| m.predict(x))
                .filter(|t| *t > 0.0 && *t < step / v)
                .unwrap_or(guess),
        };
        let double_support_time = self.timing.closure().double_support_time(v, step, swing_time, travel);
        if !(swing_time.is_finite() && swing_time > 0.02 && swing_time < 3.0) {
            return Err(OptimError::InvalidInput {
                field: "swing_time_s",
                value: swing_time,
                reason: "the gait's swing time must lie in (0.02, 3) s: no walking gait swings outside it".into(),
            });
        }
        let start = self.walker.toe_off_angles(theta, step)?;
        let target = self.walker.heel_strike_angles(step)?;
        Ok(Gait {
            step_length: step,
            swing_time,
            double_support_time,
            double_support_travel: travel,
            boundary: Boundary {
                start,
                target,
                duration: swing_time,
            },
        })
    }

    /// Solves the step of design point `x` and measures its cost and constraints.
    pub fn evaluate_gait(&self, x: &DVector<f64>) -> Result<Evaluation, OptimError> {
        if let Some((deadline, seconds)) = self.deadline.get() {
            if Instant::now() >= deadline {
                return Err(OptimError::TimeLimit { seconds });
            }
        }
        let mut gait = self.gait(x)?;
        let step = match self.double_support() {
            DoubleSupport::Dynamic => self.periodic_step(&mut gait)?,
            DoubleSupport::Imposed => {
                let (shot, creep) = self.swing(&gait.boundary)?;
                complete_step(&self.walker, shot, creep, self.heel_strike)?
            }
        };
        let periodic = step.periodic().map(|p| &p.ledger);
        let terms = self
            .cost
            .per_step(&self.walker, self.speed, gait.step_length, &step.ledger, periodic);
        let cost_per_m = terms.iter().map(|t| t.1).sum::<f64>() / gait.step_length;
        let (margins, min_foot_height, path) = self.margins(&gait, &step)?;
        Ok(Evaluation {
            gait,
            step,
            terms,
            cost_per_m,
            margins,
            min_foot_height,
            path,
        })
    }

    /// The swing of boundary `b`: Newton from the warm start if there is one, else from the
    /// straight guess with creeping. The solution becomes the next warm start.
    pub(super) fn swing(&self, b: &Boundary<3>) -> Result<(Shot<3>, Vec<CreepStep<3>>), OptimError> {
        let warm = *self.warm.borrow();
        let shooting = self.evaluation_shooting();
        let (shot, creep) = match warm.map(|w| shoot(&self.walker.swing, b, &w, &shooting)) {
            Some(Ok(shot)) => (shot, Vec::new()),
            _ => solve(&self.walker.swing, b, &b.straight_guess(), &shooting, &self.creep)?,
        };
        *self.warm.borrow_mut() = Some(shot.initial_rates);
        Ok((shot, creep))
    }
}

/// The shooting and integration tolerance of screening evaluations, rad (the integrator's a
/// tenth of it): ranking the screening grid by merit needs no more.
pub const SCREENING_TOLERANCE: f64 = 1e-6;

impl ConstrainedProblem for GaitProblem {
    fn bounds(&self) -> (DVector<f64>, DVector<f64>) {
        let design = self.timing.closure().design_variables(self.walker.body.leg_length());
        (
            DVector::from_iterator(design.len(), design.iter().map(|d| d.lower)),
            DVector::from_iterator(design.len(), design.iter().map(|d| d.upper)),
        )
    }

    /// `name@k` for sample k of each path constraint, `double_support`, `toe_reach`, then the
    /// end-rate constraints.
    fn constraint_names(&self) -> Vec<String> {
        let n = self.samples.get().max(8);
        let mut names: Vec<String> = PATH_CONSTRAINTS
            .iter()
            .flat_map(|c| (0..n).map(move |k| format!("{c}@{k}")))
            .collect();
        names.push("double_support".into());
        names.push(TOE_REACH.into());
        names.extend(END_CONSTRAINTS.iter().map(|c| c.to_string()));
        let dynamic = self.double_support() == DoubleSupport::Dynamic;
        if self.heel_strike == HeelStrike::Transfer && !dynamic {
            names.push(RELEASED_FOOT.into());
        }
        if dynamic {
            let m = self.double_support_samples();
            names.extend(
                DOUBLE_SUPPORT_CONSTRAINTS
                    .iter()
                    .flat_map(|c| (0..m).map(move |k| format!("{c}@{k}"))),
            );
            names.extend(DOUBLE_SUPPORT_SCALARS.iter().map(|c| c.to_string()));
        }
        names
    }

    /// The evaluation at the screening tolerance: ranking starts needs no more, and the SQP
    /// evaluates every start again at the problem's own.
    fn screen(&self, x: &DVector<f64>) -> Result<Point, OptimError> {
        self.screening.set(true);
        let e = self.evaluate_gait(x);
        self.screening.set(false);
        let e = e?;
        Ok(Point {
            objective: e.cost_per_m,
            constraints: e.path,
        })
    }

    fn evaluate(&self, x: &DVector<f64>) -> Result<Point, OptimError> {
        let e = self.evaluate_gait(x)?;
        let point = Point {
            objective: e.cost_per_m,
            constraints: e.path.clone(),
        };
        if self.has_exact_derivatives() {
            *self.last.borrow_mut() = Some((x.clone(), self.samples(), e));
        }
        Ok(point)
    }

    /// Exact derivatives (see [`super::sensitivity`]) from the last evaluation if it was at `x`,
    /// else from a new one; `None` where the problem has none.
    fn derivatives(&self, x: &DVector<f64>) -> Option<Result<Derivatives, OptimError>> {
        if !self.has_exact_derivatives() {
            return None;
        }
        let cached = self.last.borrow_mut().take();
        let e = match cached {
            Some((y, n, e)) if &y == x && n == self.samples() => e,
            _ => match self.evaluate_gait(x) {
                Ok(e) => e,
                Err(err) => return Some(Err(err)),
            },
        };
        Some(self.design_derivatives(x, &e))
    }
}
