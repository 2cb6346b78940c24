//! `gait thesis`: the thesis's tables and figures that this model can produce, rebuilt from
//! `experiments/thesis/{free,improved}.json`, with `REPORT.md` setting them beside the thesis's
//! own Tables 1-3 ([`published`]) and its claims ([`claims`]). Every verdict in the report is
//! computed here, so the report cannot drift from the code. One function per table and figure
//! ([`figures`]); [`report`] writes the text.

pub mod claims;
pub mod figures;
pub mod published;
pub mod report;

use crate::error::GaitError;
use crate::output::{write_atomic, write_json};
use crate::plot::{self, Curve};
use crate::provenance::Provenance;
use crate::runfile::{deg_vec, Loaded, RunFile};
use crate::shoot;
use gait_model::energy::Ledger;
use gait_model::impact::HeelStrike;
use gait_model::shooting::{Boundary, CreepSettings, Trajectory};
use gait_model::step::{solve_step, Step};
use gait_model::walker::{SwingParameters, Walker, SWING_LINKS};
use published::{CreepRates, SwingLegEnergy};
use serde::Serialize;
use serde_json::json;
use std::path::Path;

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// One of the thesis's claims, checked against this model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Claim {
    /// Short key.
    pub key: &'static str,
    /// The claim as the thesis makes it.
    pub claim: &'static str,
    /// Whether it holds here.
    pub holds: bool,
    /// The numbers that decide it.
    pub evidence: String,
}

/// A swing's shank motion: its peak angular rate (the "kick") and how far its angle strays
/// beyond the straight path from toe-off to heel strike.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Shape {
    /// Peak shank angular rate over the swing, deg/s.
    pub kick_deg_s: f64,
    /// `max sigma - min sigma - |sigma(T) - sigma(0)|`, deg: 0 for a shank that swings
    /// monotonically from toe-off to heel strike, the flattest curve possible.
    pub excess_range_deg: f64,
}

/// The thesis's Tables 1-3 beside this model's in the same form.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Published {
    /// The thesis's Table 1 (free model, 0.40 s).
    pub table1_thesis: Vec<published::Shot>,
    /// This model's shots from the thesis's first guess at 0.40 s (free model).
    pub table1: Vec<published::Shot>,
    /// Why this model's Newton iteration from that guess failed, if it did.
    pub table1_failure: Option<String>,
    /// The thesis's Table 2.
    pub table2_thesis: Vec<CreepRates>,
    /// This model's creeping rates at the same swing times (free model).
    pub table2: Vec<CreepRates>,
    /// The thesis's Table 3, `(model, energies)`.
    pub table3_thesis: Vec<(String, SwingLegEnergy)>,
    /// This model's Table 3 in the thesis's terms, `(model, energies)`, with the thesis's own
    /// heel strike (`thesis-euclidean`).
    pub table3: Vec<(String, SwingLegEnergy)>,
    /// The same with MODEL.md's heel strike (`transfer`).
    pub table3_transfer: Vec<(String, SwingLegEnergy)>,
}

/// Everything `make thesis` computes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ThesisResults {
    /// Shank shapes with the anti-gravity factor on all limbs, `(k, shape)`.
    pub k_all: Vec<(f64, Option<Shape>)>,
    /// Shank shapes with k = 0.6 on one limb at a time, `(limb, shape)`.
    pub k_one_limb: Vec<(String, Option<Shape>)>,
    /// Shank shapes against knee friction c (N m s/rad).
    pub knee_friction: Vec<(f64, Option<Shape>)>,
    /// Shank shapes against hip friction b (N m s/rad).
    pub hip_friction: Vec<(f64, Option<Shape>)>,
    /// Ledgers of the free and improved swings (Table 3).
    pub ledger_free: Ledger,
    /// Improved model's ledger.
    pub ledger_improved: Ledger,
    /// Heel-strike models on both swings: `(swing, model, loss J, hip speed after m/s)`.
    pub heel_strike_models: Vec<(String, String, f64, f64)>,
    /// The thesis's own tables beside this model's.
    pub published: Published,
    /// The claims and verdicts.
    pub claims: Vec<Claim>,
    /// Figures written.
    pub figures: Vec<String>,
}

/// The figures written so far into one folder.
pub struct Charts<'a> {
    out: &'a Path,
    files: Vec<String>,
}

impl Charts<'_> {
    /// A line chart `file` in the folder; none if no curve has a point (a model without, say,
    /// creeping steps: the report then says so instead of linking it).
    fn line(&mut self, file: &str, title: &str, x: &str, y: &str, curves: &[Curve]) -> Result<(), GaitError> {
        if curves.iter().all(|c| c.runs.iter().all(|r| r.is_empty())) {
            return Ok(());
        }
        plot::line_chart(&self.out.join(file), Some(title), x, y, curves, &[])?;
        self.files.push(file.to_string());
        Ok(())
    }
}

