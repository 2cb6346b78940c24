//! The swing as a two-point boundary value problem (MODEL.md section 4): find the initial rates
//! `v(0)` that carry the chain from `q(0)` to `q(T)` in time `T`. Damped Newton on
//! `r(v0) = q(T; v0) - q_target` with the exact Jacobian `dq(T)/dv0` from the variational
//! equations, and creeping (continuation in `T`) when Newton fails from the guess.

use crate::dynamics::{Flow, Swing, SwingState, Tangent, TangentFlow, TangentState};
use crate::error::ModelError;
use crate::integrate::{hermite5_weights, integrate, Hermite5, IntegratorSettings, Knot};
use nalgebra::{SMatrix, SVector};

/// Shooting settings. Defaults: residual tolerance 1e-10 rad, 30 Newton iterations, step
/// damping halved down to 1/1024, stagnation after 5 iterations, the default integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShootingSettings {
    /// Convergence when `max_i |q_i(T) - target_i|` falls below this, rad.
    pub tolerance: f64,
    /// Newton iteration budget.
    pub max_iterations: usize,
    /// Smallest step fraction the line search may take before Newton is declared stalled.
    pub min_damping: f64,
    /// Newton is declared stagnated when, after this many accepted iterations, the residual is
    /// still above [`STAGNATION_RESIDUAL`] and has not halved over the last this many (0: never).
    /// Far from every solution a damped Newton creeps along with steps that barely reduce the
    /// residual; each of its shots is a long integration of a wild swing, so the budget would
    /// cost more than creeping in the swing time, which a failure hands the problem to.
    pub stagnation_iterations: usize,
    /// The integrator used for every shot.
    pub integrator: IntegratorSettings,
}

impl Default for ShootingSettings {
    fn default() -> Self {
        ShootingSettings {
            tolerance: 1e-10,
            max_iterations: 30,
            min_damping: 1.0 / 1024.0,
            stagnation_iterations: 5,
            integrator: IntegratorSettings::default(),
        }
    }
}

/// The residual (rad) below which Newton is never declared stagnated: there it converges fast,
/// and a slow iteration is one limited by the integration's accuracy, not lost.
pub const STAGNATION_RESIDUAL: f64 = 1e-3;

/// Creeping settings. Defaults: start at 0.25 s (the thesis's Table 2), steps of 0.05 s, halved
/// on failure down to 0.5 ms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CreepSettings {
    /// The short swing time solved first, s (the target if that is shorter).
    pub start_s: f64,
    /// First continuation step in swing time, s.
    pub step_s: f64,
    /// Smallest step before creeping is declared stalled, s.
    pub min_step_s: f64,
}

impl Default for CreepSettings {
    fn default() -> Self {
        CreepSettings {
            start_s: 0.25,
            step_s: 0.05,
            min_step_s: 5e-4,
        }
    }
}

/// The boundary conditions of one swing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundary<const N: usize> {
    /// Angles at the start (toe-off), rad.
    pub start: SVector<f64, N>,
    /// Angles to reach at the end (heel strike), rad.
    pub target: SVector<f64, N>,
    /// Swing time `T`, s.
    pub duration: f64,
}

impl<const N: usize> Boundary<N> {
    /// The constant-rate guess `(target - start) / T`, rad/s.
    pub fn straight_guess(&self) -> SVector<f64, N> {
        (self.target - self.start) / self.duration
    }
}

/// One shot of the Newton iteration (a row of thesis Table 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Iterate<const N: usize> {
    /// Initial rates tried, rad/s.
    pub initial_rates: SVector<f64, N>,
    /// Angles reached at `T`, rad.
    pub final_angles: SVector<f64, N>,
    /// `max |q(T) - target|`, rad.
    pub residual: f64,
    /// Fraction of the Newton step that produced this shot (1 for the first shot).
    pub damping: f64,
}

/// A converged swing.
#[derive(Clone, Debug, PartialEq)]
pub struct Shot<const N: usize> {
    /// The boundary problem solved.
    pub boundary: Boundary<N>,
    /// Initial rates found, rad/s.
    pub initial_rates: SVector<f64, N>,
    /// State at `T` (angles, rates, friction integral, sensitivities).
    pub end: SwingState<N>,
    /// Every accepted shot, first guess first.
    pub log: Vec<Iterate<N>>,
    /// Right-hand-side evaluations over all shots, including rejected line-search trials.
    pub rhs_evaluations: usize,
    /// The converged swing at every integrator step: the final shot's own integration, so a
    /// step needs no replay to sample it.
    pub trajectory: Trajectory<N>,
}

