//! `gait sweep`: every (variant, speed) point of a run file optimised in parallel, then a
//! continuation pass that re-solves each speed from its neighbours' optima and keeps the better.
//!
//! Each finished point is written at once (atomically) under `DIR/points/`, keyed by the tool
//! version, the variant's resolved run and the speed, so an interrupted sweep resumes where it
//! stopped. Both passes read only results of the pass before, so the output is byte-identical
//! whatever the number of threads.

use crate::error::GaitError;
use crate::observed::{compare, data_sets, Comparison, CurvePoint};
use crate::optimize::problem;
use crate::plot;
use crate::provenance::{ModelRecord, Provenance, TOOL};
use crate::runfile::{speeds, Loaded, RunFile};
use gait_optim::optimum::{optimize, OptimizeSettings};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nalgebra::{DVector, Vector3};
use rayon::prelude::*;
use serde::Serialize;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// One point of the sweep.
#[derive(Clone, Debug)]
struct Task {
    variant: usize,
    name: String,
    run: RunFile,
    speed: f64,
    key: String,
}

/// FNV-1a, 64 bit: a stable key for resumable point files (not a security hash).
fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

/// A fingerprint of the running executable, so that a rebuilt tool never resumes from points an
/// older build computed (the version number alone does not change with every edit).
fn build() -> &'static str {
    static BUILD: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    BUILD.get_or_init(|| {
        std::env::current_exe()
            .and_then(std::fs::read)
            .map(|bytes| fnv1a(&bytes))
            .unwrap_or_else(|_| "unknown-build".into())
    })
}

/// Writes `text` to `path` atomically: a temporary file in the same folder, then a rename. The
/// temporary name carries the process and a per-process counter, so no two writers share one.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), GaitError> {
    static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!("{name}.tmp.{}.{n}", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| GaitError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| GaitError::io(path, e))
}

/// Writes `value` as pretty JSON with a final newline to `path`, atomically.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<(), GaitError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| GaitError::field("output", e.to_string()))?;
    write_atomic(path, &(text + "\n"))
}

/// The folder of a variant's point files: its index and its name made file-safe.
fn variant_dir(out: &Path, index: usize, name: &str) -> PathBuf {
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.+=".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    out.join("points").join(format!("{index:05}-{safe}"))
}

/// A point's file: the speed written exactly (shortest round-trip form), so that no two speeds
/// share one.
fn point_file(out: &Path, t: &Task, pass: u8) -> PathBuf {
    variant_dir(out, t.variant, &t.name).join(format!("{}.pass{pass}.json", t.speed))
}

/// A finished point read back, if its file exists and carries `key`.
fn cached(path: &Path, key: &str) -> Option<Value> {
    let text = std::fs::read_to_string(path).ok()?;
    let v: Value = serde_json::from_str(&text).ok()?;
    (v.get("key")?.as_str()? == key)
        .then(|| v.get("point").cloned())
        .flatten()
}

fn store(path: &Path, key: &str, point: &Value) -> Result<(), GaitError> {
    let text = serde_json::to_string(&json!({"key": key, "point": point}))
        .map_err(|e| GaitError::field("output", e.to_string()))?;
    write_atomic(path, &text)
}

fn is_optimal(p: &Value) -> bool {
    p.get("status").and_then(Value::as_str) == Some("optimal")
}

fn cost(p: &Value) -> f64 {
    p.get("cost_J_per_m").and_then(Value::as_f64).unwrap_or(f64::INFINITY)
}

fn design(p: &Value) -> Option<DVector<f64>> {
    let d: Vec<f64> = p.get("design")?.as_array()?.iter().filter_map(Value::as_f64).collect();
    (!d.is_empty()).then(|| DVector::from_vec(d))
}

fn rates(p: &Value) -> Option<Vector3<f64>> {
    let r: Vec<f64> = p
        .get("initial_rates_deg_s")?
        .as_array()?
        .iter()
        .filter_map(Value::as_f64)
        .collect();
    (r.len() == 3).then(|| Vector3::new(r[0], r[1], r[2]) * (std::f64::consts::PI / 180.0))
}