fn shape(step: &Step) -> Shape {
    let t_end = step.shot.trajectory.duration();
    let samples: Vec<(f64, f64)> = (0..=400)
        .filter_map(|k| {
            let (q, v, _) = step.shot.trajectory.at(t_end * k as f64 / 400.0)?;
            Some((q[2] * DEG, v[2] * DEG))
        })
        .collect();
    let max = samples.iter().map(|s| s.0).fold(f64::NEG_INFINITY, f64::max);
    let min = samples.iter().map(|s| s.0).fold(f64::INFINITY, f64::min);
    let kick = samples.iter().map(|s| s.1.abs()).fold(0.0, f64::max);
    Shape {
        kick_deg_s: kick,
        excess_range_deg: max
            - min
            - (samples.last().map_or(0.0, |s| s.0) - samples.first().map_or(0.0, |s| s.0)).abs(),
    }
}

fn angle_curves(label: &str, traj: &Trajectory<SWING_LINKS>, which: &[usize]) -> Vec<Curve> {
    let names = ["theta", "phi", "sigma"];
    let t_end = traj.duration();
    which
        .iter()
        .map(|&j| Curve {
            label: format!("{label} {}", names[j]),
            style: None,
            runs: vec![(0..=120)
                .filter_map(|k| {
                    let t = t_end * k as f64 / 120.0;
                    Some((t, traj.at(t)?.0[j] * DEG))
                })
                .collect()],
        })
        .collect()
}

/// The swing of `run` with `params`, solved from the constant-rate guess (creeping if needed).
fn swing(run: &RunFile, params: SwingParameters) -> Result<(Walker, Step), GaitError> {
    let walker = Walker::new(run.body()?, params)?;
    let b = boundary(run)?;
    let step = solve_step(
        &walker,
        &b,
        run.heel_strike,
        &b.straight_guess(),
        &run.shooting_settings()?,
        &CreepSettings::default(),
    )?;
    Ok((walker, step))
}

fn boundary(run: &RunFile) -> Result<Boundary<SWING_LINKS>, GaitError> {
    let missing = |f: &str| GaitError::field(f, "required by `gait thesis`");
    Ok(Boundary {
        start: deg_vec(run.toe_off_deg.ok_or_else(|| missing("toe_off_deg"))?),
        target: deg_vec(run.heel_strike_deg.ok_or_else(|| missing("heel_strike_deg"))?),
        duration: run.swing_time_s.ok_or_else(|| missing("swing_time_s"))?,
    })
}

/// The three heel-strike models on both swings: `(swing, model, loss J, hip speed after m/s)`.
fn heel_strike_models(swings: [(&str, &Walker, &Step); 2]) -> Result<Vec<(String, String, f64, f64)>, GaitError> {
    let mut rows = Vec::new();
    for (name, w, step) in swings {
        for model in [
            HeelStrike::Transfer,
            HeelStrike::DoubleSupport,
            HeelStrike::ThesisEuclidean,
        ] {
            let ev = w.heel_strike(model, &step.shot.end.q, &step.knee_lock.after)?;
            rows.push((
                name.to_string(),
                model.name().to_string(),
                ev.loss,
                ev.after[0].hypot(ev.after[1]),
            ));
        }
    }
    Ok(rows)
}

/// Rebuilds the thesis's results into `out` (`REPORT.md`, `results.json`, figures).
pub fn run(free: &Loaded, improved: &Loaded, out: &Path) -> Result<ThesisResults, GaitError> {
    std::fs::create_dir_all(out).map_err(|e| GaitError::io(out, e))?;
    let (fr, ir) = (&free.run, &improved.run);
    let mut charts = Charts { out, files: Vec::new() };
    let walker = Walker::new(fr.body()?, fr.parameters())?;
    let table1 = figures::table1_and_figure4(&mut charts, fr, &walker)?;
    let free_report = shoot::run(free)?;
    figures::figure7_creeping(&mut charts, fr, &walker, &free_report)?;
    let (_, free_step) = swing(fr, fr.parameters())?;
    let lowest = figures::figure5_infeasible(&mut charts, &walker, &free_step)?;
    let blow_error = figures::figure6_blowup(&mut charts, fr, &walker, &free_step)?;
    let families = figures::figures8_to_11(&mut charts, fr)?;
    let (iw, improved_step) = swing(ir, ir.parameters())?;
    figures::figures13_14(&mut charts, &free_step, &improved_step)?;
    figures::figure15_losses(&mut charts, &free_step, &improved_step)?;
    let heel_strike_models = heel_strike_models([("free", &walker, &free_step), ("improved", &iw, &improved_step)])?;
    let published = figures::published_tables(
        fr,
        &walker,
        &free_report,
        [(&walker, &free_step), (&iw, &improved_step)],
    )?;
    let claims = claims::claims(
        &families.k_all,
        &families.k_one_limb,
        &free_step,
        &improved_step,
        &heel_strike_models,
    );
    let results = ThesisResults {
        k_all: families.k_all,
        k_one_limb: families.k_one_limb,
        knee_friction: families.knee_friction,
        hip_friction: families.hip_friction,
        ledger_free: free_step.ledger,
        ledger_improved: improved_step.ledger,
        heel_strike_models,
        published,
        claims,
        figures: charts.files,
    };
    let text = report::render(&results, &table1, &free_report, lowest, &blow_error);
    write_atomic(&out.join("REPORT.md"), &text)?;
    let record = json!({"provenance": [Provenance::new("thesis", free), Provenance::new("thesis", improved)], "results": results});
    write_json(&out.join("results.json"), &record)?;
    Ok(results)
}
