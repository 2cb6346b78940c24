//! Every run-file field is read by some command, and docs/RUNFILE.md's table of which command
//! reads which field is true: each field is changed between two otherwise identical runs of
//! each command, and the command's result (its output without `provenance` and the resolved
//! model it echoes) must differ where the table says `reads`, be the same where it says `-`,
//! and be an error naming the field where it says `refused`. A field the schema accepts but no
//! command reads fails the test, as does a field missing from the table.

use gait_experiments::runfile::{self, RunFile};
use gait_experiments::{calibrate, fit, optimize, shoot, sweep};
use rayon::prelude::*;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const COMMANDS: [&str; 5] = ["shoot", "optimize", "sweep", "fit", "calibrate"];

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

/// A path inside the repository, absolute, as a JSON string.
fn file(relative: &str) -> Value {
    Value::String(repo().join(relative).to_string_lossy().into_owned())
}

/// The table in docs/RUNFILE.md, "Which command reads which field": field to its cell per
/// command.
fn table() -> BTreeMap<String, [String; 5]> {
    let doc = std::fs::read_to_string(repo().join("docs/RUNFILE.md")).unwrap();
    let section = doc
        .split("## Which command reads which field")
        .nth(1)
        .expect("docs/RUNFILE.md has the section `Which command reads which field`");
    let mut rows = BTreeMap::new();
    for line in section.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<String> = line
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().to_string())
            .collect();
        assert_eq!(cells.len(), 1 + COMMANDS.len(), "row {line}");
        let field = cells[0].trim_matches('`').to_string();
        let row: [String; 5] = std::array::from_fn(|i| cells[i + 1].clone());
        assert!(rows.insert(field, row).is_none(), "a field twice: {line}");
    }
    rows
}

/// A run each command accepts: a body, the thesis's improved swing, a swing for `shoot` and
/// `fit`, one speed for `optimize`, two for `sweep`, and for `calibrate` Kuo's term without its
/// coefficient and a coarse search.
fn base(command: &str) -> Value {
    let mut run = json!({
        "body": {"height_m": 1.72, "mass_kg": 70.2},
        "anti_gravity": [0.0, 0.2, 0.7],
        "hip_friction": 0.02,
        "knee_friction": 0.015,
        "toe_off_deg": [13.89, -7.19, -51.04],
        "heel_strike_deg": [-25.18, 20.86, 18.07],
        "swing_time_s": 0.386,
        "timing": {"closure": "hip-travel"},
    });
    let extra = match command {
        "optimize" => json!({"speed_m_s": 1.2}),
        "sweep" => json!({"speeds_m_s": [1.2, 1.3]}),
        "fit" => json!({"fit": {
            "swing": file("data/swing/winter_tableA1_swing_mean_resampled.csv"),
            "parameters": ["knee_friction"], "lower": [0.0], "upper": [20.0]
        }}),
        "calibrate" => json!({
            "speeds_m_s": [1.2, 1.3],
            "cost": ["heel_strike", "knee_lock", "friction", "kuo_swing"],
            "calibrate": {"coefficient_range": [0.1, 1.0], "scan_points": 3, "tolerance": 0.45}
        }),
        _ => json!({}),
    };
    for (k, v) in extra.as_object().unwrap() {
        run[k] = v.clone();
    }
    run
}

