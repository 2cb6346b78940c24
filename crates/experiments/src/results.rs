//! The typed results of a sweep: one [`Point`] per (variant, speed), one [`VariantSummary`] per
//! variant and the [`Summary`] that `summary.json` holds. Sweep, merge, calibration, figures and
//! reports all read these types; JSON appears only when a file is written or read
//! ([`Summary::to_json`] sorts every object's keys, so a struct's field order never changes a
//! file).

use crate::error::GaitError;
use crate::observed::{compare, Comparison, CurvePoint};
use crate::provenance::{ModelRecord, Provenance};
use crate::record::OptimumRecord;
use crate::runfile::{Loaded, RunFile};
use gait_optim::status::OptimumStatus;
use nalgebra::{DVector, Vector3};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;

/// One (variant, speed) point of a sweep: the optimum at that speed, labelled with its variant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// The variant's name.
    pub variant: String,
    /// The pass whose result was kept: 1 (screening) or 2 (continuation from the neighbouring
    /// speeds). Absent in a pass's own point file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pass: Option<u8>,
    /// The optimum (its `evaluations` count both passes once the passes are joined).
    #[serde(flatten)]
    pub optimum: OptimumRecord,
}

impl Point {
    /// Walking speed, m/s.
    pub fn speed(&self) -> f64 {
        self.optimum.speed_m_s
    }

    /// Whether an optimal gait was found.
    pub fn is_optimal(&self) -> bool {
        self.optimum.is_optimal()
    }

    /// The cost, J/m; infinite without a gait (so any gait compares as better).
    pub fn cost(&self) -> f64 {
        self.optimum.cost_per_m.unwrap_or(f64::INFINITY)
    }

    /// The design vector, if the point has one.
    pub fn design(&self) -> Option<DVector<f64>> {
        self.optimum
            .design
            .as_ref()
            .filter(|d| !d.is_empty())
            .map(|d| DVector::from_column_slice(d))
    }

    /// The initial swing rates, rad/s, if the point has them.
    pub fn initial_rates(&self) -> Option<Vector3<f64>> {
        self.optimum
            .initial_rates_deg_s
            .map(|r| Vector3::new(r[0], r[1], r[2]) * (std::f64::consts::PI / 180.0))
    }
}

/// A point without an optimal gait, as a variant's summary lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OtherPoint {
    /// m/s.
    pub speed_m_s: f64,
    /// Why there is no optimal gait (the point's `status`).
    pub status: OptimumStatus,
}

/// The summary of one variant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VariantSummary {
    /// Its name.
    pub name: String,
    /// Its label in figures: the run file's `label`, or one made from the name.
    pub label: String,
    /// The model it resolves to.
    pub model: ModelRecord,
    /// Speeds at which an optimal gait was found.
    pub optimal_points: usize,
    /// Speeds without one, with the reason.
    pub other_points: Vec<OtherPoint>,
    /// Against each data set, by the data set's name.
    pub against: BTreeMap<String, Comparison>,
    /// Against each data set, only at the speeds where every variant of the sweep has an
    /// optimal gait (`common_speeds_m_s`), so that variants are compared on the same observations.
    pub against_at_common_speeds: BTreeMap<String, Comparison>,
    /// The grid's values this variant was made with, by field path (`knee_friction`,
    /// `anti_gravity[2]`); empty without a grid.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub grid: BTreeMap<String, Value>,
}

/// A data set the summary compares with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DataSetRecord {
    /// Its short name (the keys of `against`).
    pub name: String,
    /// Where it comes from.
    pub citation: String,
    /// How many observations it has.
    pub observations: usize,
    /// The CSV file the run file names, for one of the run's own `data_sets`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub csv: Option<String>,
}

/// What a shard's summary records so that `gait merge` can refuse shards of different sweeps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardRecord {
    /// K of `--shard K/N` (1-based).
    pub index: usize,
    /// N of `--shard K/N`.
    pub count: usize,
    /// The fingerprint of the executable that computed it.
    pub build: String,
    /// The content hash of every file the variants link to, by path.
    pub linked_files: BTreeMap<String, String>,
}

