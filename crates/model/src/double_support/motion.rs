//! The reduced one-degree-of-freedom motion of double support, the push-off force that makes
//! the step periodic, and both feet's ground reactions (MODEL.md section 9).

use super::landing::Landing;
use super::path::{PathPoint, RearLegPath};
use super::reduced::{MemoContents, PathMemo, PathSample, Recorder, Reduced};
use crate::chain::{link_direction, link_direction_rate, position};
use crate::dynamics::Swing;
use crate::error::ModelError;
use crate::integrate::{
    integrate, integrate_on_mesh, integrate_on_mesh_checked, IntegratorSettings, Knot, OdeState, OdeSystem,
};
use crate::walker::{Walker, SWING_LINKS};
use nalgebra::{Vector2, Vector3};
use std::cell::RefCell;

/// The state integrated along double support, in `u = s+ - s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoubleSupportState {
    /// `e = s'^2 / 2`, rad^2/s^2.
    pub e: f64,
    /// Time since heel strike, s.
    pub t: f64,
    /// Energy dissipated by hip and knee friction, J.
    pub friction: f64,
    /// Net work of the anti-gravity (muscle) forces, J.
    pub anti_gravity_work: f64,
    /// `de / dtau`, for the push-off's Newton iteration.
    pub de_dtau: f64,
}

impl OdeState for DoubleSupportState {
    fn axpy(&mut self, a: f64, x: &Self) {
        self.e += a * x.e;
        self.t += a * x.t;
        self.friction += a * x.friction;
        self.anti_gravity_work += a * x.anti_gravity_work;
        self.de_dtau += a * x.de_dtau;
    }
    fn zero() -> Self {
        DoubleSupportState {
            e: 0.0,
            t: 0.0,
            friction: 0.0,
            anti_gravity_work: 0.0,
            de_dtau: 0.0,
        }
    }
}

impl DoubleSupportState {
    /// The stance rate `s' = -sqrt(2 e)`, rad/s (the hip moves forward).
    pub fn rate(&self) -> f64 {
        -(2.0 * self.e.max(0.0)).sqrt()
    }
}

struct Flow<'a, 'm> {
    swing: &'a Swing<SWING_LINKS>,
    path: &'a RearLegPath,
    tau: f64,
    recorder: Option<RefCell<Recorder<'m>>>,
}

impl Flow<'_, '_> {
    /// The path and its reduced mechanics at `u`, from the memo where it has them.
    fn path_sample(&self, u: f64) -> Option<PathSample> {
        let compute = || {
            let (q, g, h) = self.path.motion_at(self.path.landing_angle - u).ok()?;
            Some(PathSample {
                u,
                reduced: Reduced::at(self.swing, (&q, &g, &h)),
            })
        };
        match &self.recorder {
            Some(r) => r.borrow_mut().sample(u, compute),
            None => compute(),
        }
    }
}

impl OdeSystem for Flow<'_, '_> {
    type State = DoubleSupportState;

    fn derivative(&self, u: f64, x: &DoubleSupportState) -> DoubleSupportState {
        let nan = DoubleSupportState {
            e: f64::NAN,
            ..DoubleSupportState::zero()
        };
        if x.e.is_nan() || x.e <= 0.0 {
            return nan;
        }
        // Only the configuration and its derivatives: the rear foot's landmarks are not needed.
        let Some(PathSample { reduced: r, .. }) = self.path_sample(u) else {
            return nan;
        };
        let rate = x.rate();
        let speed = -rate;
        // d/du = -d/ds = -(1/s') d/dt; the powers are those of the velocity `G s'`.
        let drate_dtau = x.de_dtau / rate;
        let dacc_dtau = ((2.0 * r.quadratic * rate + r.damping) * drate_dtau + 1.0) / r.mass;
        DoubleSupportState {
            e: -r.acceleration(rate, self.tau),
            t: 1.0 / speed,
            friction: r.dissipation * speed,
            anti_gravity_work: -r.anti_gravity,
            de_dtau: -dacc_dtau,
        }
    }

    fn error_norm(&self, err: &DoubleSupportState, y0: &DoubleSupportState, y1: &DoubleSupportState, tol: f64) -> f64 {
        let se = tol * (1.0 + y0.e.abs().max(y1.e.abs()));
        let st = tol * (1.0 + y0.t.abs().max(y1.t.abs()));
        let sz = tol * (1.0 + y0.de_dtau.abs().max(y1.de_dtau.abs()));
        (((err.e / se).powi(2) + (err.t / st).powi(2) + (err.de_dtau / sz).powi(2)) / 3.0).sqrt()
    }

