//! Identification of the swing's muscle and friction parameters from a measured swing: a
//! bounded Levenberg-Marquardt least-squares fit of the simulated thigh and shank angles to the
//! measured ones, with the boundary angles and swing time taken from the measurement.

use crate::error::OptimError;
use gait_model::body::Body;
use gait_model::shooting::{shoot, solve, Boundary, CreepSettings, ShootingSettings, Trajectory};
use gait_model::walker::{SwingParameters, Walker, SHANK, SWING_LINKS, THIGH};
use nalgebra::{DMatrix, DVector, Vector3};
use std::cell::RefCell;

/// A fitted parameter of the swing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parameter {
    /// `k` of link 0 (stance), 1 (thigh) or 2 (shank).
    AntiGravity(usize),
    /// Hip friction b.
    HipFriction,
    /// Knee friction c.
    KneeFriction,
}

impl Parameter {
    /// Parses a run-file name: `anti_gravity[i]`, `hip_friction`, `knee_friction`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "hip_friction" => Some(Parameter::HipFriction),
            "knee_friction" => Some(Parameter::KneeFriction),
            "anti_gravity[0]" => Some(Parameter::AntiGravity(0)),
            "anti_gravity[1]" => Some(Parameter::AntiGravity(1)),
            "anti_gravity[2]" => Some(Parameter::AntiGravity(2)),
            _ => None,
        }
    }

    fn set(self, p: &mut SwingParameters, value: f64) {
        match self {
            Parameter::AntiGravity(i) => p.anti_gravity[i] = value,
            Parameter::HipFriction => p.hip_friction = value,
            Parameter::KneeFriction => p.knee_friction = value,
        }
    }
}

/// A measured swing: times from toe-off (s) and thigh and shank angles (rad); the first and
/// last samples are the boundary conditions.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredSwing {
    /// s, increasing, first 0.
    pub times: Vec<f64>,
    /// Thigh angle `phi`, rad.
    pub thigh: Vec<f64>,
    /// Shank angle `sigma`, rad.
    pub shank: Vec<f64>,
}

/// The least-squares problem of one swing.
#[derive(Debug)]
pub struct SwingFit {
    /// Segment data.
    pub body: Body,
    /// Parameters not fitted keep these values.
    pub base: SwingParameters,
    /// What is fitted.
    pub parameters: Vec<Parameter>,
    /// Stance angles at toe-off and heel strike, rad (not measured on the swing leg).
    pub stance: (f64, f64),
    /// The measurement.
    pub data: MeasuredSwing,
    /// Shooting settings.
    pub shooting: ShootingSettings,
    warm: RefCell<Option<Vector3<f64>>>,
}

impl SwingFit {
    /// The problem; `data` needs at least three samples.
    pub fn new(
        body: Body,
        base: SwingParameters,
        parameters: Vec<Parameter>,
        stance: (f64, f64),
        data: MeasuredSwing,
        shooting: ShootingSettings,
    ) -> Result<Self, OptimError> {
        if data.times.len() < 3 || data.thigh.len() != data.times.len() || data.shank.len() != data.times.len() {
            return Err(OptimError::InvalidInput {
                field: "swing",
                value: data.times.len() as f64,
                reason: "needs at least three samples of time, thigh and shank".into(),
            });
        }
        Ok(SwingFit {
            body,
            base,
            parameters,
            stance,
            data,
            shooting,
            warm: RefCell::new(None),
        })
    }

    fn boundary(&self) -> Boundary<SWING_LINKS> {
        let n = self.data.times.len() - 1;
        Boundary {
            start: Vector3::new(self.stance.0, self.data.thigh[0], self.data.shank[0]),
            target: Vector3::new(self.stance.1, self.data.thigh[n], self.data.shank[n]),
            duration: self.data.times[n] - self.data.times[0],
        }
    }

