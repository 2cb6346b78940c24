//! What serde cannot check: ranges, units and cross-field rules, each error naming its field.

use super::model::deg_vec;
use super::schema::{RunFile, SpeedsSpec};
use crate::error::GaitError;
use gait_optim::cost::{CostModel, CostTerm};
use gait_optim::error::OptimError;
use gait_optim::gait::{check_speed, SwingActuation};

/// The most speeds a run may list (either form of `speeds_m_s`): a speed every 0.0001 m/s over
/// 0.6-1.6 m/s; a study of walking speeds needs tens.
pub const MAX_SPEEDS: usize = 10_000;
/// The most variants a run may have after its grid is expanded: a 30 x 30 grid over a
/// variant; the canonical sweep has 27, the parameter study 45.
pub const MAX_VARIANTS: usize = 1_000;
/// The most points (variants x speeds) one sweep may solve: at about 0.2 s and 5 kB of summary a
/// point, about an hour on two cores and 100 MB; the canonical sweep has 783.
pub const MAX_POINTS: usize = 20_000;

/// `value` as an error message shows it: as written for ordinary magnitudes, in scientific
/// notation beyond them (1e300 is not 301 digits).
pub(crate) fn short(value: f64) -> String {
    let a = value.abs();
    if value == 0.0 || !value.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

pub(crate) fn check(field: &str, value: f64, ok: bool, reason: &str) -> Result<(), GaitError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(GaitError::field(field, format!("{} {reason}", short(value))))
    }
}

/// A model's error as a run-file error: a range error names its field under `prefix`, with the
/// value, as [`check`] words it; any other is the `model`'s.
pub(crate) fn model_error(prefix: &str, e: gait_model::ModelError) -> GaitError {
    match e {
        gait_model::ModelError::InvalidInput { field, value, reason } => {
            GaitError::field(format!("{prefix}{field}"), format!("{} {reason}", short(value)))
        }
        other => GaitError::field(format!("{prefix}model"), other.to_string()),
    }
}

/// An optimiser's range error as a run-file error: its field under `prefix`, with the value, as
/// [`check`] words it.
pub(crate) fn with_value(prefix: &str, e: OptimError) -> GaitError {
    match e {
        OptimError::InvalidInput { field, value, reason } => {
            GaitError::field(format!("{prefix}{field}"), format!("{} {reason}", short(value)))
        }
        other => GaitError::field(format!("{prefix}timing"), other.to_string()),
    }
}

