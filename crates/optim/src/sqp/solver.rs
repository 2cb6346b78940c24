//! The Sl1QP iteration itself, as an argmin `Solver`.

use super::problem::{ConstrainedProblem, Point};
use super::settings::SqpSettings;
use crate::error::OptimError;
use crate::qp;
use argmin::core::{Error as ArgminError, IterState, Problem, Solver, State, TerminationReason, KV};
use nalgebra::{DMatrix, DVector};

mod kkt;
mod step;

/// How an optimisation ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// A KKT point (or a step below tolerance) at a feasible point.
    Optimal,
    /// No feasible point was found; the reason says what was tried.
    Infeasible(String),
    /// The search ended at a feasible point that is not a KKT point: the iteration budget ran
    /// out there, or the search later left feasibility for good and its best feasible iterate is
    /// returned.
    MaxIterations,
    /// The method could not continue (trust region collapse, QP failure).
    Failed(String),
}

impl Status {
    /// `optimal`, `infeasible: ...`, `max-iterations` or `failed: ...`.
    pub fn label(&self) -> String {
        match self {
            Status::Optimal => "optimal".into(),
            Status::Infeasible(r) => format!("infeasible: {r}"),
            Status::MaxIterations => "max-iterations".into(),
            Status::Failed(r) => format!("failed: {r}"),
        }
    }
}

/// The result of an SQP run.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Final design point.
    pub x: DVector<f64>,
    /// Objective and constraints there.
    pub point: Point,
    /// Multipliers of the constraints (>= 0).
    pub multipliers: DVector<f64>,
    /// `max(|grad L|_inf / s, violation, max |lambda_i c_i| / s)` with `s = 1 + |grad f|_inf`.
    pub kkt_residual: f64,
    /// Names of the active constraints, and `lower:i` / `upper:i` for active bounds.
    pub active: Vec<String>,
    /// How it ended.
    pub status: Status,
    /// Problem evaluations, finite differences included.
    pub evaluations: usize,
    /// SQP iterations.
    pub iterations: u64,
}

/// The SQP method as an argmin solver. Construct with [`Sqp::new`], run through argmin's
/// `Executor` with the start as the initial parameter, read [`Sqp::solution`] afterwards. It
/// holds the problem's state (`S`, [`ConstrainedProblem::State`]) for the run.
#[derive(Debug)]
pub struct Sqp<'a, S> {
    settings: SqpSettings,
    /// The problem's state, passed to every evaluation.
    problem_state: &'a mut S,
    names: Vec<String>,
    lower: DVector<f64>,
    upper: DVector<f64>,
    x: DVector<f64>,
    /// The current point (objective infinite until `init` has evaluated the start).
    point: Point,
    gradient: DVector<f64>,
    jacobian: DMatrix<f64>,
    hessian: DMatrix<f64>,
    /// The Hessian model's starting scale (`hessian` starts as this times the identity).
    hessian_scale: f64,
    multipliers: DVector<f64>,
    radius: f64,
    penalty: f64,
    kkt: f64,
    evaluations: usize,
    exit: Option<Status>,
    /// The feasible iterate of lowest objective so far, with its QP multipliers and KKT
    /// residual: what the run returns if it ends infeasible after it.
    best_feasible: Option<Iterate>,
}

/// An iterate of the SQP as [`Sqp::solution`] reports it.
#[derive(Clone, Debug)]
struct Iterate {
    x: DVector<f64>,
    point: Point,
    multipliers: DVector<f64>,
    kkt: f64,
}

type SqpState = IterState<DVector<f64>, (), (), (), (), f64>;

/// The l1 penalty is never raised above this: beyond it the QP is too badly scaled to trust.
const MAX_PENALTY: f64 = 1e6;

/// The Hessian model's largest eigenvalue is kept within this factor of its smallest and of its
/// starting scale.
const MAX_CONDITION: f64 = 1e12;

