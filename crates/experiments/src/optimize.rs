//! `gait optimize`: the energy-optimal gait at one speed.

use crate::error::GaitError;
use crate::provenance::{ModelRecord, Provenance};
use crate::record::OptimumRecord;
use crate::runfile::{deg_vec, Loaded, RunFile};
use crate::shoot::SwingSamples;
use crate::stride::Stride;
use gait_optim::cost::CostModel;
use gait_optim::error::OptimError;
use gait_optim::gait::{check_speed, GaitProblem, GaitState};
use gait_optim::optimum::{optimize, OptimizeSettings};
use serde::Serialize;

/// `gait optimize --json`: the optimum with the model and provenance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OptimizeReport {
    /// The optimum (or the reason there is none).
    #[serde(flatten)]
    pub optimum: OptimumRecord,
    /// The optimal swing, 101 samples from toe-off to the knee lock (none without a gait).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<SwingSamples>,
    /// One stride of the optimal gait over the gait cycle, 201 samples from the right heel
    /// strike to the next (none without a gait): what `--mot` exports.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stride: Option<Stride>,
    /// The model solved.
    pub model: ModelRecord,
    /// What produced this report.
    pub provenance: Provenance,
}

/// Intervals of the reported stride: a sample every 0.5 % of the gait cycle.
pub const STRIDE_INTERVALS: usize = 200;

/// The gait problem of `run` at `speed` (m/s).
pub fn problem(run: &RunFile, speed: f64) -> Result<GaitProblem, GaitError> {
    Ok(GaitProblem::new(
        run.walker()?,
        speed,
        run.timing,
        run.heel_strike,
        CostModel::with_coefficients(run.cost.clone(), run.kuo_coefficient, run.hip_spring_coefficient)?,
        run.shooting_settings()?,
    )?
    .with_gradients(run.gradients)
    .with_actuation(run.swing_actuation))
}

/// Optimises the run file's gait at `speed` (or its `speed_m_s`).
pub fn run(loaded: &Loaded, speed: Option<f64>) -> Result<OptimizeReport, GaitError> {
    let speed = speed
        .or(loaded.run.speed_m_s)
        .ok_or_else(|| GaitError::field("speed_m_s", "give --speed or set speed_m_s in the run file"))?;
    check_speed(speed).map_err(|e| match e {
        OptimError::InvalidInput { value, reason, .. } => GaitError::field("--speed", format!("{value} {reason}")),
        other => GaitError::field("--speed", other.to_string()),
    })?;
    let p = problem(&loaded.run, speed)?;
    let mut state = GaitState::default();
    let optimum = OptimumRecord::from(&optimize(&p, &mut state, &OptimizeSettings::default(), &[]));
    // The optimal step solved again from its design and rates, for its trajectory.
    let evaluation = optimum.design.as_ref().and_then(|d| {
        if let Some(r) = optimum.initial_rates_deg_s {
            state.warm_start(deg_vec(r));
        }
        p.evaluate_gait(&mut state, &nalgebra::DVector::from_column_slice(d))
            .ok()
    });
    let trajectory = evaluation
        .as_ref()
        .map(|e| SwingSamples::of(&e.step.shot.trajectory, 100));
    let stride = match &evaluation {
        Some(e) => Some(Stride::of(&loaded.run.body()?, e, STRIDE_INTERVALS)?),
        None => None,
    };
    Ok(OptimizeReport {
        optimum,
        trajectory,
        stride,
        model: ModelRecord::of(&loaded.run)?,
        provenance: Provenance::new("optimize", loaded),
    })
}