/// Optimises one point; `neighbours` are optimal points of nearby speeds to start from (the
/// continuation pass) or empty (the first pass, with the screening grid).
fn solve(t: &Task, neighbours: &[&Value], time_limit_s: Option<f64>) -> Value {
    let mut point = match problem(&t.run, t.speed) {
        Err(e) => json!({"speed_m_s": t.speed, "status": format!("failed: {e}")}),
        Ok(p) => {
            let starts: Vec<DVector<f64>> = neighbours.iter().filter_map(|n| design(n)).collect();
            if let Some(r) = neighbours.iter().find_map(|n| rates(n)) {
                p.warm_start(r);
            }
            let settings = pass_settings(!neighbours.is_empty(), time_limit_s);
            serde_json::to_value(optimize(&p, &settings, &starts))
                .unwrap_or_else(|e| json!({"speed_m_s": t.speed, "status": format!("failed: {e}")}))
        }
    };
    if let Some(obj) = point.as_object_mut() {
        obj.insert("variant".into(), Value::String(t.name.clone()));
    }
    point
}

/// The optimiser's settings for a point: the screening grid in the first pass, only the
/// neighbours' optima as starts in the continuation pass; the wall-clock limit in both (it is per
/// point and pass).
fn pass_settings(continuation: bool, time_limit_s: Option<f64>) -> OptimizeSettings {
    if continuation {
        OptimizeSettings {
            step_fractions: vec![],
            stance_fractions: vec![],
            keep: 0,
            time_limit_s,
            ..Default::default()
        }
    } else {
        OptimizeSettings {
            time_limit_s,
            ..Default::default()
        }
    }
}

/// The summary of one variant.
#[derive(Clone, Debug, Serialize)]
pub struct VariantSummary {
    /// Its name.
    pub name: String,
    /// The model it resolves to.
    pub model: ModelRecord,
    /// Speeds at which an optimal gait was found.
    pub optimal_points: usize,
    /// Speeds without one, with the reason.
    pub other_points: Vec<Value>,
    /// Against each data set.
    pub against: BTreeMap<&'static str, Comparison>,
    /// Against each data set, only at the speeds where every variant of the sweep has an
    /// optimal gait (`common_speeds_m_s`), so that variants are compared on the same observations.
    pub against_at_common_speeds: BTreeMap<&'static str, Comparison>,
}

/// Options of a sweep run.
#[derive(Clone, Debug, Default)]
pub struct SweepOptions {
    /// Stop after this many newly computed points (testing resumption); `None`: run to the end.
    pub stop_after: Option<usize>,
    /// Wall-clock limit per point and pass, s; a point past it is recorded as failed. `None`
    /// (the default) keeps results independent of the machine's speed.
    pub point_time_limit_s: Option<f64>,
    /// `(K, N)`: run only the K-th (1-based) of N slices of the variants (variant index
    /// `i` with `i % N == K - 1`); `gait merge` joins the slices.
    pub shard: Option<(usize, usize)>,
    /// Write no figures (the calibration's inner sweeps need only the summary).
    pub skip_figures: bool,
}

