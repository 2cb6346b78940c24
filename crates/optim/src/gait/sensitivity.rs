//! Exact design sensitivities: the cost's gradient and the constraints' Jacobian with respect to
//! the design `x` (`S`, and `theta_i` where it is free), from one evaluation's own swing, in place
//! of `2n` more swing solves for central differences.
//!
//! The design fixes the boundary problem, `b(x) = (q(0), q_target, T)`, by the closed-form
//! geometry of MODEL.md section 6 and the timing closure. The swing's initial rates `v0` solve
//! `q(T; q(0), v0) = q_target`, so by the implicit function theorem
//! `dv0 = (dq(T)/dv0)^-1 (dq_target - dq(T)/dq(0) dq(0) - q'(T) dT)`, with every matrix from the
//! variational equations, integrated along a replay of the converged swing
//! ([`gait_model::shooting::replay_with_tangents`]).
//! The state at sample time `t_k = c_k T` then moves by `Phi(t_k) (dq(0), dv0) + x'(t_k) c_k dT`
//! (`Phi` from the dense variational solution), the friction integral by its own quadrature's
//! sensitivities plus `D(T) dT`, and the muscles' positive work by the quadrature of its
//! integrand's sensitivity over the same positive pieces plus `sum max(0, P_i(T)) dT`.
//!
//! The boundary problem's section 6 geometry and timing, and the impacts (the knee lock and the
//! heel strike), run on dual numbers ([`gait_model::scalar::Dual64`]): their derivatives are
//! exact, with no step to choose (near the toe-off reach edge the geometry's derivative grows
//! without bound, where any difference step fails). What remains are sums and products of
//! those quantities: the ledger, the works behind the cost's terms, and the constraint formulas
//! at each sample. Their directional derivatives along the exact tangent are central
//! differences (step `1e-5` relative) of maps with no integration and no solve inside, so their
//! error is near rounding level, far below the integrator's tolerance. The cost's own slope is
//! composed from its works' (`cost_slope`, with [`crate::cost::positive_part_slope`]): the
//! smoothed positive part of a push-off or launch work is too curved near zero to difference.
//!
//! The periodic closure's swing time is not closed form: it is the root of
//! `h = T + T_ds - S/v = 0`, where double support (itself solved for its push-off force) follows
//! the swing. There `T` is a third direction of the swing's tangent, and the local map runs the
//! knee lock, the heel strike onto double support and the push-off solve from the local
//! quantities, replaying the evaluation's own double-support steps (a frozen mesh: the
//! differences are then those of one smooth discrete map, not of independent adaptive solves).
//! The implicit function theorem on `h` then gives `dT/dx = -(dh/dx) / (dh/dT)`, and each
//! output's total derivative is its derivative at fixed `T` plus its `T` derivative times
//! `dT/dx`.

use super::closure::{DoubleSupport, SwingTime};
use super::constraints::{clearance_at, end_constraints, knee_at, reaction_at};
use super::evaluation::Evaluation;
use super::gradients::Gradients;
use super::names::PATH_CONSTRAINTS;
use super::problem::GaitProblem;
use super::sampling::Sampling;
use super::state::GaitState;
use super::warm_start::MAX_DESIGN;
use crate::cost::{positive_part_slope, CostModel, CostTerm};
use crate::error::OptimError;
use crate::sqp::Derivatives;
use gait_model::double_support::PushOffSolve;
use gait_model::dynamics::Tangent;
use gait_model::energy::{anti_gravity_positive_work_tangent, hip_peak_times, largest_magnitude, HIP_PEAK_SAMPLES};
use gait_model::energy::{Ledger, PeriodicLedger, SwingIntegrals};
use gait_model::impact::{HeelStrike, ImpactEvent};
use gait_model::scalar::{Dual64, Scalar};
use gait_model::shooting::{replay_with_tangents, TangentSwing};
use gait_model::step::periodic_end;
use gait_model::walker::{Walker, STANCE, SWING_LINKS};
use nalgebra::{DMatrix, DVector, Vector3};

