//! A run file's own observed `data_sets`: a lab's CSV, written here, is compared beside the
//! shipped data sets with the same metrics, and every bad cell is refused by line and column.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gaitopt-data-sets-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `gait sweep run.json --out out` in `dir` with `run` as the run file; the output.
fn sweep(dir: &Path, run: &str) -> std::process::Output {
    std::fs::write(dir.join("run.json"), run).unwrap();
    Command::new(env!("CARGO_BIN_EXE_gait"))
        .current_dir(dir)
        .args(["sweep", "run.json", "--out", "out"])
        .output()
        .unwrap()
}

fn run_with(data_sets: &str) -> String {
    format!(
        r#"{{"body": {{"height_m": 1.72, "mass_kg": 70.2}}, "anti_gravity": [0, 0.2, 0.7],
            "speeds_m_s": [1.0, 1.2, 1.4], "data_sets": {data_sets}}}"#
    )
}

#[test]
fn a_labs_csv_is_compared_like_the_shipped_data_sets() {
    let dir = temp("compare");
    // The predictions themselves, to build data sets with known errors from them.
    let out = sweep(&dir, &run_with("[]"));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: Value = serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).unwrap()).unwrap();
    let predicted: Vec<(f64, f64, f64)> = summary["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let n = |k: &str| p[k].as_f64().unwrap();
            (n("speed_m_s"), n("cadence_steps_min"), n("step_length_m"))
        })
        .collect();
    assert_eq!(predicted.len(), 3);
    // `exact` is what the model predicts; `offset` 10 steps/min faster with 5 % longer steps
    // and no step-length column in a subfolder, given with a comment line and a column the
    // comparison ignores.
    let exact: Vec<String> = predicted
        .iter()
        .map(|(v, c, l)| format!("{v},{c:.17},{l:.17}"))
        .collect();
    std::fs::write(
        dir.join("exact.csv"),
        format!("speed_m_s,cadence_steps_min,step_length_m\n{}\n", exact.join("\n")),
    )
    .unwrap();
    std::fs::create_dir_all(dir.join("lab")).unwrap();
    let offset: Vec<String> = predicted
        .iter()
        .enumerate()
        .map(|(i, (v, c, _))| format!("s{i},{v},{:.17},treadmill", c + 10.0))
        .collect();
    std::fs::write(
        dir.join("lab/offset.csv"),
        format!(
            "# our lab\nsubject,speed_m_s,cadence_steps_min,condition\n{}\n",
            offset.join("\n")
        ),
    )
    .unwrap();
    let out = sweep(
        &dir,
        &run_with(
            r#"[{"name": "exact", "csv": "exact.csv"},
                {"name": "offset", "csv": "lab/offset.csv", "citation": "Our lab (2026)"}]"#,
        ),
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: Value = serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).unwrap()).unwrap();
    let names: Vec<&str> = summary["data_sets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["wbds_young_treadmill", "winter_table_a1", "exact", "offset"]);
    assert_eq!(summary["data_sets"][3]["csv"], "lab/offset.csv");
    assert_eq!(summary["data_sets"][3]["citation"], "Our lab (2026)");
    assert_eq!(summary["data_sets"][2]["citation"], "exact.csv");
    let against = &summary["variants"][0]["against"];
    let n = |set: &str, k: &str| against[set][k].as_f64().unwrap_or(f64::NAN);
    assert_eq!(against["exact"]["compared"], 3);
    assert!(n("exact", "cadence_rmse_steps_min") < 1e-9, "{}", against["exact"]);
    assert!(n("exact", "step_length_rmse_m") < 1e-12, "{}", against["exact"]);
    assert!((n("offset", "cadence_bias_steps_min") + 10.0).abs() < 1e-9);
    assert!((n("offset", "cadence_rmse_steps_min") - 10.0).abs() < 1e-9);
    let mean: f64 = predicted.iter().map(|p| p.1 + 10.0).sum::<f64>() / 3.0;
    assert!((n("offset", "cadence_rel_rmse") - 10.0 / mean).abs() < 1e-12);
    assert!(
        against["offset"]["step_length_rmse_m"].is_null(),
        "no step-length column"
    );
    let report = std::fs::read_to_string(dir.join("out/REPORT.md")).unwrap();
    assert!(report.contains("## Against `offset` (the run's own data, 3 observations, `lab/offset.csv`)"));
    assert!(report.contains("| `base` | 3 | 0.000 | 0.0 | 0.000 | - |"), "{report}");
    assert!(
        report.contains("| `base` | 3 |") && report.contains("| -10.0 |"),
        "{report}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_data_sets_are_refused_naming_the_field_line_and_column() {
    let dir = temp("refused");
    let cases: [(&str, &str, &str); 8] = [
        (
            "speed_m_s,cadence_steps_min\n1.0,100\n1.2,fast\n",
            r#"[{"name": "lab", "csv": "lab.csv"}]"#,
            "data_sets[0].csv: lab.csv: line 3, column 2 (cadence_steps_min): `fast` is not a positive number",
        ),
        (
            "cadence_steps_min,speed_m_s\n100,-1.0\n",
            r#"[{"name": "lab", "csv": "lab.csv"}]"#,
            "line 2, column 2 (speed_m_s): `-1.0` is not a positive number",
        ),
        (
            "speed,cadence_steps_min\n1.0,100\n",
            r#"[{"name": "lab", "csv": "lab.csv"}]"#,
            "line 1: no `speed_m_s` column",
        ),
        (
            "speed_m_s,cadence_steps_min\n1.0,100,7\n",
            r#"[{"name": "lab", "csv": "lab.csv"}]"#,
            "line 2: 3 cells where the header has 2 columns",
        ),
        (
            "# only a header\nspeed_m_s,cadence_steps_min\n",
            r#"[{"name": "lab", "csv": "lab.csv"}]"#,
            "no data rows after the header (line 2)",
        ),
        (
            "speed_m_s,cadence_steps_min\n1.0,100\n",
            r#"[{"name": "lab", "csv": "missing.csv"}]"#,
            "data_sets[0].csv: cannot read missing.csv",
        ),
        (
            "speed_m_s,cadence_steps_min\n1.0,100\n",
            r#"[{"name": "winter_table_a1", "csv": "lab.csv"}]"#,
            "data_sets[0].name: `winter_table_a1` is already a data set's name",
        ),
        (
            "speed_m_s,cadence_steps_min\n1.0,100\n",
            r#"[{"name": "a", "csv": "lab.csv"}, {"name": "a", "csv": "lab.csv"}]"#,
            "data_sets[1].name: `a` is already a data set's name",
        ),
    ];
    for (csv, sets, expected) in cases {
        std::fs::write(dir.join("lab.csv"), csv).unwrap();
        let out = sweep(&dir, &run_with(sets));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(expected), "{sets} {csv:?}: {err}");
        assert!(
            !dir.join("out/summary.json").exists(),
            "nothing is solved before the refusal"
        );
    }
    // It belongs to the whole run: a variant may not set it.
    let run = r#"{"body": {"height_m": 1.72, "mass_kg": 70.2}, "speeds_m_s": [1.2],
                  "variants": [{"name": "a", "data_sets": []}]}"#;
    let out = sweep(&dir, run);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("variants[0].data_sets: a variant may not set it"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
