//! `gait fit`: the swing's muscle and friction parameters identified from a measured swing
//! (the run file's `fit` block), reported with uncertainties, beside the free pendulum's residual.

use crate::error::GaitError;
use crate::output::{sorted, write_json};
use crate::plot::{self, Curve, Scatter};
use crate::provenance::Provenance;
use crate::runfile::{FitSpec, Loaded};
use gait_model::shooting::Trajectory;
use gait_model::walker::{SwingParameters, SHANK, SWING_LINKS, THIGH};
use gait_optim::fit::{fit, FitSettings, MeasuredSwing, Parameter, SwingFit};
use plotters::style::RGBColor;
use serde::{Deserialize, Serialize};
use std::path::Path;

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// Reads a swing CSV: `pct_swing`, `thigh_deg`, `shank_deg` columns, `#` comments.
pub fn read_swing(path: &str, duration: f64) -> Result<MeasuredSwing, GaitError> {
    let text = crate::input::read_text(path, crate::input::MAX_INPUT_BYTES)?;
    let bad = |reason: String| GaitError::RunFile {
        path: path.into(),
        reason,
    };
    let mut lines = text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| bad("empty file".into()))?
        .split(',')
        .collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| h.trim() == n)
            .ok_or_else(|| bad(format!("no `{n}` column")))
    };
    let (p, t, s) = (col("pct_swing")?, col("thigh_deg")?, col("shank_deg")?);
    let mut data = MeasuredSwing {
        times: Vec::new(),
        thigh: Vec::new(),
        shank: Vec::new(),
    };
    for (i, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        let num = |k: usize| {
            cells
                .get(k)
                .and_then(|c| c.trim().parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("row {}: not a number in column {k}", i + 1)))
        };
        data.times.push(num(p)? / 100.0 * duration);
        data.thigh.push(num(t)? / DEG);
        data.shank.push(num(s)? / DEG);
    }
    if data.times.windows(2).any(|w| w[1] <= w[0]) || data.times.first() != Some(&0.0) {
        return Err(bad("pct_swing must start at 0 and increase".into()));
    }
    // The last sample is heel strike: a table that stops short would silently shorten the swing.
    if data.times.last() != Some(&duration) {
        return Err(bad(format!(
            "pct_swing must end at 100 (heel strike), not {}",
            data.times.last().map_or(0.0, |t| 100.0 * t / duration)
        )));
    }
    Ok(data)
}

/// One fitted parameter in `fit.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FittedParameter {
    /// The fitted value (k dimensionless; b, c in N m s/rad).
    pub value: f64,
    /// One standard deviation from the Jacobian at the fit; `null` where it is undefined.
    pub uncertainty: Option<f64>,
    /// Why the uncertainty is undefined, when it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty_undefined: Option<String>,
    /// Whether the value sits at a bound (its uncertainty then does not describe the fit).
    pub at_bound: bool,
}

/// The body a fit was made with: what `parameters_from_fit` scales the frictions by (dynamic
/// similarity).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitBody {
    /// Whole-body mass, kg.
    pub mass_kg: f64,
    /// Leg length (thigh + shank), m.
    pub leg_length_m: f64,
    /// m/s^2.
    pub gravity_m_s2: f64,
}

/// `fit.json`: the fitted parameters, the residuals and what produced them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    /// By name (`anti_gravity[1]`, `hip_friction`, ...).
    pub parameters: std::collections::BTreeMap<String, FittedParameter>,
    /// The body fitted.
    pub body: FitBody,
    /// RMS of the angle residuals at the fit, deg.
    pub residual_rms_deg: f64,
    /// RMS of the free pendulum's (every parameter zero) residuals, deg.
    pub free_pendulum_rms_deg: f64,
    /// Levenberg-Marquardt iterations.
    pub iterations: usize,
    /// Residual evaluations.
    pub evaluations: usize,
    /// The measured swing's file.
    pub swing: String,
    /// What produced it.
    pub provenance: Provenance,
}

/// The parameters and bounds of a `fit` block, checked.
fn parameters(spec: &FitSpec) -> Result<Vec<Parameter>, GaitError> {
    let parameters: Vec<Parameter> = spec
        .parameters
        .iter()
        .map(|n| {
            Parameter::parse(n).ok_or_else(|| {
                GaitError::field(
                    "fit.parameters",
                    format!("`{n}`: use anti_gravity[0..2], hip_friction or knee_friction"),
                )
            })
        })
        .collect::<Result<_, _>>()?;
    if let Some((i, n)) = spec
        .parameters
        .iter()
        .enumerate()
        .find(|(i, n)| spec.parameters[..*i].contains(n))
    {
        return Err(GaitError::field(
            format!("fit.parameters[{i}]"),
            format!("`{n}` is listed twice"),
        ));
    }
    if spec.lower.len() != parameters.len()
        || spec.upper.len() != parameters.len()
        || spec
            .lower
            .iter()
            .zip(&spec.upper)
            .any(|(l, u)| !(l.is_finite() && u.is_finite() && l <= u))
    {
        return Err(GaitError::field(
            "fit.lower/upper",
            "one finite bound pair, lower <= upper, per parameter",
        ));
    }
    Ok(parameters)
}