/// The quantities of one evaluation from which its cost and constraints follow by closed-form
/// maps (or, as a tangent, their rates of change along one design direction).
#[derive(Clone, Debug, PartialEq)]
struct Local {
    /// The design point.
    design: DVector<f64>,
    /// Angles at toe-off, rad.
    start: Vector3<f64>,
    /// Swing time, s.
    duration: f64,
    /// Hip travel in double support, m.
    travel: f64,
    /// Initial swing rates, rad/s.
    rates: Vector3<f64>,
    /// `(q, v)` at each sample time ([`Sampling::swing_times`]).
    samples: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// `(q, v)` at heel strike, before the knee lock.
    end: (Vector3<f64>, Vector3<f64>),
    /// The hip angle `phi - theta` (rad) at each of [`hip_peak_times`].
    hip_angles: Vec<f64>,
    /// Friction over the swing, J.
    friction: f64,
    /// Positive work of the anti-gravity muscles over the swing, J.
    positive_work: f64,
    /// The knee lock at heel strike.
    knee_lock: ImpactEvent,
    /// The heel strike after it (`None` under the periodic closure, whose heel strike onto
    /// double support is part of double support's map).
    heel_strike: Option<ImpactEvent>,
}

/// `a + s d`, field by field.
fn stepped(a: &ImpactEvent, s: f64, d: &ImpactEvent) -> ImpactEvent {
    ImpactEvent {
        before: a.before + s * d.before,
        after: a.after + s * d.after,
        loss: a.loss + s * d.loss,
        released_foot_vertical_velocity: a.released_foot_vertical_velocity + s * d.released_foot_vertical_velocity,
    }
}

impl Local {
    /// `self + s d`.
    fn step(&self, s: f64, d: &Local) -> Local {
        Local {
            design: &self.design + s * &d.design,
            start: self.start + s * d.start,
            duration: self.duration + s * d.duration,
            travel: self.travel + s * d.travel,
            rates: self.rates + s * d.rates,
            samples: self
                .samples
                .iter()
                .zip(&d.samples)
                .map(|(a, b)| (a.0 + s * b.0, a.1 + s * b.1))
                .collect(),
            end: (self.end.0 + s * d.end.0, self.end.1 + s * d.end.1),
            hip_angles: self
                .hip_angles
                .iter()
                .zip(&d.hip_angles)
                .map(|(a, b)| a + s * b)
                .collect(),
            friction: self.friction + s * d.friction,
            positive_work: self.positive_work + s * d.positive_work,
            knee_lock: stepped(&self.knee_lock, s, &d.knee_lock),
            heel_strike: self.heel_strike.zip(d.heel_strike).map(|(a, b)| stepped(&a, s, &b)),
        }
    }
}

/// The rates of change of the boundary problem along one direction: of the design, the toe-off
/// angles (rad), the heel-strike angles (rad), the swing time (s), the hip's travel in double
/// support (m) and the hip spring's stiffness (N m/rad), each per unit of the direction.
struct Geometry {
    design: DVector<f64>,
    start: Vector3<f64>,
    target: Vector3<f64>,
    duration: f64,
    travel: f64,
    stiffness: f64,
}

impl Geometry {
    /// The periodic closure's swing-time direction in a design space of dimension `n`: only `T`
    /// changes, at unit rate.
    fn swing_time(n: usize) -> Geometry {
        Geometry {
            design: DVector::zeros(n),
            start: Vector3::zeros(),
            target: Vector3::zeros(),
            duration: 1.0,
            travel: 0.0,
            stiffness: 0.0,
        }
    }
}

/// `(q, v, q'')` (rad, rad/s, rad/s^2) and the tangent at one time of the swing.
type SwingPoint = (Vector3<f64>, Vector3<f64>, Vector3<f64>, Tangent<SWING_LINKS>);