    fn check(&self, x: &DoubleSupportState) -> Result<(), String> {
        if !(x.e > 0.0 && x.e.is_finite() && x.t.is_finite()) {
            return Err("the hip stalls: the stance rate reaches zero before toe-off".into());
        }
        Ok(())
    }
}

/// One sample of the double-support motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time since heel strike, s.
    pub time: f64,
    /// Stance angle `s`, rad.
    pub angle: f64,
    /// `s'`, rad/s.
    pub rate: f64,
    /// The path there.
    pub path: PathPoint,
    /// Vertical ground reaction on B's sole, N (>= 0: the ground pushes).
    pub front_reaction: f64,
    /// Vertical ground reaction on A's toe, N.
    pub rear_reaction: f64,
}

/// A solved double-support phase: from heel strike to toe-off with the push-off force that makes
/// it end at the swing's stance rate.
#[derive(Clone, Debug, PartialEq)]
pub struct DoubleSupportPhase {
    /// The path.
    pub path: RearLegPath,
    /// The heel strike onto it.
    pub landing: Landing,
    /// The constant push-off generalised force `tau` along `s`, N m (negative pushes the hip
    /// forward, since `s` decreases).
    pub push_off_force: f64,
    /// Its work `W_push = tau (theta_i - s+)`, J.
    pub push_off_work: f64,
    /// `T_ds`, s.
    pub duration: f64,
    /// `s'` at toe-off, rad/s: equal to the swing's `theta'_i` to the root solve's tolerance.
    pub end_rate: f64,
    /// Energy dissipated by friction, J.
    pub friction: f64,
    /// Net work of the anti-gravity forces, J.
    pub anti_gravity_work: f64,
    /// Mechanical energy (true gravity, potential zero at the ground) at the start and the end, J.
    pub energy: (f64, f64),
    /// `|E_end - E_start - (W_push + W_k - friction)|`, J: the integration's energy closure.
    pub closure: f64,
    /// Push-off Newton iterations.
    pub iterations: usize,
    /// Right-hand-side evaluations over every integration.
    pub rhs_evaluations: usize,
    knots: Vec<Knot<DoubleSupportState>>,
}

/// Mechanical energy (J) of the walker in double support at path point `p` with rate `rate`.
fn energy(swing: &Swing<SWING_LINKS>, p: &PathPoint, rate: f64) -> f64 {
    swing.mechanical_energy(&p.q, &(p.g * rate))
}

/// Integrates double support on `path` from the landing rate `landing_rate` (rad/s, < 0) under
/// the constant push-off force `tau` (N m) up to toe-off (`s = theta_i`), recording the
/// integrator's steps in `knots` if given. With `mesh` (increasing fractions of the span
/// `s+ - theta_i` from 0 to 1, e.g. another phase's [`DoubleSupportPhase::mesh`]) the steps are
/// those, without error control (a replay); without, adaptive to `integrator`'s tolerance. The
/// state at the end: `e`, `T_ds`, friction, muscle work. A stall before toe-off is an error.
pub fn simulate(
    walker: &Walker,
    path: &RearLegPath,
    landing_rate: f64,
    tau: f64,
    integrator: &IntegratorSettings,
    mesh: Option<&[f64]>,
    knots: Option<&mut Vec<Knot<DoubleSupportState>>>,
) -> Result<crate::integrate::Integration<DoubleSupportState>, ModelError> {
    let flow = Flow {
        swing: &walker.swing,
        path,
        tau,
        recorder: None,
    };
    let x0 = start_state(landing_rate);
    match mesh {
        None => integrate(&flow, integrator, 0.0, x0, span(path), knots),
        Some(fractions) => integrate_on_mesh(&flow, &integrator.method, &times(path, fractions), x0, knots),
    }
}

/// The state at heel strike, landing rate `landing_rate` (rad/s).
fn start_state(landing_rate: f64) -> DoubleSupportState {
    DoubleSupportState {
        e: 0.5 * landing_rate * landing_rate,
        ..DoubleSupportState::zero()
    }
}

/// The span of `u`, `s+ - theta_i` (rad).
fn span(path: &RearLegPath) -> f64 {
    path.landing_angle - path.toe_off_angle
}

