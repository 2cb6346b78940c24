//! A gait at a given speed (MODEL.md section 6): design variables to boundary conditions and
//! swing time, the step's evaluation, and its constraints along the dense swing trajectory.

use crate::cost::{CostModel, CostTerm};
use crate::error::OptimError;
use crate::sqp::{ConstrainedProblem, Point};
use gait_model::double_support::DoubleSupportPhase;
use gait_model::impact::HeelStrike;
use gait_model::shooting::{shoot, solve, Boundary, CreepSettings, CreepStep, ShootingSettings, Shot};
use gait_model::step::{complete_periodic_step, complete_step, Step};
use gait_model::walker::{Walker, SHANK, STANCE, THIGH};
use nalgebra::{DVector, Vector3};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::cell::{Cell, RefCell};
use std::time::{Duration, Instant};

/// How the swing time follows from the step (run-file `timing.closure`). Every closure assumes
/// the hip advances at the walking speed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "closure", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Timing {
    /// Mochon & McMahon (1980, eq. 8): the hip travels `0.9 d` in double support, which fixes
    /// the stance angle at toe-off; `T = S / v - T_ds`. Only the step length is free.
    MochonMcmahon,
    /// Stance angle at toe-off free; `T_ds = D_ds / v`, `T = (S/2 + L sin theta_i) / v`.
    HipTravel,
    /// Stance angle free; `T = f S / v`.
    FixedFraction {
        /// `f`, the swing's share of the step period (0.8 unless stated).
        #[serde(default = "default_fraction")]
        swing_fraction: f64,
    },
    /// The periodic step (MODEL.md section 9): stance angle free; the swing time `T` and the
    /// push-off force `tau` follow from the step's two equalities, the speed
    /// `v = S / (T + T_ds)` (a root solve in `T`) and the stance rate's continuity at toe-off
    /// (a root solve in `tau` inside double support). Nothing about the timing is imposed.
    Periodic,
}

fn default_fraction() -> f64 {
    0.8
}

impl Timing {
    /// Refuses what the closure cannot honour, naming the field: under `periodic` a body whose
    /// stance leg is not its straight thigh + shank (both legs are the same leg); under the
    /// others a cost term that needs double support.
    pub fn check(&self, body: &gait_model::body::Body, cost: &CostModel) -> Result<(), OptimError> {
        if *self == Timing::Periodic {
            if let Some((field, value, expected)) = body.stance_leg_mismatch() {
                return Err(OptimError::InvalidInput {
                    field,
                    value,
                    reason: format!(
                        "differs from the straight thigh + shank ({expected:.6}): the periodic closure needs both legs alike (a height/mass body gets it derived)"
                    ),
                });
            }
        } else if let Some(t) = cost.terms.iter().find(|t| t.needs_double_support()) {
            return Err(OptimError::InvalidInput {
                field: "cost",
                value: f64::NAN,
                reason: format!(
                    "the term `{}` needs double support: use timing.closure = \"periodic\"",
                    t.name()
                ),
            });
        }
        Ok(())
    }

    /// The run-file name of the closure.
    pub fn name(&self) -> &'static str {
        match self {
            Timing::MochonMcmahon => "mochon-mcmahon",
            Timing::HipTravel => "hip-travel",
            Timing::FixedFraction { .. } => "fixed-fraction",
            Timing::Periodic => "periodic",
        }
    }
}