/// What every design direction shares: the replayed swing's state, acceleration and tangent at
/// each sample time and at heel strike, and the sensitivities of its two integrals.
struct Shared {
    /// The swing at each sample time ([`Sampling::swing_times`]).
    samples: Vec<SwingPoint>,
    /// Each sample's time as a fraction of the swing time.
    fractions: Vec<f64>,
    /// The swing at heel strike.
    end: SwingPoint,
    /// The swing at each of [`hip_peak_times`].
    hip_points: Vec<SwingPoint>,
    /// `d friction / d(q0, v0, kappa)` (J/rad, J s/rad, J rad/(N m)) and the dissipated power at
    /// `T` (W).
    friction: Integral,
    /// The same for the muscles' positive work (zero when no cost term reads it).
    positive_work: Integral,
}

/// An integral's sensitivities to the swing's initial angles and rates and to the spring's
/// stiffness, and its integrand at the swing's end.
type Integral = (Vector3<f64>, Vector3<f64>, f64, f64);

/// `d f / d s` at `s = 0` by the central difference with step `h`.
fn central(f: impl Fn(f64) -> Result<DVector<f64>, OptimError>, h: f64) -> Result<DVector<f64>, OptimError> {
    Ok((f(h)? - f(-h)?) / (2.0 * h))
}

/// What the periodic closure's local map keeps of the evaluation's double support: its steps (as
/// fractions of its span, replayed) and its friction (J, the push-off solve's first guess).
struct DoubleSupportBase {
    mesh: Vec<f64>,
    friction: f64,
}

impl GaitProblem {
    /// Whether [`GaitProblem::design_derivatives`] applies: exact gradients asked for.
    pub fn has_exact_derivatives(&self) -> bool {
        self.gradients() == Gradients::Exact
    }

    /// The cost's gradient (J/m per design unit) and the constraints' Jacobian (rows in the
    /// order of [`crate::sqp::ConstrainedProblem::constraint_names`]) at design `x`, whose
    /// evaluation in `state` is `e`. A periodic closure's exact `dT/dx` goes to the next root
    /// solve's warm start in `state`.
    pub fn design_derivatives(
        &self,
        state: &mut GaitState,
        x: &DVector<f64>,
        e: &Evaluation,
    ) -> Result<Derivatives, OptimError> {
        self.at_design(x.as_slice())?.derivatives_with_own_walker(state, x, e)
    }