impl<'a, S> Sqp<'a, S> {
    /// A solver with `settings`, evaluating its problem in `problem_state`.
    pub fn new(settings: SqpSettings, problem_state: &'a mut S) -> Self {
        Sqp {
            settings,
            problem_state,
            names: Vec::new(),
            lower: DVector::zeros(0),
            upper: DVector::zeros(0),
            x: DVector::zeros(0),
            point: Point {
                objective: f64::INFINITY,
                constraints: DVector::zeros(0),
            },
            gradient: DVector::zeros(0),
            jacobian: DMatrix::zeros(0, 0),
            hessian: DMatrix::zeros(0, 0),
            hessian_scale: 1.0,
            multipliers: DVector::zeros(0),
            radius: settings.initial_radius,
            penalty: settings.initial_penalty,
            kkt: f64::INFINITY,
            evaluations: 0,
            exit: None,
            best_feasible: None,
        }
    }

    fn merit(&self, p: &Point) -> f64 {
        p.objective + self.penalty * p.violation()
    }

    fn evaluate<O: ConstrainedProblem<State = S>>(
        &mut self,
        problem: &mut Problem<O>,
        x: &DVector<f64>,
    ) -> Result<Point, OptimError> {
        self.evaluations += 1;
        let r = problem
            .problem("evaluation_count", |p| Ok(p.evaluate(&mut *self.problem_state, x)))
            .unwrap_or_else(|e| Err(OptimError::Qp(e.to_string())))?;
        if !r.objective.is_finite() {
            return Err(OptimError::NonFinite {
                what: "objective".into(),
            });
        }
        if let Some(i) = r.constraints.iter().position(|c| !c.is_finite()) {
            return Err(OptimError::NonFinite {
                what: self.names.get(i).cloned().unwrap_or_default(),
            });
        }
        Ok(r)
    }

    /// First derivatives at `self.x`: the problem's own if it has them (and they have the
    /// point's shape), else central differences of objective and constraints (one-sided at a
    /// bound or where the other side fails).
    fn differentiate<O: ConstrainedProblem<State = S>>(&mut self, problem: &mut Problem<O>) -> Result<(), OptimError> {
        let n = self.x.len();
        let base = self.point.clone();
        let m = base.constraints.len();
        let exact = problem
            .problem("derivative_count", |p| {
                Ok(p.derivatives(&mut *self.problem_state, &self.x))
            })
            .ok()
            .flatten();
        if let Some(Ok(d)) = exact {
            let finite = d.gradient.iter().chain(d.jacobian.iter()).all(|z| z.is_finite());
            if finite && d.gradient.len() == n && d.jacobian.shape() == (m, n) {
                self.gradient = d.gradient;
                self.jacobian = d.jacobian;
                return Ok(());
            }
        }
        self.gradient = DVector::zeros(n);
        self.jacobian = DMatrix::zeros(m, n);
        for j in 0..n {
            let h = self.settings.difference_step * self.x[j].abs().max(1.0);
            let mut xp = self.x.clone();
            let mut xm = self.x.clone();
            xp[j] = (self.x[j] + h).min(self.upper[j]);
            xm[j] = (self.x[j] - h).max(self.lower[j]);
            let fp = self.evaluate(problem, &xp).ok();
            let fm = self.evaluate(problem, &xm).ok();
            let (a, b, xa, xb) = match (fp, fm) {
                (Some(p), Some(q)) => (p, q, xp[j], xm[j]),
                (Some(p), None) => (p, base.clone(), xp[j], self.x[j]),
                (None, Some(q)) => (base.clone(), q, self.x[j], xm[j]),
                (None, None) => return Err(OptimError::Qp(format!("no finite difference possible in variable {j}"))),
            };
            let dx = xa - xb;
            if dx <= 0.0 {
                return Err(OptimError::Qp(format!("variable {j} has an empty bound interval")));
            }
            self.gradient[j] = (a.objective - b.objective) / dx;
            self.jacobian.set_column(j, &((&a.constraints - &b.constraints) / dx));
        }
        Ok(())
    }