/// Writes the stride of `report` (an [`OptimizeReport`] as JSON, e.g. read back from `--json`
/// or handed over from Python) to `mot` (OpenSim Storage) and beside it, with the extension
/// `.csv`, over % of the gait cycle; both headed by its provenance. Refused, naming `--mot`,
/// where the report has no gait, and where `mot` ends in `.csv`.
pub fn export(report: &serde_json::Value, mot: &std::path::Path) -> Result<(), GaitError> {
    let bad = |reason: String| GaitError::field("--mot", reason);
    if mot.extension().is_some_and(|e| e == "csv") {
        return Err(bad(format!(
            "{}: name the .mot file; the CSV is written beside it",
            mot.display()
        )));
    }
    let text = |v: &serde_json::Value| match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    let speed = text(&report["speed_m_s"]);
    if report["stride"].is_null() {
        return Err(bad(format!(
            "no gait to export at {speed} m/s: {}",
            text(&report["status"])
        )));
    }
    let stride: Stride = serde_json::from_value(report["stride"].clone())
        .map_err(|e| bad(format!("the report's stride is not one gaitopt wrote: {e}")))?;
    let p: Provenance = serde_json::from_value(report["provenance"].clone())
        .map_err(|e| bad(format!("the report's provenance is not one gaitopt wrote: {e}")))?;
    let mut lines = vec![
        ("tool", p.tool.clone()),
        ("command", format!("gait {}", p.command)),
        ("run_file", p.run_file.clone()),
        ("speed_m_s", speed),
        ("status", text(&report["status"])),
        ("double_support", stride.double_support.clone()),
    ];
    if let Some(v) = &p.variant {
        lines.push(("variant", v.clone()));
    }
    if !p.overrides.is_empty() {
        lines.push(("overrides", p.overrides.join(" ")));
    }
    if let Some(git) = &p.git {
        lines.push(("git_commit", git.describe()));
    }
    crate::output::write_atomic(mot, &crate::stride::to_mot(&stride, &lines))?;
    crate::output::write_atomic(&mot.with_extension("csv"), &crate::stride::to_csv(&stride, &lines))
}

/// A short text summary of an optimum.
pub fn render(o: &OptimumRecord) -> String {
    let mut s = format!("speed {:.3} m/s: {}\n", o.speed_m_s, o.status);
    if let (Some(sl), Some(c), Some(t), Some(cost)) =
        (o.step_length_m, o.cadence_steps_min, o.swing_time_s, o.cost_per_m)
    {
        s += &format!(
            "  step length {sl:.4} m, cadence {c:.1} steps/min, swing {t:.4} s, double support {:.4} s\n",
            o.double_support_s.unwrap_or(f64::NAN)
        );
        s += &format!(
            "  cost {cost:.4} J/m (cost of transport {:.5})\n",
            o.cost_of_transport.unwrap_or(f64::NAN)
        );
        for (name, v) in &o.terms {
            let used = if o.cost_terms.contains(name) {
                ""
            } else {
                " (not in the cost)"
            };
            s += &format!(
                "    {name:<13} {v:>10.4} J/step {:>10.4} J/m{used}\n",
                o.terms_per_m[name]
            );
        }
        s += &format!(
            "  active constraints: {}\n",
            if o.active_constraints.is_empty() {
                "none".into()
            } else {
                o.active_constraints.join(", ")
            }
        );
    }
    if let Some(p) = &o.periodic {
        let e = &p.energy;
        s += &format!(
            "  periodic step: period {:.4} s, duty factor {:.3}, push-off force {:.3} N m, stance rate {:.2} -> {:.2} deg/s\n",
            p.step_period_s,
            p.duty_factor,
            p.push_off_force,
            p.landing_stance_rate_deg_s,
            p.toe_off_stance_rate_deg_s
        );
        let spring = o.ledger.map_or(0.0, |l| l.hip_spring_work);
        s += &format!(
            "  energy per step: W_pre {:.4} J + W_push {:.4} J + W_launch {:.4} J + W_k {:.4} J + W_h {:.4} J = {:.4} J supplied, {:.4} J dissipated (residual {:.1e} J)\n",
            e.pre_emptive_push_off, e.push_off, e.toe_off_launch, e.anti_gravity_step, spring, e.supplied, e.dissipated, e.balance_residual
        );
    }
    if let (Some(k), Some(l)) = (o.hip_spring_n_m_per_rad, &o.ledger) {
        s += &format!(
            "  hip spring: {k:.3} N m/rad, peak torque {:.3} N m, work {:.4} J over the swing\n",
            l.hip_spring_peak_torque, l.hip_spring_work
        );
    }
    for m in &o.margins {
        let at = m.time_s.map(|t| format!(" at t = {t:.4} s")).unwrap_or_default();
        s += &format!("  margin {:<16} {:>11.3e} {}{at}\n", m.name, m.value, m.units);
    }
    s += &format!(
        "  KKT residual {}, {} step evaluations\n",
        o.kkt_residual.map_or("-".into(), |k| format!("{k:.2e}")),
        o.evaluations
    );
    s
}