    /// [`GaitProblem::design_derivatives`] with `self.walker` as the design's walker.
    fn derivatives_with_own_walker(
        &self,
        state: &mut GaitState,
        x: &DVector<f64>,
        e: &Evaluation,
    ) -> Result<Derivatives, OptimError> {
        if !self.has_exact_derivatives() {
            return Err(OptimError::InvalidInput {
                field: "gradients",
                value: f64::NAN,
                reason: "exact derivatives were not asked for (gradients = central-differences)".into(),
            });
        }
        // The shots carry only the rates' sensitivities, which Newton needs: the converged one is
        // replayed with the whole state's, one integration per derivative (screening and
        // rejected trials need none).
        let shot = replay_with_tangents(&self.walker.swing, &e.step.shot, &self.shooting.integrator)?;
        let sampling = state.sampling().clone();
        let shared = self.shared(e, &shot, &sampling)?;
        let base = self.local(x, e, &shared);
        let ds = e.step.periodic().map(|p| DoubleSupportBase {
            mesh: p.phase.mesh(),
            friction: p.phase.friction,
        });
        let values = |l: &Local| self.local_values(l, ds.as_ref(), &sampling);
        let m = e.path.len();
        let periodic = e.step.periodic().map(|p| &p.ledger);
        let works = self.term_works(x[0], &e.step.ledger, periodic);
        let mut columns = Vec::with_capacity(x.len());
        for j in 0..x.len() {
            let h = 1e-5 * x[j].abs().max(1.0);
            let tangent = self.tangent(x, &shared, &base, j)?;
            let mut column = central(|s| values(&base.step(s, &tangent)), h)?;
            column[0] = self.cost_slope(x[0], e.cost_per_m, &works, &column, tangent.design[0]);
            columns.push(column);
        }
        if self.double_support() == DoubleSupport::Dynamic {
            // The periodic closure: the columns so far hold `T` fixed; row `1 + m` is `h`.
            let dt = e.gait.swing_time * 1e-5;
            let tangent = self.propagate(&shared, &base, Geometry::swing_time(x.len()))?;
            let mut along_t = central(|s| values(&base.step(s, &tangent)), dt)?;
            along_t[0] = self.cost_slope(x[0], e.cost_per_m, &works, &along_t, 0.0);
            let slope = along_t[1 + m];
            if !(slope.is_finite() && slope.abs() > 1e-9) {
                return Err(OptimError::NonFinite {
                    what: format!("d(T + T_ds)/dT = {slope:e}: the period does not depend on the swing time"),
                });
            }
            let mut gradient_t = [0.0; MAX_DESIGN];
            for (column, dt_dx) in columns.iter_mut().zip(gradient_t.iter_mut()) {
                *dt_dx = -column[1 + m] / slope;
                *column += &along_t * *dt_dx;
            }
            state.learn_periodic(x, e.gait.swing_time, gradient_t, slope);
        }
        let gradient = DVector::from_iterator(x.len(), columns.iter().map(|c| c[0]));
        let jacobian = DMatrix::from_fn(m, x.len(), |i, j| columns[j][1 + i]);
        Ok(Derivatives { gradient, jacobian })
    }

    /// The works behind the cost's terms (J per step, in the terms' order) of a step of
    /// `step_m` m with swing ledger `ledger` and, for a periodic step, whole-step ledger
    /// `periodic`.
    fn term_works(&self, step_m: f64, ledger: &Ledger, periodic: Option<&PeriodicLedger>) -> Vec<(CostTerm, f64)> {
        self.cost
            .terms
            .iter()
            .filter_map(|&t| {
                Some((
                    t,
                    self.cost
                        .term_work(t, &self.walker, self.speed, step_m, ledger, periodic)?,
                ))
            })
            .collect()
    }

    /// The cost's rate of change (J/m per unit of the direction) along a direction in which the
    /// works behind its terms (the values `works`, J) and then the terms' offsets
    /// ([`CostModel::term_offset`]) change at the rates ending `column`, and
    /// the step length `step_m` at `d_step` m: each term's exact slope (the positive part's
    /// included) times its work's rate, over `S`, less the cost `cost` (J/m) times `dS / S`.
    fn cost_slope(&self, step_m: f64, cost: f64, works: &[(CostTerm, f64)], column: &DVector<f64>, d_step: f64) -> f64 {
        let k = works.len();
        let rates = column.rows(column.len() - 2 * k, k);
        let offsets = column.rows(column.len() - k, k);
        let per_step: f64 = works
            .iter()
            .zip(rates.iter().zip(offsets.iter()))
            .map(|(&(t, w), (dw, doffset))| {
                if t.is_positive_part() {
                    positive_part_slope(w) * dw + doffset
                } else {
                    *dw
                }
            })
            .sum();
        (per_step - cost * d_step) / step_m
    }

