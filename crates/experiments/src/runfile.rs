//! Run files (JSON): parsing, validation of every field, variants and speed lists. The names
//! are the contract in the project's `RUNFILE.md`: angles in degrees, rates in deg/s, SI units
//! everywhere else. Unknown fields are rejected with their name.

use crate::error::GaitError;
use gait_model::body::Body;
use gait_model::impact::HeelStrike;
use gait_model::integrate::{IntegratorSettings, Method};
use gait_model::shooting::ShootingSettings;
use gait_model::walker::{SwingParameters, Walker};
use gait_optim::cost::{CostModel, CostTerm};
use gait_optim::error::OptimError;
use gait_optim::gait::Timing;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

/// A body as a run file states it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum BodySpec {
    /// Scaled from height and mass with Dempster/Winter fractions.
    Scaled(ScaledBody),
    /// Every segment explicit.
    Explicit(ExplicitBody),
}

/// `{height_m, mass_kg}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScaledBody {
    /// m.
    pub height_m: f64,
    /// kg.
    pub mass_kg: f64,
}

/// The explicit body: every field of `RUNFILE.md`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ExplicitBody {
    pub thigh_length_m: f64,
    pub shank_length_m: f64,
    pub foot_length_m: f64,
    pub stance_leg_mass_kg: f64,
    pub upper_body_mass_kg: f64,
    pub thigh_mass_kg: f64,
    pub shank_mass_kg: f64,
    pub stance_leg_com_from_hip_m: f64,
    pub thigh_com_from_hip_m: f64,
    pub shank_com_from_knee_m: f64,
    pub stance_leg_inertia_kg_m2: f64,
    pub thigh_inertia_kg_m2: f64,
    pub shank_inertia_kg_m2: f64,
}

/// The integrator block: `{"method": "adaptive", "tolerance": 1e-10}` or
/// `{"method": "rk4", "step_s": 0.001}` (with an optional shooting `tolerance`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSpec {
    /// `adaptive` or `rk4`.
    pub method: String,
    /// Tolerance on the angles, rad: the shooting residual; the adaptive integrator's local
    /// tolerance is a tenth of it. Default 1e-10.
    #[serde(default)]
    pub tolerance: Option<f64>,
    /// RK4 step, s.
    #[serde(default)]
    pub step_s: Option<f64>,
}

impl Default for IntegratorSpec {
    fn default() -> Self {
        IntegratorSpec {
            method: "adaptive".into(),
            tolerance: Some(1e-10),
            step_s: None,
        }
    }
}

/// `speeds_m_s`: a list, or `{from, to, step}` inclusive.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SpeedsSpec {
    /// Explicit speeds, m/s.
    List(Vec<f64>),
    /// A range, m/s.
    Range(SpeedRange),
}

/// `{from, to, step}`, m/s.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct SpeedRange {
    pub from: f64,
    pub to: f64,
    pub step: f64,
}