    fn lagrangian_gradient(&self, gradient: &DVector<f64>, jacobian: &DMatrix<f64>) -> DVector<f64> {
        gradient - jacobian.transpose() * &self.multipliers
    }

    /// The solution reached (call after the executor has run). A run that ends infeasible
    /// after a feasible iterate returns that iterate's gait (the feasible one of lowest
    /// objective) as `max-iterations`: a feasible gait, not proven optimal.
    pub fn solution(&self) -> Option<Solution> {
        let last = Iterate {
            x: self.x.clone(),
            point: Some(self.point.clone()).filter(|p| p.objective.is_finite())?,
            multipliers: self.multipliers.clone(),
            kkt: self.kkt,
        };
        let feasible = last.point.violation() <= self.settings.feasibility_tolerance;
        let status = match &self.exit {
            Some(Status::Optimal) if !feasible => Status::Infeasible(format!(
                "the search converged to a stationary point of the violation ({:.3e})",
                last.point.violation()
            )),
            Some(s) => s.clone(),
            None if feasible => Status::MaxIterations,
            None => Status::Infeasible(format!(
                "iteration budget ended with violation {:.3e}",
                last.point.violation()
            )),
        };
        let (it, status) = match (&status, &self.best_feasible) {
            (Status::Infeasible(_), Some(best)) => (best.clone(), Status::MaxIterations),
            _ => (last, status),
        };
        let tol = self.settings.active_tolerance;
        let mut active: Vec<String> = (0..it.point.constraints.len())
            .filter(|&i| it.point.constraints[i].abs() <= tol || it.multipliers[i] > tol)
            .map(|i| self.names[i].clone())
            .collect();
        for j in 0..it.x.len() {
            let span = (self.upper[j] - self.lower[j]).max(1.0);
            if it.x[j] - self.lower[j] <= 1e-9 * span {
                active.push(format!("lower:{j}"));
            }
            if self.upper[j] - it.x[j] <= 1e-9 * span {
                active.push(format!("upper:{j}"));
            }
        }
        Some(Solution {
            x: it.x,
            point: it.point,
            multipliers: it.multipliers,
            kkt_residual: it.kkt,
            active,
            status,
            evaluations: self.evaluations,
            iterations: 0,
        })
    }

    fn stop(&mut self, state: SqpState, status: Status) -> Result<(SqpState, Option<KV>), ArgminError> {
        let reason = match &status {
            Status::Optimal => TerminationReason::SolverConverged,
            other => TerminationReason::SolverExit(other.label()),
        };
        self.exit = Some(status);
        Ok((state.terminate_with(reason), None))
    }
}

