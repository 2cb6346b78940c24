//! `gait calibrate`: the coefficient that no paper fixes of Kuo's swing cost (`kuo_swing`) or
//! of the hip spring's force-rate cost (`hip_spring`, MODEL.md section 12), chosen so that the
//! model's optimal cadence best matches an observed data set (by default, and in `make
//! calibrate`, the WBDS young adults only).
//!
//! The objective of a coefficient `c` is the cadence relative RMSE of the run's optimal-gait
//! curve (the full two-pass sweep over its `speeds_m_s`) against the data set, exactly the
//! figure a sweep's summary reports. A log-spaced scan brackets the best coefficient, argmin's
//! golden-section search refines it, and the best of every coefficient tried in the range (the
//! cross-validation's searches included) is chosen. Where the objective is flat the file says so:
//! the coefficients tried whose errors are within [`ERROR_RESOLUTION`] of the chosen one's
//! (`indistinguishable`), and whether the term beats the model without it by more than that
//! (`term_needed`). The trials' sweeps share their screening
//! grids, which the coefficient does not change (see [`crate::sweep`]). The result is a file (`kuo.json`, or `hip_spring.json`) that
//! run files read with `kuo_calibration` (`hip_spring_calibration`), so no calibrated number is
//! ever written into code or a run file by hand.

use crate::error::GaitError;
use crate::observed::{compare, CurvePoint, DataSet};
use crate::output::{sorted, write_json};
use crate::plot::{self, Curve, Scatter};
use crate::provenance::{ModelRecord, Provenance};
use crate::results::{curve_of, Point};
use crate::runfile::{self, CalibrateSpec, Loaded, RunFile};
use crate::sweep::{self, SweepOptions};
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::goldensectionsearch::GoldenSectionSearch;
use gait_optim::cost::CostTerm;
use gait_optim::gait::ScreeningMemo;
use plotters::style::RGBColor;
use serde::Serialize;
use serde_json::json;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// The cost term whose coefficient a calibration chooses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Calibrated {
    /// Kuo's swing cost, `kuo_coefficient`.
    KuoSwing,
    /// The hip spring's force-rate cost, `hip_spring_coefficient`.
    HipSpring,
}

impl Calibrated {
    /// The run-file field of the coefficient (and the calibration file's key for it).
    pub fn field(self) -> &'static str {
        match self {
            Calibrated::KuoSwing => "kuo_coefficient",
            Calibrated::HipSpring => "hip_spring_coefficient",
        }
    }

    /// The calibration file's name.
    pub fn file(self) -> &'static str {
        match self {
            Calibrated::KuoSwing => "kuo.json",
            Calibrated::HipSpring => "hip_spring.json",
        }
    }

    /// The cost term.
    pub fn term(self) -> CostTerm {
        match self {
            Calibrated::KuoSwing => CostTerm::KuoSwing,
            Calibrated::HipSpring => CostTerm::HipSpring,
        }
    }

    /// The coefficient as the figure names it.
    fn label(self) -> &'static str {
        match self {
            Calibrated::KuoSwing => "Kuo's coefficient c",
            Calibrated::HipSpring => "the hip spring's coefficient c_h",
        }
    }

    /// The coefficient set by the run (`None` where it is to be calibrated).
    fn given(self, r: &RunFile) -> Option<f64> {
        match self {
            Calibrated::KuoSwing => r.kuo_coefficient,
            Calibrated::HipSpring => r.hip_spring_coefficient,
        }
    }
}

/// One coefficient tried: the objective and how many observations it was measured on.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trial {
    /// The calibrated term's coefficient (dimensionless).
    pub coefficient: f64,
    /// Cadence relative RMSE against the data set (`null`: no observation within the curve).
    pub cadence_rel_rmse: Option<f64>,
    /// Observations within the curve's speeds.
    pub compared: usize,
    /// Speeds with an optimal gait, of the sweep's.
    pub optimal_points: usize,
}