/// The mesh `fractions` of the span as values of `u` (rad).
fn times(path: &RearLegPath, fractions: &[f64]) -> Vec<f64> {
    fractions.iter().map(|f| f * span(path)).collect()
}

/// [`simulate`] with the integrations of the same design remembered in `memo` (see
/// [`PathMemo`]); `knots` receives the steps of the integration that is returned.
fn simulate_remembered(
    flow: (&Swing<SWING_LINKS>, &RearLegPath, f64),
    landing_rate: f64,
    how: &PushOffSolve,
    memo: &mut MemoContents,
    knots: &mut Vec<Knot<DoubleSupportState>>,
) -> Result<crate::integrate::Integration<DoubleSupportState>, ModelError> {
    let (swing, path, tau) = flow;
    memo.keep_for(path);
    let x0 = start_state(landing_rate);
    if let Some(fractions) = how.mesh {
        // A replay: the caller's steps, without error control.
        memo.mesh = times(path, fractions);
    }
    if !memo.mesh.is_empty() {
        let flow = Flow {
            swing,
            path,
            tau,
            recorder: Some(RefCell::new(Recorder {
                samples: &mut memo.samples,
                next: 0,
            })),
        };
        let method = &how.integrator.method;
        let run = match how.mesh {
            Some(_) => Some(integrate_on_mesh(&flow, method, &memo.mesh, x0, Some(knots))?),
            None => integrate_on_mesh_checked(&flow, method, &memo.mesh, x0, Some(knots))?,
        };
        if let Some(run) = run {
            return Ok(run);
        }
        // The mesh does not fit this solution: adaptive steps, and their mesh from now on.
        knots.clear();
    }
    let flow = Flow {
        swing,
        path,
        tau,
        recorder: None,
    };
    let run = integrate(&flow, how.integrator, 0.0, x0, span(path), Some(knots))?;
    memo.mesh = knots.iter().map(|k| k.t).collect();
    Ok(run)
}

/// How [`solve`] solves double support for its push-off force.
#[derive(Clone, Copy, Debug)]
pub struct PushOffSolve<'a> {
    /// Double support's friction (J) the Newton iteration's first guess assumes.
    pub friction_guess: f64,
    /// The integrator.
    pub integrator: &'a IntegratorSettings,
    /// `None`: adaptive steps (on the memo's mesh where it fits); else the steps at these
    /// fractions of the span (a replay of another phase, see [`simulate`]).
    pub mesh: Option<&'a [f64]>,
    /// The integrations of the same design so far (see [`PathMemo`]); `None`: this solve's
    /// own.
    pub memo: Option<&'a PathMemo>,
}

impl<'a> PushOffSolve<'a> {
    /// Adaptive steps from the energy balance's guess with `friction_guess` J of friction, and
    /// a memo of this solve's own.
    pub fn adaptive(friction_guess: f64, integrator: &'a IntegratorSettings) -> Self {
        PushOffSolve {
            friction_guess,
            integrator,
            mesh: None,
            memo: None,
        }
    }
}

