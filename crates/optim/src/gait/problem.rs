//! The gait problem: a design point to its gait, step, cost and constraints, for the SQP.

use super::actuation::SwingActuation;
use super::closure::{Closure, DesignVariable, DoubleSupport, Kinematics, SwingTime, Timing};
use super::evaluation::{Evaluation, Gait, Measure};
use super::gradients::Gradients;
use super::names::{
    DOUBLE_SUPPORT_CONSTRAINTS, DOUBLE_SUPPORT_SCALARS, END_CONSTRAINTS, PATH_CONSTRAINTS, PRE_EMPTIVE_ANKLE,
    RELEASED_FOOT, TOE_REACH,
};
use super::state::{Accuracy, GaitState};
use crate::cost::{CostModel, CostTerm};
use crate::error::OptimError;
use crate::sqp::{ConstrainedProblem, Derivatives, Point};
use gait_model::energy::{anti_gravity_positive_work, Ledger, PeriodicLedger, PositiveWork};
use gait_model::impact::HeelStrike;
use gait_model::scalar::Scalar;
use gait_model::shooting::{shoot, solve, Boundary, CreepSettings, CreepStep, ShootingSettings, Shot};
use gait_model::step::complete_step;
use gait_model::walker::{Walker, SWING_LINKS};
use nalgebra::DVector;
use std::borrow::Cow;

/// The one range check of a walking speed (m/s, field `speed_m_s`): positive, finite and below
/// 10 m/s (no walking gait of this model is faster).
pub fn check_speed(speed: f64) -> Result<(), OptimError> {
    if speed.is_finite() && speed > 0.0 && speed < 10.0 {
        Ok(())
    } else {
        Err(OptimError::InvalidInput {
            field: "speed_m_s",
            value: speed,
            reason: "must lie in (0, 10) m/s".into(),
        })
    }
}