/// `fit.svg`: the measured swing against the fitted model and the free pendulum.
fn figure(
    path: &Path,
    data: &MeasuredSwing,
    duration: f64,
    fitted: &Trajectory<SWING_LINKS>,
    free: &Trajectory<SWING_LINKS>,
) -> Result<(), GaitError> {
    let curve = |label: &str, traj: &Trajectory<SWING_LINKS>, j: usize| Curve {
        label: label.into(),
        style: None,
        runs: vec![(0..=100)
            .filter_map(|k| {
                let t = duration * k as f64 / 100.0;
                Some((t, traj.at(t)?.0[j] * DEG))
            })
            .collect()],
    };
    let measured = |j: &[f64]| data.times.iter().zip(j).map(|(t, a)| (*t, a * DEG)).collect::<Vec<_>>();
    plot::line_chart(
        path,
        Some("Measured swing against the fitted model and the free pendulum"),
        "time from toe-off (s)",
        "angle from vertical (deg)",
        &[
            curve("fitted thigh", fitted, THIGH),
            curve("fitted shank", fitted, SHANK),
            curve("free thigh", free, THIGH),
            curve("free shank", free, SHANK),
        ],
        &[
            Scatter {
                label: "measured thigh",
                points: measured(&data.thigh),
                colour: RGBColor(0, 0, 0),
            },
            Scatter {
                label: "measured shank",
                points: measured(&data.shank),
                colour: RGBColor(120, 120, 120),
            },
        ],
    )
}

/// Fits the run file's swing (the measured swing at `swing`, else the `fit` block's) and writes
/// `fit.json` and `fit.svg` into `out`.
pub fn run(loaded: &Loaded, swing: Option<&str>, out: &Path) -> Result<FitReport, GaitError> {
    let r = &loaded.run;
    let spec = r
        .fit
        .clone()
        .ok_or_else(|| GaitError::field("fit", "required by `gait fit`"))?;
    let parameters = parameters(&spec)?;
    let duration = r
        .swing_time_s
        .ok_or_else(|| GaitError::field("swing_time_s", "required by `gait fit`"))?;
    let stance = (
        r.toe_off_deg
            .ok_or_else(|| GaitError::field("toe_off_deg", "its first angle is the stance angle at toe-off"))?[0]
            / DEG,
        r.heel_strike_deg
            .ok_or_else(|| GaitError::field("heel_strike_deg", "its first angle is the stance angle at heel strike"))?
            [0]
            / DEG,
    );
    if r.swing_actuation != gait_optim::gait::SwingActuation::Passive {
        return Err(GaitError::field(
            "swing_actuation",
            "`gait fit` fits a given swing: give a hip spring's stiffness as hip_spring_N_m_per_rad",
        ));
    }
    // A swing given on the command line is read from the working folder, the run file's from
    // its folder; the report names it as given.
    let (path, read_from) = match swing {
        Some(s) => (s.to_string(), s.to_string()),
        None => (
            spec.swing.clone(),
            r.linked_path(&spec.swing).to_string_lossy().into_owned(),
        ),
    };
    let data = read_swing(&read_from, duration)?;
    // The parameters not fitted keep the run's values; the free pendulum has none at all.
    let free = SwingParameters {
        gravity: r.gravity_m_s2,
        ..SwingParameters::free()
    };
    let (body, shooting) = (r.body()?, r.shooting_settings()?);
    let fit_from =
        |base: SwingParameters| SwingFit::new(body.clone(), base, parameters.clone(), stance, data.clone(), shooting);
    let (problem, pendulum) = (fit_from(r.parameters())?, fit_from(free)?);
    let zero = vec![0.0; spec.parameters.len()];
    let free_rms = pendulum
        .residuals(&zero)
        .map(|res| (res.norm_squared() / res.len() as f64).sqrt() * DEG)?;
    let start: Vec<f64> = spec.lower.iter().zip(&spec.upper).map(|(l, u)| 0.5 * (l + u)).collect();
    let result = fit(&problem, &start, &spec.lower, &spec.upper, &FitSettings::default())?;
    std::fs::create_dir_all(out).map_err(|e| GaitError::io(out, e))?;
    figure(
        &out.join("fit.svg"),
        &data,
        duration,
        &problem.simulate(&result.values)?,
        &pendulum.simulate(&zero)?,
    )?;
    let fitted = spec
        .parameters
        .iter()
        .zip(result.values.iter().zip(&result.uncertainty))
        .zip(spec.lower.iter().zip(&spec.upper))
        .map(|((n, (v, u)), (lo, hi))| {
            let entry = FittedParameter {
                value: *v,
                uncertainty: u.as_ref().ok().copied(),
                uncertainty_undefined: u.as_ref().err().map(|why| why.to_string()),
                // At a bound the Jacobian's uncertainty does not describe the fit: flag it.
                at_bound: (v - lo).abs() < 1e-9 || (hi - v).abs() < 1e-9,
            };
            (n.clone(), entry)
        })
        .collect();
    let report = FitReport {
        parameters: fitted,
        body: FitBody {
            mass_kg: body.total_mass(),
            leg_length_m: body.leg_length(),
            gravity_m_s2: r.gravity_m_s2,
        },
        residual_rms_deg: result.rms * DEG,
        free_pendulum_rms_deg: free_rms,
        iterations: result.iterations,
        evaluations: result.evaluations,
        swing: path,
        provenance: Provenance::new("fit", loaded),
    };
    write_json(&out.join("fit.json"), &sorted(&report)?)?;
    Ok(report)
}