/// What the last periodic root solve leaves for the next: the swing time near the last solved
/// design as `T(x) = T0 + g . (x - x0)`, with the gradient learnt by Broyden's rank-one update
/// from one solve to the next (the optimiser's finite differences step one coordinate at a time,
/// so the update learns each partial derivative in turn and the opposite step of a central
/// difference starts next to its root), the secant slope `d(T + T_ds)/dT` and the
/// double-support friction (J, the push-off solve's guess).
#[derive(Clone, Copy, Debug, PartialEq)]
struct PeriodicWarmStart {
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
    fn predict(&self, x: &DVector<f64>) -> f64 {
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
    /// The constraints the SQP sees: each path constraint at every sample, `double_support`, then
    /// the end rates ([`END_CONSTRAINTS`]).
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
    samples: Cell<usize>,
    /// When set, evaluations after this instant fail with [`OptimError::TimeLimit`].
    deadline: Cell<Option<(Instant, f64)>>,
    warm: RefCell<Option<Vector3<f64>>>,
    /// What the last periodic root solve leaves for the next.
    warm_periodic: Cell<Option<PeriodicWarmStart>>,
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
        if let Timing::FixedFraction { swing_fraction } = timing {
            if !(swing_fraction.is_finite() && swing_fraction > 0.0 && swing_fraction <= 1.0) {
                return Err(OptimError::InvalidInput {
                    field: "timing.swing_fraction",
                    value: swing_fraction,
                    reason: "must lie in (0, 1]".into(),
                });
            }
        }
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
        })
    }

    /// Number of design variables: 1 (step length) for `mochon-mcmahon`, else 2 (step length,
    /// stance angle at toe-off in rad).
    pub fn dimension(&self) -> usize {
        match self.timing {
            Timing::MochonMcmahon => 1,
            _ => 2,
        }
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

    /// The gait of design point `x`.
    pub fn gait(&self, x: &DVector<f64>) -> Result<Gait, OptimError> {
        if x.len() != self.dimension() {
            return Err(OptimError::InvalidInput {
                field: "design",
                value: x.len() as f64,
                reason: format!(
                    "the `{}` closure has {} design variables",
                    self.timing.name(),
                    self.dimension()
                ),
            });
        }
        let l = self.walker.body.leg_length();
        let d = self.walker.body.foot_length;
        let v = self.speed;
        let step = x[0];
        let (theta, travel) = match self.timing {
            Timing::MochonMcmahon => {
                let travel = 0.9 * d;
                let s = (step / 2.0 - travel) / l;
                if !(-1.0..=1.0).contains(&s) {
                    return Err(OptimError::InvalidInput {
                        field: "step_length_m",
                        value: step,
                        reason: "no stance angle gives the Mochon-McMahon double support".into(),
                    });
                }
                (s.asin(), travel)
            }
            _ => (x[1], step / 2.0 - l * x[1].sin()),
        };
        let swing_time = match self.timing {
            Timing::MochonMcmahon => step / v - travel / v,
            Timing::HipTravel => (step / 2.0 + l * theta.sin()) / v,
            Timing::FixedFraction { swing_fraction } => swing_fraction * step / v,
            // A first guess only: `evaluate_gait` solves for it.
            Timing::Periodic => self
                .warm_periodic
                .get()
                .map(|m| m.predict(x))
                .filter(|t| *t > 0.0 && *t < step / v)
                .unwrap_or((step / 2.0 + l * theta.sin()) / v),
        };
        let double_support_time = match self.timing {
            Timing::FixedFraction { .. } | Timing::Periodic => step / v - swing_time,
            _ => travel / v,
        };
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
        let step = match self.timing {
            Timing::Periodic => self.periodic_step(&mut gait)?,
            _ => {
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
    fn swing(&self, b: &Boundary<3>) -> Result<(Shot<3>, Vec<CreepStep<3>>), OptimError> {
        let warm = *self.warm.borrow();
        let (shot, creep) = match warm.map(|w| shoot(&self.walker.swing, b, &w, &self.shooting)) {
            Some(Ok(shot)) => (shot, Vec::new()),
            _ => solve(&self.walker.swing, b, &b.straight_guess(), &self.shooting, &self.creep)?,
        };
        *self.warm.borrow_mut() = Some(shot.initial_rates);
        Ok((shot, creep))
    }

    /// The periodic step of `gait` (MODEL.md section 9): the swing time that makes the step's
    /// period `T + T_ds` equal `S / v`, by a safeguarded secant iteration on
    /// `h(T) = T + T_ds(T) - S/v` from the gait's guess (each `h` is a swing solve and a double
    /// support solved for the push-off force). Sets the gait's swing and double-support times.
    fn periodic_step(&self, gait: &mut Gait) -> Result<Step, OptimError> {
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

    /// The constraint margins along the swing, and the path constraints sampled for the SQP.
    fn margins(&self, gait: &Gait, step: &Step) -> Result<Margins, OptimError> {
        let w = &self.walker;
        let t_end = gait.swing_time;
        let traj = &step.shot.trajectory;
        let weight = w.chain.total_mass() * w.parameters.gravity;
        // Each margin is scaled so that it does not vanish at the swing's ends, where the toe
        // (t = 0) and the sole (t = T) touch the ground and the knee locks (t = T): a foot that
        // leaves or meets the ground from below shows as a negative margin there. The scale is
        // capped (END) so that interpolation error near the ends is not amplified without bound.
        // Every sample lies inside the swing; a time outside it would be a NaN the SQP refuses.
        let height = |t: f64| {
            let Some((q, _, _)) = traj.at(t) else { return f64::NAN };
            let lm = w.landmarks(&q);
            lm.sole.y.min(lm.toe.y)
        };
        let clearance = |t: f64| height(t) * t_end * t_end / (4.0 * (t * (t_end - t) + END * t_end * t_end));
        let knee = |t: f64| {
            let Some((q, _, _)) = traj.at(t) else { return f64::NAN };
            (q[THIGH] - q[SHANK]) * t_end / (t_end - t + END * t_end)
        };
        let reaction = |t: f64| {
            let Some((q, v, _)) = traj.at(t) else { return f64::NAN };
            let a = w
                .swing
                .accelerations(&q, &v)
                .unwrap_or_else(|| Vector3::repeat(f64::NAN));
            w.ground_reaction(&q, &v, &a).y / weight
        };
        let n = self.samples.get().max(8);
        let times: Vec<f64> = (0..n).map(|k| (k as f64 + 0.5) * t_end / n as f64).collect();
        let k = PATH_CONSTRAINTS.len();
        let mut path = vec![0.0; k * n + 1 + END_CONSTRAINTS.len()];
        let mut margins = Vec::new();
        let functions: [&dyn Fn(f64) -> f64; 3] = [&clearance, &knee, &reaction];
        for (c, f) in functions.iter().enumerate() {
            let values: Vec<f64> = times.iter().map(|&t| f(t)).collect();
            path[c * n..(c + 1) * n].copy_from_slice(&values);
            let h = t_end / n as f64;
            let (value, time) = refine_minimum(*f, &times, &values, 1e-3 * h, t_end - 1e-3 * h);
            margins.push(Margin {
                name: Cow::Borrowed(PATH_CONSTRAINTS[c]),
                value,
                time_s: Some(time),
                units: Cow::Borrowed(PATH_UNITS[c]),
            });
        }
        path[k * n] = gait.double_support_travel;
        margins.push(Margin {
            name: Cow::Borrowed("double_support"),
            value: gait.double_support_travel,
            time_s: None,
            units: Cow::Borrowed("m"),
        });
        // At the ends the margins above vanish; their rates decide: the toe must lift off, the
        // sole must come down onto the ground and the knee must be extending into the lock.
        let (q0, v0) = (gait.boundary.start, step.shot.initial_rates);
        let (q1, v1) = (step.shot.end.q, step.shot.end.v);
        let toe_lift = w.foot_vertical_velocities(&q0, &v0).1;
        let heel_descent = -w.foot_vertical_velocities(&q1, &v1).0;
        let knee_rate = v1[SHANK] - v1[THIGH];
        for (i, (value, units)) in [(toe_lift, "m/s"), (heel_descent, "m/s"), (knee_rate, "rad/s")]
            .into_iter()
            .enumerate()
        {
            path[k * n + 1 + i] = value;
            margins.push(Margin {
                name: Cow::Borrowed(END_CONSTRAINTS[i]),
                value,
                time_s: None,
                units: Cow::Borrowed(units),
            });
        }
        // After a `transfer` heel strike the old stance foot must leave the ground, not enter it
        // (MODEL.md section 5).
        if let (HeelStrike::Transfer, Some(h)) = (self.heel_strike, step.heel_strike()) {
            path.push(h.released_foot_vertical_velocity);
            margins.push(Margin {
                name: Cow::Borrowed(RELEASED_FOOT),
                value: h.released_foot_vertical_velocity,
                time_s: None,
                units: Cow::Borrowed("m/s"),
            });
        }
        if let Some(end) = step.periodic() {
            self.double_support_margins(&end.phase, &mut margins, &mut path)?;
        }
        let heights: Vec<f64> = times.iter().map(|&t| height(t)).collect();
        let lowest = lowest_interior_minimum(&heights, t_end);
        Ok((margins, lowest, DVector::from_vec(path)))
    }

    /// Samples of double support's path constraints per constraint (half the swing's, at least 8).
    fn double_support_samples(&self) -> usize {
        (self.samples.get() / 2).max(8)
    }

    /// Double support's constraints (the periodic step, MODEL.md section 9): B's vertical ground
    /// reaction and A's heel height, each sampled at the cell centres of `u = s+ - s`, then the
    /// slowest stance rate and the loop closure's smallest margin over the samples and both ends.
    fn double_support_margins(
        &self,
        phase: &DoubleSupportPhase,
        margins: &mut Vec<Margin>,
        path: &mut Vec<f64>,
    ) -> Result<(), OptimError> {
        let w = &self.walker;
        let weight = w.chain.total_mass() * w.parameters.gravity;
        let span = phase.path.landing_angle - phase.path.toe_off_angle;
        let m = self.double_support_samples();
        // The reaction does not vanish at either end, so its samples include both; the heel is on
        // the ground at heel strike, so its samples are the cell centres.
        let nodes: Vec<f64> = (0..m).map(|k| k as f64 * span / (m - 1) as f64).collect();
        let centres: Vec<f64> = (0..m).map(|k| (k as f64 + 0.5) * span / m as f64).collect();
        let reaction = |u: f64| phase.sample(w, u).map_or(f64::NAN, |s| s.front_reaction / weight);
        // The heel is on the ground at heel strike: scaled like the swing's clearance near there.
        let heel_of =
            |s: &gait_model::double_support::Sample, u: f64| s.path.rear_heel_height * span / (u + END * span);
        let heel = |u: f64| phase.sample(w, u).map_or(f64::NAN, |s| heel_of(&s, u));
        // The samples at the cell centres serve the heel, the stance rate and the loop margin.
        let at_centres = centres
            .iter()
            .map(|&u| phase.sample(w, u))
            .collect::<Result<Vec<_>, _>>()?;
        let h = span / m as f64;
        // Each constraint: its samples into the SQP's vector, its refined minimum as a margin.
        let mut record = |c: usize, f: &dyn Fn(f64) -> f64, us: &[f64], values: Vec<f64>, end: f64| {
            let (value, u) = refine_minimum(f, us, &values, end, span - end);
            path.extend(values);
            margins.push(Margin {
                name: Cow::Borrowed(DOUBLE_SUPPORT_CONSTRAINTS[c]),
                value,
                time_s: phase.at(u).map(|x| x.0),
                units: Cow::Borrowed(DOUBLE_SUPPORT_UNITS[c]),
            });
        };
        record(0, &reaction, &nodes, nodes.iter().map(|&u| reaction(u)).collect(), 0.0);
        let heels = at_centres.iter().zip(&centres).map(|(s, &u)| heel_of(s, u)).collect();
        record(1, &heel, &centres, heels, 1e-3 * h);
        let mut slowest = (-phase.landing.rate).min(-phase.end_rate);
        let mut closure = f64::INFINITY;
        for s in &at_centres {
            slowest = slowest.min(-s.rate);
            closure = closure.min(s.path.closure_margin);
        }
        for angle in [phase.path.landing_angle, phase.path.toe_off_angle] {
            closure = closure.min(phase.path.at(angle)?.closure_margin);
        }
        for (i, (value, units)) in [(slowest, "rad/s"), (closure, "1")].into_iter().enumerate() {
            path.push(value);
            margins.push(Margin {
                name: Cow::Borrowed(DOUBLE_SUPPORT_SCALARS[i]),
                value,
                time_s: None,
                units: Cow::Borrowed(units),
            });
        }
        Ok(())
    }
}

/// Constraints on the rates at the swing's ends: toe vertical velocity at toe-off, minus the
/// sole's at heel strike, knee extension rate at the lock.
pub const END_CONSTRAINTS: [&str; 3] = ["toe_lift_off", "heel_descent", "knee_lock_rate"];

/// The `transfer` heel strike's constraint: the released foot's vertical velocity (m/s) after the
/// impact, >= 0.
pub const RELEASED_FOOT: &str = "released_foot";

/// Every margin, the lowest mid-swing foot height `(m, s)` and the constraints the SQP sees.
type Margins = (Vec<Margin>, (f64, f64), DVector<f64>);

/// Double support's sampled constraints (periodic step): the new stance foot's vertical ground
/// reaction (body weights) and the rear heel's height (m, scaled near heel strike).
pub const DOUBLE_SUPPORT_CONSTRAINTS: [&str; 2] = ["double_support_front_reaction", "double_support_rear_heel"];
const DOUBLE_SUPPORT_UNITS: [&str; 2] = ["body weights", "m"];
/// Double support's scalar constraints: the slowest stance rate `-s'` (rad/s, > 0: no stall) and
/// the rear leg's loop-closure margin (> 0: it reaches its toe all along).
pub const DOUBLE_SUPPORT_SCALARS: [&str; 2] = ["double_support_stance_rate", "double_support_loop"];

/// Caps the end scaling of the path margins at 1/END (see [`GaitProblem::evaluate_gait`]).
const END: f64 = 1e-3;

/// Path constraints, each sampled at the cell centres of the swing for the SQP.
pub const PATH_CONSTRAINTS: [&str; 3] = ["foot_clearance", "knee_extension", "stance_reaction"];
const PATH_UNITS: [&str; 3] = ["m", "rad", "body weights"];

/// Sampled local minima at or below this value (in the constraint's units) are refined between
/// samples, besides the lowest sample: a constraint near activity can dip below zero between any
/// two samples, not only next to its lowest one.
const REFINE_BELOW: f64 = 0.05;

/// The minimum of `f` on `[lo, hi]` from its values at the increasing sample points `times`:
/// golden section between the neighbours of the lowest sample and of every other sampled local
/// minimum at or below [`REFINE_BELOW`] (an end sample counts, bracketed by `lo` or `hi`).
/// Returns `(value, where)`.
fn refine_minimum(f: &dyn Fn(f64) -> f64, times: &[f64], values: &[f64], lo: f64, hi: f64) -> (f64, f64) {
    let n = values.len();
    let lowest = (0..n).min_by(|&i, &j| values[i].total_cmp(&values[j])).unwrap_or(0);
    let mut best = (values[lowest], times[lowest]);
    for k in 0..n {
        let local = (k == 0 || values[k] <= values[k - 1]) && (k + 1 == n || values[k] <= values[k + 1]);
        if !(k == lowest || (local && values[k] <= REFINE_BELOW)) {
            continue;
        }
        let a = if k == 0 { lo } else { times[k - 1] };
        let b = if k + 1 == n { hi } else { times[k + 1] };
        let (v, t) = golden_section(f, a, b);
        if v < best.0 {
            best = (v, t);
        }
    }
    best
}

/// The minimum of `f` on `[a, b]` by 30 golden-section steps: `(value, where)`.
fn golden_section(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..30 {
        if f1 < f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2);
        }
    }
    // The bracket's ends themselves: the minimum of a monotone stretch sits on one.
    [(f1, x1), (f2, x2), (f(a), a), (f(b), b)]
        .into_iter()
        .min_by(|p, q| p.0.total_cmp(&q.0))
        .unwrap_or((f1, x1))
}

/// The lowest interior local minimum of sampled `values` on `(0, t_end)` (the foot's mid-swing
/// clearance), or the lowest sample if there is none.
fn lowest_interior_minimum(values: &[f64], t_end: f64) -> (f64, f64) {
    let n = values.len();
    let h = t_end / n as f64;
    let interior = (1..n.saturating_sub(1)).filter(|&k| values[k] <= values[k - 1] && values[k] <= values[k + 1]);
    let k = interior
        .min_by(|&i, &j| values[i].total_cmp(&values[j]))
        .or_else(|| (0..n).min_by(|&i, &j| values[i].total_cmp(&values[j])))
        .unwrap_or(0);
    (values[k], (k as f64 + 0.5) * h)
}

impl ConstrainedProblem for GaitProblem {
    fn bounds(&self) -> (DVector<f64>, DVector<f64>) {
        let l = self.walker.body.leg_length();
        match self.timing {
            Timing::MochonMcmahon => (DVector::from_element(1, 0.15 * l), DVector::from_element(1, 1.6 * l)),
            _ => (
                DVector::from_vec(vec![0.15 * l, -0.3]),
                DVector::from_vec(vec![1.6 * l, 0.8]),
            ),
        }
    }

    /// `name@k` for sample k of each path constraint, `double_support`, then the end-rate
    /// constraints.
    fn constraint_names(&self) -> Vec<String> {
        let n = self.samples.get().max(8);
        let mut names: Vec<String> = PATH_CONSTRAINTS
            .iter()
            .flat_map(|c| (0..n).map(move |k| format!("{c}@{k}")))
            .collect();
        names.push("double_support".into());
        names.extend(END_CONSTRAINTS.iter().map(|c| c.to_string()));
        if self.heel_strike == HeelStrike::Transfer && self.timing != Timing::Periodic {
            names.push(RELEASED_FOOT.into());
        }
        if self.timing == Timing::Periodic {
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

    fn evaluate(&self, x: &DVector<f64>) -> Result<Point, OptimError> {
        let e = self.evaluate_gait(x)?;
        Ok(Point {
            objective: e.cost_per_m,
            constraints: e.path,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dip_between_samples_is_found_near_any_near_active_minimum() {
        // Two local minima of the samples: the lowest sample (0.02 at t = 0.25) sits on a shallow
        // valley, while a narrow dip to -0.01 hides between the samples near t = 0.7, where the samples
        // read 0.04, not the lowest. Refining only around the lowest sample misses it.
        let f = |t: f64| {
            let shallow = 0.02 + 2.0 * (t - 0.25).powi(2);
            let dip = 0.04 - 0.05 * (-((t - 0.71) / 0.01).powi(2)).exp();
            shallow.min(dip)
        };
        let times: Vec<f64> = (0..10).map(|k| (k as f64 + 0.5) / 10.0).collect();
        let values: Vec<f64> = times.iter().map(|&t| f(t)).collect();
        let (value, at) = refine_minimum(&f, &times, &values, 1e-3, 1.0 - 1e-3);
        assert!(value < -0.009 && (at - 0.71).abs() < 0.005, "{value} at {at}");
        // A minimum at an end of a monotone stretch is found at the bracket's end.
        let g = |t: f64| t;
        let nodes: Vec<f64> = (0..5).map(|k| k as f64 / 4.0).collect();
        let gv: Vec<f64> = nodes.iter().map(|&t| g(t)).collect();
        assert_eq!(refine_minimum(&g, &nodes, &gv, 0.0, 1.0), (0.0, 0.0));
    }
}
