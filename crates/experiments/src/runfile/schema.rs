//! The run file's schema: every field `RUNFILE.md` names, with its unit and default, as serde
//! types. Unknown fields are rejected by name; ranges are checked in [`super::validate`].

use gait_model::impact::HeelStrike;
use gait_optim::cost::CostTerm;
use gait_optim::gait::{Gradients, SwingActuation, Timing};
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
    /// A variant's label in figures (free text); default: made from its name (`.` parts joined
    /// by commas, `-` and `_` as spaces).
    #[serde(default)]
    pub label: Option<String>,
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
    /// How the optimiser differentiates: `exact` (the default: the swing's variational
    /// equations) or `central-differences` (to check them, or to reproduce results made with
    /// them).
    #[serde(default)]
    pub gradients: Gradients,
    /// Walking speed for `gait optimize`, m/s.
    #[serde(default)]
    pub speed_m_s: Option<f64>,
    /// Timing closure. Default `fixed-fraction` with 0.8.
    #[serde(default)]
    pub timing: Timing,
    /// Cost terms. Default the thesis's: heel strike, knee lock, friction.
    #[serde(default = "default_cost")]
    pub cost: Vec<CostTerm>,
    /// Kuo's dimensionless swing-cost coefficient for the `kuo_swing` term (>= 0); or read from
    /// `kuo_calibration`.
    #[serde(default)]
    pub kuo_coefficient: Option<f64>,
    /// A calibration file written by `gait calibrate` (path relative to the run file's folder):
    /// sets `kuo_coefficient` to its `kuo_coefficient`.
    #[serde(default)]
    pub kuo_calibration: Option<String>,
    /// How the swing is actuated: `passive` (the default) or `hip-spring` (MODEL.md section 12:
    /// `optimize` and `sweep` choose the hip spring's stiffness as a design variable).
    #[serde(default)]
    pub swing_actuation: SwingActuation,
    /// The hip spring's stiffness `kappa`, N m/rad, for `gait shoot` (>= 0; default 0). The
    /// optimiser chooses it under `swing_actuation = "hip-spring"` and refuses it otherwise.
    #[serde(default, rename = "hip_spring_N_m_per_rad")]
    pub hip_spring_n_m_per_rad: f64,
    /// The hip spring's dimensionless force-rate cost coefficient `c_h` for the `hip_spring`
    /// term (>= 0); or read from `hip_spring_calibration`.
    #[serde(default)]
    pub hip_spring_coefficient: Option<f64>,
    /// A calibration file written by `gait calibrate` for the `hip_spring` term (path relative
    /// to the run file's folder): sets `hip_spring_coefficient` to its `hip_spring_coefficient`.
    #[serde(default)]
    pub hip_spring_calibration: Option<String>,
    /// A fit file written by `gait fit` (path relative to the run file's folder): sets the fitted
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
    pub fit: Option<FitSpec>,
    /// Calibration of the Kuo or hip-spring cost coefficient on observed cadence (`gait calibrate`).
    #[serde(default)]
    pub calibrate: Option<CalibrateSpec>,
    /// Observed data sets of the user's own, compared beside the shipped ones in a sweep's
    /// summary, REPORT.md and figures, and calibrated on by `gait calibrate` (`calibrate.data`).
    #[serde(default)]
    pub data_sets: Vec<DataSetSpec>,
    /// The folder the run's relative paths (its linked files, `fit.swing`) are read from: the
    /// run file's own folder (the working folder for a run given as text). Not a field of the
    /// file.
    #[serde(skip)]
    pub folder: std::path::PathBuf,
}

fn default_gravity() -> f64 {
    9.81
}
fn default_cost() -> Vec<CostTerm> {
    CostTerm::THESIS.to_vec()
}

/// The run file's `fit` block.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitSpec {
    /// The measured swing: CSV with `pct_swing`, `thigh_deg`, `shank_deg` (path relative to the
    /// run file's folder); `--swing` (relative to the working folder) overrides it.
    pub swing: String,
    /// Fitted parameters: any of `anti_gravity[0..2]`, `hip_friction`, `knee_friction`.
    pub parameters: Vec<String>,
    /// Lower bounds, one per parameter.
    pub lower: Vec<f64>,
    /// Upper bounds, one per parameter.
    pub upper: Vec<f64>,
}

/// One of the run file's `data_sets`: a name and a CSV file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataSetSpec {
    /// The name summaries use (letters, digits and `- _ .`; not a shipped data set's).
    pub name: String,
    /// The CSV (path relative to the run file's folder): columns `speed_m_s` and
    /// `cadence_steps_min`, optionally `step_length_m` (m), `swing_time_s` (s) and `subject`;
    /// `#` lines are comments.
    pub csv: String,
    /// The source to cite. Default: the CSV's path.
    #[serde(default)]
    pub citation: Option<String>,
    /// Its label in figures. Default: made from the name (`_` as spaces).
    #[serde(default)]
    pub label: Option<String>,
}

/// The run file's `calibrate` block.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrateSpec {
    /// `[lowest, highest]` Kuo coefficient searched (dimensionless, 0 < lowest < highest).
    pub coefficient_range: [f64; 2],
    /// Log-spaced coefficients of the bracketing scan (3 to 40). Default 9.
    #[serde(default = "default_scan")]
    pub scan_points: usize,
    /// Relative width of the final bracket (golden section), in (0, 0.5). Default 0.02.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// The data set calibrated on: a shipped one or one of the run's `data_sets`. Default
    /// `wbds_young_treadmill`.
    #[serde(default = "default_data")]
    pub data: String,
}

fn default_scan() -> usize {
    9
}
fn default_tolerance() -> f64 {
    0.02
}
fn default_data() -> String {
    "wbds_young_treadmill".into()
}
