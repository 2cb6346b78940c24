//! The `gait` command line as a user meets it: real processes, real files.

mod common;

use common::without_git;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn gait() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gait"))
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `gait ARGS` in `dir` and asserts that it succeeds.
fn run_in(dir: &Path, args: &[&str]) {
    let out = gait().current_dir(dir).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gaitopt-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn shoot_json_has_the_contract_fields_and_replays_the_target() {
    let out = gait()
        .current_dir(repo())
        .args(["shoot", "experiments/thesis-example.json", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["converged"], true);
    for k in [
        "initial_rates_deg_s",
        "final_angles_deg",
        "final_rates_deg_s",
        "rhs_evaluations",
        "newton_iterations",
    ] {
        assert!(!v[k].is_null(), "missing {k}");
    }
    for k in [
        "friction_J",
        "knee_lock_J",
        "heel_strike_J",
        "muscle_work_J",
        "closure_J",
        "initial_energy_J",
        "swing_leg_initial_kinetic_J",
    ] {
        assert!(v["ledger"][k].is_number(), "missing ledger.{k}");
    }
    let target = [-22.02, 22.02, 22.02];
    for (i, t) in target.iter().enumerate() {
        assert!((v["final_angles_deg"][i].as_f64().unwrap() - t).abs() < 1e-6);
    }
    // The thesis example needs creeping for the free swing, and its toe is below the ground.
    assert!(!v["creeping"].as_array().unwrap().is_empty());
    assert!(v["warnings"][0].as_str().unwrap().contains("below the ground"));
    assert_eq!(v["provenance"]["run_file"], "experiments/thesis-example.json");
    let text = gait()
        .current_dir(repo())
        .args(["shoot", "experiments/thesis-example.json"])
        .output()
        .unwrap();
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("Table 1") && text.contains("Table 2") && text.contains("Table 3"));
}

#[test]
fn the_provenance_names_the_git_commit_the_tool_was_built_from() {
    let out = gait()
        .current_dir(repo())
        .args(["shoot", "experiments/thesis-example.json", "--json"])
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    let git = |args: &[&str]| {
        let o = Command::new("git").arg("-C").arg(repo()).args(args).output().ok()?;
        o.status
            .success()
            .then(|| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let Some(head) = git(&["rev-parse", "HEAD"]) else {
        assert!(
            v["provenance"]["git"].is_null(),
            "a commit where there is no repository"
        );
        return;
    };
    assert_eq!(v["provenance"]["git"]["commit"], head.as_str());
    if git(&["status", "--porcelain", "--untracked-files=no"]).as_deref() == Some("") {
        assert_eq!(v["provenance"]["git"]["dirty"], false, "a clean tree built as dirty");
    }
    // The comparisons with committed results drop exactly that block and nothing else.
    let mut expected = v.clone();
    expected["provenance"].as_object_mut().unwrap().remove("git");
    let stripped: Value = serde_json::from_str(&without_git(&text)).unwrap();
    assert_eq!(stripped, expected);
}

#[test]
fn bad_run_files_fail_with_the_field_named() {
    let dir = temp("bad");
    let cases = [
        (
            r#"{"body": {"height_m": 1.75, "mass_kg": 70}, "toe_off_deg": [10, -9.4, -55], "heel_strike_deg": [-22, 22, 22], "swing_time_s": 0.4, "knee_friction": -1}"#,
            "knee_friction",
        ),
        (r#"{"body": {"height_m": 1.75, "mass_kg": 70}, "speed": 1.3}"#, "speed"),
        (
            r#"{"body": {"height_m": 1.75, "mass_kg": 70}, "anti_gravity": [0, 0, 1.5]}"#,
            "anti_gravity",
        ),
        (r#"{"body": {"height_m": 1.75}}"#, "mass_kg"),
    ];
    for (i, (text, field)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad{i}.json"));
        std::fs::write(&path, text).unwrap();
        let out = gait().args(["shoot", path.to_str().unwrap()]).output().unwrap();
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: ") && err.contains(field), "case {i}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "one readable line: {err}");
    }
}

#[test]
fn optimize_reports_a_status_and_exits_zero_where_no_gait_exists() {
    let dir = temp("opt");
    let path = dir.join("run.json");
    // With the Mochon-McMahon closure the free swing scuffs the ground at 1.3 m/s.
    std::fs::write(
        &path,
        r#"{"body": {"height_m": 1.72, "mass_kg": 70.2}, "timing": {"closure": "mochon-mcmahon"}}"#,
    )
    .unwrap();
    let out = gait()
        .args(["optimize", path.to_str().unwrap(), "--speed", "1.3", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(
        v["status"].as_str().unwrap().starts_with("infeasible"),
        "{}",
        v["status"]
    );
    assert!(v["step_length_m"].is_null());
    let out = gait()
        .args(["optimize", path.to_str().unwrap(), "--speed=-1"])
        .output()
        .unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("speed"));
}

const SMALL: &str = r#"{
  "body": { "height_m": 1.72, "mass_kg": 70.2 },
  "speeds_m_s": [0.05, 1.0, 1.2, 1.4],
  "variants": [
    {"name": "free", "timing": {"closure": "fixed-fraction", "swing_fraction": 0.8}},
    {"name": "improved", "anti_gravity": [0, 0.2, 0.7], "hip_friction": 0.02, "knee_friction": 0.015}
  ]
}"#;

/// `gait sweep run.json --out out` in `dir`, with `text` written as `run.json` and `threads` as
/// `RAYON_NUM_THREADS` (unset: `None`).
fn sweep_file(dir: &Path, text: &str, threads: Option<&str>, extra: &[&str]) -> std::process::Output {
    std::fs::write(dir.join("run.json"), text).unwrap();
    let mut command = gait();
    command
        .current_dir(dir)
        .args(["sweep", "run.json", "--out", "out"])
        .args(extra);
    if let Some(t) = threads {
        command.env("RAYON_NUM_THREADS", t);
    }
    command.output().unwrap()
}

fn sweep(dir: &Path, threads: &str, extra: &[&str]) -> std::process::Output {
    sweep_file(dir, SMALL, Some(threads), extra)
}

fn outputs(dir: &Path) -> (Vec<u8>, Vec<u8>) {
    (
        std::fs::read(dir.join("out/summary.json")).unwrap(),
        std::fs::read(dir.join("out/points.csv")).unwrap(),
    )
}

#[test]
fn sweep_is_byte_identical_on_one_and_two_threads_and_keeps_failed_points() {
    let (a, b) = (temp("t1"), temp("t2"));
    assert!(sweep(&a, "1", &[]).status.success());
    assert!(sweep(&b, "2", &[]).status.success());
    assert_eq!(outputs(&a), outputs(&b), "thread count changed the output");
    let v: Value = serde_json::from_slice(&outputs(&a).0).unwrap();
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 8, "every (variant, speed) point is recorded");
    let slow = &points[0];
    assert_eq!(slow["speed_m_s"], 0.05);
    assert_ne!(slow["status"], "optimal", "{slow}");
    assert!(
        slow["status"].as_str().unwrap().contains(':'),
        "a reason is given: {}",
        slow["status"]
    );
    assert!(points.iter().filter(|p| p["status"] == "optimal").count() >= 5);
    for k in ["cadence_rmse_steps_min", "cadence_rel_rmse", "step_length_rmse_m"] {
        assert!(
            v["variants"][1]["against"]["wbds_young_treadmill"][k].is_number(),
            "{k}"
        );
    }
    assert!(a.join("out/cadence.svg").exists() && a.join("out/stick_figure.svg").exists());
}

#[test]
fn an_interrupted_sweep_resumes_to_the_same_result() {
    let (clean, cut) = (temp("clean"), temp("cut"));
    assert!(sweep(&clean, "2", &[]).status.success());
    let stopped = sweep(&cut, "2", &["--stop-after", "3"]);
    assert!(!stopped.status.success(), "the stopped run says it did not finish");
    assert!(!cut.join("out/summary.json").exists());
    assert!(sweep(&cut, "2", &[]).status.success());
    assert_eq!(outputs(&clean), outputs(&cut));
}

#[test]
fn a_killed_sweep_resumes_to_the_same_result() {
    let (clean, killed) = (temp("kclean"), temp("killed"));
    assert!(sweep(&clean, "1", &[]).status.success());
    let run = killed.join("run.json");
    std::fs::write(&run, SMALL).unwrap();
    let mut child = gait()
        .current_dir(&killed)
        .env("RAYON_NUM_THREADS", "1")
        .args(["sweep", "run.json", "--out", "out"])
        .spawn()
        .unwrap();
    // Kill it as soon as some points are on disk (a real SIGKILL, mid-run).
    let points = killed.join("out/points");
    let start = std::time::Instant::now();
    loop {
        let n = walk(&points);
        if n >= 2 || start.elapsed().as_secs() > 60 {
            break;
        }
        if let Ok(Some(_)) = child.try_wait() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    // The kill must land mid-run: the process still running, some points but not all on disk.
    let running = matches!(child.try_wait(), Ok(None));
    child.kill().unwrap();
    let status = child.wait().unwrap();
    let on_disk = walk(&points);
    assert!(
        running && !status.success(),
        "the sweep finished before the kill ({status})"
    );
    assert!(
        !killed.join("out/summary.json").exists() && (2..2 * 8).contains(&on_disk),
        "{on_disk} point files: not mid-run"
    );
    assert!(sweep(&killed, "1", &[]).status.success());
    assert_eq!(outputs(&clean), outputs(&killed));
}

#[test]
fn a_point_past_its_time_limit_is_recorded_and_the_sweep_completes() {
    let dir = temp("limit");
    let out = sweep(&dir, "2", &["--point-time-limit", "1e-9"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&outputs(&dir).0).unwrap();
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 8);
    for p in points {
        assert!(
            p["status"].as_str().unwrap().starts_with("failed: time limit"),
            "{}",
            p["status"]
        );
    }
    // The limit is in the provenance, and in the points' cache key: resumed without it, the sweep
    // solves every point again instead of reusing the failures.
    assert_eq!(v["provenance"]["command"], "sweep --point-time-limit 0.000000001");
    let out = sweep(&dir, "2", &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&outputs(&dir).0).unwrap();
    assert_eq!(v["provenance"]["command"], "sweep");
    let failed = v["points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["status"].as_str().unwrap().starts_with("failed: time limit"))
        .count();
    assert_eq!(failed, 0);
}

#[test]
fn a_thread_count_beyond_the_cap_is_refused_naming_the_variable() {
    let dir = temp("threads");
    let out = sweep(&dir, "99999", &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("RAYON_NUM_THREADS") && err.contains("256"),
        "{err}"
    );
}

#[test]
fn a_sweep_over_more_points_than_the_cap_is_refused_before_it_starts() {
    let dir = temp("points");
    let speeds: Vec<String> = (0..6000).map(|i| format!("{:.4}", 0.5 + i as f64 * 1e-4)).collect();
    let variants: Vec<String> = (0..4)
        .map(|i| format!(r#"{{"name": "v{i}", "knee_friction": {}}}"#, i as f64 * 0.01))
        .collect();
    let run = format!(
        r#"{{"body": {{"height_m": 1.72, "mass_kg": 70.2}}, "speeds_m_s": [{}], "variants": [{}]}}"#,
        speeds.join(", "),
        variants.join(", ")
    );
    let out = sweep_file(&dir, &run, None, &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("24000 points") && err.contains("at most 20000"),
        "{err}"
    );
    assert!(!dir.join("out/points").exists(), "nothing is made before the check");
}

const GRID: &str = r#"{
  "body": { "height_m": 1.72, "mass_kg": 70.2 },
  "anti_gravity": [0.0, 0.2, 0.0],
  "speeds_m_s": [1.0, 1.3],
  "grid": { "anti_gravity[2]": [0.0, 0.7], "knee_friction": [0.0, 0.03] }
}"#;

#[test]
fn three_shards_merge_to_the_unsharded_sweep_byte_for_byte() {
    let dir = temp("shards");
    std::fs::write(dir.join("grid.json"), GRID).unwrap();
    let run = |args: &[&str]| run_in(&dir, args);
    run(&["sweep", "grid.json", "--out", "whole"]);
    for k in 1..=3 {
        run(&[
            "sweep",
            "grid.json",
            "--out",
            &format!("shard{k}"),
            "--shard",
            &format!("{k}/3"),
        ]);
    }
    run(&["merge", "shard1", "shard2", "shard3", "--out", "merged"]);
    for file in ["summary.json", "points.csv"] {
        let a = std::fs::read(dir.join("whole").join(file)).unwrap();
        let b = std::fs::read(dir.join("merged").join(file)).unwrap();
        assert!(a == b, "{file} differs between the unsharded and the merged sweep");
    }
    let v: Value = serde_json::from_slice(&std::fs::read(dir.join("whole/summary.json")).unwrap()).unwrap();
    assert_eq!(v["variants"].as_array().unwrap().len(), 4);
    assert_eq!(v["variants"][1]["name"], "anti_gravity[2]=0.0,knee_friction=0.03");
    // A missing shard is named, and shards of another run file are refused.
    let out = gait()
        .current_dir(&dir)
        .args(["merge", "shard1", "shard3", "--out", "bad"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("anti_gravity[2]=0.0,knee_friction=0.03"),
        "{err}"
    );
    std::fs::write(dir.join("other.json"), GRID.replace("1.3]", "1.4]")).unwrap();
    run(&["sweep", "other.json", "--out", "other", "--shard", "2/3"]);
    let out = gait()
        .current_dir(&dir)
        .args(["merge", "shard1", "other", "shard3", "--out", "bad"])
        .output()
        .unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("different sweeps"));
    let out = gait()
        .current_dir(&dir)
        .args(["sweep", "grid.json", "--out", "x", "--shard", "4/3"])
        .output()
        .unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--shard"));
}

#[test]
fn fitting_winters_swing_beats_the_free_pendulum() {
    let out = temp("fit");
    let run = gait()
        .current_dir(repo())
        .args(["fit", "experiments/fit-winter.json", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let v: Value = serde_json::from_slice(&std::fs::read(out.join("fit.json")).unwrap()).unwrap();
    let (fitted, free) = (
        v["residual_rms_deg"].as_f64().unwrap(),
        v["free_pendulum_rms_deg"].as_f64().unwrap(),
    );
    assert!(
        fitted.is_finite() && fitted < free,
        "fitted {fitted} deg vs free {free} deg"
    );
    let spec: Value =
        serde_json::from_slice(&std::fs::read(repo().join("experiments/fit-winter.json")).unwrap()).unwrap();
    let fit = &spec["fit"];
    for (i, name) in fit["parameters"].as_array().unwrap().iter().enumerate() {
        let x = v["parameters"][name.as_str().unwrap()]["value"].as_f64().unwrap();
        let (lo, hi) = (fit["lower"][i].as_f64().unwrap(), fit["upper"][i].as_f64().unwrap());
        assert!((lo..=hi).contains(&x), "{name} = {x} outside [{lo}, {hi}]");
    }
    assert!(out.join("fit.svg").exists());
    // The committed fit, which the canonical sweep's fitted variants read, is this one.
    assert_eq!(
        without_git(&std::fs::read_to_string(out.join("fit.json")).unwrap()),
        without_git(&std::fs::read_to_string(repo().join("results/fit/fit.json")).unwrap()),
        "results/fit/fit.json is stale: run `make fit`"
    );
}

fn walk(dir: &Path) -> usize {
    let Ok(rd) = std::fs::read_dir(dir) else { return 0 };
    rd.flatten()
        .map(|e| if e.path().is_dir() { walk(&e.path()) } else { 1 })
        .sum()
}

#[test]
fn calibrate_refuses_what_it_cannot_calibrate() {
    let dir = temp("calibrate");
    let cases = [
        (
            r#""cost": ["heel_strike"], "calibrate": {"coefficient_range": [0.1, 1]}"#,
            "kuo_swing",
        ),
        (
            r#""cost": ["heel_strike", "kuo_swing"], "calibrate": {"coefficient_range": [1, 0.1]}"#,
            "calibrate.coefficient_range",
        ),
        (
            r#""cost": ["heel_strike", "kuo_swing"], "calibrate": {"coefficient_range": [0.1, 1], "data": "mars"}"#,
            "calibrate.data",
        ),
        (
            r#""cost": ["heel_strike", "kuo_swing"], "kuo_coefficient": 1, "calibrate": {"coefficient_range": [0.1, 1]}"#,
            "kuo_coefficient",
        ),
        (r#""cost": ["heel_strike", "kuo_swing"]"#, "kuo_coefficient"),
    ];
    for (i, (fields, expected)) in cases.iter().enumerate() {
        let file = dir.join(format!("c{i}.json"));
        std::fs::write(
            &file,
            format!(r#"{{"body": {{"height_m": 1.75, "mass_kg": 70.0}}, "speeds_m_s": [1.2], {fields}}}"#),
        )
        .unwrap();
        let out = gait()
            .arg("calibrate")
            .arg(&file)
            .arg("--out")
            .arg(dir.join("out"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(expected), "case {i}: {err}");
        assert_eq!(err.lines().count(), 1, "one line: {err}");
    }
}

#[test]
fn shoot_runs_one_whole_periodic_step_that_balances_its_energy() {
    let out = gait()
        .current_dir(repo())
        .args(["shoot", "experiments/periodic-step.json", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let ds = &v["double_support"];
    let e = &ds["energy"];
    let (supplied, dissipated) = (e["supplied_J"].as_f64().unwrap(), e["dissipated_J"].as_f64().unwrap());
    assert!(supplied > 0.0 && (supplied - dissipated).abs() < 1e-7 * supplied, "{e}");
    // The step's speed is its length over its period, and the period is the swing plus T_ds.
    let (s, period, t_ds) = (
        ds["step_length_m"].as_f64().unwrap(),
        ds["step_period_s"].as_f64().unwrap(),
        ds["duration_s"].as_f64().unwrap(),
    );
    assert!((period - 0.40 - t_ds).abs() < 1e-12 && (ds["speed_m_s"].as_f64().unwrap() - s / period).abs() < 1e-12);
    // Continuity: double support ends at the swing's own stance rate.
    let rates = ds["stance_rates_deg_s"].as_array().unwrap();
    assert!((rates[1].as_f64().unwrap() - v["initial_rates_deg_s"][0].as_f64().unwrap()).abs() < 1e-6);
    // Samples run from heel strike (the rear foot flat, both feet loaded) to toe-off.
    let samples = ds["samples"].as_array().unwrap();
    assert_eq!(samples[0][0].as_f64().unwrap(), 0.0);
    assert!((samples.last().unwrap()[0].as_f64().unwrap() - t_ds).abs() < 1e-9);
    assert!(v["released_foot_vertical_velocity_m_s"].is_null());
    assert_eq!(v["model"]["heel_strike"], "onto-double-support");
}

#[test]
fn periodic_run_files_refuse_what_the_closure_cannot_honour() {
    let dir = temp("periodic-refusals");
    let body = r#""body": {"height_m": 1.72, "mass_kg": 70.2}"#;
    let cases = [
        (
            format!(r#"{{{body}, "timing": {{"closure": "periodic"}}, "heel_strike": "transfer"}}"#),
            "heel_strike",
        ),
        (format!(r#"{{{body}, "cost": ["push_off"]}}"#), "cost"),
        (
            format!(r#"{{{body}, "timing": {{"closure": "periodic", "swing_fraction": 0.8}}}}"#),
            "swing_fraction",
        ),
        (
            r#"{"body": {"thigh_length_m": 0.42, "shank_length_m": 0.49, "foot_length_m": 0.26,
            "stance_leg_mass_kg": 11.3, "upper_body_mass_kg": 47.6, "thigh_mass_kg": 7.02,
            "shank_mass_kg": 4.28, "stance_leg_com_from_hip_m": 0.38, "thigh_com_from_hip_m": 0.18,
            "shank_com_from_knee_m": 0.26, "stance_leg_inertia_kg_m2": 0.9, "thigh_inertia_kg_m2": 0.13,
            "shank_inertia_kg_m2": 0.13}, "timing": {"closure": "periodic"}}"#
                .to_string(),
            "body.stance_leg",
        ),
    ];
    for (i, (text, field)) in cases.iter().enumerate() {
        let path = dir.join(format!("run{i}.json"));
        std::fs::write(&path, text).unwrap();
        let out = gait()
            .arg("optimize")
            .arg(&path)
            .args(["--speed", "1.0"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(field), "case {i}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_absurd_point_time_limit_is_refused_not_a_panic() {
    let dir = temp("huge-limit");
    for limit in ["1e300", "inf", "0"] {
        let out = gait()
            .current_dir(repo())
            .args([
                "sweep",
                "experiments/thesis-example.json",
                "--point-time-limit",
                limit,
                "--out",
            ])
            .arg(&dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains("--point-time-limit") && !err.contains("panicked"),
            "{limit}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fits_that_cannot_identify_their_parameters_are_refused_not_a_panic() {
    let dir = temp("fit-refusals");
    let mut base: Value =
        serde_json::from_str(&std::fs::read_to_string(repo().join("experiments/fit-winter.json")).unwrap()).unwrap();
    // The copies are written elsewhere: the measured swing by its absolute path.
    let swing = repo().join("data/swing/winter_tableA1_swing_mean_resampled.csv");
    base["fit"]["swing"] = Value::String(swing.to_string_lossy().into_owned());
    let cases: [(&str, Value, &str); 4] = [
        (
            "none",
            serde_json::json!({"parameters": [], "lower": [], "upper": []}),
            "fit.parameters",
        ),
        (
            "twice",
            serde_json::json!({"parameters": ["knee_friction", "knee_friction"], "lower": [0, 0], "upper": [1, 1]}),
            "fit.parameters[1]",
        ),
        (
            "fixed",
            serde_json::json!({"parameters": ["knee_friction"], "lower": [0.5], "upper": [0.5]}),
            "fit.lower/upper",
        ),
        (
            "reversed",
            serde_json::json!({"parameters": ["knee_friction"], "lower": [1.0], "upper": [0.5]}),
            "fit.lower/upper",
        ),
    ];
    for (name, fit, field) in cases {
        let mut run = base.clone();
        for (k, v) in fit.as_object().unwrap() {
            run["fit"][k] = v.clone();
        }
        let path = dir.join(format!("{name}.json"));
        std::fs::write(&path, run.to_string()).unwrap();
        let out = gait()
            .current_dir(repo())
            .arg("fit")
            .arg(&path)
            .arg("--out")
            .arg(dir.join(name))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(field) && !err.contains("panicked"),
            "{name}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn merge_refuses_shards_of_other_builds_or_changed_linked_files() {
    let dir = temp("merge-linked");
    std::fs::write(dir.join("kuo.json"), r#"{"kuo_coefficient": 0.3}"#).unwrap();
    let run = GRID.replace(
        r#""speeds_m_s""#,
        r#""kuo_calibration": "kuo.json", "cost": ["heel_strike", "knee_lock", "friction", "kuo_swing"], "timing": {"closure": "hip-travel"}, "speeds_m_s""#,
    );
    std::fs::write(dir.join("run.json"), run).unwrap();
    let gait_in = |args: &[&str]| gait().current_dir(&dir).args(args).output().unwrap();
    for k in 1..=2 {
        let out = gait_in(&[
            "sweep",
            "run.json",
            "--out",
            &format!("s{k}"),
            "--shard",
            &format!("{k}/2"),
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    let shard: Value = serde_json::from_slice(&std::fs::read(dir.join("s1/summary.json")).unwrap()).unwrap();
    assert!(shard["shard"]["linked_files"]["kuo.json"].is_string() && shard["shard"]["build"].is_string());
    assert!(gait_in(&["merge", "s1", "s2", "--out", "ok"]).status.success());
    // The calibration changed after the shards were computed: the merged labels would lie.
    std::fs::write(dir.join("kuo.json"), r#"{"kuo_coefficient": 0.4}"#).unwrap();
    let out = gait_in(&["merge", "s1", "s2", "--out", "bad"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("linked files"), "{err}");
    // A shard of another build.
    std::fs::write(dir.join("kuo.json"), r#"{"kuo_coefficient": 0.3}"#).unwrap();
    let mut other = shard.clone();
    other["shard"]["build"] = Value::String("0000000000000000".into());
    std::fs::write(dir.join("s1/summary.json"), other.to_string()).unwrap();
    let out = gait_in(&["merge", "s1", "s2", "--out", "bad2"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("shard.build"), "{err}");
    // Points that do not belong to the run, or values no optimisation writes, are refused; so is
    // a merge into one of its shards.
    let tamper = |edit: &dyn Fn(&mut Value)| {
        let mut t = shard.clone();
        edit(&mut t);
        std::fs::write(dir.join("s1/summary.json"), t.to_string()).unwrap();
        let out = gait_in(&["merge", "s1", "s2", "--out", "bad3"]);
        assert!(!out.status.success());
        String::from_utf8_lossy(&out.stderr).to_string()
    };
    let err = tamper(&|t| t["points"][0]["speed_m_s"] = serde_json::json!(1.15));
    assert!(err.contains("off the run's speeds"), "{err}");
    let err = tamper(&|t| t["points"][0]["variant"] = serde_json::json!("stranger"));
    assert!(err.contains("stranger"), "{err}");
    let err = tamper(&|t| t["points"][0]["cadence_steps_min"] = serde_json::json!(1e300));
    assert!(err.contains("cadence_steps_min") && err.contains("1.000e300"), "{err}");
    std::fs::write(dir.join("s1/summary.json"), shard.to_string()).unwrap();
    let out = gait_in(&["merge", "s1", "s2", "--out", "s1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("--out") && err.contains("shards merged"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `gait optimize --json` of `run` at 1.2 m/s with `extra` arguments, parsed.
fn optimize_json(run: &str, extra: &[&str]) -> Value {
    let out = gait()
        .current_dir(repo())
        .args(["optimize", run, "--speed", "1.2", "--json"])
        .args(extra)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn set_gives_the_output_of_the_edited_run_file() {
    let dir = temp("set");
    let base = serde_json::json!({
        "body": {"height_m": 1.72, "mass_kg": 70.2},
        "hip_friction": 0.02,
        "knee_friction": 0.015,
        "timing": {"closure": "fixed-fraction", "swing_fraction": 0.8},
    });
    let mut edited = base.clone();
    edited["knee_friction"] = serde_json::json!(0.03);
    // `anti_gravity` is left at its default, [0, 0, 0], in the base file.
    edited["anti_gravity"] = serde_json::json!([0.0, 0.0, 0.6]);
    edited["body"]["height_m"] = serde_json::json!(1.8);
    edited["timing"] = serde_json::json!({"closure": "hip-travel"});
    let (base_file, edited_file) = (dir.join("base.json"), dir.join("edited.json"));
    std::fs::write(&base_file, base.to_string()).unwrap();
    std::fs::write(&edited_file, edited.to_string()).unwrap();
    let sets = [
        "knee_friction=0.03",
        "anti_gravity[2]=0.6",
        "body.height_m=1.8",
        "timing.closure=hip-travel",
    ];
    let args: Vec<&str> = sets.iter().flat_map(|s| ["--set", s]).collect();
    let mut by_set = optimize_json(base_file.to_str().unwrap(), &args);
    let mut by_file = optimize_json(edited_file.to_str().unwrap(), &[]);
    // The overrides are recorded; the run recorded is the edited one.
    assert_eq!(by_set["provenance"]["overrides"], serde_json::json!(sets));
    assert!(by_file["provenance"].get("overrides").is_none());
    assert_eq!(by_set["provenance"]["run"], edited);
    for v in [&mut by_set, &mut by_file] {
        let p = v["provenance"].as_object_mut().unwrap();
        p.remove("run_file");
        p.remove("overrides");
    }
    assert_eq!(by_set, by_file);
    assert_eq!(by_set["model"]["knee_friction"], 0.03);
    assert_eq!(by_set["model"]["timing"]["closure"], "hip-travel");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn variant_chooses_one_model_and_set_edits_it_after_the_variant() {
    let dir = temp("variant");
    let file = serde_json::json!({
        "body": {"height_m": 1.72, "mass_kg": 70.2},
        "anti_gravity": [0.0, 0.2, 0.7], "hip_friction": 0.02, "knee_friction": 0.015,
        "speeds_m_s": [1.1, 1.2],
        "variants": [
            {"name": "ff", "timing": {"closure": "fixed-fraction", "swing_fraction": 0.8}},
            {"name": "ht", "timing": {"closure": "hip-travel"}, "knee_friction": 0.03}
        ]
    });
    // What the variants are, written out: the base with each variant's fields laid over it.
    let mut ff = file.clone();
    ff.as_object_mut().unwrap().remove("variants");
    ff["timing"] = serde_json::json!({"closure": "fixed-fraction", "swing_fraction": 0.75});
    let mut ht = ff.clone();
    ht["timing"] = serde_json::json!({"closure": "hip-travel"});
    ht["knee_friction"] = serde_json::json!(0.03);
    for (name, run) in [("run", &file), ("ff", &ff), ("ht", &ht)] {
        std::fs::write(dir.join(format!("{name}.json")), run.to_string()).unwrap();
    }
    let path = |name: &str| dir.join(format!("{name}.json")).to_string_lossy().into_owned();
    // Without --variant the file is refused, with its variants' names.
    let out = gait()
        .args(["optimize", &path("run"), "--speed", "1.1"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("--variant") && stderr.contains("(ff, ht)"),
        "{stderr}"
    );
    // A --set that the other variant could not take (hip-travel has no swing fraction) edits the
    // chosen one, after its own fields: the same as the file that says so.
    let result = |args: &[&str]| {
        let mut v = optimize_json(args[0], &args[1..]);
        let p = v["provenance"].as_object_mut().unwrap();
        let variant = p.remove("variant");
        for k in ["run_file", "run", "overrides"] {
            p.remove(k);
        }
        (v, variant)
    };
    let (chosen, variant) = result(&[&path("run"), "--variant", "ff", "--set", "timing.swing_fraction=0.75"]);
    assert_eq!(variant, Some(serde_json::json!("ff")));
    assert_eq!(chosen, result(&[&path("ff")]).0);
    let (chosen, _) = result(&[&path("run"), "--variant", "ht"]);
    assert_eq!(chosen, result(&[&path("ht")]).0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_readme_examples_run_from_any_folder_the_linked_files_read_from_the_run_files_folder() {
    // The README's one-hypothesis commands (a variant linking a calibration file, with `--set`)
    // and the fit (its measured swing linked), from a folder that is not the repository's root:
    // the same results as from the root.
    let elsewhere = temp("elsewhere");
    let root = repo().canonicalize().unwrap();
    let file = |f: &str| root.join(f).to_string_lossy().into_owned();
    let strip = |mut v: Value| {
        v["provenance"].as_object_mut().unwrap().remove("run_file");
        v
    };
    let optimal = file("experiments/optimal-gait.json");
    let args = [
        "optimize",
        &optimal,
        "--variant",
        "improved.thesis+kuo.fixed-fraction",
        "--speed",
        "1.3",
        "--set",
        "knee_friction=0.05",
        "--json",
    ];
    let run = |dir: &Path, args: &[&str]| {
        let out = gait().current_dir(dir).args(args).output().unwrap();
        assert!(
            out.status.success(),
            "{args:?} in {dir:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        strip(serde_json::from_slice(&out.stdout).unwrap())
    };
    let there = run(&elsewhere, &args);
    assert_eq!(there, run(&root, &args));
    assert_eq!(there["model"]["knee_friction"], 0.05);
    assert_eq!(
        there["model"]["kuo_calibration"],
        "../results/calibration/fixed-fraction/kuo.json"
    );
    let fit = file("experiments/fit-winter.json");
    let out = |dir: &Path| {
        let o = dir.join("fit-out");
        let args = ["fit", fit.as_str(), "--out", o.to_str().unwrap()];
        let done = gait().current_dir(dir).args(args).output().unwrap();
        assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
        let v: Value = serde_json::from_str(&std::fs::read_to_string(o.join("fit.json")).unwrap()).unwrap();
        let _ = std::fs::remove_dir_all(&o);
        strip(v)
    };
    let fitted = out(&elsewhere);
    assert_eq!(fitted["swing"], "../data/swing/winter_tableA1_swing_mean_resampled.csv");
    let other = temp("elsewhere-too");
    assert_eq!(fitted, out(&other));
    for d in [elsewhere, other] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn threads_sets_the_sweeps_workers_and_changes_no_result() {
    let dir = temp("threads");
    let run = r#"{"body": {"height_m": 1.72, "mass_kg": 70.2}, "anti_gravity": [0.0, 0.2, 0.7],
        "hip_friction": 0.02, "knee_friction": 0.015, "speeds_m_s": [1.0, 1.1, 1.2, 1.3]}"#;
    std::fs::write(dir.join("run.json"), run).unwrap();
    run_in(&dir, &["sweep", "run.json", "--out", "one", "--threads", "1"]);
    run_in(&dir, &["--threads", "2", "sweep", "run.json", "--out", "two"]);
    let summary = |d: &str| std::fs::read_to_string(dir.join(d).join("summary.json")).unwrap();
    assert_eq!(summary("one"), summary("two"));
    for bad in ["0", "257", "many"] {
        let out = gait()
            .current_dir(&dir)
            .args(["sweep", "run.json", "--out", "x", "--threads", bad])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && stderr.contains("--threads"),
            "--threads {bad}: {stderr}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_set_exits_non_zero_naming_the_field() {
    for (set, named) in [
        ("knee_frictio=0.05", "knee_frictio"),
        ("knee_friction=abc", "knee_friction"),
        ("knee_friction=-1", "knee_friction"),
        ("anti_gravity[7]=0.5", "anti_gravity[7]"),
        ("toe_off_deg=[1, 2]", "toe_off_deg"),
        ("knee_friction", "--set knee_friction"),
    ] {
        let file = "experiments/thesis-example.json";
        for args in [
            vec!["shoot", file, "--set", set],
            vec!["optimize", file, "--speed", "1.2", "--set", set],
        ] {
            let out = gait().current_dir(repo()).args(&args).output().unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{args:?} should fail");
            assert!(stderr.contains(named), "{args:?}: `{stderr}` does not name {named}");
        }
    }
}

#[test]
fn shards_whose_variants_link_different_files_merge_to_the_unsharded_sweep() {
    // Only the second variant links a calibration: each shard must still record the same files.
    let dir = temp("linked-shards");
    std::fs::write(dir.join("kuo.json"), r#"{"kuo_coefficient": 0.2}"#).unwrap();
    let run_file = r#"{
        "body": {"height_m": 1.72, "mass_kg": 70.2},
        "anti_gravity": [0.0, 0.2, 0.7], "hip_friction": 0.02, "knee_friction": 0.015,
        "speeds_m_s": [1.1, 1.2],
        "variants": [
            {"name": "plain"},
            {"name": "kuo", "cost": ["heel_strike", "knee_lock", "friction", "kuo_swing"], "kuo_calibration": "kuo.json"}
        ]
    }"#;
    std::fs::write(dir.join("run.json"), run_file).unwrap();
    let run = |args: &[&str]| run_in(&dir, args);
    run(&["sweep", "run.json", "--out", "whole"]);
    run(&["sweep", "run.json", "--out", "s1", "--shard", "1/2"]);
    run(&["sweep", "run.json", "--out", "s2", "--shard", "2/2"]);
    run(&["merge", "s1", "s2", "--out", "merged"]);
    for file in ["summary.json", "points.csv", "REPORT.md"] {
        let a = std::fs::read(dir.join("whole").join(file)).unwrap();
        let b = std::fs::read(dir.join("merged").join(file)).unwrap();
        assert!(a == b, "{file} differs between the unsharded and the merged sweep");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A reader that stops reading (`gait ... | head`) is no error and no panic: the output it did
/// not want is all that is lost.
#[test]
fn a_closed_output_pipe_is_not_a_panic() {
    let mut child = gait()
        .current_dir(repo())
        .args(["shoot", "experiments/thesis-example.json", "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Close the read end before the command writes anything.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && !err.contains("panicked"),
        "{:?}: {err}",
        out.status
    );
}

#[test]
fn a_sweep_owns_its_folder_removing_its_earlier_figures_and_naming_others() {
    let dir = temp("manifest");
    let run = |variants: &str| {
        let text = format!(
            r#"{{"body": {{"height_m": 1.72, "mass_kg": 70.2}}, "speeds_m_s": [1.0, 1.2], "variants": [{variants}]}}"#
        );
        sweep_file(&dir, &text, None, &[])
    };
    let two = r#"{"name": "a"}, {"name": "b", "knee_friction": 0.02}"#;
    assert!(run(two).status.success());
    assert!(dir.join("out/cost_b.svg").exists());
    std::fs::write(dir.join("out/notes.txt"), "mine").unwrap();
    let out = run(r#"{"name": "a"}"#);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        !dir.join("out/cost_b.svg").exists(),
        "the earlier sweep's figure of b is gone"
    );
    assert!(dir.join("out/cost_a.svg").exists());
    assert_eq!(std::fs::read_to_string(dir.join("out/notes.txt")).unwrap(), "mine");
    let printed = String::from_utf8_lossy(&out.stdout);
    assert!(
        printed.contains("warning:") && printed.contains("notes.txt"),
        "{printed}"
    );
}

#[test]
fn a_sweep_without_any_gait_writes_its_summary_and_report_and_succeeds() {
    // Mochon & McMahon's timing has no gait above 1.15 m/s: a legitimate outcome, not a failure.
    let dir = temp("no-gait");
    let run = r#"{"body": {"height_m": 1.72, "mass_kg": 70.2}, "speeds_m_s": [1.9, 2.0],
        "variants": [{"name": "a", "timing": {"closure": "mochon-mcmahon"}},
                     {"name": "b", "timing": {"closure": "mochon-mcmahon"}, "knee_friction": 0.01}]}"#;
    let out = sweep_file(&dir, run, None, &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).unwrap()).unwrap();
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 4);
    assert!(points.iter().all(|p| p["status"] != "optimal"));
    assert!(dir.join("out/REPORT.md").exists());
}

#[test]
fn the_thesis_command_reports_a_figure_it_has_nothing_to_draw_for_instead_of_failing() {
    // Under a tenth of a metre per second squared of gravity the free swing converges without
    // creeping: Figure 7 has no curve. Before, the whole command failed ("nothing to draw").
    let dir = temp("thesis-free");
    let mut free: Value =
        serde_json::from_str(&std::fs::read_to_string(repo().join("experiments/thesis/free.json")).unwrap()).unwrap();
    free["gravity_m_s2"] = serde_json::json!(0.1);
    std::fs::write(dir.join("free.json"), free.to_string()).unwrap();
    let improved = repo().join("experiments/thesis/improved.json");
    let out = gait()
        .current_dir(&dir)
        .args(["thesis", "--free", "free.json", "--improved"])
        .arg(&improved)
        .args(["--out", "out"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = std::fs::read_to_string(dir.join("out/REPORT.md")).unwrap();
    assert!(
        report.contains("*Figure 7: nothing to draw for this model.*"),
        "{report}"
    );
    assert!(!dir.join("out/fig7_creeping.svg").exists());
    assert!(dir.join("out/results.json").exists());
}

#[test]
fn the_committed_error_figure_ranks_the_hypotheses_as_the_report_does() {
    use gait_experiments::sweep::report;
    let read = |f: &str| std::fs::read_to_string(repo().join("results/optimal-gait").join(f)).unwrap();
    let summary: gait_experiments::results::Summary = serde_json::from_str(&read("summary.json")).unwrap();
    let rows = gait_experiments::plot::ranked_errors(&summary, "wbds_young_treadmill");
    assert!(rows.len() > 20 && rows.windows(2).all(|w| w[0].1 <= w[1].1));
    // The report's ranking, the variants with a compared observation.
    let ranked: Vec<String> = report::ranked(&summary)
        .into_iter()
        .filter(|&i| report::ranking_error(&summary, i).is_some())
        .map(|i| summary.variants[i].name.clone())
        .collect();
    let names: Vec<String> = rows.iter().map(|r| r.0.clone()).collect();
    assert_eq!(names, ranked);
    // The committed figure draws them top to bottom in that order: each label's y grows.
    let svg = read("errors.svg");
    let y_of = |name: &str| -> f64 {
        // plotters writes each label on a line of its own inside its <text>.
        let end = svg
            .find(&format!(">\n{name}\n</text>"))
            .unwrap_or_else(|| panic!("no label {name}"));
        let start = svg[..end].rfind("<text").unwrap();
        let tag = &svg[start..end];
        let y = tag.split(" y=\"").nth(1).unwrap();
        y[..y.find('"').unwrap()].parse().unwrap()
    };
    // It draws each variant's label.
    let label = |name: &str| summary.variants.iter().find(|v| v.name == name).unwrap().label.clone();
    let ys: Vec<f64> = names.iter().map(|n| y_of(&label(n))).collect();
    assert!(ys.windows(2).all(|w| w[0] < w[1]), "{names:?} at {ys:?}");
}
