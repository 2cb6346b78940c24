//! `gait sweep`: every (variant, speed) point of a run file optimised in parallel, then a
//! continuation pass that re-solves each speed from its neighbours' gaits (optimal, or feasible
//! where the search ran out of iterations) and keeps the better.
//!
//! Points whose variants differ only in their cost (and the same speed) run one after the other
//! on one thread, and all but the first re-cost the first's screening grid instead of solving it
//! again ([`gait_optim::gait::ScreeningMemo`]): the dynamics of a screening design do not depend
//! on the cost, so the results are the same bit for bit.
//!
//! Each finished point is written at once (atomically) under `DIR/points/`, keyed by the tool
//! version, the variant's resolved run and the speed, so an interrupted sweep resumes where it
//! stopped. Both passes read only results of the pass before, so the output is byte-identical
//! whatever the number of threads. [`merge()`] joins the shards of `--shard K/N` runs; [`figures`]
//! draws a summary's figures.

pub mod figures;
pub mod finalise;
pub mod merge;
pub mod report;
pub mod timing;

pub use merge::merge;

use crate::error::GaitError;
use crate::optimize::problem;
use crate::output::{build, fnv1a, write_atomic};
use crate::provenance::TOOL;
use crate::record::OptimumRecord;
use crate::results::{Point, Summary};
use crate::runfile::{speeds, Loaded, RunFile, MAX_POINTS};
use finalise::{finalise, sweep_command, Ending};
use gait_optim::gait::{GaitState, ScreeningMemo};
use gait_optim::optimum::{optimize, OptimizeSettings};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nalgebra::DVector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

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
    /// Set from another thread to stop the sweep before its next point
    /// ([`GaitError::Interrupted`]); the points finished so far stay on disk.
    pub cancel: Option<Arc<AtomicBool>>,
    /// The screenings to share with other sweeps (a calibration's trials, whose runs differ
    /// only in a cost coefficient); `None` (the default): the sweep's own. Within it, the
    /// first pass of every point whose dynamics (its variant's run but for the cost, and its
    /// speed) match a point screened before re-costs that screening instead of solving it
    /// again (see [`ScreeningMemo`]).
    pub screening: Option<Arc<ScreeningMemo>>,
}

/// One point of the sweep to compute.
#[derive(Clone, Debug)]
struct Task {
    variant: usize,
    name: String,
    /// The variant's run, shared by its tasks (a copy each would repeat its speed list per
    /// speed).
    run: Arc<RunFile>,
    speed: f64,
    key: String,
    /// What decides the point's dynamics: its variant's run but for the cost, hashed.
    dynamics: String,
}

/// A point file: the key it was computed under and the point (`None`: the continuation pass
/// had no neighbour with a gait to start from, so nothing was solved).
#[derive(Serialize, Deserialize)]
struct PointFile {
    key: String,
    point: Option<Point>,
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
    // A grid's generated names can be long: the index keeps a shortened name unique.
    let safe: String = safe.chars().take(120).collect();
    out.join("points").join(format!("{index:05}-{safe}"))
}

/// A point's file: the speed written exactly (shortest round-trip form), so that no two speeds
/// share one.
fn point_file(out: &Path, t: &Task, pass: u8) -> PathBuf {
    variant_dir(out, t.variant, &t.name).join(format!("{}.pass{pass}.json", t.speed))
}

/// A finished point read back, if its file exists and carries `key`.
fn cached(path: &Path, key: &str) -> Option<Option<Point>> {
    let text = std::fs::read_to_string(path).ok()?;
    let file: PointFile = serde_json::from_str(&text).ok()?;
    (file.key == key).then_some(file.point)
}

fn store(path: &Path, key: &str, point: &Option<Point>) -> Result<(), GaitError> {
    let file = PointFile {
        key: key.to_string(),
        point: point.clone(),
    };
    let text = serde_json::to_string(&file).map_err(|e| GaitError::field("output", e.to_string()))?;
    write_atomic(path, &text)
}

