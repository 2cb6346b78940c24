//! The periodic closure's root solves (MODEL.md section 9): the swing time that makes the step
//! repeat at the walking speed, warm-started from the last design.

use super::{Gait, GaitProblem};
use crate::error::OptimError;
use gait_model::shooting::Boundary;
use gait_model::step::{complete_periodic_step, Step};
use gait_model::walker::STANCE;
use nalgebra::DVector;
use std::cell::Cell;

/// What the last periodic root solve leaves for the next: the swing time near the last solved
/// design as `T(x) = T0 + g . (x - x0)`, with the gradient learnt by Broyden's rank-one update
/// from one solve to the next (the optimiser's finite differences step one coordinate at a time,
/// so the update learns each partial derivative in turn and the opposite step of a central
/// difference starts next to its root), the secant slope `d(T + T_ds)/dT` and the
/// double-support friction (J, the push-off solve's guess).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct PeriodicWarmStart {
    /// Design `(S m, theta_i rad)` of the last solve.
    x: [f64; 2],
    /// Its swing time, s.
    time: f64,
    /// `dT/dx` estimate, s per design unit.
    gradient: [f64; 2],
    /// The last secant slope of `T + T_ds - S/v` in `T`.
    slope: f64,
    /// The last double support's friction, J.
    friction: f64,
}

/// Designs further apart than this (design units) teach the model nothing: a jump between
/// screening candidates is not a derivative.
const LOCAL: f64 = 0.02;

impl PeriodicWarmStart {
    pub(super) fn predict(&self, x: &DVector<f64>) -> f64 {
        self.time + self.gradient[0] * (x[0] - self.x[0]) + self.gradient[1] * (x[1] - self.x[1])
    }

    /// The state after a solve at `x` that found swing time `time`.
    fn after(self, x: [f64; 2], time: f64, slope: f64, friction: f64) -> Self {
        let dx = [x[0] - self.x[0], x[1] - self.x[1]];
        let n2 = dx[0] * dx[0] + dx[1] * dx[1];
        let mut gradient = self.gradient;
        if n2 > LOCAL * LOCAL {
            gradient = [0.0; 2];
        } else if n2 > 0.0 {
            let miss = time - (self.time + gradient[0] * dx[0] + gradient[1] * dx[1]);
            gradient[0] += miss * dx[0] / n2;
            gradient[1] += miss * dx[1] / n2;
        }
        PeriodicWarmStart {
            x,
            time,
            gradient,
            slope,
            friction,
        }
    }
}

impl GaitProblem {
    /// The periodic step of `gait` (MODEL.md section 9): the swing time that makes the step's
    /// period `T + T_ds` equal `S / v`, by a safeguarded secant iteration on
    /// `h(T) = T + T_ds(T) - S/v` from the gait's guess (each `h` is a swing solve and a double
    /// support solved for the push-off force). Sets the gait's swing and double-support times.
    pub(super) fn periodic_step(&self, gait: &mut Gait) -> Result<Step, OptimError> {
        let period = gait.step_length / self.speed;
        let tolerance = 2e-10 * period;
        let warm = self.warm_periodic.get();
        // Each push-off solve starts from the friction of the one before.
        let friction = Cell::new(warm.map_or(0.0, |w| w.friction));
        let residual = |t: f64| -> Result<(Step, f64), OptimError> {
            let b = Boundary {
                duration: t,
                ..gait.boundary
            };
            let (shot, creep) = self.swing(&b)?;
            let step = complete_periodic_step(
                &self.walker,
                shot,
                creep,
                gait.step_length,
                friction.get(),
                &self.shooting.integrator,
            )?;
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
        let x = [gait.step_length, gait.boundary.start[STANCE]];
        let t_ds = step.periodic().map_or(f64::NAN, |p| p.phase.duration);
        let first = PeriodicWarmStart {
            x,
            time: t0,
            gradient: [0.0; 2],
            slope,
            friction: friction.get(),
        };
        self.warm_periodic
            .set(Some(warm.map_or(first, |w| w.after(x, t0, slope, friction.get()))));
        gait.swing_time = t0;
        // The double support integrated, not `S/v - T`: the speed equality is then checked, not
        // assumed, wherever `T + T_ds` is compared with `S/v`.
        gait.double_support_time = t_ds;
        gait.boundary.duration = t0;
        Ok(step)
    }
}