/// Runs the sweep of `loaded` into `out`, returning the summary (also written to
/// `out/summary.json`, with `out/points.csv`).
pub fn run(loaded: &Loaded, out: &Path, options: &SweepOptions) -> Result<Value, GaitError> {
    let spec = loaded
        .run
        .speeds_m_s
        .as_ref()
        .ok_or_else(|| GaitError::field("speeds_m_s", "required by `gait sweep`"))?;
    let grid = speeds(spec).map_err(|r| GaitError::field("speeds_m_s", r))?;
    let all = loaded.variants()?;
    let (k, n) = options.shard.unwrap_or((1, 1));
    if n == 0 || k == 0 || k > n {
        return Err(GaitError::field("--shard", format!("{k}/{n}: K must lie in 1..=N")));
    }
    let variants: Vec<(usize, RunFile)> = all.into_iter().filter(|(i, _)| i % n == k - 1).collect();
    let mut tasks = Vec::new();
    for (vi, run) in &variants {
        let vi = *vi;
        let name = run.name.clone().unwrap_or_else(|| format!("variant{vi}"));
        let canonical = serde_json::to_string(run).map_err(|e| GaitError::field("run", e.to_string()))?;
        std::fs::create_dir_all(variant_dir(out, vi, &name)).map_err(|e| GaitError::io(out, e))?;
        for &speed in &grid {
            let key = fnv1a(format!("{TOOL}|{}|{canonical}|{speed:.12}", build()).as_bytes());
            tasks.push(Task {
                variant: vi,
                name: name.clone(),
                run: run.clone(),
                speed,
                key,
            });
        }
    }
    let bar = ProgressBar::with_draw_target(
        Some(2 * tasks.len() as u64),
        if std::io::stderr().is_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        },
    );
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} points, {elapsed} elapsed, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_prefix("sweep");
    let computed = std::sync::atomic::AtomicUsize::new(0);
    let budget = options.stop_after.unwrap_or(usize::MAX);
    let pass = |n: u8, neighbours: &(dyn Fn(&Task) -> Vec<Value> + Sync)| -> Result<Vec<Option<Value>>, GaitError> {
        tasks
            .par_iter()
            .map(|t| {
                let path = point_file(out, t, n);
                let key = format!("{}-{n}", t.key);
                if let Some(p) = cached(&path, &key) {
                    bar.inc(1);
                    return Ok(Some(p));
                }
                if computed.fetch_add(1, std::sync::atomic::Ordering::SeqCst) >= budget {
                    return Ok(None);
                }
                let nb = neighbours(t);
                let p = if n == 2 && nb.is_empty() {
                    Value::Null
                } else {
                    solve(t, &nb.iter().collect::<Vec<_>>(), options.point_time_limit_s)
                };
                store(&path, &key, &p)?;
                bar.inc(1);
                Ok(Some(p))
            })
            .collect()
    };
    let first = pass(1, &|_| Vec::new())?;
    if first.iter().any(Option::is_none) {
        return Err(GaitError::field(
            "sweep",
            "stopped before the end (--stop-after); run again to resume",
        ));
    }
    let first: Vec<Value> = first.into_iter().flatten().collect();
    let index = |t: &Task, speed: f64| tasks.iter().position(|u| u.variant == t.variant && u.speed == speed);
    let neighbours = |t: &Task| -> Vec<Value> {
        let i = grid.iter().position(|&s| s == t.speed).unwrap_or(0);
        let around = [i.checked_sub(1), Some(i + 1)];
        around
            .iter()
            .flatten()
            .filter_map(|&j| grid.get(j))
            .filter_map(|&s| index(t, s))
            .map(|k| first[k].clone())
            .filter(is_optimal)
            .collect()
    };
    let second = pass(2, &neighbours)?;
    if second.iter().any(Option::is_none) {
        return Err(GaitError::field(
            "sweep",
            "stopped before the end (--stop-after); run again to resume",
        ));
    }
    bar.finish_and_clear();
    // Keep the better of the two passes; the first on ties, so the choice is deterministic.
    let points: Vec<Value> = first
        .iter()
        .zip(second.into_iter().flatten())
        .map(|(a, b)| {
            let better = is_optimal(&b) && (!is_optimal(a) || cost(&b) < cost(a) - 1e-9 * cost(a).abs());
            let mut chosen = if better { b.clone() } else { a.clone() };
            let evals = |p: &Value| p.get("evaluations").and_then(Value::as_u64).unwrap_or(0);
            if let Some(o) = chosen.as_object_mut() {
                o.insert("pass".into(), json!(if better { 2 } else { 1 }));
                o.insert("evaluations".into(), json!(evals(a) + evals(&b)));
            }
            chosen
        })
        .collect();
    finalise(
        loaded,
        &variants,
        &grid,
        &points,
        out,
        options.shard,
        options.skip_figures,
    )
}

/// Writes `summary.json`, `points.csv` and the figures of `points` (in variant, then speed
/// order) for `variants`; a shard's summary says which slice it is.
fn finalise(
    loaded: &Loaded,
    variants: &[(usize, RunFile)],
    grid: &[f64],
    points: &[Value],
    out: &Path,
    shard: Option<(usize, usize)>,
    skip_figures: bool,
) -> Result<Value, GaitError> {
    std::fs::create_dir_all(out).map_err(|e| GaitError::io(out, e))?;
    let mut summary = summarise(loaded, variants, grid, points)?;
    write_atomic(&out.join("points.csv"), &csv(points))?;
    let figures = if shard.is_some() || skip_figures {
        Vec::new()
    } else {
        let mut files = draw_figures(out, variants, &summary)?;
        files.extend(study_figure(out, loaded, grid, &summary)?);
        files
    };
    summary["figures"] = json!(figures);
    if let Some((k, n)) = shard {
        // What `gait merge` must find equal in every shard, and equal to the linked files it
        // reads when it labels the merged result.
        summary["shard"] = json!({
            "index": k,
            "count": n,
            "build": build(),
            "linked_files": linked_file_hashes(variants)?,
        });
    }
    write_json(&out.join("summary.json"), &summary)?;
    Ok(summary)
}