/// One fold of the two-fold cross-validation by subject.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fold {
    /// `odd-numbered subjects` or `even-numbered subjects`.
    pub calibrated_on: String,
    /// The other half.
    pub judged_on: String,
    /// The coefficient calibrated on `calibrated_on` (dimensionless).
    pub coefficient: f64,
    /// Whether it is at an end of the searched range.
    pub at_bound: bool,
    /// Its cadence relative RMSE on the subjects it was calibrated on.
    pub calibration_cadence_rel_rmse: Option<f64>,
    /// Its trial on the held-out subjects.
    pub held_out: Trial,
    /// The held-out subjects without the term (coefficient 0).
    pub held_out_without_term: Trial,
}

/// `kuo.json` or `hip_spring.json`: the calibrated coefficient, how well it does, and what
/// produced it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Calibration {
    /// The calibrated term's name (`kuo_swing`, `hip_spring`).
    pub term: String,
    /// The calibrated coefficient (dimensionless).
    pub coefficient: f64,
    /// The coefficient again under its run-file name (`kuo_coefficient`,
    /// `hip_spring_coefficient`): what `kuo_calibration` or `hip_spring_calibration` reads.
    #[serde(flatten)]
    pub linked: BTreeMap<&'static str, f64>,
    /// Whether it is at an end of the searched range.
    pub at_bound: bool,
    /// The smallest and the largest coefficient tried whose error is within
    /// [`ERROR_RESOLUTION`] of the chosen one's: the data cannot tell them apart, so where they
    /// differ the coefficient is bounded by the data, not fixed (it then moves with rounding).
    pub indistinguishable: [f64; 2],
    /// Whether the chosen coefficient beats the model without the term by more than
    /// [`ERROR_RESOLUTION`]: `false` says the data do not need the term at all.
    pub term_needed: bool,
    /// Its cadence relative RMSE against the data set.
    pub cadence_rel_rmse: Option<f64>,
    /// Observations compared.
    pub compared: usize,
    /// Observations in the data set.
    pub observations: usize,
    /// The data set's name.
    pub data: String,
    /// The data set's citation.
    pub citation: String,
    /// The same model without the term (coefficient 0).
    pub without_term: Trial,
    /// The two folds, for a data set with numbered subjects (`null` otherwise).
    pub cross_validation: Option<Vec<Fold>>,
    /// Every coefficient tried, ascending.
    pub trials: Vec<Trial>,
    /// The model calibrated, with the coefficient.
    pub model: ModelRecord,
    /// What produced it.
    pub provenance: Provenance,
}

impl Calibration {
    /// A short text summary: the coefficient, its error and the folds'.
    pub fn render(&self) -> String {
        let rel = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.4}"));
        let mut text = format!(
            "{} coefficient {} (cadence relative RMSE {} on {} observations of {}; without the term {}{})\n",
            self.term,
            self.coefficient,
            rel(self.cadence_rel_rmse),
            self.compared,
            self.data,
            rel(self.without_term.cadence_rel_rmse),
            if self.at_bound { "; at the end of the range" } else { "" }
        );
        let [a, b] = self.indistinguishable;
        if a != b {
            text += &format!(
                "  every coefficient tried from {a} to {b} fits as well (errors within {ERROR_RESOLUTION:e}): the data bound it, they do not fix it\n"
            );
        }
        if !self.term_needed {
            text += &format!("  the data do not need the term: without it the error is within {ERROR_RESOLUTION:e}\n");
        }
        for fold in self.cross_validation.iter().flatten() {
            text += &format!(
                "  calibrated on the {}: c = {}, held-out error {} on the {} (without the term {})\n",
                fold.calibrated_on,
                fold.coefficient,
                rel(fold.held_out.cadence_rel_rmse),
                fold.judged_on,
                rel(fold.held_out_without_term.cadence_rel_rmse),
            );
        }
        text
    }
}