impl<const N: usize> Shot<N> {
    /// Newton iterations taken (shots after the first).
    pub fn newton_iterations(&self) -> usize {
        self.log.len() - 1
    }
}

/// One continuation step of creeping (a row of thesis Table 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CreepStep<const N: usize> {
    /// Swing time solved, s.
    pub duration: f64,
    /// Initial rates found, rad/s.
    pub initial_rates: SVector<f64, N>,
    /// Newton iterations it took.
    pub newton_iterations: usize,
}

/// Integrates one shot, with its sensitivities if `sensitivities` (else they are left at their
/// start values and no trajectory is recorded: the angles, rates and friction are the same bit
/// for bit, since neither the step-size control nor the checks read the sensitivities). While
/// the residual `residual` is above 1e-3 rad the adaptive tolerance is loosened to 1e-6 rad: an
/// inexact Newton step is as good as an exact one far from the solution, and several times
/// cheaper. Returns the end state, the evaluations, the tolerance used (0 for a fixed-step
/// method) and the trajectory.
fn fire<const N: usize>(
    swing: &Swing<N>,
    b: &Boundary<N>,
    v0: &SVector<f64, N>,
    integrator: &IntegratorSettings,
    residual: f64,
    sensitivities: bool,
) -> Result<(SwingState<N>, usize, f64, Trajectory<N>), ModelError> {
    let mut settings = *integrator;
    let mut used = 0.0;
    if let Some(tolerance) = integrator.method.tolerance() {
        used = if residual > 1e-3 {
            tolerance.max(1e-6)
        } else {
            tolerance
        };
        settings.method = integrator.method.with_tolerance(used);
    }
    let flow = Flow {
        swing,
        variational: sensitivities,
    };
    // Only a shot at the full tolerance can be the converged one: record the steps of those.
    let full = sensitivities && integrator.method.tolerance().is_none_or(|t| used == t);
    let mut knots = Vec::new();
    let r = integrate(
        &flow,
        &settings,
        0.0,
        SwingState::start(b.start, *v0),
        b.duration,
        full.then_some(&mut knots),
    )?;
    // The sensitivities do not enter the step-size control, so these steps and states are the
    // ones a replay without them would take.
    let trajectory = Trajectory {
        knots,
        rhs_evaluations: 0,
    };
    Ok((r.x, r.rhs_evaluations, used, trajectory))
}

/// Damped Newton shooting from `guess` (rad/s). Line-search trials that blow up count as a
/// failed trial and shrink the step; a failure of the first shot, a singular Jacobian or a
/// stalled line search is an error value. The first shot, whose residual is not known yet, is
/// integrated at a loose tolerance (see [`shoot_near`] for a guess known to be close).
pub fn shoot<const N: usize>(
    swing: &Swing<N>,
    boundary: &Boundary<N>,
    guess: &SVector<f64, N>,
    settings: &ShootingSettings,
) -> Result<Shot<N>, ModelError> {
    shoot_from(swing, boundary, guess, settings, f64::INFINITY)
}

/// [`shoot`] from a guess known to be within about 1e-3 rad of the target (a first-order
/// prediction from a neighbouring solution): the first shot is integrated at the full
/// tolerance, so that it can be the converged one.
pub fn shoot_near<const N: usize>(
    swing: &Swing<N>,
    boundary: &Boundary<N>,
    guess: &SVector<f64, N>,
    settings: &ShootingSettings,
) -> Result<Shot<N>, ModelError> {
    shoot_from(swing, boundary, guess, settings, 0.0)
}