    /// What the design directions share, from evaluation `e` (sampled at `sampling`) and its
    /// swing replayed with its tangents.
    fn shared(
        &self,
        e: &Evaluation,
        shot: &TangentSwing<SWING_LINKS>,
        sampling: &Sampling,
    ) -> Result<Shared, OptimError> {
        let w = &self.walker;
        let traj = &shot.trajectory;
        let acceleration = |q: &Vector3<f64>, v: &Vector3<f64>| {
            w.swing.accelerations(q, v).ok_or(OptimError::NonFinite {
                what: "the swing's acceleration (singular mass matrix)".into(),
            })
        };
        let point = |t: f64| -> Result<SwingPoint, OptimError> {
            let (q, v, _) = traj.at(t).ok_or_else(|| outside(t))?;
            let tangent = traj.tangent_at(t).ok_or_else(|| outside(t))?;
            Ok((q, v, acceleration(&q, &v)?, tangent))
        };
        let samples = sampling
            .swing_times(e.gait.swing_time)
            .into_iter()
            .map(point)
            .collect::<Result<Vec<_>, OptimError>>()?;
        // The hip angle's peak is sampled only where the spring's torque is a cost.
        let hip_points = if self.cost.terms.contains(&CostTerm::HipSpring) {
            hip_peak_times(e.gait.swing_time)
                .map(point)
                .collect::<Result<Vec<_>, OptimError>>()?
        } else {
            Vec::new()
        };
        let end = &shot.end;
        let (q1, v1) = (end.swing.q, end.swing.v);
        // Only the `anti_gravity_work` term reads the positive work.
        let positive_work = if self.cost.terms.contains(&CostTerm::AntiGravityWork) {
            let (gq, gv, gk) = anti_gravity_positive_work_tangent(&w.swing, traj);
            let end_power: f64 = w.swing.anti_gravity_powers(&q1, &v1).iter().map(|p| p.max(0.0)).sum();
            (gq, gv, gk, end_power)
        } else {
            (Vector3::zeros(), Vector3::zeros(), 0.0, 0.0)
        };
        Ok(Shared {
            samples,
            fractions: sampling.swing_times(1.0),
            end: (q1, v1, acceleration(&q1, &v1)?, end.tangent()),
            hip_points,
            friction: (
                end.dfriction_q0,
                end.dfriction_v0,
                end.dfriction_k,
                w.swing.dissipated_power(&v1),
            ),
            positive_work,
        })
    }

    /// The local quantities of evaluation `e`, its swing sampled as `shared` holds it.
    fn local(&self, x: &DVector<f64>, e: &Evaluation, shared: &Shared) -> Local {
        Local {
            design: x.clone(),
            start: e.gait.boundary.start,
            duration: e.gait.swing_time,
            travel: e.gait.double_support_travel,
            rates: e.step.shot.initial_rates,
            samples: shared.samples.iter().map(|s| (s.0, s.1)).collect(),
            end: (shared.end.0, shared.end.1),
            hip_angles: shared.hip_points.iter().map(|s| Walker::hip_angle(&s.0)).collect(),
            friction: e.step.ledger.friction,
            positive_work: e.step.ledger.anti_gravity_positive_work,
            knee_lock: e.step.knee_lock,
            heel_strike: e.step.heel_strike().copied(),
        }
    }

    /// The rates of change of the local quantities along design direction `j` (per unit of
    /// `x_j`; under the periodic closure at fixed swing time), the boundary problem's closed-form
    /// geometry and timing differentiated by dual numbers.
    fn tangent(&self, x: &DVector<f64>, shared: &Shared, base: &Local, j: usize) -> Result<Local, OptimError> {
        let xd: Vec<Dual64> = (0..x.len())
            .map(|i| Dual64::new(x[i], if i == j { 1.0 } else { 0.0 }))
            .collect();
        let (theta, travel) = self.stance_and_travel(&xd)?;
        // The periodic closure's swing time is not closed form: its direction is apart.
        let duration = match self.swing_time(xd[0], theta, travel) {
            SwingTime::Closed(t) => t.slope(),
            SwingTime::Solved { .. } => 0.0,
        };
        let start = self.walker.toe_off_angles(theta, xd[0])?;
        let target = self.walker.heel_strike_angles(xd[0])?;
        let stiffness = match self.hip_spring_index() {
            Some(i) if i == j => self.walker.hip_spring_scale(),
            _ => 0.0,
        };
        self.propagate(
            shared,
            base,
            Geometry {
                design: DVector::from_iterator(x.len(), xd.iter().map(|d| d.slope())),
                start: start.map(Dual64::slope),
                target: target.map(Dual64::slope),
                duration,
                travel: travel.slope(),
                stiffness,
            },
        )
    }