/// Optimises one point; `neighbours` are points of nearby speeds with a gait (optimal or
/// max-iterations) to start from (the continuation pass) or empty (the first pass, with the
/// screening grid).
fn solve(t: &Task, neighbours: &[&Point], time_limit_s: Option<f64>, screening: &Arc<ScreeningMemo>) -> Point {
    let optimum = match problem(&t.run, t.speed) {
        Err(e) => OptimumRecord::failed(t.speed, &e.to_string()),
        Ok(p) => {
            let starts: Vec<DVector<f64>> = neighbours.iter().filter_map(|n| n.design()).collect();
            let mut state = GaitState::default();
            if let Some(r) = neighbours.iter().find_map(|n| n.initial_rates()) {
                state.warm_start(r);
            }
            // Only the first pass screens the grid, from a state of its own.
            if neighbours.is_empty() {
                let key = fnv1a(format!("{}|{:.12}", t.dynamics, t.speed).as_bytes());
                state.share_screening(Arc::clone(screening), key);
            }
            OptimumRecord::from(&optimize(
                &p,
                &mut state,
                &pass_settings(!neighbours.is_empty(), time_limit_s),
                &starts,
            ))
        }
    };
    Point {
        variant: t.name.clone(),
        pass: None,
        optimum,
    }
}

/// The optimiser's settings for a point: the screening grid in the first pass, only the
/// neighbours' gaits as starts in the continuation pass; the wall-clock limit in both (it is per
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

/// Variants with their index in the run file.
type Indexed = Vec<(usize, RunFile)>;

/// The tasks of the variants of `loaded` in shard `options.shard`, in variant then speed order.
fn tasks(loaded: &Loaded, grid: &[f64], out: &Path, options: &SweepOptions) -> Result<(Indexed, Vec<Task>), GaitError> {
    let (k, n) = options.shard.unwrap_or((1, 1));
    if n == 0 || k == 0 || k > n {
        return Err(GaitError::field("--shard", format!("{k}/{n}: K must lie in 1..=N")));
    }
    let variants: Vec<(usize, RunFile)> = loaded.variants()?.into_iter().filter(|(i, _)| i % n == k - 1).collect();
    // Counted before any point is made: the cap bounds the sweep's memory and its folders.
    let count = variants.len().saturating_mul(grid.len());
    if count > MAX_POINTS {
        return Err(GaitError::field(
            "speeds_m_s",
            format!(
                "{count} points ({} variants x {} speeds): one sweep solves at most {MAX_POINTS} (split it with --shard K/N)",
                variants.len(),
                grid.len()
            ),
        ));
    }
    let mut tasks = Vec::new();
    for (vi, run) in &variants {
        let name = run.name.clone().unwrap_or_else(|| format!("variant{vi}"));
        let canonical = serde_json::to_string(run).map_err(|e| GaitError::field("run", e.to_string()))?;
        // Everything that decides a point: the tool, the build, the variant's run, the speed and
        // the time limit (a point that failed a shorter limit is solved again under a longer
        // one, or none). The run is hashed once per variant.
        let variant_key = of_this_build(&canonical);
        let limit = options
            .point_time_limit_s
            .map_or(String::new(), |s| format!("|limit={s}"));
        std::fs::create_dir_all(variant_dir(out, *vi, &name)).map_err(|e| GaitError::io(out, e))?;
        let shared = Arc::new(run.clone());
        let dynamics = dynamics_key(run)?;
        for &speed in grid {
            let key = fnv1a(format!("{variant_key}|{speed:.12}{limit}").as_bytes());
            tasks.push(Task {
                variant: *vi,
                name: name.clone(),
                run: Arc::clone(&shared),
                speed,
                key,
                dynamics: dynamics.clone(),
            });
        }
    }
    Ok((variants, tasks))
}