/// [`shoot`] with the first shot integrated as after a residual of `expected` rad.
fn shoot_from<const N: usize>(
    swing: &Swing<N>,
    boundary: &Boundary<N>,
    guess: &SVector<f64, N>,
    settings: &ShootingSettings,
    expected: f64,
) -> Result<Shot<N>, ModelError> {
    if !(boundary.duration.is_finite() && boundary.duration > 0.0) {
        return Err(ModelError::InvalidInput {
            field: "swing_time_s",
            value: boundary.duration,
            reason: "the swing time must be positive and finite".into(),
        });
    }
    let full = settings.integrator.method.tolerance().unwrap_or(0.0);
    let (mut end, mut evals, mut used, mut trajectory) =
        fire(swing, boundary, guess, &settings.integrator, expected, true)?;
    let mut v0 = *guess;
    let residual = |e: &SwingState<N>| (e.q - boundary.target).amax();
    let mut log = vec![Iterate {
        initial_rates: v0,
        final_angles: end.q,
        residual: residual(&end),
        damping: 1.0,
    }];
    loop {
        let r = residual(&end);
        if r < settings.tolerance && used == full {
            return Ok(Shot {
                boundary: *boundary,
                initial_rates: v0,
                end,
                log,
                rhs_evaluations: evals,
                trajectory,
            });
        }
        let failed = |reason: String| ModelError::ShootingFailed {
            iterations: log.len() - 1,
            residual_rad: r,
            reason,
        };
        if log.len() > settings.max_iterations {
            return Err(failed("iteration budget exhausted".into()));
        }
        let k = settings.stagnation_iterations;
        if k > 0 && log.len() > k && r > STAGNATION_RESIDUAL && r > 0.5 * log[log.len() - 1 - k].residual {
            return Err(failed(format!(
                "stagnated: the residual did not halve over the last {k} iterations"
            )));
        }
        let Some(step) = end.dq.try_inverse().map(|inv| inv * (boundary.target - end.q)) else {
            return Err(failed("the shooting Jacobian dq(T)/dv(0) is singular".into()));
        };
        let mut lambda = 1.0;
        loop {
            let trial = v0 + lambda * step;
            // The full step is usually taken, so it is shot with its sensitivities at once; a
            // shortened one, or any step after a shortened one, is often rejected, so it is shot
            // without them first and again with them only if it is taken (a stalled line search
            // shoots ten shortened steps).
            let whole = lambda == 1.0 && log[log.len() - 1].damping == 1.0;
            match fire(swing, boundary, &trial, &settings.integrator, r, whole) {
                Ok((e, n, tol, traj)) => {
                    evals += n;
                    let rt = residual(&e);
                    // A loose previous shot measured r only to about 100 times its tolerance.
                    let noise = if used > full { 100.0 * used } else { 0.0 };
                    if rt.is_finite() && (rt < (1.0 - 1e-4 * lambda) * r + noise || r < settings.tolerance) {
                        let (e, traj) = if whole {
                            (e, traj)
                        } else {
                            let (e, n, _, traj) = fire(swing, boundary, &trial, &settings.integrator, r, true)?;
                            evals += n;
                            (e, traj)
                        };
                        v0 = trial;
                        end = e;
                        used = tol;
                        trajectory = traj;
                        log.push(Iterate {
                            initial_rates: v0,
                            final_angles: e.q,
                            residual: rt,
                            damping: lambda,
                        });
                        break;
                    }
                }
                Err(ModelError::BlowUp { .. }) | Err(ModelError::IntegratorFailed { .. }) => {}
                Err(e) => return Err(e),
            }
            lambda *= 0.5;
            if lambda < settings.min_damping {
                return Err(failed("the line search stalled: no step reduces the residual".into()));
            }
        }
    }
}

/// A converged swing replayed with the sensitivities to its whole initial state.
#[derive(Clone, Debug, PartialEq)]
pub struct TangentSwing<const N: usize> {
    /// The state at `T` with its sensitivities.
    pub end: TangentState<N>,
    /// The swing at every integrator step, sensitivities included.
    pub trajectory: Trajectory<N, TangentState<N>>,
}

/// The converged `shot` replayed with the sensitivities to its whole initial state
/// ([`TangentFlow`]), for design sensitivities, by `integrator` (the shot's own). The
/// sensitivities do not enter the step-size control, so the replay takes the shot's own steps:
/// its angles and rates are the shot's, bit for bit.
pub fn replay_with_tangents<const N: usize>(
    swing: &Swing<N>,
    shot: &Shot<N>,
    integrator: &IntegratorSettings,
) -> Result<TangentSwing<N>, ModelError> {
    let mut knots = Vec::new();
    let r = integrate(
        &TangentFlow { swing },
        integrator,
        0.0,
        TangentState::start(shot.boundary.start, shot.initial_rates),
        shot.boundary.duration,
        Some(&mut knots),
    )?;
    Ok(TangentSwing {
        end: r.x,
        trajectory: Trajectory {
            knots,
            rhs_evaluations: r.rhs_evaluations,
        },
    })
}