/// `summary.json`: what a sweep found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// What produced it.
    pub provenance: Provenance,
    /// The sweep's speeds, m/s.
    pub speeds_m_s: Vec<f64>,
    /// The speeds at which every variant has an optimal gait, m/s.
    pub common_speeds_m_s: Vec<f64>,
    /// The data sets compared with.
    pub data_sets: Vec<DataSetRecord>,
    /// One summary per variant, in run-file order.
    pub variants: Vec<VariantSummary>,
    /// Every point, in variant then speed order.
    pub points: Vec<Point>,
    /// The figures written beside it (file names).
    #[serde(default)]
    pub figures: Vec<String>,
    /// Set on a shard's summary only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<ShardRecord>,
    /// What the user should know about the output folder (files of others left in it); printed,
    /// not written.
    #[serde(skip)]
    pub warnings: Vec<String>,
}

impl Summary {
    /// The summary of `points` (in variant, then speed order) of `variants` over the speed grid,
    /// compared with every shipped data set; no figures yet.
    pub fn new(
        loaded: &Loaded,
        variants: &[(usize, RunFile)],
        grid: &[f64],
        points: Vec<Point>,
    ) -> Result<Summary, GaitError> {
        let sets = &loaded.data_sets;
        let curves: Vec<(&RunFile, Vec<CurvePoint>)> = variants
            .iter()
            .map(|(_, run)| {
                let name = run.name.clone().unwrap_or_default();
                let mine: Vec<&Point> = points.iter().filter(|p| p.variant == name).collect();
                (run, curve_of(&mine))
            })
            .collect();
        // The speeds at which every variant has an optimal gait: errors there compare the
        // hypotheses on the same observations.
        let common: Vec<f64> = grid
            .iter()
            .copied()
            .filter(|&s| curves.iter().all(|(_, c)| c.iter().any(|p| p.0 == s && p.1.is_some())))
            .collect();
        let grid_values: BTreeMap<String, crate::runfile::grid::Assignments> =
            loaded.grid_values()?.into_iter().collect();
        let mut summaries = Vec::new();
        for (run, curve) in &curves {
            let name = run.name.clone().unwrap_or_default();
            let restricted: Vec<CurvePoint> = curve
                .iter()
                .map(|p| (p.0, p.1.filter(|_| common.contains(&p.0))))
                .collect();
            let mine = points.iter().filter(|p| p.variant == name);
            summaries.push(VariantSummary {
                model: ModelRecord::of(run)?,
                optimal_points: mine.clone().filter(|p| p.is_optimal()).count(),
                other_points: mine
                    .filter(|p| !p.is_optimal())
                    .map(|p| OtherPoint {
                        speed_m_s: p.speed(),
                        status: p.optimum.status.clone(),
                    })
                    .collect(),
                against: sets.iter().map(|d| (d.name.to_string(), compare(curve, d))).collect(),
                against_at_common_speeds: sets
                    .iter()
                    .map(|d| (d.name.to_string(), compare(&restricted, d)))
                    .collect(),
                grid: grid_values
                    .get(&name)
                    .cloned()
                    .unwrap_or_default()
                    .into_iter()
                    .collect(),
                label: run.label.clone().unwrap_or_else(|| crate::label::default_label(&name)),
                name,
            });
        }
        Ok(Summary {
            provenance: Provenance::new("sweep", loaded),
            speeds_m_s: grid.to_vec(),
            common_speeds_m_s: common,
            data_sets: sets
                .iter()
                .map(|d| DataSetRecord {
                    name: d.name.clone(),
                    citation: d.citation.clone(),
                    observations: d.observations.len(),
                    csv: d.csv.clone(),
                })
                .collect(),
            variants: summaries,
            points,
            figures: Vec::new(),
            shard: None,
            warnings: Vec::new(),
        })
    }

    /// The summary as JSON with every object's keys in alphabetical order (the form of
    /// `summary.json`).
    pub fn to_json(&self) -> Result<Value, GaitError> {
        crate::output::sorted(self)
    }