/// How `field` is changed for `command`: the fields set in both runs (the context that makes
/// the field mean something there), then its two values (`null`: left out). `None` for a field
/// this test does not know, which fails it.
fn change(field: &str, command: &str) -> Option<(Value, Value, Value)> {
    let thesis = json!(["heel_strike", "knee_lock", "friction"]);
    let with_term = |term: &str| json!(["heel_strike", "knee_lock", "friction", term]);
    let calibrating = command == "calibrate";
    // A given spring with its force-rate cost; under `calibrate` with Kuo's term as well, whose
    // coefficient is then the one calibrated, or the spring's.
    let sprung = || {
        let mut cost = with_term("hip_spring");
        if calibrating {
            cost.as_array_mut().unwrap().push(json!("kuo_swing"));
        }
        json!({"hip_spring_N_m_per_rad": 20.0, "cost": cost})
    };
    let kuo = if calibrating {
        sprung()
    } else {
        json!({"cost": with_term("kuo_swing")})
    };
    let fit_block = |parameter: &str| {
        json!({"swing": file("data/swing/winter_tableA1_swing_mean_resampled.csv"),
               "parameters": [parameter], "lower": [0.0], "upper": [20.0]})
    };
    let calibrate_block =
        |lowest: f64| json!({"coefficient_range": [lowest, 1.0], "scan_points": 3, "tolerance": 0.45});
    let none = json!({});
    Some(match field {
        "description" | "name" | "label" => (none, json!("a"), json!("b")),
        "body" => (
            none,
            json!({"height_m": 1.72, "mass_kg": 70.2}),
            json!({"height_m": 1.8, "mass_kg": 70.2}),
        ),
        "anti_gravity" => (none, json!([0.0, 0.2, 0.7]), json!([0.0, 0.3, 0.7])),
        "hip_friction" => (none, json!(0.02), json!(0.05)),
        "knee_friction" => (none, json!(0.015), json!(0.05)),
        "gravity_m_s2" => (none, json!(9.81), json!(9.7)),
        // The stance angles: the swing's boundary in `shoot`, the stance leg's in `fit`.
        "toe_off_deg" => (none, json!([13.89, -7.19, -51.04]), json!([14.5, -7.19, -51.04])),
        "heel_strike_deg" => (none, json!([-25.18, 20.86, 18.07]), json!([-24.5, 20.86, 18.07])),
        "swing_time_s" => (none, json!(0.386), json!(0.4)),
        // Near the converged rates (-103, 144, 76 deg/s): the same swing in fewer iterations.
        "initial_rates_guess_deg_s" => (none, Value::Null, json!([-100.0, 140.0, 80.0])),
        "heel_strike" => (none, json!("transfer"), json!("double-support")),
        "integrator" => (
            none,
            json!({"method": "adaptive", "tolerance": 1e-10}),
            json!({"method": "rk4", "step_s": 0.002}),
        ),
        "gradients" => (none, json!("exact"), json!("central-differences")),
        "speed_m_s" => (none, json!(1.2), json!(1.3)),
        "timing" => (
            none,
            json!({"closure": "hip-travel"}),
            json!({"closure": "fixed-fraction", "swing_fraction": 0.8}),
        ),
        "cost" if calibrating => (
            none,
            with_term("kuo_swing"),
            json!(["heel_strike", "friction", "kuo_swing"]),
        ),
        "cost" => (none, thesis, json!(["heel_strike", "friction"])),
        "kuo_coefficient" => (kuo, json!(0.1), json!(0.5)),
        "kuo_calibration" => (
            kuo,
            file("results/calibration/hip-travel/kuo.json"),
            file("results/calibration/fixed-fraction/kuo.json"),
        ),
        "swing_actuation" => (none, json!("passive"), json!("hip-spring")),
        "hip_spring_N_m_per_rad" => (none, json!(0.0), json!(20.0)),
        "hip_spring_coefficient" => (sprung(), json!(0.01), json!(1.0)),
        "hip_spring_calibration" => (
            sprung(),
            file("results/calibration/split-hip-spring/hip_spring.json"),
            file("results/calibration/hip-travel-hip-spring/hip_spring.json"),
        ),
        "parameters_from_fit" => (
            json!({"anti_gravity": null, "hip_friction": null, "knee_friction": null}),
            Value::Null,
            file("results/fit/fit.json"),
        ),
        "speeds_m_s" => (none, json!([1.2, 1.3]), json!([1.2, 1.35])),
        "variants" => (none, json!([]), json!([{"name": "b", "knee_friction": 0.05}])),
        "grid" => (none, Value::Null, json!({"knee_friction": [0.015, 0.05]})),
        "fit" if command == "fit" => (none, fit_block("knee_friction"), fit_block("hip_friction")),
        "fit" => (none, Value::Null, fit_block("hip_friction")),
        "calibrate" if calibrating => (none, calibrate_block(0.1), calibrate_block(0.2)),
        "calibrate" => (none, Value::Null, calibrate_block(0.2)),
        // Two labs' cadences at the run's speeds under one name, which `calibrate` calibrates on.
        "data_sets" => (
            if calibrating {
                let mut block = calibrate_block(0.1);
                block["data"] = json!("lab");
                json!({ "calibrate": block })
            } else {
                none
            },
            json!([{"name": "lab", "csv": lab_csv("a", [105.0, 108.0, 111.0])}]),
            json!([{"name": "lab", "csv": lab_csv("b", [95.0, 100.0, 105.0])}]),
        ),
        _ => return None,
    })
}