/// Creeping (thesis section 3.4): solve at a short swing time from `guess`, then continue the
/// solution in `T` up to `boundary.duration`, predicting each step's guess by extrapolating the
/// last two solutions and halving the step on failure. Returns the final shot and the steps.
pub fn creep<const N: usize>(
    swing: &Swing<N>,
    boundary: &Boundary<N>,
    guess: &SVector<f64, N>,
    settings: &ShootingSettings,
    creep: &CreepSettings,
) -> Result<(Shot<N>, Vec<CreepStep<N>>), ModelError> {
    let target = boundary.duration;
    let mut t = creep.start_s.min(target);
    let first = shoot(
        swing,
        &Boundary {
            duration: t,
            ..*boundary
        },
        guess,
        settings,
    )
    .map_err(|e| ModelError::CreepingFailed {
        reached_s: 0.0,
        target_s: target,
        reason: format!("at the start T = {t:.4} s: {e}"),
    })?;
    let mut evals = first.rhs_evaluations;
    let mut steps = vec![CreepStep {
        duration: t,
        initial_rates: first.initial_rates,
        newton_iterations: first.newton_iterations(),
    }];
    let mut shot = first;
    let mut previous: Option<(f64, SVector<f64, N>)> = None;
    let mut h = creep.step_s;
    while t < target {
        // Snap to the target when within rounding of it, so that it is solved exactly once.
        let next = if t + h >= target * (1.0 - 1e-12) { target } else { t + h };
        let predicted = match previous {
            Some((tp, vp)) => shot.initial_rates + (shot.initial_rates - vp) * ((next - t) / (t - tp)),
            None => shot.initial_rates,
        };
        match shoot(
            swing,
            &Boundary {
                duration: next,
                ..*boundary
            },
            &predicted,
            settings,
        ) {
            Ok(s) => {
                evals += s.rhs_evaluations;
                previous = Some((t, shot.initial_rates));
                t = next;
                steps.push(CreepStep {
                    duration: t,
                    initial_rates: s.initial_rates,
                    newton_iterations: s.newton_iterations(),
                });
                shot = s;
            }
            Err(e) => {
                h *= 0.5;
                if h < creep.min_step_s {
                    return Err(ModelError::CreepingFailed {
                        reached_s: t,
                        target_s: target,
                        reason: e.to_string(),
                    });
                }
            }
        }
    }
    shot.rhs_evaluations = evals;
    Ok((shot, steps))
}

/// Plain Newton from `guess`, and creeping from the same guess if that fails. The creeping steps
/// are empty when Newton alone converged.
pub fn solve<const N: usize>(
    swing: &Swing<N>,
    boundary: &Boundary<N>,
    guess: &SVector<f64, N>,
    settings: &ShootingSettings,
    creep_settings: &CreepSettings,
) -> Result<(Shot<N>, Vec<CreepStep<N>>), ModelError> {
    match shoot(swing, boundary, guess, settings) {
        Ok(s) => Ok((s, Vec::new())),
        Err(direct) => creep(swing, boundary, guess, settings, creep_settings).map_err(|c| match c {
            ModelError::CreepingFailed {
                reached_s,
                target_s,
                reason,
            } => ModelError::CreepingFailed {
                reached_s,
                target_s,
                reason: format!("{reason}; plain Newton: {direct}"),
            },
            other => other,
        }),
    }
}

/// A swing sampled densely: every integrator step with angles, rates and accelerations (and, for
/// a state `S` = [`TangentState`], the sensitivities), and quintic Hermite interpolation between
/// them.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory<const N: usize, S = SwingState<N>> {
    knots: Vec<Knot<S>>,
    rhs_evaluations: usize,
}

impl<const N: usize> Trajectory<N> {
    /// Integrates the swing from `start` (rad) with rates `v0` (rad/s) for `duration` s,
    /// recording every step (no sensitivities).
    pub fn simulate(
        swing: &Swing<N>,
        start: &SVector<f64, N>,
        v0: &SVector<f64, N>,
        duration: f64,
        integrator: &IntegratorSettings,
    ) -> Result<Self, ModelError> {
        let mut knots = Vec::new();
        let flow = Flow {
            swing,
            variational: false,
        };
        let r = integrate(
            &flow,
            integrator,
            0.0,
            SwingState::start(*start, *v0),
            duration,
            Some(&mut knots),
        )?;
        Ok(Trajectory {
            knots,
            rhs_evaluations: r.rhs_evaluations,
        })
    }
}

impl<const N: usize, S: AsRef<SwingState<N>>> Trajectory<N, S> {
    /// The swing time, s.
    pub fn duration(&self) -> f64 {
        self.knots.last().map_or(0.0, |k| k.t)
    }