/// The optimal-gait curves of the run at each coefficient swept so far: one sweep per
/// coefficient (cached on disk under `work/` and here), whatever data set it is measured on.
struct Sweeps<'a> {
    loaded: &'a Loaded,
    calibrated: Calibrated,
    work: &'a Path,
    curves: RefCell<Vec<(f64, Vec<CurvePoint>, usize)>>,
    /// The screenings the sweeps share: their runs differ only in the coefficient.
    screening: Arc<ScreeningMemo>,
}

impl Sweeps<'_> {
    /// The curve at coefficient `c` and its number of optimal speeds.
    fn curve(&self, c: f64) -> Result<(Vec<CurvePoint>, usize), GaitError> {
        if let Some((_, curve, n)) = self.curves.borrow().iter().find(|t| t.0 == c) {
            return Ok((curve.clone(), *n));
        }
        let mut source = self.loaded.source.clone();
        if let Some(obj) = source.as_object_mut() {
            obj.remove("calibrate");
            obj.insert(self.calibrated.field().into(), json!(c));
        }
        let text = serde_json::to_string(&source).map_err(|e| GaitError::field("calibrate", e.to_string()))?;
        let field = self.calibrated.field();
        let run = runfile::parse(&format!("{} ({field} {c:.6e})", self.loaded.path), &text)?;
        let options = SweepOptions {
            skip_figures: true,
            screening: Some(Arc::clone(&self.screening)),
            ..Default::default()
        };
        let summary = sweep::run(&run, &self.work.join(format!("c={c:.6e}")), &options)?;
        let points: Vec<&Point> = summary.points.iter().collect();
        let curve = curve_of(&points);
        let n = curve.iter().filter(|p| p.1.is_some()).count();
        self.curves.borrow_mut().push((c, curve.clone(), n));
        Ok((curve, n))
    }

    /// The trial of coefficient `c` against `data`.
    fn trial(&self, c: f64, data: &DataSet) -> Result<Trial, GaitError> {
        let (curve, optimal_points) = self.curve(c)?;
        let e = compare(&curve, data);
        Ok(Trial {
            coefficient: c,
            cadence_rel_rmse: e.cadence_rel_rmse,
            compared: e.compared,
            optimal_points,
        })
    }
}

/// The objective as argmin sees it: the cadence relative RMSE against `data`, infinite without
/// a compared observation.
struct Objective<'a, 'b> {
    sweeps: &'a Sweeps<'b>,
    data: &'a DataSet,
}

impl Objective<'_, '_> {
    fn value(&self, c: f64) -> Result<f64, GaitError> {
        Ok(self
            .sweeps
            .trial(c, self.data)?
            .cadence_rel_rmse
            .unwrap_or(f64::INFINITY))
    }
}

impl CostFunction for Objective<'_, '_> {
    type Param = f64;
    type Output = f64;

    fn cost(&self, c: &f64) -> Result<f64, argmin::core::Error> {
        Ok(self.value(*c)?)
    }
}

/// Two cadence errors (relative RMSE) closer than this are the same error: the optima they are
/// measured on are accurate to the SQP's KKT tolerance, and noise at that level moves the errors
/// by up to about 1e-8 (docs/BENCHMARKS.md), while a coefficient the data fix moves them by 1e-5
/// and more between neighbouring trials.
pub const ERROR_RESOLUTION: f64 = 1e-6;

/// The smallest and the largest coefficient of `trials` whose cadence error is within
/// [`ERROR_RESOLUTION`] of `error` (`[chosen, chosen]` if none other is).
pub fn indistinguishable(trials: &[Trial], chosen: f64, error: Option<f64>) -> [f64; 2] {
    let Some(error) = error else {
        return [chosen, chosen];
    };
    trials
        .iter()
        .filter(|t| t.coefficient > 0.0)
        .filter(|t| {
            t.cadence_rel_rmse
                .is_some_and(|e| (e - error).abs() <= ERROR_RESOLUTION)
        })
        .fold([chosen, chosen], |[a, b], t| {
            [a.min(t.coefficient), b.max(t.coefficient)]
        })
}