/// The indices of `tasks` grouped by dynamics and speed, each group in task order, the groups in
/// the order of their first task.
fn shared_screenings(tasks: &[Task]) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut index: std::collections::HashMap<(&str, u64), usize> = std::collections::HashMap::new();
    for (i, t) in tasks.iter().enumerate() {
        let g = *index
            .entry((t.dynamics.as_str(), t.speed.to_bits()))
            .or_insert_with(|| {
                groups.push(Vec::new());
                groups.len() - 1
            });
        groups[g].push(i);
    }
    groups
}

/// What decides the dynamics of run `run`'s points (the walker, closure, heel strike, swing
/// actuation, integrator, ...): the run without its names and its cost, but with whether the
/// cost charges the anti-gravity work (a search measures that work only then), with the tool and
/// its build, hashed. Runs that differ only in their cost share it, so that their screenings
/// can be shared.
fn dynamics_key(run: &RunFile) -> Result<String, GaitError> {
    let mut value = serde_json::to_value(run).map_err(|e| GaitError::field("run", e.to_string()))?;
    if let Some(obj) = value.as_object_mut() {
        for field in [
            "name",
            "label",
            "description",
            "cost",
            "kuo_coefficient",
            "kuo_calibration",
            "hip_spring_coefficient",
            "hip_spring_calibration",
            "calibrate",
            "data_sets",
        ] {
            obj.remove(field);
        }
        let charged = run.cost.contains(&gait_optim::cost::CostTerm::AntiGravityWork);
        obj.insert(
            "cost_charges_anti_gravity_work".into(),
            serde_json::Value::Bool(charged),
        );
    }
    let text = serde_json::to_string(&value).map_err(|e| GaitError::field("run", e.to_string()))?;
    Ok(of_this_build(&text))
}

/// `text` hashed with the tool's version and build, so that no key outlives the code that made it.
fn of_this_build(text: &str) -> String {
    fnv1a(format!("{TOOL}|{}|{text}", build()).as_bytes())
}

fn progress_bar(len: usize) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(
        Some(len as u64),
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
    bar
}

fn stopped() -> GaitError {
    GaitError::field("sweep", "stopped before the end (--stop-after); run again to resume")
}

