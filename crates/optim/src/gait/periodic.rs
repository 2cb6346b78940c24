//! The periodic closure's root solves (MODEL.md section 9): the swing time that makes the step
//! repeat at the walking speed, warm-started from the last design.

use super::evaluation::Gait;
use super::problem::GaitProblem;
use super::state::GaitState;
use super::warm_start::{PeriodicWarmStart, MAX_DESIGN};
use crate::error::OptimError;
use gait_model::double_support::{PathMemo, PushOffSolve};
use gait_model::energy::PositiveWork;
use gait_model::shooting::{shoot_near, Boundary, ShootingSettings, Shot};
use gait_model::step::{complete_periodic_step, Step};
use gait_model::walker::SWING_LINKS;
use nalgebra::{DVector, Matrix3, Vector3};
use std::cell::Cell;

impl GaitProblem {
    /// The periodic step of `gait` (MODEL.md section 9): the swing time that makes the step's
    /// period `T + T_ds` equal `S / v`, by a safeguarded secant iteration on
    /// `h(T) = T + T_ds(T) - S/v` from the gait's guess (each `h` is a swing solve and a double
    /// support solved for the push-off force). Sets the gait's swing and double-support times.
    pub(super) fn periodic_step(
        &self,
        state: &mut GaitState,
        gait: &mut Gait,
        design: &DVector<f64>,
        shooting: &ShootingSettings,
    ) -> Result<Step, OptimError> {
        let period = gait.step_length / self.speed;
        // The period to the relative accuracy the swing's own residual has (2e-10 S/v by
        // default): a tighter shooting tolerance tightens both.
        let tolerance = 2.0 * shooting.tolerance * period;
        let warm = state.warm_periodic;
        // Each push-off solve starts from the friction of the one before.
        let friction = Cell::new(warm.map_or(0.0, |w| w.friction));
        // Every swing time tried shares the design's rear-leg path.
        let memo = PathMemo::default();
        // The last swing solved, which predicts the next one's initial rates.
        let last: Cell<Option<SwingEnd>> = Cell::new(None);
        let mut residual = |t: f64| -> Result<(Step, f64), OptimError> {
            let b = Boundary {
                duration: t,
                ..gait.boundary
            };
            let near = last.get().and_then(|l| l.predict(&b)).and_then(|guess| {
                let shot = shoot_near(&self.walker.swing, &b, &guess, shooting).ok()?;
                state.warm = Some(shot.initial_rates);
                Some((shot, Vec::new()))
            });
            let (shot, creep) = match near {
                Some(solved) => solved,
                None => self.swing(state, &b, shooting)?,
            };
            last.set(Some(SwingEnd::of(&shot)));
            let how = PushOffSolve {
                memo: Some(&memo),
                ..PushOffSolve::adaptive(friction.get(), &shooting.integrator)
            };
            let design = (gait.step_length, gait.push_off_impulse);
            let step = complete_periodic_step(&self.walker, shot, creep, design, &how, PositiveWork::Skipped)?;
            let t_ds = step.periodic().map_or(f64::NAN, |p| {
                friction.set(p.phase.friction);
                p.phase.duration
            });
            Ok((step, t + t_ds - period))
        };
        // The root lies in (0, S/v): T_ds > 0. Keep a bracket once the residual changes sign.
        let (lo, hi) = (0.02_f64.min(0.5 * period), period);
        let mut bracket = (lo, hi);
        let mut t0 = gait.swing_time.clamp(lo, hi * (1.0 - 1e-6));
        let (mut step, mut h0) = residual(t0)?;
        // The first step takes the last root solve's slope dh/dT (1 at first: T_ds insensitive
        // to T); then secants.
        let mut slope = warm.map_or(1.0, |w| w.slope);
        for _ in 0..40 {
            if h0.abs() <= tolerance {
                break;
            }
            if h0 < 0.0 {
                bracket.0 = bracket.0.max(t0);
            } else {
                bracket.1 = bracket.1.min(t0);
            }
            let secant = t0 - h0 / slope;
            let t1 = if secant.is_finite() && secant > bracket.0 && secant < bracket.1 {
                secant
            } else {
                0.5 * (bracket.0 + bracket.1)
            };
            let (s1, h1) = residual(t1)?;
            let secant_slope = (h1 - h0) / (t1 - t0);
            if secant_slope.is_finite() && secant_slope != 0.0 {
                slope = secant_slope;
            }
            (t0, h0, step) = (t1, h1, s1);
        }
        if h0.abs() > tolerance {
            return Err(OptimError::InvalidInput {
                field: "swing_time_s",
                value: t0,
                reason: format!(
                    "no swing time gives the periodic step the period S/v = {period:.6} s (residual {h0:.3e} s)"
                ),
            });
        }
        let x = PeriodicWarmStart::design_of(design);
        let t_ds = step.periodic().map_or(f64::NAN, |p| p.phase.duration);
        let first = PeriodicWarmStart {
            x,
            time: t0,
            gradient: [0.0; MAX_DESIGN],
            slope,
            friction: friction.get(),
        };
        state.warm_periodic = Some(warm.map_or(first, |w| w.after(x, t0, slope, friction.get())));
        gait.swing_time = t0;
        // The double support integrated, not `S/v - T`: the speed equality is then checked, not
        // assumed, wherever `T + T_ds` is compared with `S/v`.
        gait.double_support_time = t_ds;
        gait.boundary.duration = t0;
        Ok(step)
    }
}

/// What a solved swing tells of the swing with the same boundary angles and another duration:
/// its duration (s), initial rates (rad/s), end angles (rad) and rates (rad/s), and the end
/// angles' sensitivity to the initial rates `dq(T)/dv(0)` (s).
#[derive(Clone, Copy, Debug)]
struct SwingEnd {
    duration: f64,
    rates: Vector3<f64>,
    angles: Vector3<f64>,
    end_rates: Vector3<f64>,
    sensitivity: Matrix3<f64>,
}

impl SwingEnd {
    fn of(shot: &Shot<SWING_LINKS>) -> SwingEnd {
        SwingEnd {
            duration: shot.boundary.duration,
            rates: shot.initial_rates,
            angles: shot.end.q,
            end_rates: shot.end.v,
            sensitivity: shot.end.dq,
        }
    }

    /// The initial rates (rad/s) that reach `b`'s target at `b`'s duration to first order:
    /// `q(T + dT, v + dv) = q + q'(T) dT + dq/dv dv`. `None` if the sensitivity is singular.
    fn predict(&self, b: &Boundary<SWING_LINKS>) -> Option<Vector3<f64>> {
        let miss = b.target - self.angles - self.end_rates * (b.duration - self.duration);
        let guess = self.rates + self.sensitivity.try_inverse()? * miss;
        guess.iter().all(|r| r.is_finite()).then_some(guess)
    }
}