/// Whether an error `with` the term beats the error `without` it by more than
/// [`ERROR_RESOLUTION`] (`None`: no observation within the curve, which any error beats).
pub fn term_needed(with: Option<f64>, without: Option<f64>) -> bool {
    match (with, without) {
        (Some(with), Some(without)) => with < without - ERROR_RESOLUTION,
        (with, without) => with.is_some() && without.is_none(),
    }
}

/// The coefficient minimising the cadence error against `data`: a log-spaced scan of the
/// range, then golden section in the best scan point's bracket. Returns it and whether it is at
/// an end of the range.
fn search(sweeps: &Sweeps, data: &DataSet, spec: &CalibrateSpec) -> Result<(f64, bool), GaitError> {
    let [lo, hi] = spec.coefficient_range;
    let objective = Objective { sweeps, data };
    let n = spec.scan_points;
    let scan: Vec<f64> = (0..n).map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64)).collect();
    let values: Vec<f64> = scan.iter().map(|&c| objective.value(c)).collect::<Result<_, _>>()?;
    let best = (0..n).min_by(|&a, &b| values[a].total_cmp(&values[b])).unwrap_or(0);
    if !values[best].is_finite() {
        return Err(GaitError::field(
            "calibrate",
            format!(
                "no coefficient in [{lo}, {hi}] gives a curve within the speeds of {}",
                data.name
            ),
        ));
    }
    if best == 0 || best == n - 1 {
        return Ok((scan[best], true));
    }
    let solver = GoldenSectionSearch::new(scan[best - 1], scan[best + 1])
        .and_then(|s| s.with_tolerance(spec.tolerance))
        .map_err(|e| GaitError::field("calibrate", e.to_string()))?;
    let result = Executor::new(objective, solver)
        .configure(|state| state.param(scan[best]).max_iters(40))
        .run()
        .map_err(|e| GaitError::field("calibrate", e.to_string()))?;
    let state = result.state();
    // The scan's best stands if the search found nothing lower.
    let found = state
        .get_best_param()
        .copied()
        .filter(|_| state.get_best_cost() <= values[best]);
    Ok((found.unwrap_or(scan[best]), false))
}

/// `data` restricted to the subjects for which `keep(subject)` holds.
fn subset(data: &DataSet, keep: impl Fn(u32) -> bool) -> DataSet {
    DataSet {
        name: data.name.clone(),
        label: data.label.clone(),
        citation: data.citation.clone(),
        csv: data.csv.clone(),
        observations: data
            .observations
            .iter()
            .filter(|o| o.subject.is_some_and(&keep))
            .copied()
            .collect(),
    }
}

/// Checks the `calibrate` block `spec` of run `r`; returns the data set it names and the term
/// calibrated.
fn check(r: &RunFile, spec: &CalibrateSpec, sets: &[DataSet]) -> Result<(DataSet, Calibrated), GaitError> {
    let [lo, hi] = spec.coefficient_range;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi && hi <= 1e6) {
        return Err(GaitError::field(
            "calibrate.coefficient_range",
            format!("[{lo}, {hi}]: need 0 < lowest < highest <= 1e6"),
        ));
    }
    if !(3..=40).contains(&spec.scan_points) {
        return Err(GaitError::field("calibrate.scan_points", "must lie in 3..=40"));
    }
    if !(spec.tolerance > 0.0 && spec.tolerance < 0.5) {
        return Err(GaitError::field("calibrate.tolerance", "must lie in (0, 0.5)"));
    }
    let data = sets.iter().find(|d| d.name == spec.data).cloned().ok_or_else(|| {
        let names: Vec<&str> = sets.iter().map(|d| d.name.as_str()).collect();
        GaitError::field(
            "calibrate.data",
            format!("unknown data set `{}`: use one of {}", spec.data, names.join(", ")),
        )
    })?;
    // The term calibrated is the one of the two whose coefficient the run does not give.
    let open: Vec<Calibrated> = [Calibrated::KuoSwing, Calibrated::HipSpring]
        .into_iter()
        .filter(|c| r.cost.contains(&c.term()) && c.given(r).is_none())
        .collect();
    let calibrated = match open[..] {
        [c] => c,
        [] => {
            return Err(GaitError::field(
                "cost",
                "calibrate needs the kuo_swing or the hip_spring term in the cost, its coefficient not set (remove kuo_coefficient / kuo_calibration, hip_spring_coefficient / hip_spring_calibration)",
            ))
        }
        _ => {
            return Err(GaitError::field(
                "cost",
                "calibrate chooses one coefficient: set either kuo_coefficient or hip_spring_coefficient",
            ))
        }
    };
    if !r.variants.is_empty() || r.grid.is_some() {
        return Err(GaitError::field("variants", "calibrate one model: no variants or grid"));
    }
    Ok((data, calibrated))
}