    /// The rates of change of the local quantities when the boundary problem changes at the
    /// rates `g`: the implicit function theorem on the shooting residual, then the tangents.
    fn propagate(&self, shared: &Shared, base: &Local, g: Geometry) -> Result<Local, OptimError> {
        let (dq0, dtarget, dt, dk) = (g.start, g.target, g.duration, g.stiffness);
        // The implicit function theorem on the shooting residual.
        let (_, v1, a1, phi) = &shared.end;
        let rhs = dtarget - phi.q_q0 * dq0 - v1 * dt - phi.q_k * dk;
        let dv0 = phi.q_v0.lu().solve(&rhs).ok_or(OptimError::NonFinite {
            what: "the shooting Jacobian dq(T)/dv(0) (singular)".into(),
        })?;
        let samples = shared
            .samples
            .iter()
            .zip(&shared.fractions)
            .map(|((_, v, a, tangent), &c)| {
                let (dq, dv) = tangent.apply(&dq0, &dv0, dk);
                // The sample's time is a fixed fraction of the swing time.
                (dq + v * (c * dt), dv + a * (c * dt))
            })
            .collect();
        let hip_angles = shared
            .hip_points
            .iter()
            .enumerate()
            .map(|(k, (_, v, _, tangent))| {
                let dq = tangent.apply(&dq0, &dv0, dk).0 + v * ((k + 1) as f64 / HIP_PEAK_SAMPLES as f64 * dt);
                Walker::hip_angle(&dq)
            })
            .collect();
        let (dq1, dv1) = phi.apply(&dq0, &dv0, dk);
        // An integral over the swing: its sensitivity to the initial state and the stiffness,
        // plus its integrand at the end times the change of the swing time.
        let integral = |(gq, gv, gk, end): Integral| gq.dot(&dq0) + gv.dot(&dv0) + gk * dk + end * dt;
        let end = (dq1 + v1 * dt, dv1 + a1 * dt);
        let (knee_lock, heel_strike) = self.impact_tangents(base, &end)?;
        Ok(Local {
            design: g.design,
            start: dq0,
            duration: dt,
            travel: g.travel,
            rates: dv0,
            samples,
            end,
            hip_angles,
            friction: integral(shared.friction),
            positive_work: integral(shared.positive_work),
            knee_lock,
            heel_strike,
        })
    }

    /// The impacts' rates of change when the heel-strike state `base.end` moves at the rates
    /// `(dq, dv)` (rad/s and rad/s^2 per unit of the direction): the knee lock and the heel
    /// strike (where `base` has one) run on dual numbers.
    fn impact_tangents(
        &self,
        base: &Local,
        (dq, dv): &(Vector3<f64>, Vector3<f64>),
    ) -> Result<(ImpactEvent, Option<ImpactEvent>), OptimError> {
        let (q1, v1) = &base.end;
        let q = Vector3::from_fn(|i, _| Dual64::new(q1[i], dq[i]));
        let v = Vector3::from_fn(|i, _| Dual64::new(v1[i], dv[i]));
        let knee_lock = self.walker.knee_lock(&q, &v)?;
        let heel_strike = match base.heel_strike {
            Some(_) => Some(
                self.walker
                    .heel_strike(self.heel_strike, &q, &knee_lock.after)?
                    .split()
                    .1,
            ),
            None => None,
        };
        Ok((knee_lock.split().1, heel_strike))
    }