/// A run file, fields as `RUNFILE.md` names them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFile {
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// A variant's name (set on variants).
    #[serde(default)]
    pub name: Option<String>,
    /// The body.
    pub body: BodySpec,
    /// `[k_stance, k_thigh, k_shank]`, each in [0, 1). Default zeros.
    #[serde(default)]
    pub anti_gravity: [f64; 3],
    /// Hip friction b, N m s/rad. Default 0.
    #[serde(default)]
    pub hip_friction: f64,
    /// Knee friction c, N m s/rad. Default 0.
    #[serde(default)]
    pub knee_friction: f64,
    /// m/s^2. Default 9.81.
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: f64,
    /// `[theta, phi, sigma]` at toe-off, deg (single swing).
    #[serde(default)]
    pub toe_off_deg: Option<[f64; 3]>,
    /// `[theta, phi, sigma]` at heel strike, deg (single swing).
    #[serde(default)]
    pub heel_strike_deg: Option<[f64; 3]>,
    /// Swing time, s (single swing).
    #[serde(default)]
    pub swing_time_s: Option<f64>,
    /// Initial-rate guess for shooting, deg/s. Default: constant rates `(target - start) / T`.
    #[serde(default)]
    pub initial_rates_guess_deg_s: Option<[f64; 3]>,
    /// Heel-strike model. Default `transfer`.
    #[serde(default)]
    pub heel_strike: HeelStrike,
    /// Integrator. Default adaptive, tolerance 1e-10 rad.
    #[serde(default)]
    pub integrator: IntegratorSpec,
    /// Walking speed for `gait optimize`, m/s.
    #[serde(default)]
    pub speed_m_s: Option<f64>,
    /// Timing closure. Default `fixed-fraction` with 0.8.
    #[serde(default = "default_timing")]
    pub timing: Timing,
    /// Cost terms. Default the thesis's: heel strike, knee lock, friction.
    #[serde(default = "default_cost")]
    pub cost: Vec<CostTerm>,
    /// Kuo's dimensionless swing-cost coefficient for the `kuo_swing` term (>= 0); or read from
    /// `kuo_calibration`.
    #[serde(default)]
    pub kuo_coefficient: Option<f64>,
    /// A calibration file written by `gait calibrate` (path relative to the working folder):
    /// sets `kuo_coefficient` to its `kuo_coefficient`.
    #[serde(default)]
    pub kuo_calibration: Option<String>,
    /// A fit file written by `gait fit` (path relative to the working folder): sets the fitted
    /// parameters (`anti_gravity[i]`, `hip_friction`, `knee_friction`) to its values, the
    /// frictions scaled to this body by dynamic similarity (`b M^-1 L^-1.5 g^-0.5` is kept, with
    /// M the body mass and L the leg length). The run may not set those fields itself.
    #[serde(default)]
    pub parameters_from_fit: Option<String>,
    /// Sweep speeds.
    #[serde(default)]
    pub speeds_m_s: Option<SpeedsSpec>,
    /// Sweep variants: objects overriding fields of this file, each with a `name`.
    #[serde(default)]
    pub variants: Vec<Value>,
    /// A parameter grid: field path (`knee_friction`, `anti_gravity[2]`, `body.height_m`,
    /// `timing.swing_fraction`) to a list of values. The sweep runs the cartesian product, for
    /// each variant; keys in alphabetical order, the last varying fastest.
    #[serde(default)]
    pub grid: Option<Map<String, Value>>,
    /// Parameter identification from a measured swing (`gait fit`).
    #[serde(default)]
    pub fit: Option<crate::fit::FitSpec>,
    /// Calibration of the Kuo coefficient on observed cadence (`gait calibrate`).
    #[serde(default)]
    pub calibrate: Option<crate::calibrate::CalibrateSpec>,
}

fn default_gravity() -> f64 {
    9.81
}
fn default_timing() -> Timing {
    Timing::FixedFraction { swing_fraction: 0.8 }
}
fn default_cost() -> Vec<CostTerm> {
    CostTerm::THESIS.to_vec()
}

/// A parsed run file with its source, for provenance.
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    /// The file's path as given.
    pub path: String,
    /// The JSON as read.
    pub source: Value,
    /// The parsed base run.
    pub run: RunFile,
}

/// Reads and validates the run file at `path` (the base and every variant).
pub fn load(path: &str) -> Result<Loaded, GaitError> {
    let text = std::fs::read_to_string(path).map_err(|e| GaitError::io(path, e))?;
    parse(path, &text)
}

/// Parses and validates run-file text; `path` names it in errors.
pub fn parse(path: &str, text: &str) -> Result<Loaded, GaitError> {
    let source: Value = serde_json::from_str(text).map_err(|e| GaitError::RunFile {
        path: path.into(),
        reason: format!("not valid JSON: {e}"),
    })?;
    let run = from_value(path, "", &source)?;
    run.validate("")?;
    let loaded = Loaded {
        path: path.into(),
        source,
        run,
    };
    for v in loaded.variants()? {
        v.1.validate(&format!("variants[{}].", v.0))?;
    }
    Ok(loaded)
}

/// Deserialises `v` as a `T`, naming the failing field in the error by its whole path: `prefix`
/// (e.g. `variants[3].`) and the path inside `v` (e.g. `cost[1]`), for every kind of serde
/// failure (unknown variant, wrong length, wrong type, missing or unknown field).
fn typed<T: serde::de::DeserializeOwned>(path: &str, prefix: &str, v: &Value) -> Result<T, GaitError> {
    serde_path_to_error::deserialize(v.clone()).map_err(|e| {
        let inner = e.path().to_string();
        let field = match inner.as_str() {
            "." | "" => prefix.trim_end_matches('.').to_string(),
            p => format!("{prefix}{p}"),
        };
        GaitError::RunFile {
            path: path.into(),
            reason: if field.is_empty() {
                e.inner().to_string()
            } else {
                format!("{field}: {}", e.inner())
            },
        }
    })
}