    /// Right-hand-side evaluations its integration took (0 for a shot's own trajectory, whose
    /// evaluations the shot counts).
    pub fn rhs_evaluations(&self) -> usize {
        self.rhs_evaluations
    }

    /// The integrator's step end points: `(t, state, derivative)`.
    pub fn knots(&self) -> &[Knot<S>] {
        &self.knots
    }

    /// The time `t` (s) within the swing and the integrator step around it; `None` for a time
    /// outside `[0, T]` beyond rounding (1e-12 of T).
    fn step_at(&self, t: f64) -> Option<(f64, &Knot<S>, &Knot<S>)> {
        let end = self.duration();
        let slack = 1e-12 * end.max(1.0);
        if !(t >= -slack && t <= end + slack) || self.knots.len() < 2 {
            return None;
        }
        let t = t.clamp(0.0, end);
        let i = self.knots.partition_point(|k| k.t <= t).clamp(1, self.knots.len() - 1);
        Some((t, &self.knots[i - 1], &self.knots[i]))
    }

    /// Angles (rad), rates (rad/s) and friction integral (J) at time `t` (s from the start),
    /// interpolated to the integrator's order; `None` for a time outside `[0, T]` beyond rounding
    /// (1e-12 of T): such a time is refused, never clamped to the swing's ends.
    pub fn at(&self, t: f64) -> Option<(SVector<f64, N>, SVector<f64, N>, f64)> {
        let (t, ka, kb) = self.step_at(t)?;
        let (a, b) = (
            (ka.t, ka.x.as_ref(), ka.dx.as_ref()),
            (kb.t, kb.x.as_ref(), kb.dx.as_ref()),
        );
        let mut q = SVector::zeros();
        let mut v = SVector::zeros();
        let basis = Hermite5::at(a.0, b.0, t);
        for j in 0..N {
            let (qj, vj) = basis.apply([a.1.q[j], b.1.q[j]], [a.1.v[j], b.1.v[j]], [a.2.v[j], b.2.v[j]]);
            q[j] = qj;
            v[j] = vj;
        }
        let s = (t - a.0) / (b.0 - a.0);
        let friction = a.1.friction + s * (b.1.friction - a.1.friction);
        Some((q, v, friction))
    }
}

impl<const N: usize> Trajectory<N, TangentState<N>> {
    /// The sensitivities of angles and rates at time `t` (s) to the initial state, interpolated
    /// like the angles (quintic Hermite: the angle block's derivative is the rate block, whose
    /// derivative the knots hold); `None` for a time outside `[0, T]`.
    pub fn tangent_at(&self, t: f64) -> Option<Tangent<N>> {
        let (t, a, b) = self.step_at(t)?;
        let (w, dw) = hermite5_weights(a.t, b.t, t);
        // Value and rate of one block from its values, derivatives and second derivatives.
        fn block<const R: usize, const C: usize>(
            (w, dw): (&[f64; 6], &[f64; 6]),
            p: [&SMatrix<f64, R, C>; 2],
            d: [&SMatrix<f64, R, C>; 2],
            acc: [&SMatrix<f64, R, C>; 2],
        ) -> (SMatrix<f64, R, C>, SMatrix<f64, R, C>) {
            let terms = [p[0], d[0], acc[0], p[1], d[1], acc[1]];
            let mut value = SMatrix::<f64, R, C>::zeros();
            let mut rate = SMatrix::<f64, R, C>::zeros();
            for (k, m) in terms.iter().enumerate() {
                value += *m * w[k];
                rate += *m * dw[k];
            }
            (value, rate)
        }
        let weights = (&w, &dw);
        let (q_v0, v_v0) = block(
            weights,
            [&a.x.swing.dq, &b.x.swing.dq],
            [&a.x.swing.dv, &b.x.swing.dv],
            [&a.dx.swing.dv, &b.dx.swing.dv],
        );
        let (q_q0, v_q0) = block(
            weights,
            [&a.x.dq_q0, &b.x.dq_q0],
            [&a.x.dv_q0, &b.x.dv_q0],
            [&a.dx.dv_q0, &b.dx.dv_q0],
        );
        let (q_k, v_k) = block(
            weights,
            [&a.x.dq_k, &b.x.dq_k],
            [&a.x.dv_k, &b.x.dv_k],
            [&a.dx.dv_k, &b.dx.dv_k],
        );
        Some(Tangent {
            q_q0,
            q_v0,
            v_q0,
            v_v0,
            q_k,
            v_k,
        })
    }
}