    /// The simulated swing with parameter values `p`.
    pub fn simulate(&self, p: &[f64]) -> Result<Trajectory<SWING_LINKS>, OptimError> {
        let mut params = self.base;
        for (par, v) in self.parameters.iter().zip(p) {
            par.set(&mut params, *v);
        }
        let walker = Walker::new(self.body.clone(), params)?;
        let b = self.boundary();
        let warm = *self.warm.borrow();
        let shot = match warm.map(|w| shoot(&walker.swing, &b, &w, &self.shooting)) {
            Some(Ok(s)) => s,
            _ => {
                solve(
                    &walker.swing,
                    &b,
                    &b.straight_guess(),
                    &self.shooting,
                    &CreepSettings::default(),
                )?
                .0
            }
        };
        *self.warm.borrow_mut() = Some(shot.initial_rates);
        Ok(Trajectory::simulate(
            &walker.swing,
            &b.start,
            &shot.initial_rates,
            b.duration,
            &self.shooting.integrator,
        )?)
    }

    /// Residuals (rad): simulated minus measured thigh and shank at the interior samples.
    pub fn residuals(&self, p: &[f64]) -> Result<DVector<f64>, OptimError> {
        let traj = self.simulate(p)?;
        let n = self.data.times.len();
        let mut r = DVector::zeros(2 * (n - 2));
        for i in 1..n - 1 {
            let t = self.data.times[i] - self.data.times[0];
            let q = traj
                .at(t)
                .ok_or(OptimError::InvalidInput {
                    field: "fit.swing",
                    value: t,
                    reason: "a measured sample lies outside the swing".into(),
                })?
                .0;
            r[2 * (i - 1)] = q[THIGH] - self.data.thigh[i];
            r[2 * (i - 1) + 1] = q[SHANK] - self.data.shank[i];
        }
        Ok(r)
    }
}

/// Levenberg-Marquardt settings. Defaults: 50 iterations, relative cost change 1e-12,
/// central differences with step 1e-5.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitSettings {
    /// Iteration budget.
    pub max_iterations: usize,
    /// Stop when the cost falls by less than this fraction.
    pub tolerance: f64,
    /// Finite-difference step of the Jacobian, in parameter units.
    pub difference_step: f64,
}

impl Default for FitSettings {
    fn default() -> Self {
        FitSettings {
            max_iterations: 50,
            tolerance: 1e-12,
            difference_step: 1e-5,
        }
    }
}

/// A fit's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// Fitted values.
    pub values: Vec<f64>,
    /// One-standard-deviation uncertainties from `s^2 (J^T J)^-1`, `s^2 = RSS / (m - n)`, or
    /// why a parameter has none (no residual degree of freedom, a rank-deficient Jacobian, a
    /// variance that is not positive): never a 0 or an infinity standing in for "undefined".
    pub uncertainty: Vec<Result<f64, String>>,
    /// Root mean square residual, rad.
    pub rms: f64,
    /// Iterations taken.
    pub iterations: usize,
    /// Residual evaluations.
    pub evaluations: usize,
}

fn jacobian(
    f: &SwingFit,
    p: &[f64],
    lo: &[f64],
    hi: &[f64],
    h: f64,
    evals: &mut usize,
) -> Result<DMatrix<f64>, OptimError> {
    let r0 = f.residuals(p)?;
    let mut j = DMatrix::zeros(r0.len(), p.len());
    for k in 0..p.len() {
        let (mut a, mut b) = (p.to_vec(), p.to_vec());
        a[k] = (p[k] + h).min(hi[k]);
        b[k] = (p[k] - h).max(lo[k]);
        let (ra, rb) = (f.residuals(&a)?, f.residuals(&b)?);
        *evals += 2;
        j.set_column(k, &((ra - rb) / (a[k] - b[k])));
    }
    Ok(j)
}