/// The run of the JSON object `v` read from `path`; `prefix` locates it in that file
/// (`variants[3].` for a variant, empty for the base) in every error.
fn from_value(path: &str, prefix: &str, v: &Value) -> Result<RunFile, GaitError> {
    let obj = v.as_object().ok_or_else(|| GaitError::RunFile {
        path: path.into(),
        reason: format!("{prefix}the run must be a JSON object"),
    })?;
    if let Some(body) = obj.get("body") {
        check_body_form(path, prefix, body)?;
    }
    let mut run: RunFile = typed(path, prefix, v)?;
    // serde ignores extra fields of the unit closures; refuse them, naming the field.
    if let Some(timing) = obj.get("timing").and_then(Value::as_object) {
        let takes_fraction = matches!(run.timing, Timing::FixedFraction { .. });
        if let Some(key) = timing
            .keys()
            .find(|k| k.as_str() != "closure" && !(takes_fraction && k.as_str() == "swing_fraction"))
        {
            return Err(GaitError::field(
                format!("{prefix}timing.{key}"),
                format!("the `{}` closure takes no `{key}`", run.timing.name()),
            ));
        }
    }
    if run.timing == Timing::Periodic && obj.contains_key("heel_strike") {
        return Err(GaitError::field(
            format!("{prefix}heel_strike"),
            "the periodic closure lands onto double support (MODEL.md section 9): heel_strike applies to the other closures; remove it",
        ));
    }
    run.read_linked_files(obj)?;
    Ok(run)
}

/// A JSON file a run file links to, parsed; errors name `field`.
fn read_linked(field: &str, file: &str) -> Result<Value, GaitError> {
    let text =
        std::fs::read_to_string(file).map_err(|e| GaitError::field(field, format!("cannot read {file}: {e}")))?;
    serde_json::from_str(&text).map_err(|e| GaitError::field(field, format!("{file} is not valid JSON: {e}")))
}

impl RunFile {
    /// Sets the fields that `kuo_calibration` and `parameters_from_fit` link to; `obj` is the run
    /// as written, to refuse fields set both ways.
    fn read_linked_files(&mut self, obj: &Map<String, Value>) -> Result<(), GaitError> {
        if let Some(file) = &self.kuo_calibration {
            if obj.contains_key("kuo_coefficient") {
                return Err(GaitError::field(
                    "kuo_coefficient",
                    "set either kuo_coefficient or kuo_calibration, not both",
                ));
            }
            let c = read_linked("kuo_calibration", file)?;
            let value = c["kuo_coefficient"].as_f64().filter(|x| *x >= 0.0).ok_or_else(|| {
                GaitError::field(
                    "kuo_calibration",
                    format!("{file} has no non-negative number `kuo_coefficient`"),
                )
            })?;
            self.kuo_coefficient = Some(value);
        }
        if let Some(file) = self.parameters_from_fit.clone() {
            let fit = read_linked("parameters_from_fit", &file)?;
            let bad = |reason: String| GaitError::field("parameters_from_fit", format!("{file}: {reason}"));
            let params = fit["parameters"]
                .as_object()
                .ok_or_else(|| bad("no `parameters` object".into()))?;
            // Dynamic similarity: damping scales with M L^1.5 g^0.5; k is dimensionless.
            let scale = |m: f64, l: f64, g: f64| m * l.powf(1.5) * g.sqrt();
            let number = |k: &str| fit["body"][k].as_f64();
            let fitted = match (number("mass_kg"), number("leg_length_m"), number("gravity_m_s2")) {
                (Some(m), Some(l), Some(g)) => scale(m, l, g),
                _ => return Err(bad(
                    "no `body` with mass_kg, leg_length_m and gravity_m_s2 (write it with this version's `gait fit`)"
                        .into(),
                )),
            };
            let body = self.body().map_err(|e| GaitError::field("body", e.to_string()))?;
            let here = scale(body.total_mass(), body.leg_length(), self.gravity_m_s2);
            for (name, p) in params {
                let value = p["value"]
                    .as_f64()
                    .ok_or_else(|| bad(format!("parameter `{name}` has no number `value`")))?;
                let (key, slot) = match name.as_str() {
                    "hip_friction" => ("hip_friction", &mut self.hip_friction),
                    "knee_friction" => ("knee_friction", &mut self.knee_friction),
                    n => match n.strip_prefix("anti_gravity[").and_then(|r| r.strip_suffix(']')) {
                        Some(i) => match i.parse::<usize>().ok().filter(|&i| i < 3) {
                            Some(i) => ("anti_gravity", &mut self.anti_gravity[i]),
                            None => return Err(bad(format!("unknown parameter `{name}`"))),
                        },
                        None => return Err(bad(format!("unknown parameter `{name}`"))),
                    },
                };
                if obj.contains_key(key) {
                    return Err(GaitError::field(
                        key,
                        format!("set by parameters_from_fit ({file}): remove it from the run"),
                    ));
                }
                *slot = if key == "anti_gravity" {
                    value
                } else {
                    value * here / fitted
                };
            }
        }
        Ok(())
    }
}

