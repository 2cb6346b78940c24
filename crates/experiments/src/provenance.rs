//! What produced an output file: the tool and its version, the command, the run file as read
//! and the model it resolved to. Every JSON output carries one.

use crate::runfile::{Loaded, RunFile};
use gait_model::body::Body;
use gait_optim::gait::SwingActuation;
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// The tool's name and version (from Cargo).
pub const TOOL: &str = concat!("gaitopt ", env!("CARGO_PKG_VERSION"));

/// The provenance block of an output file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// `gaitopt <version>`.
    pub tool: String,
    /// The subcommand and its options, e.g. `sweep`.
    pub command: String,
    /// The run file's path as given on the command line.
    pub run_file: String,
    /// The run file's content as parsed (with the `--set` assignments applied).
    pub run: Value,
    /// The `--set FIELD=VALUE` assignments applied to the run file, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<String>,
    /// The variant of the run file a single-model command solved (`--variant`), if it chose
    /// one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<String>,
    /// The git commit the tool was built from, where the build had one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub git: Option<GitSource>,
}

/// The git commit a build was compiled from (recorded by `build.rs`).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct GitSource {
    /// The commit's full hash.
    pub commit: String,
    /// Whether the compiled sources (the crates' `src/`, the manifests, `Cargo.lock`) had
    /// changes not in that commit.
    pub dirty: bool,
}

impl GitSource {
    /// This build's commit, or `None` where it was built outside a git repository.
    pub fn of_build() -> Option<Self> {
        Some(GitSource {
            commit: option_env!("GAITOPT_GIT_COMMIT")?.into(),
            dirty: option_env!("GAITOPT_GIT_DIRTY") != Some("false"),
        })
    }

    /// `abc1234` or `abc1234 (with uncommitted changes)`: for reports.
    pub fn describe(&self) -> String {
        let short = &self.commit[..self.commit.len().min(12)];
        if self.dirty {
            format!("{short} (with uncommitted changes)")
        } else {
            short.to_string()
        }
    }
}

impl Provenance {
    /// Provenance of `command` on `loaded`.
    pub fn new(command: &str, loaded: &Loaded) -> Self {
        Provenance {
            tool: TOOL.into(),
            command: command.into(),
            run_file: loaded.path.clone(),
            run: loaded.source.clone(),
            overrides: loaded.overrides.clone(),
            variant: loaded.variant.clone(),
            git: GitSource::of_build(),
        }
    }
}

/// The model a run resolved to: the explicit body (SI) and the parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelRecord {
    /// Explicit segment data (m, kg, kg m^2).
    pub body: Body,
    /// `[k_stance, k_thigh, k_shank]`.
    pub anti_gravity: [f64; 3],
    /// N m s/rad.
    pub hip_friction: f64,
    /// N m s/rad.
    pub knee_friction: f64,
    /// m/s^2.
    pub gravity_m_s2: f64,
    /// The heel-strike model (`onto-double-support` under the periodic closure).
    pub heel_strike: String,
    /// The timing closure.
    pub timing: gait_optim::gait::Timing,
    /// Cost terms.
    pub cost: Vec<String>,
    /// Kuo's dimensionless swing-cost coefficient, if set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kuo_coefficient: Option<f64>,
    /// The calibration file the coefficient was read from.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kuo_calibration: Option<String>,
    /// The fit file the muscle and friction parameters were read from.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parameters_from_fit: Option<String>,
    /// The swing's actuation, when it is not passive.
    #[serde(default, skip_serializing_if = "is_passive")]
    pub swing_actuation: SwingActuation,
    /// The given hip-spring stiffness, N m/rad, when it is not 0.
    #[serde(default, rename = "hip_spring_N_m_per_rad", skip_serializing_if = "is_zero")]
    pub hip_spring_n_m_per_rad: f64,
    /// The hip spring's cost coefficient, if set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hip_spring_coefficient: Option<f64>,
    /// The calibration file it was read from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hip_spring_calibration: Option<String>,
}

/// Whether `a` is the passive swing (omitted from records, which predate the hip spring).
fn is_passive(a: &SwingActuation) -> bool {
    *a == SwingActuation::Passive
}

/// Whether `x` is exactly 0.
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl ModelRecord {
    /// The record of `run`, whose body must be valid (it was validated on loading).
    pub fn of(run: &RunFile) -> Result<Self, gait_model::ModelError> {
        Ok(ModelRecord {
            body: run.body()?,
            anti_gravity: run.anti_gravity,
            hip_friction: run.hip_friction,
            knee_friction: run.knee_friction,
            gravity_m_s2: run.gravity_m_s2,
            heel_strike: match run.timing.closure().double_support() {
                gait_optim::gait::DoubleSupport::Dynamic => "onto-double-support",
                gait_optim::gait::DoubleSupport::Imposed => run.heel_strike.name(),
            }
            .into(),
            timing: run.timing,
            cost: run.cost.iter().map(|c| c.name().to_string()).collect(),
            kuo_coefficient: run.kuo_coefficient,
            kuo_calibration: run.kuo_calibration.clone(),
            parameters_from_fit: run.parameters_from_fit.clone(),
            swing_actuation: run.swing_actuation,
            hip_spring_n_m_per_rad: run.hip_spring_n_m_per_rad,
            hip_spring_coefficient: run.hip_spring_coefficient,
            hip_spring_calibration: run.hip_spring_calibration.clone(),
        })
    }
}