/// Fits `problem` from `start` within `[lower, upper]` by bounded Levenberg-Marquardt.
pub fn fit(
    problem: &SwingFit,
    start: &[f64],
    lower: &[f64],
    upper: &[f64],
    settings: &FitSettings,
) -> Result<Fit, OptimError> {
    let n = start.len();
    check_bounds(start, lower, upper)?;
    let clamp = |p: &[f64]| -> Vec<f64> { (0..n).map(|i| p[i].clamp(lower[i], upper[i])).collect() };
    let mut p = clamp(start);
    let mut r = problem.residuals(&p)?;
    if r.len() < n {
        return Err(OptimError::InvalidInput {
            field: "fit.parameters",
            value: n as f64,
            reason: format!("{} residuals cannot identify {n} parameters", r.len()),
        });
    }
    let mut evals = 1;
    let mut cost = r.norm_squared();
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut j = jacobian(problem, &p, lower, upper, settings.difference_step, &mut evals)?;
    while iterations < settings.max_iterations {
        iterations += 1;
        let jtj = j.transpose() * &j;
        let g = j.transpose() * &r;
        let mut improved = false;
        for _ in 0..12 {
            let mut a = jtj.clone();
            for i in 0..n {
                a[(i, i)] += lambda * jtj[(i, i)].max(1e-12);
            }
            let Some(step) = a.lu().solve(&(-&g)) else { break };
            let trial = clamp(&(0..n).map(|i| p[i] + step[i]).collect::<Vec<_>>());
            evals += 1;
            match problem.residuals(&trial) {
                Ok(rt) if rt.norm_squared() < cost => {
                    let drop = (cost - rt.norm_squared()) / cost.max(1e-300);
                    p = trial;
                    r = rt;
                    cost = r.norm_squared();
                    lambda = (lambda / 3.0).max(1e-12);
                    improved = true;
                    if drop < settings.tolerance {
                        iterations = settings.max_iterations;
                    }
                    break;
                }
                _ => lambda *= 4.0,
            }
        }
        if !improved {
            break;
        }
        j = jacobian(problem, &p, lower, upper, settings.difference_step, &mut evals)?;
    }
    let m = r.len();
    let uncertainty = uncertainties(&j, cost, m, n);
    Ok(Fit {
        values: p,
        uncertainty,
        rms: (cost / m as f64).sqrt(),
        iterations,
        evaluations: evals,
    })
}

/// Refuses what cannot be fitted: no parameter, bounds of another length, non-finite bounds or
/// start, and `lower >= upper` (a parameter held fixed cannot be identified).
fn check_bounds(start: &[f64], lower: &[f64], upper: &[f64]) -> Result<(), OptimError> {
    let n = start.len();
    let bad = |value: f64, reason: String| OptimError::InvalidInput {
        field: "fit.lower/upper",
        value,
        reason,
    };
    if n == 0 {
        return Err(OptimError::InvalidInput {
            field: "fit.parameters",
            value: 0.0,
            reason: "name at least one parameter to fit".into(),
        });
    }
    if lower.len() != n || upper.len() != n {
        return Err(bad(
            lower.len().min(upper.len()) as f64,
            format!("{n} parameters need {n} lower and {n} upper bounds"),
        ));
    }
    for i in 0..n {
        if !(lower[i].is_finite() && upper[i].is_finite() && start[i].is_finite()) {
            return Err(bad(lower[i], format!("parameter {i}: bounds and start must be finite")));
        }
        if lower[i] >= upper[i] {
            return Err(bad(
                lower[i],
                format!(
                    "parameter {i}: lower {} must lie below upper {} (a fixed parameter is not fitted)",
                    lower[i], upper[i]
                ),
            ));
        }
    }
    Ok(())
}