/// A data set's CSV with `cadences` (steps/min) at 1.2, 1.25 and 1.3 m/s, written to a
/// temporary file named for `name`; its absolute path as a JSON string.
fn lab_csv(name: &str, cadences: [f64; 3]) -> Value {
    let dir = std::env::temp_dir().join(format!("gaitopt-fields-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.csv"));
    let rows: Vec<String> = [1.2, 1.25, 1.3]
        .iter()
        .zip(cadences)
        .map(|(v, c)| format!("{v},{c}"))
        .collect();
    std::fs::write(&path, format!("speed_m_s,cadence_steps_min\n{}\n", rows.join("\n"))).unwrap();
    Value::String(path.to_string_lossy().into_owned())
}

/// `run` with `fields` set (`null`: removed).
fn with(mut run: Value, fields: &Value) -> Value {
    for (k, v) in fields.as_object().unwrap() {
        if v.is_null() {
            run.as_object_mut().unwrap().remove(k);
        } else {
            run[k] = v.clone();
        }
    }
    run
}

/// Removes what a result echoes of its input rather than computes from it: `provenance`, the
/// resolved `model` (also inside each variant), `calibrated_on`-style texts are kept.
fn result_only(mut v: Value) -> Value {
    if let Some(o) = v.as_object_mut() {
        o.remove("provenance");
        o.remove("model");
        for (_, child) in o.iter_mut() {
            *child = result_only(child.take());
        }
    } else if let Some(a) = v.as_array_mut() {
        for child in a.iter_mut() {
            *child = result_only(child.take());
        }
    }
    v
}

/// The result of `command` on `run` without its echoes, or the error's text.
fn outcome(command: &str, run: &Value, scratch: &Path) -> Result<Value, String> {
    let loaded = runfile::parse("t.json", &run.to_string()).map_err(|e| e.to_string())?;
    let _ = std::fs::remove_dir_all(scratch);
    let json = |v: Result<Value, String>| v.map(result_only);
    let value = |s: serde_json::Result<Value>| s.map_err(|e| e.to_string());
    // The single-model commands solve one model of the file, as the CLI's `--variant` chooses it.
    let single = || loaded.single(None, &[]).map_err(|e| e.to_string());
    match command {
        "shoot" => json(value(serde_json::to_value(
            shoot::run(&single()?).map_err(|e| e.to_string())?,
        ))),
        "optimize" => json(value(serde_json::to_value(
            optimize::run(&single()?, None).map_err(|e| e.to_string())?,
        ))),
        "sweep" => {
            let options = sweep::SweepOptions {
                skip_figures: true,
                ..Default::default()
            };
            json(value(serde_json::to_value(
                sweep::run(&loaded, scratch, &options).map_err(|e| e.to_string())?,
            )))
        }
        "fit" => json(value(serde_json::to_value(
            fit::run(&loaded, None, scratch).map_err(|e| e.to_string())?,
        ))),
        "calibrate" => json(value(serde_json::to_value(
            calibrate::run(&loaded, scratch).map_err(|e| e.to_string())?,
        ))),
        _ => unreachable!(),
    }
}