/// Gives the body's form errors their field path (serde's untagged enums cannot): the form is
/// the height/mass one if either of its fields is present, else the explicit one.
fn check_body_form(path: &str, prefix: &str, body: &Value) -> Result<(), GaitError> {
    let field = format!("{prefix}body");
    let Some(obj) = body.as_object() else {
        return Err(GaitError::RunFile {
            path: path.into(),
            reason: format!("{field}: must be an object"),
        });
    };
    let inner = format!("{field}.");
    let scaled = obj.contains_key("height_m") || obj.contains_key("mass_kg");
    if scaled {
        typed::<ScaledBody>(path, &inner, body).map(|_| ())
    } else {
        typed::<ExplicitBody>(path, &inner, body).map(|_| ())
    }
    .map_err(|e| match e {
        GaitError::RunFile { path, reason } => GaitError::RunFile {
            path,
            reason: format!(
                "{reason} (the {} body form)",
                if scaled { "height/mass" } else { "explicit" }
            ),
        },
        other => other,
    })
}

fn check(field: &str, value: f64, ok: bool, reason: &str) -> Result<(), GaitError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(GaitError::field(field, format!("{value} {reason}")))
    }
}

impl RunFile {
    /// Validates what serde cannot: ranges, units and cross-field consistency. `prefix` names
    /// the variant in errors.
    pub fn validate(&self, prefix: &str) -> Result<(), GaitError> {
        let f = |name: &str| format!("{prefix}{name}");
        self.walker().map_err(|e| GaitError::field(f("model"), e.to_string()))?;
        for (i, k) in self.anti_gravity.iter().enumerate() {
            check(
                &f(&format!("anti_gravity[{i}]")),
                *k,
                (0.0..1.0).contains(k),
                "must lie in [0, 1)",
            )?;
        }
        check(
            &f("hip_friction"),
            self.hip_friction,
            self.hip_friction >= 0.0,
            "must be >= 0 N m s/rad",
        )?;
        check(
            &f("knee_friction"),
            self.knee_friction,
            self.knee_friction >= 0.0,
            "must be >= 0 N m s/rad",
        )?;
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
            check(&f("speed_m_s"), v, v > 0.0 && v < 10.0, "must lie in (0, 10) m/s")?;
        }
        if let Timing::FixedFraction { swing_fraction } = self.timing {
            check(
                &f("timing.swing_fraction"),
                swing_fraction,
                swing_fraction > 0.0 && swing_fraction <= 1.0,
                "must lie in (0, 1]",
            )?;
        }
        if self.cost.is_empty() {
            return Err(GaitError::field(f("cost"), "name at least one term"));
        }
        // `gait calibrate` supplies the Kuo coefficient itself.
        let coefficient = self.kuo_coefficient.or(self.calibrate.as_ref().map(|_| 0.0));
        let named = |e: OptimError| match e {
            OptimError::InvalidInput { field, reason, .. } => GaitError::field(f(field), reason),
            other => GaitError::field(f("cost"), other.to_string()),
        };
        let cost = CostModel::new(self.cost.clone(), coefficient).map_err(named)?;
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

    /// The body in explicit SI form. Under the periodic closure a height/mass body's stance leg
    /// is its straight thigh + shank (MODEL.md section 9: both legs are the same leg), not
    /// Dempster's whole-leg segment.
    pub fn body(&self) -> Result<Body, gait_model::ModelError> {
        match self.body {
            BodySpec::Scaled(s) if self.timing == Timing::Periodic => {
                Ok(Body::from_height_mass(s.height_m, s.mass_kg)?.with_stance_leg_from_thigh_and_shank())
            }
            BodySpec::Scaled(s) => Body::from_height_mass(s.height_m, s.mass_kg),
            BodySpec::Explicit(e) => {
                let b = Body {
                    thigh_length: e.thigh_length_m,
                    shank_length: e.shank_length_m,
                    foot_length: e.foot_length_m,
                    stance_leg_mass: e.stance_leg_mass_kg,
                    upper_body_mass: e.upper_body_mass_kg,
                    thigh_mass: e.thigh_mass_kg,
                    shank_mass: e.shank_mass_kg,
                    stance_leg_com_from_hip: e.stance_leg_com_from_hip_m,
                    thigh_com_from_hip: e.thigh_com_from_hip_m,
                    shank_com_from_knee: e.shank_com_from_knee_m,
                    stance_leg_inertia: e.stance_leg_inertia_kg_m2,
                    thigh_inertia: e.thigh_inertia_kg_m2,
                    shank_inertia: e.shank_inertia_kg_m2,
                };
                b.validate()?;
                Ok(b)
            }
        }
    }