/// The problem of the best gait at one speed. It never changes while it is solved: what
/// evaluations carry from one to the next is a [`GaitState`] its driver owns.
#[derive(Clone, Debug)]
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
    /// The swing's actuation (default passive); the hip spring's stiffness is then a design
    /// variable and the walker's own stiffness is not used.
    pub actuation: SwingActuation,
    gradients: Gradients,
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
        check_speed(speed)?;
        timing.check(&walker.body, &cost)?;
        Ok(GaitProblem {
            walker,
            speed,
            timing,
            heel_strike,
            cost,
            shooting,
            creep: CreepSettings::default(),
            actuation: SwingActuation::Passive,
            gradients: Gradients::Exact,
        })
    }

    /// The problem with the swing actuated by `actuation`.
    pub fn with_actuation(mut self, actuation: SwingActuation) -> Self {
        self.actuation = actuation;
        self
    }

    /// The design variables in order: the closure's, then the actuation's.
    pub fn design_variables(&self) -> Vec<DesignVariable> {
        let mut design = self.timing.closure().design_variables(self.walker.body.leg_length());
        design.extend_from_slice(self.actuation.design_variables());
        design
    }

    /// The index of the hip spring's stiffness in the design (in units of
    /// [`Walker::hip_spring_scale`]), `None` for a passive swing.
    pub fn hip_spring_index(&self) -> Option<usize> {
        (self.actuation == SwingActuation::HipSpring).then(|| self.timing.closure().design_variables(1.0).len())
    }

    /// The hip spring's stiffness of design `x`, N m/rad (the walker's own for a passive swing).
    pub fn hip_spring(&self, x: &[f64]) -> f64 {
        match self.hip_spring_index() {
            Some(i) => x[i] * self.walker.hip_spring_scale(),
            None => self.walker.hip_spring(),
        }
    }

    /// Refuses a design `x` of the wrong dimension.
    fn check_dimension(&self, x: &[f64]) -> Result<(), OptimError> {
        if x.len() != self.dimension() {
            return Err(OptimError::InvalidInput {
                field: "design",
                value: x.len() as f64,
                reason: format!(
                    "the `{}` closure with a {} swing has {} design variables",
                    self.timing.closure().name(),
                    self.actuation.name(),
                    self.dimension()
                ),
            });
        }
        Ok(())
    }

    /// The walker of design `x`: this problem's, with the design's hip spring.
    pub fn walker_at(&self, x: &[f64]) -> Result<Cow<'_, Walker>, OptimError> {
        self.check_dimension(x)?;
        Ok(match self.hip_spring_index() {
            Some(_) => Cow::Owned(self.walker.with_hip_spring(self.hip_spring(x))?),
            None => Cow::Borrowed(&self.walker),
        })
    }

    /// This problem with the walker of design `x` ([`GaitProblem::walker_at`]).
    pub(super) fn at_design(&self, x: &[f64]) -> Result<Cow<'_, GaitProblem>, OptimError> {
        Ok(match self.walker_at(x)? {
            Cow::Borrowed(_) => Cow::Borrowed(self),
            Cow::Owned(walker) => Cow::Owned(GaitProblem { walker, ..self.clone() }),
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

    /// Number of design variables (the closure's and the actuation's; the step length first).
    pub fn dimension(&self) -> usize {
        self.timing.closure().design_variables(1.0).len() + self.actuation.design_variables().len()
    }

    /// The design of step length `step` m and stance angle at toe-off `stance` rad (ignored by a
    /// closure that fixes it), every further variable at its screening start.
    pub fn design_at(&self, step: f64, stance: f64) -> DVector<f64> {
        let design = self.design_variables();
        let values = design.iter().enumerate().map(|(i, d)| match i {
            0 => step,
            1 => stance,
            _ => d.start.unwrap_or(d.lower),
        });
        DVector::from_iterator(design.len(), values)
    }

    /// What follows the swing under this problem's closure.
    pub fn double_support(&self) -> DoubleSupport {
        self.timing.closure().double_support()
    }

    /// The pre-emptive push-off impulse of design `x`, N s (MODEL.md section 11; 0 unless the
    /// closure has one): its design variable is in units of `M sqrt(g L)`.
    pub fn push_off_impulse(&self, x: &[f64]) -> f64 {
        match self.timing.closure().pre_emptive_impulse() {
            Some(i) => x[i] * self.impulse_scale(),
            None => 0.0,
        }
    }

    /// `M sqrt(g L)`, N s: the unit of the pre-emptive impulse's design variable and of the
    /// heel strike's ground impulses in the constraints.
    pub fn impulse_scale(&self) -> f64 {
        let b = &self.walker.body;
        b.total_mass() * (self.walker.parameters.gravity * b.leg_length()).sqrt()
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

    /// The gait of design point `x`; a periodic closure's swing time is a first guess there,
    /// predicted from the last periodic solve in `state` where there is one.
    pub fn gait(&self, state: &GaitState, x: &DVector<f64>) -> Result<Gait, OptimError> {
        self.check_dimension(x.as_slice())?;
        let v = self.speed;
        let step = x[0];
        let (theta, travel) = self.stance_and_travel(x.as_slice())?;
        let swing_time = match self.swing_time(step, theta, travel) {
            SwingTime::Closed(t) => t,
            // A first guess only: `evaluate_gait` solves for it.
            SwingTime::Solved { guess } => state
                .warm_periodic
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
            push_off_impulse: self.push_off_impulse(x.as_slice()),
            hip_spring: self.hip_spring(x.as_slice()),
            boundary: Boundary {
                start,
                target,
                duration: swing_time,
            },
        })
    }

    /// Solves the step of design point `x` at the problem's own accuracy and measures its cost
    /// and constraints, starting from (and updating) the warm starts in `state`.
    pub fn evaluate_gait(&self, state: &mut GaitState, x: &DVector<f64>) -> Result<Evaluation, OptimError> {
        self.evaluate_gait_at(state, x, Accuracy::Problem)
    }

    /// [`GaitProblem::evaluate_gait`] at `accuracy`.
    pub fn evaluate_gait_at(
        &self,
        state: &mut GaitState,
        x: &DVector<f64>,
        accuracy: Accuracy,
    ) -> Result<Evaluation, OptimError> {
        self.evaluate_measuring(state, x, accuracy, Measure::Report)
    }

    /// [`GaitProblem::evaluate_gait`] measuring only what a search reads ([`Measure::Search`]):
    /// the same cost and sampled constraints bit for bit, without the margins and the lowest
    /// foot height, for callers that rank designs by those alone (the evidence grid).
    pub(crate) fn evaluate_for_search(
        &self,
        state: &mut GaitState,
        x: &DVector<f64>,
    ) -> Result<Evaluation, OptimError> {
        self.evaluate_measuring(state, x, Accuracy::Problem, Measure::Search)
    }

    /// [`GaitProblem::evaluate_gait_at`], measuring what `measure` says.
    pub(super) fn evaluate_measuring(
        &self,
        state: &mut GaitState,
        x: &DVector<f64>,
        accuracy: Accuracy,
        measure: Measure,
    ) -> Result<Evaluation, OptimError> {
        self.at_design(x.as_slice())?
            .evaluate_with_own_walker(state, x, accuracy, measure)
    }

    /// [`GaitProblem::evaluate_measuring`] with `self.walker` as the design's walker.
    fn evaluate_with_own_walker(
        &self,
        state: &mut GaitState,
        x: &DVector<f64>,
        accuracy: Accuracy,
        measure: Measure,
    ) -> Result<Evaluation, OptimError> {
        state.check_deadline()?;
        let shooting = accuracy.shooting(&self.shooting);
        let mut gait = self.gait(state, x)?;
        let mut step = match self.double_support() {
            DoubleSupport::Dynamic => self.periodic_step(state, &mut gait, x, &shooting)?,
            DoubleSupport::Imposed => {
                let (shot, creep) = self.swing(state, &gait.boundary, &shooting)?;
                complete_step(&self.walker, shot, creep, self.heel_strike, PositiveWork::Skipped)?
            }
        };
        // The positive work's quadrature, once for the step found (the periodic closure's
        // secant completes several), and only where it is read.
        if measure == Measure::Report || self.cost.terms.contains(&CostTerm::AntiGravityWork) {
            step.ledger.anti_gravity_positive_work =
                anti_gravity_positive_work(&self.walker.swing, &step.shot.trajectory);
        }
        let (terms, cost_per_m) = self.cost_of(&gait, &step.ledger, step.periodic().map(|p| &p.ledger));
        let (margins, min_foot_height, path) = self.margins(state.sampling(), &gait, &step, measure)?;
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

    /// The cost's terms (J per step) and the cost (J/m) of a step of gait `gait` with the
    /// swing's ledger `ledger` and, for a periodic step, the whole step's `periodic`, with this
    /// problem's walker (the design's, for a problem from [`GaitProblem::at_design`]).
    pub(super) fn cost_of(
        &self,
        gait: &Gait,
        ledger: &Ledger,
        periodic: Option<&PeriodicLedger>,
    ) -> (Vec<(CostTerm, f64)>, f64) {
        let terms = self
            .cost
            .per_step(&self.walker, self.speed, gait.step_length, ledger, periodic);
        let cost_per_m = terms.iter().map(|t| t.1).sum::<f64>() / gait.step_length;
        (terms, cost_per_m)
    }

    /// The swing of boundary `b` with `shooting`: Newton from the warm start in `state` if
    /// there is one, else from the straight guess with creeping. The solution becomes the next
    /// warm start.
    pub(super) fn swing(
        &self,
        state: &mut GaitState,
        b: &Boundary<SWING_LINKS>,
        shooting: &ShootingSettings,
    ) -> Result<(Shot<SWING_LINKS>, Vec<CreepStep<SWING_LINKS>>), OptimError> {
        let (shot, creep) = match state.warm.map(|w| shoot(&self.walker.swing, b, &w, shooting)) {
            Some(Ok(shot)) => (shot, Vec::new()),
            _ => solve(&self.walker.swing, b, &b.straight_guess(), shooting, &self.creep)?,
        };
        state.warm = Some(shot.initial_rates);
        Ok((shot, creep))
    }
}

impl ConstrainedProblem for GaitProblem {
    type State = GaitState;

    fn bounds(&self) -> (DVector<f64>, DVector<f64>) {
        let design = self.design_variables();
        (
            DVector::from_iterator(design.len(), design.iter().map(|d| d.lower)),
            DVector::from_iterator(design.len(), design.iter().map(|d| d.upper)),
        )
    }

    /// `name@k` for sample k of each path constraint, `double_support`, `toe_reach`, then the
    /// end-rate constraints.
    fn constraint_names(&self, state: &GaitState) -> Vec<String> {
        let n = state.sampling().swing_count();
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
            let m = state.sampling().double_support_count();
            names.extend(
                DOUBLE_SUPPORT_CONSTRAINTS
                    .iter()
                    .flat_map(|c| (0..m).map(move |k| format!("{c}@{k}"))),
            );
            names.extend(DOUBLE_SUPPORT_SCALARS.iter().map(|c| c.to_string()));
            if self.timing.closure().pre_emptive_impulse().is_some() {
                names.push(PRE_EMPTIVE_ANKLE.into());
            }
        }
        names
    }

    /// The evaluation at the screening tolerance: ranking starts needs no more, and the SQP
    /// evaluates every start again at the problem's own.
    fn screen(&self, state: &mut GaitState, x: &DVector<f64>) -> Result<Point, OptimError> {
        Ok(self
            .evaluate_measuring(state, x, Accuracy::Screening, Measure::Search)?
            .point())
    }

    fn evaluate(&self, state: &mut GaitState, x: &DVector<f64>) -> Result<Point, OptimError> {
        let e = self.evaluate_for_search(state, x)?;
        let point = e.point();
        if self.has_exact_derivatives() {
            state.last = Some((x.clone(), state.sampling().clone(), e));
        }
        Ok(point)
    }

    /// Exact derivatives (see [`super::sensitivity`]) from the last evaluation if it was at `x`,
    /// else from a new one; `None` where the problem has none.
    fn derivatives(&self, state: &mut GaitState, x: &DVector<f64>) -> Option<Result<Derivatives, OptimError>> {
        if !self.has_exact_derivatives() {
            return None;
        }
        let e = match state.last.take() {
            Some((y, sampling, e)) if &y == x && &sampling == state.sampling() => e,
            _ => match self.evaluate_for_search(state, x) {
                Ok(e) => e,
                Err(err) => return Some(Err(err)),
            },
        };
        Some(self.design_derivatives(state, x, &e))
    }
}

/// `GaitProblem` is shared, never mutated, while it is solved: a compile-time check.
const _: fn() = || {
    fn shared<T: Sync + Send>() {}
    shared::<GaitProblem>();
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::{test_problem, FixedFraction, Periodic};

    /// A search's evaluation leaves out only what no search reads: the same cost and sampled
    /// constraints bit for bit as the reported evaluation from the same warm start, no margins,
    /// and the positive anti-gravity work only where the cost charges it; the reported one has
    /// that work as the quadrature gives it, at least the net muscle work.
    #[test]
    fn a_search_evaluation_is_the_report_without_its_margins_and_unread_work() {
        let timings = [
            (Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 }), 0.2),
            (Timing::Periodic(Periodic::default()), 0.15),
        ];
        for (timing, theta) in timings {
            for charged in [false, true] {
                let mut terms = CostModel::thesis().terms;
                if charged {
                    terms.push(CostTerm::AntiGravityWork);
                }
                let p = test_problem(timing, CostModel::new(terms, None).unwrap());
                let x = DVector::from_vec(vec![0.7, theta]);
                let search = p.evaluate_for_search(&mut GaitState::default(), &x).unwrap();
                let report = p.evaluate_gait(&mut GaitState::default(), &x).unwrap();
                assert_eq!(search.cost_per_m.to_bits(), report.cost_per_m.to_bits());
                assert_eq!(search.path, report.path);
                assert!(search.margins.is_empty() && search.min_foot_height.0.is_nan());
                assert!(!report.margins.is_empty() && report.min_foot_height.0.is_finite());
                let work = report.step.ledger.anti_gravity_positive_work;
                assert_eq!(
                    work,
                    anti_gravity_positive_work(&p.walker.swing, &report.step.shot.trajectory)
                );
                assert!(work > 0.0 && work >= report.step.ledger.muscle_work - 1e-12, "{work}");
                let searched = search.step.ledger.anti_gravity_positive_work;
                if charged {
                    assert_eq!(searched, work);
                } else {
                    assert!(searched.is_nan());
                }
            }
        }
    }
}