/// Calibrates the run's coefficient and writes `kuo.json` (`hip_spring.json`) and
/// `calibration.svg` into `out`
/// (sweeps cached under `out/work/`). Returns the calibration file's content.
pub fn run(loaded: &Loaded, out: &Path) -> Result<Calibration, GaitError> {
    let r = &loaded.run;
    let spec = r
        .calibrate
        .clone()
        .ok_or_else(|| GaitError::field("calibrate", "required by `gait calibrate`"))?;
    let (data, calibrated) = check(r, &spec, &loaded.data_sets)?;
    let work = out.join("work");
    let sweeps = Sweeps {
        loaded,
        calibrated,
        work: &work,
        curves: RefCell::new(Vec::new()),
        screening: Arc::default(),
    };
    let without = sweeps.trial(0.0, &data)?;
    let (searched, _) = search(&sweeps, &data, &spec)?;
    // Two-fold cross-validation by subject: calibrate on the odd-numbered subjects, judge on the
    // even-numbered ones, and the other way round. The scan is shared; each fold refines alone.
    let folds = if data.observations.iter().all(|o| o.subject.is_some()) {
        let mut folds = Vec::new();
        for (train, test, parity) in [("odd", "even", 1), ("even", "odd", 0)] {
            let on = subset(&data, |s| s % 2 == parity);
            let off = subset(&data, |s| s % 2 != parity);
            let (c, at_bound) = search(&sweeps, &on, &spec)?;
            folds.push(Fold {
                calibrated_on: format!("{train}-numbered subjects"),
                judged_on: format!("{test}-numbered subjects"),
                coefficient: c,
                at_bound,
                calibration_cadence_rel_rmse: sweeps.trial(c, &on)?.cadence_rel_rmse,
                held_out: sweeps.trial(c, &off)?,
                held_out_without_term: sweeps.trial(0.0, &off)?,
            });
        }
        Some(folds)
    } else {
        None
    };
    let tried: Vec<f64> = sweeps.curves.borrow().iter().map(|t| t.0).collect();
    let mut trials: Vec<Trial> = tried
        .into_iter()
        .map(|c| sweeps.trial(c, &data))
        .collect::<Result<_, _>>()?;
    trials.sort_by(|a, b| a.coefficient.total_cmp(&b.coefficient));
    // The folds' searches try coefficients the first one did not: the objective is not smooth
    // (a speed gains or loses its optimum), so the best of every coefficient tried in the range
    // is the one chosen.
    let [lo, hi] = spec.coefficient_range;
    let error = |t: &Trial| t.cadence_rel_rmse.unwrap_or(f64::INFINITY);
    let coefficient = trials
        .iter()
        .filter(|t| (lo..=hi).contains(&t.coefficient))
        .min_by(|a, b| {
            error(a)
                .total_cmp(&error(b))
                .then(a.coefficient.total_cmp(&b.coefficient))
        })
        .map_or(searched, |t| t.coefficient);
    let at_bound = coefficient == lo || coefficient == hi;
    let chosen = sweeps.trial(coefficient, &data)?;
    std::fs::create_dir_all(out).map_err(|e| GaitError::io(out, e))?;
    let tried: Vec<(f64, f64)> = trials
        .iter()
        .filter(|t| t.coefficient > 0.0)
        .filter_map(|t| Some((t.coefficient.log10(), t.cadence_rel_rmse?)))
        .collect();
    plot::line_chart(
        &out.join("calibration.svg"),
        Some(&format!(
            "Cadence error against {} as {} varies",
            data.name,
            calibrated.label()
        )),
        &format!("log10 of {}", calibrated.label()),
        "cadence relative RMSE",
        &[Curve {
            label: "optimal gait of the model".into(),
            style: None,
            runs: vec![tried.clone()],
        }],
        &[Scatter {
            label: "chosen",
            points: vec![(coefficient.log10(), chosen.cadence_rel_rmse.unwrap_or(f64::NAN))],
            colour: RGBColor(200, 0, 0),
        }],
    )?;
    let mut model_run = r.clone();
    match calibrated {
        Calibrated::KuoSwing => model_run.kuo_coefficient = Some(coefficient),
        Calibrated::HipSpring => model_run.hip_spring_coefficient = Some(coefficient),
    }
    let report = Calibration {
        term: calibrated.term().name().into(),
        coefficient,
        linked: BTreeMap::from([(calibrated.field(), coefficient)]),
        at_bound,
        indistinguishable: indistinguishable(&trials, coefficient, chosen.cadence_rel_rmse),
        term_needed: term_needed(chosen.cadence_rel_rmse, without.cadence_rel_rmse),
        cadence_rel_rmse: chosen.cadence_rel_rmse,
        compared: chosen.compared,
        observations: data.observations.len(),
        data: data.name,
        citation: data.citation,
        without_term: without,
        cross_validation: folds,
        trials,
        model: ModelRecord::of(&model_run)?,
        provenance: Provenance::new("calibrate", loaded),
    };
    write_json(&out.join(calibrated.file()), &sorted(&report)?)?;
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::{indistinguishable, term_needed, Trial, ERROR_RESOLUTION};

    fn trials(points: &[(f64, Option<f64>)]) -> Vec<Trial> {
        points
            .iter()
            .map(|&(coefficient, cadence_rel_rmse)| Trial {
                coefficient,
                cadence_rel_rmse,
                compared: 10,
                optimal_points: 5,
            })
            .collect()
    }

    #[test]
    fn a_flat_objective_is_reported_as_a_range_and_a_sharp_one_as_its_point() {
        let r = ERROR_RESOLUTION;
        // Sharp: the neighbours are worse by ten resolutions.
        let sharp = trials(&[(0.1, Some(0.2)), (0.3, Some(0.05)), (0.31, Some(0.05 + 10.0 * r))]);
        assert_eq!(indistinguishable(&sharp, 0.3, Some(0.05)), [0.3, 0.3]);
        // Flat to rounding from 0.01 to 1 (the term switched off, coefficient 0, is not counted).
        let flat = trials(&[
            (0.0, Some(0.205_482_92)),
            (0.01, Some(0.205_482_92)),
            (0.8, Some(0.205_482_91)),
            (1.0, Some(0.205_482_915)),
            (5.0, Some(0.288)),
            (7.0, None),
        ]);
        assert_eq!(indistinguishable(&flat, 0.8, Some(0.205_482_91)), [0.01, 1.0]);
        assert_eq!(indistinguishable(&flat, 0.8, None), [0.8, 0.8]);
    }

    #[test]
    fn the_term_is_needed_only_if_it_beats_the_model_without_it_by_more_than_the_resolution() {
        let r = ERROR_RESOLUTION;
        assert!(term_needed(Some(0.05), Some(0.23)));
        assert!(!term_needed(Some(0.2 - 0.1 * r), Some(0.2)));
        assert!(!term_needed(Some(0.3), Some(0.2)));
        assert!(term_needed(Some(0.3), None));
        assert!(!term_needed(None, Some(0.2)) && !term_needed(None, None));
    }
}