    /// The muscle and friction parameters.
    pub fn parameters(&self) -> SwingParameters {
        SwingParameters {
            anti_gravity: self.anti_gravity,
            hip_friction: self.hip_friction,
            knee_friction: self.knee_friction,
            gravity: self.gravity_m_s2,
        }
    }

    /// The walker this file describes.
    pub fn walker(&self) -> Result<Walker, gait_model::ModelError> {
        Walker::new(self.body()?, self.parameters())
    }

    /// Shooting settings: the tolerance is the shooting residual; an adaptive integrator runs
    /// at a tenth of it.
    pub fn shooting_settings(&self) -> Result<ShootingSettings, GaitError> {
        let tolerance = self.integrator.tolerance.unwrap_or(1e-10);
        let step = self.integrator.step_s;
        let method = match (self.integrator.method.as_str(), step) {
            ("adaptive", None) => Method::Adaptive {
                tolerance: 0.1 * tolerance,
            },
            ("dopri5", None) => Method::Dopri5 {
                tolerance: 0.1 * tolerance,
            },
            ("adaptive" | "dopri5", Some(_)) => {
                return Err(GaitError::field(
                    "integrator.step_s",
                    "only the rk4 method takes a step",
                ));
            }
            ("rk4", Some(step_s)) => Method::Rk4 { step_s },
            ("rk4", None) => return Err(GaitError::field("integrator.step_s", "the rk4 method needs step_s (s)")),
            (other, _) => {
                return Err(GaitError::field(
                    "integrator.method",
                    format!("unknown method `{other}`: use `adaptive` (DOP853), `dopri5` or `rk4`"),
                ));
            }
        };
        check(
            "integrator.tolerance",
            tolerance,
            (1e-13..=1e-3).contains(&tolerance),
            "must lie in [1e-13, 1e-3] rad",
        )?;
        let integrator = IntegratorSettings {
            method,
            ..Default::default()
        };
        integrator.validate()?;
        Ok(ShootingSettings {
            tolerance,
            integrator,
            ..Default::default()
        })
    }
}