    /// The cost per metre followed by the constraints the SQP sees, from the local quantities:
    /// the closed-form maps of [`GaitProblem::evaluate_gait`], in its order. Under the periodic
    /// closure (`ds` given) double support is solved on its base mesh, and the period's residual
    /// `h = T + T_ds - S/v` (s) follows the constraints.
    fn local_values(
        &self,
        l: &Local,
        ds: Option<&DoubleSupportBase>,
        sampling: &Sampling,
    ) -> Result<DVector<f64>, OptimError> {
        // The hip spring's stiffness is the design's.
        let walker = self.walker_at(l.design.as_slice())?;
        let w: &Walker = &walker;
        let n = l.samples.len();
        let times = sampling.swing_times(l.duration);
        let (q1, v1) = l.end;
        let mut out = Vec::with_capacity(1 + PATH_CONSTRAINTS.len() * n + 5);
        out.push(f64::NAN);
        out.extend(
            l.samples
                .iter()
                .zip(&times)
                .map(|((q, _), &t)| clearance_at(w, q, t, l.duration)),
        );
        out.extend(
            l.samples
                .iter()
                .zip(&times)
                .map(|((q, _), &t)| knee_at(q, t, l.duration)),
        );
        out.extend(l.samples.iter().map(|(q, v)| reaction_at(w, q, v)));
        out.push(l.travel);
        out.push(w.toe_reach_margin(l.start[STANCE], l.design[0]));
        out.extend(end_constraints(w, (&l.start, &l.rates), (&q1, &v1)));
        let step_length = l.design[0];
        let integrals = SwingIntegrals {
            friction: l.friction,
            anti_gravity_positive_work: l.positive_work,
            hip_angle_peak: largest_magnitude(
                [Walker::hip_angle(&l.start), Walker::hip_angle(&q1)]
                    .into_iter()
                    .chain(l.hip_angles.iter().copied()),
            ),
            duration: l.duration,
        };
        let (start, end) = ((&l.start, &l.rates), (&q1, &v1));
        let (ledger, periodic) = match (ds, &l.heel_strike) {
            (Some(base), _) => {
                let solve = PushOffSolve {
                    friction_guess: base.friction,
                    integrator: &self.shooting.integrator,
                    mesh: Some(&base.mesh),
                    memo: None,
                };
                let design = (step_length, self.push_off_impulse(l.design.as_slice()));
                let (periodic, ledger) = periodic_end(w, design, start, end, &l.knee_lock, integrals, &solve)?;
                out.extend(self.double_support_values(&periodic.phase, sampling)?);
                (ledger, Some(periodic))
            }
            (None, Some(heel_strike)) => {
                if self.heel_strike == HeelStrike::Transfer {
                    out.push(heel_strike.released_foot_vertical_velocity);
                }
                let ledger = Ledger::of_step(w, start, end, integrals, &l.knee_lock, heel_strike.loss);
                (ledger, None)
            }
            (None, None) => {
                return Err(OptimError::NonFinite {
                    what: "the local map of a step with neither a heel strike nor double support".into(),
                })
            }
        };
        let terms = self.cost.per_step(
            w,
            self.speed,
            step_length,
            &ledger,
            periodic.as_ref().map(|p| &p.ledger),
        );
        out[0] = terms.iter().map(|t| t.1).sum::<f64>() / step_length;
        if let Some(p) = &periodic {
            out.push(l.duration + p.phase.duration - step_length / self.speed);
        }
        // The works behind the terms and the terms' offsets, last: the cost's derivative is
        // composed from theirs.
        let whole_step = periodic.as_ref().map(|p| &p.ledger);
        let works = self.term_works(step_length, &ledger, whole_step);
        out.extend(works.iter().map(|(_, w)| *w));
        out.extend(works.iter().map(|(t, _)| CostModel::term_offset(*t, whole_step)));
        Ok(DVector::from_vec(out))
    }
}

/// The error for a sample time outside the swing (never expected: every time lies inside).
fn outside(t: f64) -> OptimError {
    OptimError::NonFinite {
        what: format!("the swing at {t} s (outside the swing)"),
    }
}

#[cfg(test)]
mod tests;