impl<O: ConstrainedProblem> Solver<O, SqpState> for Sqp<'_, O::State> {
    fn name(&self) -> &str {
        "Sl1QP"
    }

    fn init(&mut self, problem: &mut Problem<O>, state: SqpState) -> Result<(SqpState, Option<KV>), ArgminError> {
        let x0 = state
            .get_param()
            .cloned()
            .ok_or_else(|| argmin::core::ArgminError::NotInitialized {
                text: "the SQP needs a starting point".into(),
            })?;
        let (lo, hi) = problem.problem("bounds_count", |p| Ok(p.bounds()))?;
        self.names = problem.problem("names_count", |p| Ok(p.constraint_names(&*self.problem_state)))?;
        self.x = DVector::from_iterator(x0.len(), (0..x0.len()).map(|i| x0[i].clamp(lo[i], hi[i])));
        self.lower = lo;
        self.upper = hi;
        let n = self.x.len();
        let point = self.evaluate(problem, &self.x.clone())?;
        self.multipliers = DVector::zeros(point.constraints.len());
        self.point = point;
        self.differentiate(problem)?;
        // Start the Hessian model at a scale the gradient suggests.
        self.hessian_scale = (self.gradient.amax() / self.settings.initial_radius.max(1e-12)).clamp(1e-3, 1e6);
        self.hessian = DMatrix::identity(n, n) * self.hessian_scale;
        let merit = self.merit(&self.point);
        Ok((state.param(self.x.clone()).cost(merit), None))
    }

    fn next_iter(&mut self, problem: &mut Problem<O>, state: SqpState) -> Result<(SqpState, Option<KV>), ArgminError> {
        let n = self.x.len();
        let point = self.point.clone();
        let lower = DVector::from_fn(n, |i, _| (self.lower[i] - self.x[i]).max(-self.radius));
        let upper = DVector::from_fn(n, |i, _| (self.upper[i] - self.x[i]).min(self.radius));
        let s = match self.subproblem_or_restart(&point, &lower, &upper) {
            Ok(s) => s,
            Err(status) => return self.stop(state, status),
        };
        self.multipliers = s.multipliers.clone();
        // Only multipliers of constraints the step can meet measure the price of feasibility;
        // an elastic constraint's multiplier is the penalty itself.
        let price = (0..s.slack.len())
            .filter(|&i| s.slack[i] <= 1e-9)
            .map(|i| s.multipliers[i])
            .fold(0.0, f64::max);
        self.penalty = self.penalty.max(1.5 * price).min(MAX_PENALTY);
        self.kkt = self.kkt_residual(&s, &point);
        let feasible = point.violation() <= self.settings.feasibility_tolerance;
        if feasible
            && self
                .best_feasible
                .as_ref()
                .is_none_or(|b| point.objective < b.point.objective)
        {
            self.best_feasible = Some(Iterate {
                x: self.x.clone(),
                point: point.clone(),
                multipliers: self.multipliers.clone(),
                kkt: self.kkt,
            });
        }
        if feasible && self.kkt <= self.settings.kkt_tolerance {
            return self.stop(state, Status::Optimal);
        }
        let d = &s.step;
        let linear = &point.constraints + &self.jacobian * d;
        let linear_violation: f64 = linear.iter().map(|c| (-c).max(0.0)).sum();
        let predicted = -(self.gradient.dot(d) + 0.5 * d.dot(&(&self.hessian * d)))
            + self.penalty * (point.violation() - linear_violation);
        let stalled = d.amax() <= self.settings.step_tolerance || predicted <= 1e-14 * (1.0 + point.objective.abs());
        if stalled
            || (!feasible
                && point.violation() - linear_violation <= 1e-12 * point.violation()
                && d.amax() < 0.5 * self.radius)
        {
            self.certify(feasible);
            return self.stop(state, self.stalled_status(feasible, &point));
        }
        self.try_step(problem, d, predicted, (&lower, &upper), linear_violation);
        if self.radius < self.settings.min_radius {
            let point = self.point.clone();
            let feasible = point.violation() <= self.settings.feasibility_tolerance;
            self.certify(feasible);
            let status = self.stalled_status(feasible, &point);
            return self.stop(state, status);
        }
        let merit = self.merit(&self.point);
        Ok((state.param(self.x.clone()).cost(merit), None))
    }
}