/// Degrees to a radian vector.
pub fn deg_vec(a: [f64; 3]) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(a[0], a[1], a[2]) * (std::f64::consts::PI / 180.0)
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
            if count.is_nan() || count > 10_000.0 {
                return Err(format!("{count:.0} speeds: at most 10000"));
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
    for v in &list {
        if !(v.is_finite() && *v > 0.0 && *v < 10.0) {
            return Err(format!("speed {v} must lie in (0, 10) m/s"));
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

impl Loaded {
    /// The variants in file order: `(index, run)` with each variant's fields laid over the base.
    /// A file without variants has one, named `base`.
    pub fn variants(&self) -> Result<Vec<(usize, RunFile)>, GaitError> {
        let combos = self.grid_combinations()?;
        let mut out = Vec::new();
        let declared = !self.run.variants.is_empty();
        for (i, base) in self.declared_variants()?.into_iter().enumerate() {
            let prefix = if declared {
                format!("variants[{i}].")
            } else {
                String::new()
            };
            for (label, assignments) in &combos {
                let mut merged = base.clone();
                for (path, value) in assignments {
                    set_path(&mut merged, path, value.clone())
                        .map_err(|r| GaitError::field(format!("grid.{path}"), r))?;
                }
                let name = match (label.is_empty(), base.get("name").and_then(Value::as_str)) {
                    (true, Some(n)) => n.to_string(),
                    (true, None) => "base".to_string(),
                    (false, Some(n)) if !self.run.variants.is_empty() => format!("{n}/{label}"),
                    (false, _) => label.clone(),
                };
                merged.insert("name".into(), Value::String(name.clone()));
                let located = if label.is_empty() {
                    self.path.clone()
                } else {
                    format!("{} (grid combination {label})", self.path)
                };
                let run = from_value(&located, &prefix, &Value::Object(merged))?;
                out.push((out.len(), run));
            }
        }
        Ok(out)
    }

    /// The grid's combinations in order: a label (`key=value,...`, empty without a grid) and the
    /// assignments.
    fn grid_combinations(&self) -> Result<Vec<Combination>, GaitError> {
        let Some(grid) = &self.run.grid else {
            return Ok(vec![(String::new(), Vec::new())]);
        };
        let mut combos: Vec<Combination> = vec![(String::new(), Vec::new())];
        for (key, values) in grid {
            if ["speeds_m_s", "variants", "name", "grid"].contains(&key.as_str()) {
                return Err(GaitError::field(
                    format!("grid.{key}"),
                    "a grid varies model fields; speeds, variants and names are set outside it",
                ));
            }
            let list = values
                .as_array()
                .filter(|l| !l.is_empty())
                .ok_or_else(|| GaitError::field(format!("grid.{key}"), "must be a non-empty list of values"))?;
            let mut next = Vec::new();
            for (label, assignments) in &combos {
                for v in list {
                    let mut a = assignments.clone();
                    a.push((key.clone(), v.clone()));
                    let part = format!("{key}={v}");
                    next.push((
                        if label.is_empty() {
                            part
                        } else {
                            format!("{label},{part}")
                        },
                        a,
                    ));
                }
            }
            combos = next;
            if combos.len() > 1_000_000 {
                return Err(GaitError::field("grid", "more than 1,000,000 combinations"));
            }
        }
        Ok(combos)
    }

    /// The declared variants laid over the base, as JSON objects (the base alone if none).
    fn declared_variants(&self) -> Result<Vec<Map<String, Value>>, GaitError> {
        let mut base: Map<String, Value> = self.source.as_object().cloned().unwrap_or_default();
        base.remove("variants");
        base.remove("grid");
        if self.run.variants.is_empty() {
            return Ok(vec![base]);
        }
        let mut names = std::collections::BTreeSet::new();
        let mut out = Vec::new();
        for (i, v) in self.run.variants.iter().enumerate() {
            let field = format!("variants[{i}]");
            let obj = v
                .as_object()
                .ok_or_else(|| GaitError::field(&field, "must be an object"))?;
            let name = obj
                .get("name")
                .and_then(Value::as_str)
                .ok_or_else(|| GaitError::field(&field, "needs a `name` (string)"))?;
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.+".contains(c)) {
                return Err(GaitError::field(
                    format!("{field}.name"),
                    format!("`{name}`: use letters, digits and - _ . + only"),
                ));
            }
            if !names.insert(name.to_string()) {
                return Err(GaitError::field(
                    format!("{field}.name"),
                    format!("`{name}` is used twice"),
                ));
            }
            for key in ["variants", "speeds_m_s", "grid"] {
                if obj.contains_key(key) {
                    return Err(GaitError::field(format!("{field}.{key}"), "a variant may not set it"));
                }
            }
            let mut merged = base.clone();
            for (k, val) in obj {
                merged.insert(k.clone(), val.clone());
            }
            from_value(
                &format!("{} (variant {name})", self.path),
                &format!("{field}."),
                &Value::Object(merged.clone()),
            )?;
            out.push(merged);
        }
        Ok(out)
    }
}

/// One grid combination: its label (`key=value,...`) and the field assignments.
type Combination = (String, Vec<(String, Value)>);

/// Sets the field at `path` (`a.b`, `a[2]`, `a.b[0]`) of a run-file object to `value`.
fn set_path(obj: &mut Map<String, Value>, path: &str, value: Value) -> Result<(), String> {
    let mut parts = path.split('.').peekable();
    let mut current: &mut Map<String, Value> = obj;
    while let Some(part) = parts.next() {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => {
                let i: usize = rest
                    .strip_suffix(']')
                    .and_then(|x| x.parse().ok())
                    .ok_or(format!("bad index in `{part}`"))?;
                (n, Some(i))
            }
            None => (part, None),
        };
        let last = parts.peek().is_none();
        match (index, last) {
            (None, true) => {
                current.insert(name.to_string(), value);
                return Ok(());
            }
            (None, false) => {
                current = current
                    .entry(name.to_string())
                    .or_insert_with(|| Value::Object(Map::new()))
                    .as_object_mut()
                    .ok_or(format!("`{name}` is not an object"))?;
            }
            (Some(i), true) => {
                let slot = current
                    .get_mut(name)
                    .and_then(Value::as_array_mut)
                    .and_then(|a| a.get_mut(i))
                    .ok_or(format!(
                        "`{name}` has no element {i} to set (state the whole list in the base file)"
                    ))?;
                *slot = value;
                return Ok(());
            }
            (Some(_), false) => return Err(format!("`{part}`: only the last part of a path may be indexed")),
        }
    }
    Err("empty field path".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}}"#;

    fn err(text: &str) -> String {
        parse("t.json", text).unwrap_err().to_string()
    }

    #[test]
    fn defaults_and_speed_ranges() {
        let l = parse("t.json", BASE).unwrap();
        assert_eq!(l.run.heel_strike, HeelStrike::Transfer);
        assert_eq!(l.run.cost, CostTerm::THESIS.to_vec());
        let s = speeds(&SpeedsSpec::Range(SpeedRange {
            from: 0.6,
            to: 2.0,
            step: 0.05,
        }))
        .unwrap();
        assert_eq!(s.len(), 29);
        assert_eq!(s[28], 2.0);
    }

    #[test]
    fn errors_name_the_field() {
        assert!(err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "knee_fricton": 1}"#).contains("knee_fricton"));
        assert!(err(r#"{"body": {"height_m": 1.75, "mass_kg": -70.0}}"#).contains("body.mass_kg"));
        assert!(
            err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "anti_gravity": [0, 1.0, 0]}"#)
                .contains("anti_gravity")
        );
        assert!(err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "hip_friction": -1}"#).contains("hip_friction"));
        assert!(err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0, "legs": 2}}"#).contains("legs"));
        assert!(err(r#"{"body": {"thigh_length_m": 0.4}}"#).contains("explicit"));
        assert!(
            err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "speeds_m_s": [1.0, -1.0]}"#).contains("speeds_m_s")
        );
        assert!(
            err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "integrator": {"method": "euler"}}"#)
                .contains("euler")
        );
        assert!(
            err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "toe_off_deg": [30, 0, 0]}"#).contains("toe_off_deg")
        );
        assert!(err(
            r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "variants": [{"name": "a", "hip_friction": -2}]}"#
        )
        .contains("variants[0]"));
        assert!(
            err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "variants": [{"name": "a"}, {"name": "a"}]}"#)
                .contains("twice")
        );
        assert!(err("{").contains("JSON"));
    }

    #[test]
    fn linked_calibration_and_fit_files_set_their_fields() {
        let dir = std::env::temp_dir().join(format!("gaitopt-linked-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = |name: &str, text: &str| {
            let p = dir.join(name);
            std::fs::write(&p, text).unwrap();
            p.display().to_string()
        };
        let body = r#""body": {"height_m": 1.75, "mass_kg": 70.0}"#;
        assert!(err(&format!(r#"{{{body}, "cost": ["heel_strike", "kuo_swing"]}}"#)).contains("kuo_coefficient"));
        let kuo = file("kuo.json", r#"{"kuo_coefficient": 0.25}"#);
        let l = parse("t.json", &format!(r#"{{{body}, "kuo_calibration": "{kuo}"}}"#)).unwrap();
        assert_eq!(l.run.kuo_coefficient, Some(0.25));
        assert!(err(&format!(
            r#"{{{body}, "kuo_calibration": "{kuo}", "kuo_coefficient": 1}}"#
        ))
        .contains("not both"));
        let missing = dir.join("none.json").display().to_string();
        let e = err(&format!(r#"{{{body}, "kuo_calibration": "{missing}"}}"#));
        assert!(e.contains("kuo_calibration") && e.contains("none.json"), "{e}");
        // A fit to a body of half this mass and the same leg: frictions double, k is kept.
        let b = Body::from_height_mass(1.75, 70.0).unwrap();
        let fit = file(
            "fit.json",
            &format!(
                r#"{{"body": {{"mass_kg": {}, "leg_length_m": {}, "gravity_m_s2": 9.81}},
                "parameters": {{"anti_gravity[2]": {{"value": 0.4}}, "hip_friction": {{"value": 0.5}}}}}}"#,
                0.5 * b.total_mass(),
                b.leg_length()
            ),
        );
        let l = parse("t.json", &format!(r#"{{{body}, "parameters_from_fit": "{fit}"}}"#)).unwrap();
        assert_eq!(l.run.anti_gravity, [0.0, 0.0, 0.4]);
        assert!((l.run.hip_friction - 1.0).abs() < 1e-12, "{}", l.run.hip_friction);
        assert_eq!(l.run.knee_friction, 0.0);
        let e = err(&format!(
            r#"{{{body}, "parameters_from_fit": "{fit}", "hip_friction": 0.1}}"#
        ));
        assert!(e.contains("hip_friction") && e.contains("parameters_from_fit"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn grids_expand_in_a_stable_order() {
        let l = parse(
            "t.json",
            r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "anti_gravity": [0, 0, 0],
            "grid": {"knee_friction": [0.0, 0.5], "anti_gravity[2]": [0.1, 0.2, 0.3]},
            "variants": [{"name": "a"}, {"name": "b", "hip_friction": 0.1}]}"#,
        )
        .unwrap();
        let v = l.variants().unwrap();
        assert_eq!(v.len(), 12);
        // Keys alphabetical (anti_gravity[2] before knee_friction), the last fastest.
        assert_eq!(v[0].1.name.as_deref(), Some("a/anti_gravity[2]=0.1,knee_friction=0.0"));
        assert_eq!(v[1].1.knee_friction, 0.5);
        assert_eq!(v[2].1.anti_gravity[2], 0.2);
        assert_eq!(v[6].1.hip_friction, 0.1);
        assert!(
            err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "grid": {"anti_gravity[5]": [0.1]}}"#)
                .contains("grid.anti_gravity[5]")
        );
        assert!(
            err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "grid": {"knee_friction": []}}"#)
                .contains("grid.knee_friction")
        );
        assert!(
            err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "grid": {"knee_friction": [-1]}}"#)
                .contains("knee_friction")
        );
    }

    #[test]
    fn every_kind_of_serde_failure_names_the_whole_field_path() {
        let body = r#""body": {"height_m": 1.75, "mass_kg": 70.0}"#;
        // (fragment, field path, what serde says), at the top level and inside variants[1].
        let cases = [
            (r#""heel_strike": "bounce""#, "heel_strike", "unknown variant"),
            (r#""toe_off_deg": [10, -9.4]"#, "toe_off_deg", "invalid length 2"),
            (r#""cost": ["heel_strike", "bogus"]"#, "cost[1]", "unknown variant"),
            (r#""hip_friction": "a lot""#, "hip_friction", "invalid type"),
            (
                r#""timing": {"closure": "weekly"}"#,
                "timing.closure",
                "unknown variant",
            ),
            (r#""knee_fricton": 1"#, "knee_fricton", "unknown field"),
            (r#""body": {"height_m": 1.7}"#, "body", "missing field `mass_kg`"),
            (
                r#""body": {"height_m": 1.7, "mass_kg": 70, "legs": 2}"#,
                "body.legs",
                "unknown field",
            ),
            (
                r#""integrator": {"method": "adaptive", "tolerance": "tight"}"#,
                "integrator.tolerance",
                "invalid type",
            ),
        ];
        for (fragment, field, what) in cases {
            let base = if fragment.starts_with(r#""body""#) {
                format!("{{{fragment}}}")
            } else {
                format!("{{{body}, {fragment}}}")
            };
            let e = err(&base);
            assert!(e.contains(&format!(": {field}: ")) && e.contains(what), "{e}");
            let variant = format!(r#"{{{body}, "variants": [{{"name": "a"}}, {{"name": "b", {fragment}}}]}}"#);
            let e = err(&variant);
            assert!(e.contains(&format!("variants[1].{field}: ")) && e.contains(what), "{e}");
        }
        assert!(err(r#"{"anti_gravity": [0, 0, 0]}"#).contains("missing field `body`"));
    }

    #[test]
    fn settings_that_would_be_ignored_or_bent_are_refused() {
        let base = r#""body": {"height_m": 1.75, "mass_kg": 70.0}"#;
        for key in ["speeds_m_s", "variants", "name"] {
            let e = err(&format!(r#"{{{base}, "grid": {{"{key}": [1, 2]}}}}"#));
            assert!(e.contains(&format!("grid.{key}")), "{e}");
        }
        for list in ["[1.4, 1.0, 1.2]", "[1.0, 1.0]"] {
            let e = err(&format!(r#"{{{base}, "speeds_m_s": {list}}}"#));
            assert!(e.contains("speeds_m_s") && e.contains("increasing"), "{e}");
        }
        let e = err(&format!(
            r#"{{{base}, "speeds_m_s": {{"from": 0.5, "to": 2.0, "step": 1e-300}}}}"#
        ));
        assert!(e.contains("speeds_m_s") && e.contains("at most"), "{e}");
        let e = err(&format!(r#"{{{base}, "gravity_m_s2": 0}}"#));
        assert!(e.contains("gravity_m_s2"), "{e}");
        let e = err(&format!(
            r#"{{{base}, "timing": {{"closure": "hip-travel", "swing_fraction": 0.5}}}}"#
        ));
        assert!(e.contains("timing.swing_fraction"), "{e}");
    }

    #[test]
    fn variants_override_the_base() {
        let l = parse(
            "t.json",
            r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "knee_friction": 0.5,
            "variants": [{"name": "free", "knee_friction": 0.0}, {"name": "same"}]}"#,
        )
        .unwrap();
        let v = l.variants().unwrap();
        assert_eq!(v[0].1.knee_friction, 0.0);
        assert_eq!(v[1].1.knee_friction, 0.5);
        assert_eq!(v[1].1.name.as_deref(), Some("same"));
    }
}