/// The content hash (FNV-1a) of every file the variants link to (`kuo_calibration`,
/// `parameters_from_fit`), by path.
fn linked_file_hashes(variants: &[(usize, RunFile)]) -> Result<BTreeMap<String, String>, GaitError> {
    let mut out = BTreeMap::new();
    for (_, run) in variants {
        for file in [&run.kuo_calibration, &run.parameters_from_fit].into_iter().flatten() {
            if !out.contains_key(file) {
                let bytes = std::fs::read(file).map_err(|e| GaitError::io(file, e))?;
                out.insert(file.clone(), fnv1a(&bytes));
            }
        }
    }
    Ok(out)
}

/// `gait merge`: joins the shards' `summary.json` files into one result set in `out`,
/// byte-identical to the unsharded sweep. Refuses shards of different run files or tool
/// versions and names the variants no shard holds.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Value, GaitError> {
    let mut shards = Vec::new();
    for d in dirs {
        let path = d.join("summary.json");
        let text = std::fs::read_to_string(&path).map_err(|e| GaitError::io(&path, e))?;
        let v: Value = serde_json::from_str(&text).map_err(|e| GaitError::RunFile {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        shards.push((path, v));
    }
    let Some((first_path, first)) = shards.first() else {
        return Err(GaitError::field("merge", "name at least one folder"));
    };
    for (path, v) in &shards {
        if v["shard"]["build"].is_null() {
            return Err(GaitError::field(
                format!("merge: {}", path.display()),
                "not a shard of `gait sweep --shard K/N` (no build record)",
            ));
        }
        for (block, key) in [
            ("provenance", "tool"),
            ("provenance", "run_file"),
            ("provenance", "run"),
            ("shard", "build"),
            ("shard", "linked_files"),
        ] {
            if v[block][key] != first[block][key] {
                return Err(GaitError::field(
                    format!("merge: {}", path.display()),
                    format!(
                        "its {block}.{key} differs from {}'s: shards of different sweeps, builds or linked files",
                        first_path.display()
                    ),
                ));
            }
        }
    }
    let run_file = first["provenance"]["run_file"].as_str().unwrap_or_default().to_string();
    let text =
        serde_json::to_string(&first["provenance"]["run"]).map_err(|e| GaitError::field("merge", e.to_string()))?;
    let loaded = crate::runfile::parse(&run_file, &text)?;
    let variants = loaded.variants()?;
    // The merged result is labelled with the linked files as they are now: they must be the
    // ones the shards were computed with.
    let now =
        serde_json::to_value(linked_file_hashes(&variants)?).map_err(|e| GaitError::field("merge", e.to_string()))?;
    if now != first["shard"]["linked_files"] {
        return Err(GaitError::field(
            "merge",
            format!(
                "the linked files (kuo_calibration, parameters_from_fit) have changed since the shards were computed: shards {}, now {now}",
                first["shard"]["linked_files"]
            ),
        ));
    }
    let grid: Vec<f64> = first["speeds_m_s"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(Value::as_f64)
        .collect();
    let mut points = Vec::new();
    let mut missing = Vec::new();
    for (_, run) in &variants {
        let name = run.name.clone().unwrap_or_default();
        let mine: Vec<Value> = shards
            .iter()
            .flat_map(|(_, v)| v["points"].as_array().cloned().unwrap_or_default())
            .filter(|p| p["variant"] == name.as_str())
            .collect();
        if mine.len() != grid.len() {
            missing.push(name);
            continue;
        }
        points.extend(mine);
    }
    if !missing.is_empty() {
        return Err(GaitError::field(
            "merge",
            format!("no shard holds every point of: {}", missing.join(", ")),
        ));
    }
    finalise(&loaded, &variants, &grid, &points, out, None, false)
}

/// The variant whose cadence is closest to the first data set's (lowest RMSE), first on ties.
fn featured(summary: &Value) -> Option<(usize, String)> {
    let variants = summary["variants"].as_array()?;
    let mut best: Option<(f64, usize)> = None;
    for (i, v) in variants.iter().enumerate() {
        if let Some(r) = v["against"]["wbds_young_treadmill"]["cadence_rmse_steps_min"].as_f64() {
            if best.is_none_or(|(b, _)| r < b) {
                best = Some((r, i));
            }
        }
    }
    best.map(|(_, i)| (i, variants[i]["name"].as_str().unwrap_or_default().to_string()))
}

/// For a single-speed grid over two fields: cadence against the first field, one line per
/// value of the second (`study.svg`).
fn study_figure(out: &Path, loaded: &Loaded, speeds: &[f64], summary: &Value) -> Result<Option<String>, GaitError> {
    let Some(grid) = &loaded.run.grid else { return Ok(None) };
    if grid.len() != 2 || speeds.len() != 1 || !loaded.run.variants.is_empty() {
        return Ok(None);
    }
    let keys: Vec<&String> = grid.keys().collect();
    let values: Vec<Vec<f64>> = grid
        .values()
        .map(|v| v.as_array().into_iter().flatten().filter_map(Value::as_f64).collect())
        .collect();
    let points = summary["points"].as_array().cloned().unwrap_or_default();
    if values[0].len() * values[1].len() != points.len() {
        return Ok(None);
    }
    let mut curves = Vec::new();
    for (j, second) in values[1].iter().enumerate() {
        let mut run = Vec::new();
        for (i, first) in values[0].iter().enumerate() {
            let p = &points[i * values[1].len() + j];
            if let (Some("optimal"), Some(c)) = (p["status"].as_str(), p["cadence_steps_min"].as_f64()) {
                run.push((*first, c));
            }
        }
        curves.push(plot::Curve {
            label: format!("{} = {second}", keys[1]),
            runs: vec![run],
        });
    }
    let file = "study.svg".to_string();
    plot::line_chart(
        &out.join(&file),
        &format!("Optimal cadence at {} m/s", speeds[0]),
        keys[0],
        "cadence (steps/min)",
        &curves,
        &[],
    )?;
    Ok(Some(file))
}

/// Every figure of a sweep; returns their file names.
fn draw_figures(out: &Path, variants: &[(usize, RunFile)], summary: &Value) -> Result<Vec<String>, GaitError> {
    // Curves against speed need two speeds at least; a figure per variant, a readable number.
    let speeds = summary["speeds_m_s"].as_array().map_or(0, Vec::len);
    let mut files = if speeds > 1 {
        plot::speed_figures(out, summary, &data_sets())?
    } else {
        Vec::new()
    };
    if speeds > 1
        && variants.len() <= 40
        && plot::error_figure(&out.join("errors.svg"), summary, "wbds_young_treadmill")?
    {
        files.push("errors.svg".into());
    }
    let per_variant: &[(usize, RunFile)] = if speeds > 1 && variants.len() <= 24 {
        variants
    } else {
        &[]
    };
    for (_, run) in per_variant {
        let name = run.name.clone().unwrap_or_default();
        let file = format!("cost_{name}.svg");
        if plot::runs(
            summary["points"].as_array().map(Vec::as_slice).unwrap_or(&[]),
            &name,
            "cost_J_per_m",
        )
        .is_empty()
        {
            continue;
        }
        plot::cost_figure(&out.join(&file), summary, &name)?;
        files.push(file);
    }
    let Some((vi, name)) = featured(summary) else {
        return Ok(files);
    };
    let run = &variants[vi].1;
    let optimal: Vec<&Value> = summary["points"]
        .as_array()
        .into_iter()
        .flatten()
        .filter(|p| p["variant"] == name.as_str() && is_optimal(p))
        .collect();
    let nearest = |target: f64| {
        optimal
            .iter()
            .min_by(|a, b| {
                (cost_speed(a) - target)
                    .abs()
                    .total_cmp(&(cost_speed(b) - target).abs())
            })
            .copied()
    };
    let mut series = Vec::new();
    let mut picked: Vec<f64> = Vec::new();
    for target in [0.8, 1.2, 1.6] {
        let Some(p) = nearest(target) else { continue };
        if picked.contains(&cost_speed(p)) {
            continue;
        }
        picked.push(cost_speed(p));
        if let Some(e) = re_evaluate(run, p) {
            let n = 60;
            let samples = (0..=n)
                .filter_map(|k| {
                    let t = e.gait.swing_time * k as f64 / n as f64;
                    let q = e.step.shot.trajectory.at(t)?.0 * (180.0 / std::f64::consts::PI);
                    Some((t, [q[0], q[1], q[2]]))
                })
                .collect();
            series.push((format!("{:.2} m/s", cost_speed(p)), samples));
        }
    }
    if !series.is_empty() {
        let file = "swing_angles.svg".to_string();
        plot::angle_figure(&out.join(&file), &format!("Optimal swings of {name}"), &series)?;
        files.push(file);
    }
    if let Some(p) = nearest(1.3) {
        if let (Some(e), Ok(walker)) = (re_evaluate(run, p), run.walker()) {
            let frames = swing_frames(&e, 8, "t =");
            let file = "stick_figure.svg".to_string();
            plot::stick_figure(
                &out.join(&file),
                &format!(
                    "One optimal step of {name} at {:.2} m/s (stance leg black)",
                    cost_speed(p)
                ),
                &walker,
                &frames,
            )?;
            files.push(file);
        }
    }
    files.extend(periodic_figures(out, variants, summary)?);
    Ok(files)
}

/// The periodic variants' figures: swing time, double-support time and duty factor against speed
/// beside Winter's trial (`periodic_timing.svg`; the WBDS table has no stance times), and one
/// whole optimal step, swing and double support, of the periodic variant closest to the WBDS
/// cadences (`periodic_step.svg`).
fn periodic_figures(out: &Path, variants: &[(usize, RunFile)], summary: &Value) -> Result<Vec<String>, GaitError> {
    let periodic: Vec<(usize, &RunFile)> = variants
        .iter()
        .enumerate()
        .filter(|(_, (_, r))| r.timing == gait_optim::gait::Timing::Periodic)
        .map(|(i, (_, r))| (i, r))
        .collect();
    let points = summary["points"].as_array().map(Vec::as_slice).unwrap_or(&[]);
    let mut times = Vec::new();
    let mut duty = Vec::new();
    for (_, run) in &periodic {
        let name = run.name.clone().unwrap_or_default();
        times.push(plot::Curve {
            label: format!("{name}: swing"),
            runs: plot::runs(points, &name, "swing_time_s"),
        });
        times.push(plot::Curve {
            label: format!("{name}: double support"),
            runs: plot::runs(points, &name, "double_support_s"),
        });
        duty.push(plot::Curve {
            label: name.clone(),
            runs: plot::runs(points, &name, "periodic/duty_factor"),
        });
    }
    times.retain(|c| !c.runs.is_empty());
    duty.retain(|c| !c.runs.is_empty());
    if duty.is_empty() {
        return Ok(Vec::new());
    }
    // Winter's trial: swing time measured; double support and duty factor from it and the cadence.
    let winter: Vec<(f64, f64, f64, f64)> = data_sets()
        .iter()
        .flat_map(|d| d.observations.clone())
        .filter_map(|o| {
            let t = o.swing_time_s?;
            let period = 60.0 / o.cadence_steps_min;
            Some((
                o.speed_m_s,
                t,
                period - t,
                gait_model::double_support::duty_factor(t, period - t),
            ))
        })
        .collect();
    let grey = plotters::style::RGBColor(0, 0, 0);
    let scatter_times = [
        plot::Scatter {
            label: "Winter: swing",
            points: winter.iter().map(|w| (w.0, w.1)).collect(),
            colour: grey,
        },
        plot::Scatter {
            label: "Winter: double support",
            points: winter.iter().map(|w| (w.0, w.2)).collect(),
            colour: plotters::style::RGBColor(150, 150, 150),
        },
    ];
    let scatter_duty = [plot::Scatter {
        label: "Winter",
        points: winter.iter().map(|w| (w.0, w.3)).collect(),
        colour: grey,
    }];
    let mut files = vec!["periodic_timing.svg".to_string()];
    plot::timing_figure(
        &out.join(&files[0]),
        "The periodic step's timing, predicted (MODEL.md section 9)",
        (&times, &scatter_times),
        (&duty, &scatter_duty),
    )?;
    // The periodic variant closest to the WBDS cadences, near 1.1 m/s.
    let error = |i: usize| {
        summary["variants"][i]["against"]["wbds_young_treadmill"]["cadence_rel_rmse"]
            .as_f64()
            .unwrap_or(f64::INFINITY)
    };
    let Some((_, run)) = periodic.iter().min_by(|a, b| error(a.0).total_cmp(&error(b.0))) else {
        return Ok(files);
    };
    let name = run.name.clone().unwrap_or_default();
    let Some(p) = points
        .iter()
        .filter(|p| p["variant"] == name.as_str() && is_optimal(p))
        .min_by(|a, b| (cost_speed(a) - 1.1).abs().total_cmp(&(cost_speed(b) - 1.1).abs()))
    else {
        return Ok(files);
    };
    let (Some(e), Ok(walker)) = (re_evaluate(run, p), run.walker()) else {
        return Ok(files);
    };
    let Some(end) = e.step.periodic() else { return Ok(files) };
    let mut frames = swing_frames(&e, 5, "swing");
    let span = end.phase.path.landing_angle - end.phase.path.toe_off_angle;
    for k in 0..4 {
        let s = end.phase.sample(&walker, span * k as f64 / 3.0)?;
        frames.push(plot::StickFrame {
            label: format!("double support {:.3} s", s.time),
            q: s.path.q,
            foot_angle: Some(s.path.foot_angle),
        });
    }
    files.push("periodic_step.svg".into());
    plot::stick_figure(
        &out.join(&files[1]),
        &format!(
            "One whole periodic step of {name} at {:.2} m/s: swing, then double support (rear leg grey) to the next toe-off",
            cost_speed(p)
        ),
        &walker,
        &frames,
    )?;
    Ok(files)
}

/// `n` stick-figure frames evenly over the swing of `e`, captioned `"{caption} {t} s"`.
fn swing_frames(e: &gait_optim::gait::Evaluation, n: usize, caption: &str) -> Vec<plot::StickFrame> {
    (0..n)
        .filter_map(|k| {
            let t = e.gait.swing_time * k as f64 / (n - 1) as f64;
            Some(plot::StickFrame {
                label: format!("{caption} {t:.3} s"),
                q: e.step.shot.trajectory.at(t)?.0,
                foot_angle: None,
            })
        })
        .collect()
}

fn cost_speed(p: &Value) -> f64 {
    p["speed_m_s"].as_f64().unwrap_or(f64::NAN)
}

/// The step of an optimal sweep point, solved again from its design and rates.
fn re_evaluate(run: &RunFile, p: &Value) -> Option<gait_optim::gait::Evaluation> {
    let prob = problem(run, cost_speed(p)).ok()?;
    if let Some(r) = rates(p) {
        prob.warm_start(r);
    }
    prob.evaluate_gait(&design(p)?).ok()
}

fn summarise(
    loaded: &Loaded,
    variants: &[(usize, RunFile)],
    grid: &[f64],
    points: &[Value],
) -> Result<Value, GaitError> {
    let sets = data_sets();
    let mut curves = Vec::new();
    for (_, run) in variants {
        let name = run.name.clone().unwrap_or_default();
        let mine: Vec<&Value> = points.iter().filter(|p| p["variant"] == name.as_str()).collect();
        let curve = curve_of(&mine);
        curves.push((run, mine, curve));
    }
    // The speeds at which every variant has an optimal gait: errors there compare the
    // hypotheses on the same observations.
    let common: Vec<f64> = grid
        .iter()
        .copied()
        .filter(|&s| {
            curves
                .iter()
                .all(|(_, _, c)| c.iter().any(|p| p.0 == s && p.1.is_some()))
        })
        .collect();
    let mut summaries = Vec::new();
    for (run, mine, curve) in &curves {
        let restricted: Vec<CurvePoint> = curve
            .iter()
            .map(|p| (p.0, p.1.filter(|_| common.contains(&p.0))))
            .collect();
        summaries.push(VariantSummary {
            name: run.name.clone().unwrap_or_default(),
            model: ModelRecord::of(run)?,
            optimal_points: mine.iter().filter(|p| is_optimal(p)).count(),
            other_points: mine
                .iter()
                .filter(|p| !is_optimal(p))
                .map(|p| json!({"speed_m_s": p.get("speed_m_s"), "status": p.get("status")}))
                .collect(),
            against: sets.iter().map(|d| (d.name, compare(curve, d))).collect(),
            against_at_common_speeds: sets.iter().map(|d| (d.name, compare(&restricted, d))).collect(),
        });
    }
    Ok(json!({
        "provenance": Provenance::new("sweep", loaded),
        "speeds_m_s": grid,
        "common_speeds_m_s": common,
        "data_sets": sets.iter().map(|d| json!({"name": d.name, "citation": d.citation, "observations": d.observations.len()})).collect::<Vec<_>>(),
        "variants": summaries,
        "points": points,
    }))
}

/// The curve of a variant's points (in speed order): speed and, where the gait is optimal, its
/// step length (m), cadence (steps/min) and swing time (s).
pub fn curve_of(points: &[&Value]) -> Vec<CurvePoint> {
    points
        .iter()
        .map(|p| {
            let speed = p.get("speed_m_s").and_then(Value::as_f64).unwrap_or(f64::NAN);
            let get = |k: &str| p.get(k).and_then(Value::as_f64);
            let v = if is_optimal(p) {
                Some((get("step_length_m"), get("cadence_steps_min"), get("swing_time_s")))
            } else {
                None
            };
            (speed, v.and_then(|(a, b, c)| Some((a?, b?, c?))))
        })
        .collect()
}

fn csv(points: &[Value]) -> String {
    let cols = [
        "variant",
        "speed_m_s",
        "status",
        "step_length_m",
        "cadence_steps_min",
        "swing_time_s",
        "double_support_s",
        "swing_hip_speed_ratio",
        "cost_J_per_m",
        "cost_of_transport",
        "kkt_residual",
        "evaluations",
        // The periodic step's own quantities (empty for the other closures).
        "periodic/duty_factor",
        "periodic/push_off_force_N_m",
        "periodic/energy/push_off_J",
        "periodic/energy/toe_off_launch_J",
        "periodic/energy/balance_residual_J",
    ];
    let header: Vec<&str> = cols.iter().map(|c| c.rsplit('/').next().unwrap_or(c)).collect();
    let mut s = header.join(",") + ",active_constraints\n";
    for p in points {
        let cells: Vec<String> = cols
            .iter()
            .map(|c| match c.split('/').try_fold(p, |v, k| v.get(k)) {
                Some(Value::String(x)) => format!("\"{}\"", x.replace('"', "'")),
                Some(Value::Null) | None => String::new(),
                Some(v) => v.to_string(),
            })
            .collect();
        let active = p
            .get("active_constraints")
            .and_then(Value::as_array)
            .map(|a| a.iter().filter_map(Value::as_str).collect::<Vec<_>>().join(" "))
            .unwrap_or_default();
        s += &format!("{},{}\n", cells.join(","), active);
    }
    s
}

/// The summary as a printed table: per variant, the optimal points and the errors against each
/// data set.
pub fn render(summary: &Value) -> String {
    let variants = summary["variants"].as_array().cloned().unwrap_or_default();
    let width = variants
        .iter()
        .filter_map(|v| v["name"].as_str().map(str::len))
        .max()
        .unwrap_or(0)
        .max(7);
    let mut s = format!(
        "{:<width$} {:>7}  {:>22}  {:>12}  {:>18}\n",
        "variant", "optimal", "WBDS cadence RMSE (rel)", "step RMSE m", "Winter cadence err"
    );
    for v in &variants {
        let total =
            v["optimal_points"].as_u64().unwrap_or(0) + v["other_points"].as_array().map_or(0, |a| a.len() as u64);
        let w = &v["against"]["wbds_young_treadmill"];
        let f = |x: &Value, p: usize| x.as_f64().map_or("-".to_string(), |y| format!("{y:.p$}"));
        s += &format!(
            "{:<width$} {:>3}/{:<3}  {:>13} ({:>6})  {:>12}  {:>18}\n",
            v["name"].as_str().unwrap_or(""),
            v["optimal_points"],
            total,
            f(&w["cadence_rmse_steps_min"], 1),
            f(&w["cadence_rel_rmse"], 3),
            f(&w["step_length_rmse_m"], 3),
            f(&v["against"]["winter_table_a1"]["cadence_bias_steps_min"], 1),
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_passes_carry_the_point_time_limit() {
        for continuation in [false, true] {
            assert_eq!(pass_settings(continuation, Some(2.5)).time_limit_s, Some(2.5));
            assert_eq!(pass_settings(continuation, None).time_limit_s, None);
        }
        assert!(pass_settings(true, None).step_fractions.is_empty());
    }

    #[test]
    fn nearby_speeds_and_concurrent_writers_never_share_a_file() {
        let task = |speed: f64| Task {
            variant: 0,
            name: "v".into(),
            run: crate::runfile::parse("t.json", r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}}"#)
                .unwrap()
                .run,
            speed,
            key: String::new(),
        };
        let out = Path::new("/tmp/x");
        assert_ne!(point_file(out, &task(1.00001), 1), point_file(out, &task(1.00002), 1));
        let dir = std::env::temp_dir().join(format!("gaitopt-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("same.json");
        std::thread::scope(|s| {
            for i in 0..8 {
                let path = &path;
                s.spawn(move || write_atomic(path, &format!("{i}")).unwrap());
            }
        });
        assert!(std::fs::read_to_string(&path).unwrap().parse::<u32>().unwrap() < 8);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
