//! The committed canonical results are what the code produces today.

mod common;

use common::without_git;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `gait COMMAND RUN --out <fresh temporary folder named NAME>` in the repository and
/// returns the folder.
fn run_gait(command: &str, run: &str, name: &str) -> PathBuf {
    run_gait_with(command, run, name, &[])
}

/// [`run_gait`] with extra arguments (`--set FIELD=VALUE`).
fn run_gait_with(command: &str, run: &str, name: &str, extra: &[&str]) -> PathBuf {
    let out = std::env::temp_dir().join(format!("gaitopt-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_gait"))
        .current_dir(repo())
        .args([command, run, "--out"])
        .arg(&out)
        .args(extra)
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    out
}

#[test]
fn committed_optimal_gait_summary_is_reproduced() {
    let repo = repo();
    let out = run_gait("sweep", "experiments/optimal-gait.json", "canonical");
    for file in ["summary.json", "points.csv", "REPORT.md"] {
        let fresh = std::fs::read_to_string(out.join(file)).unwrap();
        let committed = std::fs::read_to_string(repo.join("results/optimal-gait").join(file)).unwrap();
        assert!(
            without_git(&fresh) == without_git(&committed),
            "results/optimal-gait/{file} is stale: run `make optimal-gait` and commit it"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// One variant of each timing closure and push-off, with and without the hip spring, Kuo's term
/// and a free swing: the variants `make test` sweeps again with central differences (about a
/// third of the canonical sweep's work; `make fuzz` sweeps them all), in the run file's order.
/// The sweep solves each variant on its own, so these points are the ones the whole sweep gives
/// them.
const DIFFERENCES_SUBSET: [&str; 7] = [
    "free.thesis.mochon-mcmahon",
    "improved.thesis.hip-travel",
    "improved.thesis+kuo.fixed-fraction",
    "improved.thesis.periodic",
    "improved.thesis.split",
    "improved.thesis+hip-spring.split.hip-spring",
    "improved.thesis+hip-spring.hip-travel.hip-spring",
];

#[test]
fn exact_gradients_give_one_variant_of_each_closure_the_same_status_and_optimum_as_central_differences() {
    let counts = compare_with_central_differences(Some(&DIFFERENCES_SUBSET));
    // Every speed of each variant compared.
    let speeds = committed_summary()["speeds_m_s"].as_array().unwrap().len();
    assert_eq!(counts.points, DIFFERENCES_SUBSET.len() * speeds);
    assert!(counts.optimal > 140, "{counts:?}");
    // The sprung split step at 2.0 m/s (docs/FINDINGS.md).
    assert!(counts.uncertified.len() <= 1, "{counts:?}");
    // `improved.thesis.split` at 0.6 m/s (docs/BENCHMARKS.md).
    assert!(counts.above_on_edge.len() <= 1, "{counts:?}");
}

/// The whole canonical sweep with central differences: about 180 CPU-s on top of `make test`'s
/// other checks, so `make fuzz` runs it.
#[test]
#[ignore = "minutes: run by `make fuzz`"]
fn exact_gradients_give_every_canonical_point_the_same_status_and_optimum_as_central_differences() {
    let counts = compare_with_central_differences(None);
    assert!(counts.points > 500);
    assert!(counts.optimal > 400, "{counts:?}");
    // Three since the path check tightened to 1e-6 (docs/FINDINGS.md): the fitted split step at
    // 1.9 m/s under both costs (one problem: their optima are the same) and the sprung split
    // step at 2.0 m/s.
    assert!(counts.uncertified.len() <= 3, "{counts:?}");
    assert!(counts.above_on_edge.len() <= 1, "{counts:?}");
}

/// What [`compare_with_central_differences`] counted.
#[derive(Debug)]
struct Comparison {
    /// Points compared.
    points: usize,
    /// Points both call optimal (the exact optimum no costlier than the differences').
    optimal: usize,
    /// Points only exact gradients took to a feasible gait (an optimum first).
    gained: usize,
    /// The same optimum, certified by the differences only.
    uncertified: Vec<String>,
    /// Exact above the differences' optimum on the toe-off reach edge.
    above_on_edge: Vec<String>,
}

/// Sweeps the canonical run file (only the variants `subset`, if given) with central differences
/// and compares each point with the committed sweep (exact gradients): at every point the same
/// status, or a feasible gait (an optimum first) where the differences found less; and at every
/// point both call optimal, the same optimum or a lower one.
fn compare_with_central_differences(subset: Option<&[&str]>) -> Comparison {
    let mut args = vec!["--set".to_string(), "gradients=central-differences".to_string()];
    let mut label = "canonical-differences".to_string();
    if let Some(names) = subset {
        let run = read_json(&repo().join("experiments/optimal-gait.json"));
        let chosen: Vec<serde_json::Value> = names
            .iter()
            .map(|n| {
                run["variants"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|v| v["name"] == *n)
                    .unwrap_or_else(|| panic!("no variant {n} in experiments/optimal-gait.json"))
                    .clone()
            })
            .collect();
        args.extend([
            "--set".to_string(),
            format!("variants={}", serde_json::Value::from(chosen)),
        ]);
        label.push_str("-subset");
    }
    let extra: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = run_gait_with("sweep", "experiments/optimal-gait.json", &label, &extra);
    let differences = read_json(&out.join("summary.json"));
    let exact = committed_summary();
    let b = differences["points"].as_array().unwrap().clone();
    let a: Vec<serde_json::Value> = exact["points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| subset.is_none_or(|names| names.iter().any(|n| p["variant"] == *n)))
        .cloned()
        .collect();
    assert_eq!(a.len(), b.len());
    let kind = |p: &serde_json::Value| p["status"].as_str().unwrap().split(':').next().unwrap().to_string();
    let mut counts = Comparison {
        points: a.len(),
        optimal: 0,
        gained: 0,
        uncertified: Vec::new(),
        above_on_edge: Vec::new(),
    };
    for (e, d) in a.iter().zip(&b) {
        let at = format!("{} at {} m/s", e["variant"], e["speed_m_s"]);
        assert_eq!((&e["variant"], &e["speed_m_s"]), (&d["variant"], &d["speed_m_s"]));
        // A feasible gait (optimum first) where the differences found less counts as gained.
        let rank = |k: &str| match k {
            "optimal" => 2,
            "max-iterations" => 1,
            _ => 0,
        };
        if rank(&kind(e)) > rank(&kind(d)) {
            counts.gained += 1;
            continue;
        }
        // The same optimum found by both, certified only by the differences: exact derivatives
        // whose double-support part is held to its dense output's accuracy can stop short of the
        // KKT tolerance at a split step's vertex (see `optimize`'s fallback). It must cost no
        // more than the differences' optimum, and stays rare.
        if (kind(e).as_str(), kind(d).as_str()) == ("max-iterations", "optimal") {
            let (ce, cd) = (e["cost_J_per_m"].as_f64().unwrap(), d["cost_J_per_m"].as_f64().unwrap());
            // On the toe-off reach edge the toe-off angles' derivative is unbounded and the two
            // searches stop at different points of the edge: there the exact one may end above
            // the differences' optimum, by at most 0.2 %, at one point (issue 30's speed work
            // moved `improved.thesis.split` at 0.6 m/s there, 0.10 % above; docs/BENCHMARKS.md).
            let on_edge = e["status"]
                .as_str()
                .unwrap()
                .contains("on the edge of the toe-off reach");
            if on_edge && (ce - cd) / cd > 1e-6 {
                assert!(
                    (ce - cd) / cd <= 2e-3,
                    "{at}: exact on the reach edge {ce} J/m, over 0.2 % above the differences' optimum {cd}"
                );
                counts.above_on_edge.push(at);
                continue;
            }
            assert!(
                (ce - cd) / cd <= 1e-6,
                "{at}: uncertified exact {ce} J/m above the differences' optimum {cd}"
            );
            counts.uncertified.push(at);
            continue;
        }
        assert_eq!(kind(e), kind(d), "{at}");
        if kind(e) == "optimal" {
            let (ce, cd) = (e["cost_J_per_m"].as_f64().unwrap(), d["cost_J_per_m"].as_f64().unwrap());
            assert!(
                (ce - cd) / cd <= 1e-6,
                "{at}: exact {ce} J/m above central differences' {cd}"
            );
            counts.optimal += 1;
        }
    }
    println!("{counts:?}");
    let _ = std::fs::remove_dir_all(&out);
    counts
}

/// Kuo's four calibrations (results/calibration/*/kuo.json) and the hip spring's two
/// (`hip_spring.json`, MODEL.md section 12), each with its run file, the run-file field that
/// links it and the coefficient's field.
const CALIBRATIONS: [(&str, &str, (&str, &str)); 6] = [
    (
        "experiments/calibrate-kuo-fixed-fraction.json",
        "results/calibration/fixed-fraction/kuo.json",
        KUO,
    ),
    (
        "experiments/calibrate-kuo-hip-travel.json",
        "results/calibration/hip-travel/kuo.json",
        KUO,
    ),
    (
        "experiments/calibrate-kuo-periodic.json",
        "results/calibration/periodic/kuo.json",
        KUO,
    ),
    (
        "experiments/calibrate-kuo-split.json",
        "results/calibration/split/kuo.json",
        KUO,
    ),
    (
        "experiments/calibrate-hip-spring-split.json",
        "results/calibration/split-hip-spring/hip_spring.json",
        HIP_SPRING,
    ),
    (
        "experiments/calibrate-hip-spring-hip-travel.json",
        "results/calibration/hip-travel-hip-spring/hip_spring.json",
        HIP_SPRING,
    ),
];
const KUO: (&str, &str) = ("kuo_calibration", "kuo_coefficient");
const HIP_SPRING: (&str, &str) = ("hip_spring_calibration", "hip_spring_coefficient");

/// `make test`'s check of every committed calibration without its whole search (280 CPU-s for
/// Kuo's four alone, so `make fuzz` runs the searches, below): the committed file is consistent
/// (its coefficient the best it tried, the canonical sweep's variant that links it using that
/// coefficient and measuring the same error), and the trials either side of the chosen
/// coefficient, the ones it had to beat, are reproduced by sweeping the calibration's run file
/// at their coefficients. The chosen coefficient's own trial is reproduced by the canonical
/// sweep (`committed_optimal_gait_summary_is_reproduced`), whose variant measures its error.
#[test]
fn committed_calibrations_agree_with_the_sweep_and_the_trials_either_side_are_reproduced() {
    let summary = committed_summary();
    for (run, committed_path, (link, field)) in CALIBRATIONS {
        let calibration = read_json(&repo().join(committed_path));
        check_committed_calibration(&summary, &calibration, committed_path, link, field);
        let trials = calibration["trials"].as_array().unwrap();
        let chosen = trials
            .iter()
            .position(|t| t["coefficient"] == calibration["coefficient"])
            .unwrap_or_else(|| panic!("{committed_path}: the chosen coefficient is among its trials"));
        // The trial at 0 is `without_term`, outside the searched range.
        let either_side = [chosen.checked_sub(1), Some(chosen + 1)]
            .into_iter()
            .flatten()
            .filter_map(|i| trials.get(i))
            .filter(|t| t["coefficient"] != 0.0);
        let mut reproduced = 0;
        for trial in either_side {
            let c = trial["coefficient"].as_f64().unwrap();
            let set = format!("{field}={c:?}");
            let label = format!("{}-{c:?}", committed_path.replace('/', "-"));
            let out = run_gait_with("sweep", run, &label, &["--set", &set]);
            let swept = read_json(&out.join("summary.json"));
            let variant = &swept["variants"][0];
            let against = &variant["against"][calibration["data"].as_str().unwrap()];
            assert_eq!(
                (&against["cadence_rel_rmse"], &against["compared"], &variant["optimal_points"]),
                (&trial["cadence_rel_rmse"], &trial["compared"], &trial["optimal_points"]),
                "{committed_path}: the trial at {c} is stale: run `make calibrate` (then `make optimal-gait`) and commit"
            );
            reproduced += 1;
            let _ = std::fs::remove_dir_all(&out);
        }
        assert!(reproduced >= 1, "{committed_path}: no trial beside the chosen one");
    }
}

/// Kuo's four calibrations run again in full (about 280 CPU-s): `make fuzz` runs them.
#[test]
#[ignore = "minutes: run by `make fuzz`"]
fn committed_kuo_calibrations_are_reproduced_by_their_whole_search() {
    let summary = committed_summary();
    for (run, committed_path, (link, field)) in &CALIBRATIONS[..4] {
        reproduce_calibration(&summary, run, committed_path, link, field);
    }
}

/// The hip spring's two calibrations run again in full (a few minutes): `make fuzz` runs them.
#[test]
#[ignore = "minutes: run by `make fuzz`"]
fn committed_hip_spring_calibrations_are_reproduced_by_their_whole_search() {
    let summary = committed_summary();
    for (run, committed_path, (link, field)) in &CALIBRATIONS[4..] {
        reproduce_calibration(&summary, run, committed_path, link, field);
    }
}

/// The JSON file at `path`.
fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The committed canonical sweep's `summary.json`.
fn committed_summary() -> serde_json::Value {
    read_json(&repo().join("results/optimal-gait/summary.json"))
}

/// Runs the calibration `run` and checks that it reproduces the committed file
/// `committed_path` byte for byte (apart from the commit that built it), and that the file is
/// consistent with the committed canonical `summary` ([`check_committed_calibration`]).
fn reproduce_calibration(summary: &serde_json::Value, run: &str, committed_path: &str, link: &str, field: &str) {
    let file = Path::new(committed_path).file_name().unwrap();
    let out = run_gait("calibrate", run, &committed_path.replace('/', "-"));
    let fresh = std::fs::read_to_string(out.join(file)).unwrap();
    let committed = std::fs::read_to_string(repo().join(committed_path)).unwrap();
    assert!(
        without_git(&fresh) == without_git(&committed),
        "{committed_path} is stale: run `make calibrate` (then `make optimal-gait`) and commit"
    );
    check_committed_calibration(
        summary,
        &serde_json::from_str(&fresh).unwrap(),
        committed_path,
        link,
        field,
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// Checks that the calibration `calibration` (committed at `committed_path`) chose the best
/// coefficient it tried, and that the variant of the canonical sweep `summary` which links it
/// (run-file field `link`) uses its coefficient (`field`) and measures the same error.
fn check_committed_calibration(
    summary: &serde_json::Value,
    calibration: &serde_json::Value,
    committed_path: &str,
    link: &str,
    field: &str,
) {
    // The chosen coefficient is the best of every coefficient tried in the searched range (the
    // term switched off, coefficient 0, is outside it: reported as `without_term`).
    let best = calibration["cadence_rel_rmse"].as_f64().unwrap();
    for t in calibration["trials"].as_array().unwrap() {
        if t["coefficient"] == 0.0 {
            assert_eq!(t, &calibration["without_term"]);
            continue;
        }
        if let Some(r) = t["cadence_rel_rmse"].as_f64() {
            assert!(
                best <= r,
                "{committed_path}: trial {t} beats the chosen coefficient's {best}"
            );
        }
    }
    // What the data fix: the coefficients tried that fit as well as the chosen one, and whether
    // the term beats the model without it, both to the errors' resolution.
    let resolution = gait_experiments::calibrate::ERROR_RESOLUTION;
    let fitting: Vec<f64> = calibration["trials"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["coefficient"] != 0.0)
        .filter(|t| {
            t["cadence_rel_rmse"]
                .as_f64()
                .is_some_and(|e| (e - best).abs() <= resolution)
        })
        .map(|t| t["coefficient"].as_f64().unwrap())
        .collect();
    let range = [
        fitting.iter().copied().fold(f64::INFINITY, f64::min),
        fitting.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    ];
    assert_eq!(
        calibration["indistinguishable"],
        serde_json::json!(range),
        "{committed_path}: the coefficients that fit as well"
    );
    let without = calibration["without_term"]["cadence_rel_rmse"].as_f64();
    assert_eq!(
        calibration["term_needed"],
        serde_json::json!(without.is_none_or(|w| best < w - resolution)),
        "{committed_path}: whether the term beats the model without it"
    );
    let variant = summary["variants"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| {
            let (m, c) = (&v["model"], &calibration["model"]);
            // The run file links it from its own folder, experiments/.
            m[link] == format!("../{committed_path}").as_str()
                && [
                    "body",
                    "anti_gravity",
                    "hip_friction",
                    "knee_friction",
                    "timing",
                    "cost",
                    "heel_strike",
                    "swing_actuation",
                ]
                .iter()
                .all(|k| m[k] == c[k])
        })
        .unwrap_or_else(|| panic!("a canonical variant is the model calibrated in {committed_path}"));
    assert_eq!(variant["model"][field], calibration[field]);
    assert_eq!(calibration[field], calibration["coefficient"]);
    assert_eq!(
        variant["against"][calibration["data"].as_str().unwrap()]["cadence_rel_rmse"],
        calibration["cadence_rel_rmse"],
        "{committed_path}"
    );
}

#[test]
fn every_committed_periodic_optimum_repeats_at_its_speed_and_balances_its_energy() {
    let summary: serde_json::Value = committed_summary();
    let mut checked = 0;
    for p in summary["points"].as_array().unwrap() {
        if p["status"] != "optimal" || p["periodic"].is_null() {
            continue;
        }
        let f = |k: &str| p[k].as_f64().unwrap();
        let (v, s, t, t_ds) = (
            f("speed_m_s"),
            f("step_length_m"),
            f("swing_time_s"),
            f("double_support_s"),
        );
        assert!(
            (s / (t + t_ds) / v - 1.0).abs() <= 1e-9,
            "{} at {v}: speed",
            p["variant"]
        );
        let e = &p["periodic"]["energy"];
        let (supplied, dissipated) = (e["supplied_J"].as_f64().unwrap(), e["dissipated_J"].as_f64().unwrap());
        assert!(
            (supplied - dissipated).abs() <= 1e-8 * dissipated,
            "{} at {v}: {e}",
            p["variant"]
        );
        let duty = (t + 2.0 * t_ds) / (2.0 * (t + t_ds));
        assert!((p["periodic"]["duty_factor"].as_f64().unwrap() - duty).abs() < 1e-12);
        checked += 1;
    }
    // Ten periodic variants, each optimal over most of 0.6-1.35 m/s at least.
    assert!(checked >= 10 * 14, "only {checked} periodic optima");
}

#[test]
fn no_committed_periodic_optimum_has_a_foot_that_pulls_on_the_ground() {
    // MODEL.md section 11: both feet only push, in double support and at heel strike, and the
    // pre-emptive impulse is a push (>= 0) whose work is never negative. The bounds are the
    // SQP's constraint tolerance: the committed optima reach -6e-8 body weights and -3e-6 N s.
    let summary: serde_json::Value = committed_summary();
    let variants: std::collections::BTreeMap<&str, &serde_json::Value> = summary["variants"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| (v["name"].as_str().unwrap(), v))
        .collect();
    let (mut checked, mut split) = (0, 0);
    for p in summary["points"].as_array().unwrap() {
        let r = &p["periodic"];
        if p["status"] != "optimal" || r.is_null() {
            continue;
        }
        let label = format!("{} at {}", p["variant"], p["speed_m_s"]);
        for k in ["front_reaction_min_body_weights", "rear_reaction_min_body_weights"] {
            assert!(r[k].as_f64().unwrap() >= -1e-7, "{label}: {k} = {}", r[k]);
        }
        for i in r["heel_strike_impulses_N_s"].as_array().unwrap() {
            assert!(i.as_f64().unwrap() >= -1e-5, "{label}: heel-strike impulse {i} N s");
        }
        let (impulse, work) = (
            r["push_off_impulse_N_s"].as_f64().unwrap(),
            r["energy"]["pre_emptive_push_off_J"].as_f64().unwrap(),
        );
        assert!(
            impulse >= 0.0 && work >= 0.0,
            "{label}: impulse {impulse} N s, work {work} J"
        );
        let model = &variants[p["variant"].as_str().unwrap()]["model"];
        if model["timing"]["push_off"] == "split" {
            split += 1;
        } else {
            assert_eq!(
                (impulse, work),
                (0.0, 0.0),
                "{label}: an impulse after heel strike only"
            );
        }
        checked += 1;
    }
    assert!(
        checked > 150 && split > 80,
        "only {checked} periodic optima, {split} split"
    );
}

#[test]
fn no_committed_transfer_optimum_drives_the_released_foot_into_the_ground() {
    let summary: serde_json::Value = committed_summary();
    let mut checked = 0;
    for p in summary["points"].as_array().unwrap() {
        if let (Some("optimal"), Some(v)) = (p["status"].as_str(), p["released_foot_vertical_velocity_m_s"].as_f64()) {
            assert!(
                v >= -1e-7,
                "{} at {}: the released foot moves down at {v} m/s",
                p["variant"],
                p["speed_m_s"]
            );
            checked += 1;
        }
    }
    assert!(checked > 300, "only {checked} transfer optima");
}

/// The README's claim about the interior optimum with Kuo's term: a 5 x 5 grid of +-2 cm and
/// +-0.02 rad around the 1.1 m/s optimum of `improved.thesis+kuo-from-ff.hip-travel` is feasible
/// and costs more everywhere.
#[test]
fn the_interior_kuo_optimum_is_a_local_minimum_on_a_grid_around_it() {
    use gait_optim::sqp::ConstrainedProblem;
    let repo = repo();
    std::env::set_current_dir(&repo).unwrap();
    let loaded = gait_experiments::runfile::load("experiments/optimal-gait.json").unwrap();
    let name = "improved.thesis+kuo-from-ff.hip-travel";
    let run = loaded
        .variants()
        .unwrap()
        .into_iter()
        .find(|(_, r)| r.name.as_deref() == Some(name))
        .unwrap()
        .1;
    let summary = committed_summary();
    let point = summary["points"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["variant"] == name && p["speed_m_s"] == 1.1)
        .unwrap();
    assert_eq!(point["status"], "optimal");
    assert!(
        point["active_constraints"].as_array().unwrap().is_empty(),
        "not interior: {point}"
    );
    let design: Vec<f64> = point["design"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let problem = gait_experiments::optimize::problem(&run, 1.1).unwrap();
    let mut state = gait_optim::gait::GaitState::default();
    let best = point["cost_J_per_m"].as_f64().unwrap();
    for i in -2..=2 {
        for j in -2..=2 {
            if i == 0 && j == 0 {
                continue;
            }
            let x = nalgebra::DVector::from_vec(vec![design[0] + 0.01 * i as f64, design[1] + 0.01 * j as f64]);
            let p = problem.evaluate(&mut state, &x).unwrap();
            assert!(p.violation() == 0.0, "({i}, {j}) infeasible: {}", p.violation());
            assert!(
                p.objective > best,
                "({i}, {j}): {} J/m below the optimum's {best}",
                p.objective
            );
        }
    }
}