/// Solves double support on `path` after `landing`, so that it ends at `s = theta_i` with the
/// stance rate `toe_off_rate` (rad/s, the swing's `theta'_i`): Newton on the push-off force, from
/// the value the energy balance along the path gives when friction dissipates
/// `how.friction_guess` J (exact without friction; a neighbouring solution's friction makes it
/// nearly exact).
pub fn solve(
    walker: &Walker,
    path: &RearLegPath,
    landing: Landing,
    toe_off_rate: f64,
    how: &PushOffSolve,
) -> Result<DoubleSupportPhase, ModelError> {
    let fail = |reason: String| ModelError::DoubleSupport { reason };
    if landing.rate.is_nan() || landing.rate >= 0.0 {
        return Err(fail(format!(
            "the body rebounds at heel strike: s'+ = {:.4} rad/s, not < 0",
            landing.rate
        )));
    }
    if toe_off_rate.is_nan() || toe_off_rate >= 0.0 {
        return Err(fail(format!(
            "the swing starts with the stance leg rotating backwards (theta'_i = {toe_off_rate:.4} rad/s, not < 0)"
        )));
    }
    let own = PathMemo::default();
    let mut memo = how.memo.unwrap_or(&own).0.borrow_mut();
    let swing = &walker.swing;
    let (start, end) = (path.at(path.landing_angle)?, path.at(path.toe_off_angle)?);
    let effective = |p: &PathPoint, rate: f64| swing.effective_energy(&p.q, &(p.g * rate));
    let travel = path.toe_off_angle - path.landing_angle;
    let mut tau = (effective(&end, toe_off_rate) - effective(&start, landing.rate) + how.friction_guess) / travel;
    let target = 0.5 * toe_off_rate * toe_off_rate;
    let mut rhs = 0;
    let mut last_good: Option<(f64, f64)> = None;
    for iteration in 1..=40 {
        let mut knots = Vec::new();
        match simulate_remembered((swing, path, tau), landing.rate, how, &mut memo, &mut knots) {
            Ok(run) => {
                rhs += run.rhs_evaluations;
                let x = run.x;
                let residual = x.e - target;
                if residual.abs() <= 1e-13 * (1.0 + target) || iteration == 40 {
                    if residual.abs() > 1e-9 * (1.0 + target) {
                        return Err(fail(format!(
                            "the push-off force did not converge (rate residual {residual:.3e})"
                        )));
                    }
                    let end_rate = x.rate();
                    let push_off_work = tau * travel;
                    let energy = (energy(swing, &start, landing.rate), energy(swing, &end, end_rate));
                    let closure = (energy.1 - energy.0 - (push_off_work + x.anti_gravity_work - x.friction)).abs();
                    return Ok(DoubleSupportPhase {
                        path: *path,
                        landing,
                        push_off_force: tau,
                        push_off_work,
                        duration: x.t,
                        end_rate,
                        friction: x.friction,
                        anti_gravity_work: x.anti_gravity_work,
                        energy,
                        closure,
                        iterations: iteration,
                        rhs_evaluations: rhs,
                        knots,
                    });
                }
                if x.de_dtau.is_nan() || x.de_dtau == 0.0 {
                    return Err(fail("the end rate does not depend on the push-off force".into()));
                }
                let step = -residual / x.de_dtau;
                last_good = Some((tau, step));
                tau += step;
            }
            Err(e) => match last_good {
                // Overshot into a stall: halve the last Newton step.
                Some((good, step)) if step.abs() > 1e-12 * (1.0 + good.abs()) => {
                    last_good = Some((good, 0.5 * step));
                    tau = good + 0.5 * step;
                }
                _ => return Err(fail(format!("no constant push-off carries the body to toe-off ({e})"))),
            },
        }
    }
    Err(fail("the push-off force did not converge".into()))
}

impl DoubleSupportPhase {
    /// The integrator's steps: `u = s+ - s` (rad), the state and its derivative in `u`.
    pub fn knots(&self) -> &[Knot<DoubleSupportState>] {
        &self.knots
    }

    /// The integrator's steps as fractions of the span `s+ - theta_i`, 0 to 1: the mesh on which
    /// [`solve`] replays this phase for a nearby design.
    pub fn mesh(&self) -> Vec<f64> {
        let span = self.path.landing_angle - self.path.toe_off_angle;
        let last = self.knots.len().saturating_sub(1);
        // The last step ends on toe-off exactly, whatever rounding the division leaves.
        (0..=last)
            .map(|i| if i == last { 1.0 } else { self.knots[i].t / span })
            .collect()
    }

    /// The motion at `u = s+ - s` in `[0, s+ - theta_i]` (rad): `(time s, rate rad/s)`, by cubic
    /// Hermite interpolation of `e` and `t` between the integrator's steps. `None` outside.
    pub fn at(&self, u: f64) -> Option<(f64, f64)> {
        let span = self.path.landing_angle - self.path.toe_off_angle;
        if !(0.0..=span * (1.0 + 1e-12)).contains(&u) || self.knots.len() < 2 {
            return None;
        }
        let i = self.knots.partition_point(|k| k.t <= u).clamp(1, self.knots.len() - 1);
        let (a, b) = (&self.knots[i - 1], &self.knots[i]);
        let h = b.t - a.t;
        let x = (u - a.t) / h;
        let (h00, h10, h01, h11) = (
            (1.0 + 2.0 * x) * (1.0 - x) * (1.0 - x),
            x * (1.0 - x) * (1.0 - x),
            x * x * (3.0 - 2.0 * x),
            x * x * (x - 1.0),
        );
        let cubic = |p0: f64, m0: f64, p1: f64, m1: f64| h00 * p0 + h10 * h * m0 + h01 * p1 + h11 * h * m1;
        let e = cubic(a.x.e, a.dx.e, b.x.e, b.dx.e);
        let t = cubic(a.x.t, a.dx.t, b.x.t, b.dx.t);
        Some((t, -(2.0 * e.max(0.0)).sqrt()))
    }