    /// The points of the variant named `name`, in speed order.
    pub fn points_of<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Point> + 'a {
        self.points.iter().filter(move |p| p.variant == name)
    }

    /// The optimal points of the variant named `name`, in speed order.
    pub fn optimal_points_of<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Point> + 'a {
        self.points_of(name).filter(|p| p.is_optimal())
    }

    /// The variant closest to the data set named `data` (lowest cadence RMSE), first on ties.
    pub fn best_against(&self, data: &str) -> Option<usize> {
        let mut best: Option<(f64, usize)> = None;
        for (i, v) in self.variants.iter().enumerate() {
            if let Some(r) = v.against.get(data).and_then(|c| c.cadence_rmse_steps_min) {
                if best.is_none_or(|(b, _)| r < b) {
                    best = Some((r, i));
                }
            }
        }
        best.map(|(_, i)| i)
    }

    /// `points.csv`: one row per point, the main quantities and the active constraints; after
    /// `variant`, a column per grid field (its value as JSON) where the run has a grid.
    pub fn csv(&self) -> String {
        let number = |x: Option<f64>| x.map_or(String::new(), |v| Value::from(v).to_string());
        let quoted = |text: &str| format!("\"{}\"", text.replace('"', "'"));
        let grid_keys: Vec<&String> = self
            .variants
            .first()
            .map(|v| v.grid.keys().collect())
            .unwrap_or_default();
        let mut s = String::from("variant,");
        for k in &grid_keys {
            s += &quoted(k);
            s += ",";
        }
        s += "speed_m_s,status,step_length_m,cadence_steps_min,swing_time_s,double_support_s,\
             swing_hip_speed_ratio,cost_J_per_m,cost_of_transport,kkt_residual,evaluations,duty_factor,\
             push_off_force_N_m,push_off_J,toe_off_launch_J,balance_residual_J,active_constraints\n";
        let grid: BTreeMap<&str, &BTreeMap<String, Value>> =
            self.variants.iter().map(|v| (v.name.as_str(), &v.grid)).collect();
        for p in &self.points {
            let o = &p.optimum;
            let periodic = o.periodic.as_ref();
            let mut row = quoted(&p.variant) + ",";
            for k in &grid_keys {
                let value = grid.get(p.variant.as_str()).and_then(|g| g.get(*k));
                row += &value.map_or(String::new(), |v| quoted(&v.to_string()));
                row += ",";
            }
            let cells = [
                number(Some(o.speed_m_s)),
                format!("\"{}\"", o.status.to_string().replace('"', "'")),
                number(o.step_length_m),
                number(o.cadence_steps_min),
                number(o.swing_time_s),
                number(o.double_support_s),
                number(o.swing_hip_speed_ratio),
                number(o.cost_per_m),
                number(o.cost_of_transport),
                number(o.kkt_residual),
                o.evaluations.to_string(),
                // The periodic step's own quantities (empty for the other closures).
                number(periodic.map(|r| r.duty_factor)),
                number(periodic.map(|r| r.push_off_force)),
                number(periodic.map(|r| r.energy.push_off)),
                number(periodic.map(|r| r.energy.toe_off_launch)),
                number(periodic.map(|r| r.energy.balance_residual)),
                o.active_constraints.join(" "),
            ];
            s += &(row + &cells.join(",") + "\n");
        }
        s
    }

    /// The summary as a printed table: per variant, the optimal points and the errors against
    /// each data set.
    pub fn render(&self) -> String {
        let width = self.variants.iter().map(|v| v.name.len()).max().unwrap_or(0).max(7);
        let mut s = format!(
            "{:<width$} {:>7}  {:>22}  {:>12}  {:>18}\n",
            "variant", "optimal", "WBDS cadence RMSE (rel)", "step RMSE m", "Winter cadence err"
        );
        let f = |x: Option<f64>, p: usize| x.map_or("-".to_string(), |y| format!("{y:.p$}"));
        for v in &self.variants {
            let total = v.optimal_points + v.other_points.len();
            let w = v.against.get("wbds_young_treadmill");
            s += &format!(
                "{:<width$} {:>3}/{:<3}  {:>13} ({:>6})  {:>12}  {:>18}\n",
                v.name,
                v.optimal_points,
                total,
                f(w.and_then(|c| c.cadence_rmse_steps_min), 1),
                f(w.and_then(|c| c.cadence_rel_rmse), 3),
                f(w.and_then(|c| c.step_length_rmse_m), 3),
                f(
                    v.against.get("winter_table_a1").and_then(|c| c.cadence_bias_steps_min),
                    1
                ),
            );
        }
        s
    }
}

/// The curve of a variant's points (in speed order): speed and, where the gait is optimal, its
/// step length (m), cadence (steps/min) and swing time (s).
pub fn curve_of(points: &[&Point]) -> Vec<CurvePoint> {
    points
        .iter()
        .map(|p| {
            let o = &p.optimum;
            let v = match (p.is_optimal(), o.step_length_m, o.cadence_steps_min, o.swing_time_s) {
                (true, Some(l), Some(c), Some(t)) => Some((l, c, t)),
                _ => None,
            };
            (p.speed(), v)
        })
        .collect()
}