impl<S> Sqp<'_, S> {
    /// [`Sqp::subproblem`], solved once more from the starting Hessian model if it fails: the
    /// quasi-Newton model may be what the QP cannot handle.
    fn subproblem_or_restart(
        &mut self,
        point: &Point,
        lower: &DVector<f64>,
        upper: &DVector<f64>,
    ) -> Result<qp::QpSolution, Status> {
        self.subproblem(point, lower, upper).or_else(|status| {
            let n = self.x.len();
            let start = DMatrix::identity(n, n) * self.hessian_scale;
            if self.hessian == start {
                return Err(status);
            }
            self.hessian = start;
            self.subproblem(point, lower, upper)
        })
    }

    /// The QP subproblem at `point` within the step bounds `lower`, `upper`. While slacks are in
    /// use, the penalty may be too small to make the linearised constraints worth meeting: it is
    /// raised, as long as that actually reduces the linearised violation (it cannot when the
    /// linearisations contradict each other). The error is the status to stop with.
    fn subproblem(
        &mut self,
        point: &Point,
        lower: &DVector<f64>,
        upper: &DVector<f64>,
    ) -> Result<qp::QpSolution, Status> {
        let mut sol: Option<qp::QpSolution> = None;
        for _ in 0..4 {
            let sub = qp::Subproblem {
                hessian: &self.hessian,
                gradient: &self.gradient,
                constraints: &point.constraints,
                jacobian: &self.jacobian,
                penalty: self.penalty,
                lower,
                upper,
            };
            let s = match (qp::solve(&sub), &sol) {
                (Ok(s), _) => s,
                (Err(_), Some(_)) => {
                    self.penalty /= 10.0;
                    break;
                }
                (Err(e), None) => return Err(Status::Failed(e.to_string())),
            };
            if let Some(prev) = &sol {
                if s.slack.sum() > 0.9 * prev.slack.sum() {
                    self.penalty /= 10.0;
                    break;
                }
            }
            let raise = s.slack.amax() > 1e-9 && self.penalty < MAX_PENALTY;
            sol = Some(s);
            if !raise {
                break;
            }
            self.penalty *= 10.0;
        }
        sol.ok_or_else(|| Status::Failed("no QP subproblem could be solved".into()))
    }

    /// The KKT residual at `point` with the subproblem's multipliers: the Lagrangian gradient
    /// with the true bounds' multipliers, the violation and the complementarity, relative to the
    /// gradient's scale so that the test means the same in any units.
    fn kkt_residual(&self, s: &qp::QpSolution, point: &Point) -> f64 {
        let mut lg = self.lagrangian_gradient(&self.gradient, &self.jacobian);
        for j in 0..self.x.len() {
            if self.upper[j] - self.x[j] <= self.radius {
                lg[j] += s.bound_multipliers.0[j];
            }
            if self.x[j] - self.lower[j] <= self.radius {
                lg[j] -= s.bound_multipliers.1[j];
            }
        }
        let complementarity = (0..point.constraints.len())
            .map(|i| (s.multipliers[i] * point.constraints[i]).abs())
            .fold(0.0, f64::max);
        self.residual_of(&lg, point, complementarity)
    }

    /// The KKT residual of a Lagrangian gradient `lg` and a `complementarity` at `point`, each
    /// relative to the gradient's scale, with `point`'s violation.
    fn residual_of(&self, lg: &DVector<f64>, point: &Point, complementarity: f64) -> f64 {
        let scale = 1.0 + self.gradient.amax();
        (lg.amax() / scale).max(point.violation()).max(complementarity / scale)
    }

    /// Where the search stalls at a feasible point its QP multipliers do not certify (the
    /// trust-region box may bind), the least-squares multipliers' residual replaces theirs if it
    /// is smaller: the residual belongs to the point, whichever multipliers attain it.
    fn certify(&mut self, feasible: bool) {
        if !feasible || self.kkt <= self.settings.acceptable_kkt {
            return;
        }
        if let Some((kkt, multipliers)) = self.least_squares_kkt() {
            if kkt < self.kkt {
                self.kkt = kkt;
                self.multipliers = multipliers;
            }
        }
    }

    /// The verdict when no further progress is possible: optimal at a feasible point whose KKT
    /// residual is within `acceptable_kkt` (the finite differences' noise floor), infeasible at
    /// an infeasible one, failed otherwise.
    fn stalled_status(&self, feasible: bool, point: &Point) -> Status {
        if !feasible {
            Status::Infeasible(format!(
                "no step reduces the constraint violation {:.3e} (most violated: {})",
                point.violation(),
                self.most_violated(point)
            ))
        } else if self.kkt <= self.settings.acceptable_kkt {
            Status::Optimal
        } else {
            Status::Failed(format!(
                "stalled at a feasible point with KKT residual {:.2e}",
                self.kkt
            ))
        }
    }

    fn most_violated(&self, point: &Point) -> String {
        (0..point.constraints.len())
            .min_by(|&a, &b| point.constraints[a].total_cmp(&point.constraints[b]))
            .map(|i| format!("{} = {:.4}", self.names[i], point.constraints[i]))
            .unwrap_or_default()
    }
}