    /// The motion and both feet's vertical ground reactions at `u = s+ - s` (rad).
    pub fn sample(&self, walker: &Walker, u: f64) -> Result<Sample, ModelError> {
        let (time, rate) = self.at(u).ok_or(ModelError::InvalidInput {
            field: "double_support.u",
            value: u,
            reason: "outside the double-support phase".into(),
        })?;
        let angle = self.path.landing_angle - u;
        let p = self.path.at(angle)?;
        let r = Reduced::at(&walker.swing, (&p.q, &p.g, &p.h));
        let acc = r.acceleration(rate, self.push_off_force);
        let (front, rear) = reactions(walker, &p, rate, acc, &self.path);
        Ok(Sample {
            time,
            angle,
            rate,
            path: p,
            front_reaction: front,
            rear_reaction: rear,
        })
    }

    /// The launch work at toe-off, J: the kinetic energy of the swing's start `(q_i, v_i)` minus
    /// that of the path's motion arriving there (same stance rate; the rear leg's rates jump).
    pub fn launch_work(
        &self,
        walker: &Walker,
        toe_off: &Vector3<f64>,
        initial_rates: &Vector3<f64>,
    ) -> Result<f64, ModelError> {
        let end = self.path.at(self.path.toe_off_angle)?;
        let swing = &walker.swing;
        Ok(swing.kinetic_energy(toe_off, initial_rates) - swing.kinetic_energy(&end.q, &(end.g * self.end_rate)))
    }
}

/// Vertical ground reactions (N) on B's sole and A's toe at path point `p`, rate `rate` and
/// acceleration `acc` along the path. Whole-body momentum balance gives their sum, and the
/// balance of angular momentum about B's sole gives A's share: both contacts lie on the ground
/// line, so only A's vertical force has a moment about B's sole. No assumption on how the
/// horizontal force is shared is needed.
fn reactions(walker: &Walker, p: &PathPoint, rate: f64, acc: f64, path: &RearLegPath) -> (f64, f64) {
    let v = p.g * rate;
    let a = p.g * acc + p.h * (rate * rate);
    let total = walker.ground_reaction(&p.q, &v, &a);
    let g = walker.parameters.gravity;
    let mut moment = 0.0;
    for m in walker.chain.masses() {
        let r = position(&m.coefficients, &p.q);
        let mut acceleration = Vector2::zeros();
        for j in 0..3 {
            acceleration +=
                m.coefficients[j] * (link_direction_rate(p.q[j]) * a[j] - link_direction(p.q[j]) * v[j] * v[j]);
        }
        moment += m.mass * (r.x * (acceleration.y + g) - r.y * acceleration.x) + m.inertia * a[m.link];
    }
    let toe_x = path.foot_length - path.step_length;
    let rear = moment / toe_x;
    (total.y - rear, rear)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::Body;
    use crate::chain::position;

    #[test]
    fn at_rest_the_feet_share_the_weight_by_the_lever_rule() {
        let body = Body::wbds_young_adult().unwrap().with_stance_leg_from_thigh_and_shank();
        let w = Walker::new(body, crate::walker::SwingParameters::free()).unwrap();
        let step = 0.7;
        let toe_off = w.toe_off_angles(0.1, step).unwrap();
        let path = RearLegPath::new(&w.body, step, &toe_off).unwrap();
        let p = path.at(0.2).unwrap();
        // Statics: the centre of mass's horizontal position splits the weight between B's sole
        // (x = 0) and A's toe (x = d - S).
        let weight = w.chain.total_mass() * w.parameters.gravity;
        let com_x = w
            .chain
            .masses()
            .iter()
            .map(|m| m.mass * position(&m.coefficients, &p.q).x)
            .sum::<f64>()
            / w.chain.total_mass();
        let toe_x = w.body.foot_length - step;
        let (front, rear) = reactions(&w, &p, 0.0, 0.0, &path);
        assert!((rear - weight * com_x / toe_x).abs() < 1e-9 * weight, "{rear}");
        assert!((front + rear - weight).abs() < 1e-9 * weight);
    }
}