/// Runs the sweep of `loaded` into `out`, returning the summary (also written to
/// `out/summary.json`, with `out/points.csv`).
pub fn run(loaded: &Loaded, out: &Path, options: &SweepOptions) -> Result<Summary, GaitError> {
    let spec = loaded
        .run
        .speeds_m_s
        .as_ref()
        .ok_or_else(|| GaitError::field("speeds_m_s", "required by `gait sweep`"))?;
    let grid = speeds(spec).map_err(|r| GaitError::field("speeds_m_s", r))?;
    let (variants, tasks) = tasks(loaded, &grid, out, options)?;
    let screening = options.screening.clone().unwrap_or_default();
    let bar = progress_bar(2 * tasks.len());
    let computed = std::sync::atomic::AtomicUsize::new(0);
    let budget = options.stop_after.unwrap_or(usize::MAX);
    // One pass over every task; a task without starts in the continuation pass is not solved.
    // The points that share dynamics and speed go to one thread, one after the other, so that
    // the first screens and the others re-cost its screening.
    let groups = shared_screenings(&tasks);
    let pass = |n: u8, neighbours: &(dyn Fn(&Task) -> Vec<Point> + Sync)| -> Result<Vec<Option<Point>>, GaitError> {
        let solved = groups.par_iter().map(|group| {
            group
                .iter()
                .map(|&i| {
                    let t = &tasks[i];
                    let path = point_file(out, t, n);
                    let key = format!("{}-{n}", t.key);
                    if let Some(p) = cached(&path, &key) {
                        bar.inc(1);
                        return Ok((i, p));
                    }
                    if options.cancel.as_ref().is_some_and(|c| c.load(Ordering::SeqCst)) {
                        return Err(GaitError::Interrupted);
                    }
                    if computed.fetch_add(1, Ordering::SeqCst) >= budget {
                        return Err(stopped());
                    }
                    let nb = neighbours(t);
                    let p = (n == 1 || !nb.is_empty()).then(|| {
                        solve(
                            t,
                            &nb.iter().collect::<Vec<_>>(),
                            options.point_time_limit_s,
                            &screening,
                        )
                    });
                    store(&path, &key, &p)?;
                    bar.inc(1);
                    Ok((i, p))
                })
                .collect::<Result<Vec<_>, GaitError>>()
        });
        let mut points: Vec<Option<Point>> = vec![None; tasks.len()];
        for group in solved.collect::<Result<Vec<_>, GaitError>>()? {
            for (i, p) in group {
                points[i] = p;
            }
        }
        Ok(points)
    };
    let first: Vec<Point> = pass(1, &|_| Vec::new())?.into_iter().flatten().collect();
    if first.len() != tasks.len() {
        return Err(GaitError::field(
            "sweep",
            "a first-pass point file holds no point: delete DIR/points",
        ));
    }
    let index = |t: &Task, speed: f64| tasks.iter().position(|u| u.variant == t.variant && u.speed == speed);
    let neighbours = |t: &Task| -> Vec<Point> {
        let i = grid.iter().position(|&s| s == t.speed).unwrap_or(0);
        [i.checked_sub(1), Some(i + 1)]
            .iter()
            .flatten()
            .filter_map(|&j| grid.get(j))
            .filter_map(|&s| index(t, s))
            .map(|k| &first[k])
            .filter(|p| p.optimum.status.has_gait())
            .cloned()
            .collect()
    };
    let second = pass(2, &neighbours)?;
    bar.finish_and_clear();
    let points = first.iter().zip(second).map(|(a, b)| better_of(a, b)).collect();
    let ending = Ending {
        shard: options.shard,
        skip_figures: options.skip_figures,
        command: &sweep_command(options.point_time_limit_s),
    };
    finalise(loaded, &variants, &grid, points, out, &ending)
}