/// Each parameter's standard deviation from `s^2 (J^T J)^-1` with `s^2 = cost / (m - n)`, or the
/// reason it has none.
fn uncertainties(j: &DMatrix<f64>, cost: f64, m: usize, n: usize) -> Vec<Result<f64, String>> {
    if m <= n {
        return vec![Err(format!("{m} residuals for {n} parameters leave no degree of freedom")); n];
    }
    let s2 = cost / (m - n) as f64;
    let Some(inverse) = (j.transpose() * j).try_inverse() else {
        return vec![Err("the Jacobian is rank-deficient: the parameters are not separately identifiable".into()); n];
    };
    (0..n)
        .map(|i| {
            let variance = inverse[(i, i)] * s2;
            if variance.is_finite() && variance > 0.0 {
                Ok(variance.sqrt())
            } else {
                Err(format!("its variance {variance:e} is not a positive number"))
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn what_cannot_be_identified_is_refused_and_undefined_uncertainty_is_said() {
        assert!(check_bounds(&[], &[], &[])
            .unwrap_err()
            .to_string()
            .contains("fit.parameters"));
        assert!(check_bounds(&[0.5], &[0.5], &[0.5]).is_err(), "a fixed parameter");
        assert!(check_bounds(&[0.5], &[0.7], &[0.2]).is_err(), "lower above upper");
        assert!(
            check_bounds(&[0.1, 0.2], &[0.0], &[1.0]).is_err(),
            "one bound pair short"
        );
        assert!(check_bounds(&[f64::NAN], &[0.0], &[1.0]).is_err());
        assert!(check_bounds(&[0.5], &[0.0], &[1.0]).is_ok());
        // The same parameter twice: equal columns, no separate uncertainties.
        let twice = DMatrix::from_fn(10, 2, |i, _| 1.0 + i as f64);
        assert!(uncertainties(&twice, 1.0, 10, 2).iter().all(|u| u.is_err()));
        // As many residuals as parameters: no degree of freedom left to estimate s^2 from.
        let square = DMatrix::<f64>::identity(2, 2);
        assert!(uncertainties(&square, 1.0, 2, 2).iter().all(|u| u.is_err()));
        // A well-posed linear fit: sd = sqrt(s^2 / sum x^2) with s^2 = cost / (m - n).
        let x = DMatrix::from_fn(5, 1, |i, _| i as f64 + 1.0);
        let sd = uncertainties(&x, 8.0, 5, 1)[0].clone().unwrap();
        assert!((sd - (2.0f64 / 55.0).sqrt()).abs() < 1e-15, "{sd}");
    }

    /// Synthetic swing generated by the model with known k_thigh, k_shank, c, plus noise.
    #[test]
    fn recovers_known_parameters_within_their_uncertainty() {
        let deg = std::f64::consts::PI / 180.0;
        let body = Body::wbds_young_adult().unwrap();
        let truth = [0.3, 0.6, 0.02];
        let params = SwingParameters {
            anti_gravity: [0.0, truth[0], truth[1]],
            hip_friction: 0.0,
            knee_friction: truth[2],
            gravity: 9.81,
            hip_spring: 0.0,
        };
        let walker = Walker::new(body.clone(), params).unwrap();
        let b = Boundary {
            start: Vector3::new(12.0, -8.0, -52.0) * deg,
            target: Vector3::new(-24.0, 22.0, 20.0) * deg,
            duration: 0.39,
        };
        let settings = ShootingSettings::default();
        let shot = solve(
            &walker.swing,
            &b,
            &b.straight_guess(),
            &settings,
            &CreepSettings::default(),
        )
        .unwrap()
        .0;
        let traj = Trajectory::simulate(
            &walker.swing,
            &b.start,
            &shot.initial_rates,
            b.duration,
            &settings.integrator,
        )
        .unwrap();
        let mut seed = 11u64;
        let mut noise = || {
            // Sum of uniforms, about normal, standard deviation 0.2 deg.
            let mut s = 0.0;
            for _ in 0..12 {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                s += (seed >> 11) as f64 / (1u64 << 53) as f64;
            }
            (s - 6.0) * 0.2 * deg
        };
        let n = 41;
        let times: Vec<f64> = (0..n).map(|i| b.duration * i as f64 / (n - 1) as f64).collect();
        let mut thigh = Vec::new();
        let mut shank = Vec::new();
        for (i, &t) in times.iter().enumerate() {
            let q = traj.at(t).unwrap().0;
            let interior = i > 0 && i < n - 1;
            thigh.push(q[THIGH] + if interior { noise() } else { 0.0 });
            shank.push(q[SHANK] + if interior { noise() } else { 0.0 });
        }
        let data = MeasuredSwing { times, thigh, shank };
        let problem = SwingFit::new(
            body,
            SwingParameters::free(),
            vec![
                Parameter::AntiGravity(1),
                Parameter::AntiGravity(2),
                Parameter::KneeFriction,
            ],
            (b.start[0], b.target[0]),
            data,
            settings,
        )
        .unwrap();
        let f = fit(
            &problem,
            &[0.0, 0.0, 0.0],
            &[0.0, 0.0, 0.0],
            &[0.95, 0.95, 1.0],
            &FitSettings::default(),
        )
        .unwrap();
        for (i, (value, sd)) in f.values.iter().zip(&f.uncertainty).enumerate() {
            let sd = sd.as_ref().unwrap();
            assert!(
                (value - truth[i]).abs() < 3.0 * sd,
                "parameter {i}: {value} +- {sd} vs {}",
                truth[i]
            );
            assert!(*sd > 0.0 && *sd < 0.2);
        }
        assert!(
            (f.rms / deg - 0.2).abs() < 0.06,
            "residual {} deg for 0.2 deg noise",
            f.rms / deg
        );
    }
}