impl RunFile {
    /// Validates what serde cannot: ranges, units and cross-field consistency. `prefix` names
    /// the variant in errors.
    pub fn validate(&self, prefix: &str) -> Result<(), GaitError> {
        let f = |name: &str| format!("{prefix}{name}");
        // The body's and the swing parameters' ranges are the model's own checks.
        self.walker().map_err(|e| model_error(prefix, e))?;
        self.shooting_settings()
            .map_err(|e| GaitError::field(f("integrator"), e.to_string()))?;
        if let Some(t) = self.swing_time_s {
            check(&f("swing_time_s"), t, t > 0.0 && t <= 5.0, "must lie in (0, 5] s")?;
        }
        for (name, angles) in [
            ("toe_off_deg", self.toe_off_deg),
            ("heel_strike_deg", self.heel_strike_deg),
        ] {
            if let Some(a) = angles {
                for (i, x) in a.iter().enumerate() {
                    check(
                        &f(&format!("{name}[{i}]")),
                        *x,
                        x.abs() <= 180.0,
                        "must lie in [-180, 180] deg",
                    )?;
                }
            }
        }
        if let Some(g) = self.initial_rates_guess_deg_s {
            for (i, x) in g.iter().enumerate() {
                check(
                    &f(&format!("initial_rates_guess_deg_s[{i}]")),
                    *x,
                    x.abs() <= 1e5,
                    "must be within 1e5 deg/s",
                )?;
            }
        }
        if let Some(v) = self.speed_m_s {
            check_speed(v).map_err(|e| with_value(prefix, e))?;
        }
        self.timing.closure().validate().map_err(|e| with_value(prefix, e))?;
        if self.cost.is_empty() {
            return Err(GaitError::field(f("cost"), "name at least one term"));
        }
        // `gait calibrate` supplies the coefficient it calibrates itself.
        let calibrating = self.calibrate.as_ref().map(|_| 0.0);
        let named = |e: OptimError| match e {
            OptimError::InvalidInput { field, reason, .. } => GaitError::field(f(field), reason),
            other => GaitError::field(f("cost"), other.to_string()),
        };
        let cost = CostModel::with_coefficients(
            self.cost.clone(),
            self.kuo_coefficient.or(calibrating),
            self.hip_spring_coefficient.or(calibrating),
        )
        .map_err(named)?;
        if self.swing_actuation == SwingActuation::HipSpring && self.hip_spring_n_m_per_rad != 0.0 {
            return Err(GaitError::field(
                f("hip_spring_N_m_per_rad"),
                "swing_actuation = \"hip-spring\" chooses the stiffness: remove hip_spring_N_m_per_rad",
            ));
        }
        // A coefficient whose term the cost does not have would be silently ignored (a linked
        // calibration, which sets its coefficient, is named first).
        let unused = [
            (CostTerm::KuoSwing, "kuo_calibration", self.kuo_calibration.is_some()),
            (CostTerm::KuoSwing, "kuo_coefficient", self.kuo_coefficient.is_some()),
            (
                CostTerm::HipSpring,
                "hip_spring_calibration",
                self.hip_spring_calibration.is_some(),
            ),
            (
                CostTerm::HipSpring,
                "hip_spring_coefficient",
                self.hip_spring_coefficient.is_some(),
            ),
        ];
        if let Some((term, field, _)) = unused.iter().find(|(t, _, given)| *given && !self.cost.contains(t)) {
            return Err(GaitError::field(
                f(field),
                format!(
                    "the cost has no `{}` term to use it: add it to cost or remove {field}",
                    term.name()
                ),
            ));
        }
        let has_spring = self.swing_actuation == SwingActuation::HipSpring || self.hip_spring_n_m_per_rad > 0.0;
        if let Some(t) = self.cost.iter().find(|t| t.needs_hip_spring() && !has_spring) {
            return Err(GaitError::field(
                f("cost"),
                format!(
                    "the term `{}` needs a hip spring: set swing_actuation = \"hip-spring\" or hip_spring_N_m_per_rad",
                    t.name()
                ),
            ));
        }
        if let Ok(body) = self.body() {
            self.timing.check(&body, &cost).map_err(named)?;
        }
        if let Some(s) = &self.speeds_m_s {
            speeds(s).map_err(|reason| GaitError::field(f("speeds_m_s"), reason))?;
        }
        if let Some(toe_off) = self.toe_off_deg {
            let w = self.walker().map_err(|e| GaitError::field(f("model"), e.to_string()))?;
            let lm = w.landmarks(&deg_vec(toe_off));
            if lm.sole.y < -1e-9 {
                return Err(GaitError::field(
                    f("toe_off_deg"),
                    format!("puts the swing sole {:.4} m below the ground", -lm.sole.y),
                ));
            }
        }
        Ok(())
    }
}

/// The speeds of a `speeds_m_s` field, ascending as written; ranges inclusive of `to`
/// (within 1e-9 m/s), each rounded to 1e-9 so that 0.6 + 28 * 0.05 prints as 2.0.
pub fn speeds(s: &SpeedsSpec) -> Result<Vec<f64>, String> {
    let list = match s {
        SpeedsSpec::List(l) => l.clone(),
        SpeedsSpec::Range(r) => {
            if !(r.from.is_finite() && r.to.is_finite() && r.step.is_finite() && r.step > 0.0 && r.to >= r.from) {
                return Err(format!(
                    "range {{from: {}, to: {}, step: {}}} needs a positive step and to >= from",
                    r.from, r.to, r.step
                ));
            }
            // Counted in floating point first: a tiny step must not overflow the conversion.
            let count = ((r.to - r.from) / r.step + 1e-9).floor() + 1.0;
            if count.is_nan() || count > MAX_SPEEDS as f64 {
                return Err(format!("{count:.0} speeds: at most {MAX_SPEEDS}"));
            }
            let n = count as usize;
            (0..n)
                .map(|i| ((r.from + i as f64 * r.step) * 1e9).round() / 1e9)
                .collect()
        }
    };
    if list.is_empty() {
        return Err("no speeds".into());
    }
    if list.len() > MAX_SPEEDS {
        return Err(format!("{} speeds: at most {MAX_SPEEDS}", list.len()));
    }
    for &v in &list {
        if let Err(OptimError::InvalidInput { reason, .. }) = check_speed(v) {
            return Err(format!("speed {v} {reason}"));
        }
    }
    // The comparison with data interpolates along the list, and a speed names its point files.
    if let Some(w) = list.windows(2).find(|w| w[1] <= w[0]) {
        return Err(format!(
            "speeds must be strictly increasing: {} is followed by {}",
            w[0], w[1]
        ));
    }
    Ok(list)
}