/// The better of a point's two passes: the continuation's if it is optimal and the first is not
/// or costs more (beyond rounding), or if neither is optimal and the continuation is a cheaper
/// gait (the best feasible gait found, as a user wants it); else the first's, so ties choose
/// deterministically. Its evaluations count both.
fn better_of(first: &Point, second: Option<Point>) -> Point {
    let spent = first.optimum.evaluations + second.as_ref().map_or(0, |b| b.optimum.evaluations);
    // Any gait is cheaper than none (whose cost is infinite).
    let cheaper = |b: &Point| !first.optimum.status.has_gait() || b.cost() < first.cost() - 1e-9 * first.cost().abs();
    let wins = |b: &Point| match (b.is_optimal(), first.is_optimal()) {
        (true, false) => true,
        (true, true) => cheaper(b),
        (false, false) => b.optimum.status.has_gait() && cheaper(b),
        (false, true) => false,
    };
    let mut chosen = match second {
        Some(b) if wins(&b) => Point { pass: Some(2), ..b },
        _ => Point {
            pass: Some(1),
            ..first.clone()
        },
    };
    chosen.optimum.evaluations = spent;
    chosen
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

    /// Runs that differ only in their names and cost share a dynamics key; a change of the
    /// model, of the closure or of whether the cost charges the anti-gravity work (which a
    /// search measures only then) gives another.
    #[test]
    fn only_runs_that_differ_in_their_cost_share_their_dynamics() {
        let key = |extra: &str| {
            let text = format!(r#"{{"body": {{"height_m": 1.75, "mass_kg": 70.0}}{extra}}}"#);
            dynamics_key(&crate::runfile::parse("t.json", &text).unwrap().run).unwrap()
        };
        let base = key(r#", "name": "a""#);
        assert_eq!(
            base,
            key(r#", "name": "b", "description": "other", "cost": ["heel_strike"]"#)
        );
        assert_eq!(
            base,
            key(r#", "cost": ["heel_strike", "kuo_swing"], "kuo_coefficient": 0.3"#)
        );
        assert_ne!(base, key(r#", "knee_friction": 0.02"#));
        assert_ne!(base, key(r#", "timing": {"closure": "hip-travel"}"#));
        assert_ne!(base, key(r#", "cost": ["heel_strike", "anti_gravity_work"]"#));
    }

    /// The points of one dynamics and speed form one group, in task order; the groups keep the
    /// order of their first points.
    #[test]
    fn points_that_can_share_a_screening_are_grouped() {
        let run = Arc::new(
            crate::runfile::parse("t.json", r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}}"#)
                .unwrap()
                .run,
        );
        let task = |variant: usize, dynamics: &str, speed: f64| Task {
            variant,
            name: format!("v{variant}"),
            run: Arc::clone(&run),
            speed,
            key: String::new(),
            dynamics: dynamics.into(),
        };
        let tasks = [
            task(0, "a", 1.0),
            task(0, "a", 1.1),
            task(1, "b", 1.0),
            task(2, "a", 1.0),
            task(2, "a", 1.1),
        ];
        assert_eq!(shared_screenings(&tasks), vec![vec![0, 3], vec![1, 4], vec![2]]);
    }

    #[test]
    fn nearby_speeds_never_share_a_file() {
        let task = |speed: f64| Task {
            variant: 0,
            name: "v".into(),
            run: Arc::new(
                crate::runfile::parse("t.json", r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}}"#)
                    .unwrap()
                    .run,
            ),
            speed,
            key: String::new(),
            dynamics: String::new(),
        };
        let out = Path::new("/tmp/x");
        assert_ne!(point_file(out, &task(1.00001), 1), point_file(out, &task(1.00002), 1));
    }

    #[test]
    fn the_continuation_wins_when_optimal_and_cheaper_or_the_cheaper_gait_without_an_optimum() {
        let point = |status: &str, cost: f64, evaluations: usize| {
            let mut optimum = OptimumRecord::failed(1.0, "");
            optimum.status = status.parse().unwrap();
            optimum.cost_per_m = Some(cost);
            optimum.evaluations = evaluations;
            Point {
                variant: "v".into(),
                pass: None,
                optimum,
            }
        };
        let first = point("optimal", 10.0, 5);
        let cheaper = better_of(&first, Some(point("optimal", 9.0, 3)));
        assert_eq!(
            (cheaper.pass, cheaper.cost(), cheaper.optimum.evaluations),
            (Some(2), 9.0, 8)
        );
        // A tie within rounding keeps the first pass, and so does a non-optimal continuation.
        assert_eq!(better_of(&first, Some(point("optimal", 10.0 - 1e-12, 3))).pass, Some(1));
        assert_eq!(better_of(&first, Some(point("max-iterations", 1.0, 3))).pass, Some(1));
        // Without an optimum in either pass, the cheaper gait is the better, and any gait beats
        // none.
        let stalled = point("max-iterations", 10.0, 5);
        assert_eq!(better_of(&stalled, Some(point("max-iterations", 9.0, 3))).pass, Some(2));
        assert_eq!(
            better_of(&stalled, Some(point("max-iterations", 11.0, 3))).pass,
            Some(1)
        );
        let mut infeasible = point("infeasible: no step reduces the violation", 10.0, 5);
        infeasible.optimum.cost_per_m = None;
        assert_eq!(
            better_of(&infeasible, Some(point("max-iterations", 11.0, 3))).pass,
            Some(2)
        );
        assert_eq!(better_of(&stalled, Some(infeasible.clone())).pass, Some(1));
        let none = better_of(&first, None);
        assert_eq!((none.pass, none.optimum.evaluations), (Some(1), 5));
    }
}