#[test]
fn every_run_file_field_is_read_by_the_commands_the_table_names_and_by_no_other() {
    let table = table();
    // The schema's fields: a parsed run serialised back lists every one.
    let parsed: RunFile = runfile::parse("t.json", &base("shoot").to_string()).unwrap().run;
    let schema: Vec<String> = serde_json::to_value(&parsed)
        .unwrap()
        .as_object()
        .unwrap()
        .keys()
        .cloned()
        .collect();
    let documented: Vec<String> = table.keys().cloned().collect();
    let mut sorted_schema = schema.clone();
    sorted_schema.sort();
    assert_eq!(
        sorted_schema, documented,
        "docs/RUNFILE.md's table against the schema's fields"
    );
    let scratch = std::env::temp_dir().join(format!("gaitopt-fields-{}", std::process::id()));
    // The two runs of each field and command: the base run with the field at two values.
    let runs = |field: &str, command: &str| -> [Value; 2] {
        let (context, a, b) = change(field, command)
            .unwrap_or_else(|| panic!("no change defined for the field `{field}`: add one to change()"));
        [a, b].map(|v| with(with(base(command), &context), &json!({ field: v })))
    };
    // Each field's two runs under each command, built once.
    let planned: BTreeMap<(&str, &str), [Value; 2]> = schema
        .iter()
        .flat_map(|field| COMMANDS.iter().map(move |command| (field.as_str(), *command)))
        .map(|(field, command)| ((field, command), runs(field, command)))
        .collect();
    let key = |command: &str, run: &Value| (command.to_string(), run.to_string());
    // Every distinct (command, run) solved once, in parallel: they are independent, and each
    // writes only into its own scratch folder.
    let jobs: BTreeMap<(String, String), &Value> = planned
        .iter()
        .flat_map(|((_, command), runs)| runs.iter().map(|run| (key(command, run), run)))
        .collect();
    let jobs: Vec<_> = jobs.into_iter().collect();
    let cache: BTreeMap<(String, String), Result<Value, String>> = jobs
        .into_par_iter()
        .enumerate()
        .map(|(k, ((command, text), run))| {
            let result = outcome(&command, run, &scratch.join(format!("{command}-{k}")));
            ((command, text), result)
        })
        .collect();
    let (mut wrong, mut seen_table) = (Vec::new(), Vec::new());
    for field in &schema {
        let row = &table[field];
        let mut observed = Vec::new();
        for (i, command) in COMMANDS.iter().enumerate() {
            let [ra, rb] = planned[&(field.as_str(), *command)]
                .each_ref()
                .map(|run| cache[&key(command, run)].clone());
            let seen = match (&ra, &rb) {
                (Ok(x), Ok(y)) if x == y => "-".to_string(),
                (Ok(_), Ok(_)) => "reads".to_string(),
                (Err(e), _) | (_, Err(e)) if e.contains(field.as_str()) => "refused".to_string(),
                (Err(e), _) | (_, Err(e)) => format!("failed: {e}"),
            };
            if seen != row[i] {
                wrong.push(format!(
                    "`{field}` in `gait {command}`: table says {}, seen {seen}",
                    row[i]
                ));
            }
            observed.push(seen);
        }
        // Free text is the one field no command reads: every output records it in its
        // provenance.
        if field != "description" && !observed.iter().any(|c| c == "reads") {
            wrong.push(format!("`{field}` is read by no command: refuse it or remove it"));
        }
        seen_table.push(format!("| `{field}` | {} |", observed.join(" | ")));
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(
        wrong.is_empty(),
        "docs/RUNFILE.md's table is wrong:\n{}\n\nas seen:\n{}",
        wrong.join("\n"),
        seen_table.join("\n")
    );
}
