//! `gait thesis`: every verdict REPORT.md states follows from the numbers it reports, every
//! figure it embeds exists, and the physics behind the claims holds.

use gait_model::impact::HeelStrike;
use gait_model::shooting::CreepSettings;
use gait_model::step::{solve_step, Step};
use gait_model::walker::Walker;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The swing of `experiments/thesis/NAME.json`, solved by the model crate alone.
fn solve(repo: &Path, name: &str) -> (Step, Walker) {
    let path = repo.join(format!("experiments/thesis/{name}.json"));
    let run = gait_experiments::runfile::load(path.to_str().unwrap()).unwrap().run;
    let walker = run.walker().unwrap();
    let deg = std::f64::consts::PI / 180.0;
    let v = |a: [f64; 3]| nalgebra::Vector3::new(a[0], a[1], a[2]) * deg;
    let boundary = gait_model::shooting::Boundary {
        start: v(run.toe_off_deg.unwrap()),
        target: v(run.heel_strike_deg.unwrap()),
        duration: run.swing_time_s.unwrap(),
    };
    let guess = run
        .initial_rates_guess_deg_s
        .map(v)
        .unwrap_or_else(|| boundary.straight_guess());
    let settings = run.shooting_settings().unwrap();
    let step = solve_step(
        &walker,
        &boundary,
        run.heel_strike,
        &guess,
        &settings,
        &CreepSettings::default(),
    )
    .unwrap();
    (step, walker)
}

/// Runs `gait thesis` into a fresh folder named by `tag`: the repository, the folder, REPORT.md
/// and results.json.
fn run_thesis(tag: &str) -> (PathBuf, PathBuf, String, Value) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = std::env::temp_dir().join(format!("gaitopt-thesis-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = Command::new(env!("CARGO_BIN_EXE_gait"))
        .current_dir(&repo)
        .args(["thesis", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    let v: Value = serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    (repo, out, report, v)
}

#[test]
fn the_report_states_what_the_numbers_say() {
    let (repo, out, report, v) = run_thesis("report");
    let r = &v["results"];

    // Every embedded figure was written.
    for line in report.lines().filter(|l| l.starts_with("![")) {
        let file = line.split('(').nth(1).unwrap().trim_end_matches(')');
        assert!(out.join(file).exists(), "missing {file}");
    }

    // Recompute each verdict from the reported numbers.
    let excess = |rows: &Value| -> Vec<f64> {
        rows.as_array()
            .unwrap()
            .iter()
            .map(|row| row[1]["excess_range_deg"].as_f64().unwrap())
            .collect()
    };
    let k_all = excess(&r["k_all"]);
    let flattens = k_all.windows(2).all(|w| w[1] <= w[0] + 1e-6) && k_all[k_all.len() - 1] < k_all[0];
    let limbs = excess(&r["k_one_limb"]);
    let shank_tames = limbs[3] < limbs[0] && limbs[3] < limbs[1] && limbs[3] < limbs[2];
    // Four claims recomputed independently of the report: the two swings solved again here by
    // the model crate from the run files. The two about k sweeps are checked against the
    // report's own numbers above (a regression check: the sweeps are the report's).
    let (free, improved) = (solve(&repo, "free"), solve(&repo, "improved"));
    let dominant = |s: &gait_model::step::Step| {
        let l = &s.ledger;
        l.heel_strike > l.knee_lock && l.heel_strike > l.friction
    };
    let peak_shank_rate = |s: &gait_model::step::Step| {
        let t = s.shot.trajectory.duration();
        (0..=1000)
            .map(|k| s.shot.trajectory.at(t * k as f64 / 1000.0).unwrap().1[2].abs())
            .fold(0.0, f64::max)
    };
    // The energy supplied at toe-off: the swing leg's kinetic energy relative to the hip.
    let w = improved.1.clone();
    let (q0, v0) = (improved.0.shot.boundary.start, improved.0.shot.initial_rates);
    let launch = w.chain.kinetic_energy_of(&[1, 2], &q0, &v0, Some(&w.hip_point()));
    // The Euclidean and the mass-weighted projection of the same double-support constraints.
    let before = improved.0.knee_lock.after;
    let q1 = improved.0.shot.end.q;
    let euclid = w.heel_strike(HeelStrike::ThesisEuclidean, &q1, &before).unwrap().loss;
    let physical = w.heel_strike(HeelStrike::DoubleSupport, &q1, &before).unwrap().loss;
    let expected = [
        ("k_flattens", flattens),
        ("shank_k_tames", shank_tames),
        ("shank_kick", peak_shank_rate(&free.0) > peak_shank_rate(&improved.0)),
        ("heel_strike_dominant", dominant(&free.0) && dominant(&improved.0)),
        ("initial_energy_9J", (launch - 9.0).abs() <= 3.6),
        ("euclidean_projection", (euclid - physical).abs() < 1e-6),
    ];
    let claims = r["claims"].as_array().unwrap();
    for (key, holds) in expected {
        let c = claims.iter().find(|c| c["key"] == key).unwrap();
        assert_eq!(c["holds"].as_bool().unwrap(), holds, "{key}");
        let row = report
            .lines()
            .find(|l| l.contains(c["claim"].as_str().unwrap()))
            .unwrap();
        assert!(
            row.contains(if holds { "**yes**" } else { "**no**" }),
            "REPORT.md says otherwise for {key}: {row}"
        );
    }

    // The physics behind the table: the ledgers close, the heel-strike models differ as stated.
    for l in [&r["ledger_free"], &r["ledger_improved"]] {
        assert!(l["closure_J"].as_f64().unwrap() < 1e-8);
    }
    let models = r["heel_strike_models"].as_array().unwrap();
    for m in models {
        let loss = m[2].as_f64().unwrap();
        if m[1] != "thesis-euclidean" {
            assert!(loss >= 0.0, "{m}");
        }
        if m[1] == "double-support" {
            assert!(m[3].as_f64().unwrap() < 1e-9, "double support stops the hip: {m}");
        }
    }
    assert!(report.contains("Table 1") && report.contains("Table 2") && report.contains("Table 3"));
    let _ = std::fs::remove_dir_all(&out);
}

/// The numbers of a `data/thesis/` table, row by row (the first column of Table 3 is a name).
fn thesis_csv(repo: &Path, file: &str) -> Vec<Vec<String>> {
    std::fs::read_to_string(repo.join("data/thesis").join(file))
        .unwrap()
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|c| c.trim().to_string()).collect())
        .collect()
}

#[test]
fn the_thesis_tables_stand_beside_ours_as_the_committed_csvs_give_them() {
    let (repo, out, report, v) = run_thesis("tables");
    let p = &v["results"]["published"];
    let num = |s: &str| s.parse::<f64>().unwrap();
    let two = |x: f64| format!("{x:.2}");

    // Table 1: every thesis shot as the CSV gives it, in results.json and in the report's row.
    let t1 = thesis_csv(&repo, "table1_shooting.csv");
    assert_eq!(p["table1_thesis"].as_array().unwrap().len(), t1.len());
    for (row, shot) in t1.iter().zip(p["table1_thesis"].as_array().unwrap()) {
        for j in 0..3 {
            assert_eq!(shot["initial_rates_deg_s"][j].as_f64().unwrap(), num(&row[1 + j]));
            assert_eq!(shot["final_angles_deg"][j].as_f64().unwrap(), num(&row[4 + j]));
        }
        let cells = format!(
            "| {} | {}, {}, {} | {}, {}, {} |",
            row[0],
            two(num(&row[1])),
            two(num(&row[2])),
            two(num(&row[3])),
            two(num(&row[4])),
            two(num(&row[5])),
            two(num(&row[6]))
        );
        assert!(report.contains(&cells), "the report lacks Table 1's row {cells}");
    }
    // Ours from the thesis's first guess reaches the heel-strike angles, and the same swing as
    // creeping does (Table 2's 0.40 s row): one solution found two ways.
    let ours = p["table1"].as_array().unwrap();
    assert!(p["table1_failure"].is_null());
    for j in 0..3 {
        // The same first guess (to the degree-radian round trip).
        assert!((ours[0]["initial_rates_deg_s"][j].as_f64().unwrap() - num(&t1[0][1 + j])).abs() < 1e-9);
    }
    let last = ours.last().unwrap();
    let target = [-22.02, 22.02, 22.02];
    for j in 0..3 {
        assert!((last["final_angles_deg"][j].as_f64().unwrap() - target[j]).abs() < 1e-6);
    }
    let creep = p["table2"].as_array().unwrap();
    let creep_040 = creep.iter().find(|r| r["swing_time_s"] == 0.4).unwrap();
    for j in 0..3 {
        let a = last["initial_rates_deg_s"][j].as_f64().unwrap();
        let b = creep_040["initial_rates_deg_s"][j].as_f64().unwrap();
        assert!(
            (a - b).abs() < 1e-5,
            "Table 1 and Table 2 disagree at 0.40 s: {a} vs {b}"
        );
    }

    // Table 2: the thesis's rows in results.json and in the report, ours beside them.
    let t2 = thesis_csv(&repo, "table2_creeping.csv");
    for (row, rates) in t2.iter().zip(p["table2_thesis"].as_array().unwrap()) {
        assert_eq!(rates["swing_time_s"].as_f64().unwrap(), num(&row[0]));
        let cells = format!(
            "| {} | {}, {}, {} |",
            two(num(&row[0])),
            two(num(&row[1])),
            two(num(&row[2])),
            two(num(&row[3]))
        );
        assert!(report.contains(&cells), "the report lacks Table 2's row {cells}");
    }
    assert_eq!(creep.len(), t2.len(), "ours covers the thesis's swing times");

    // Table 3: the thesis's rows; ours in the same terms, `remained` by the thesis's definition
    // and `initial` the ledger's launch energy.
    let t3 = thesis_csv(&repo, "table3_energy.csv");
    let keys = [
        "friction_loss_j",
        "knee_lock_loss_j",
        "heel_strike_loss_j",
        "remained_energy_j",
        "initial_energy_j",
    ];
    for (row, entry) in t3.iter().zip(p["table3_thesis"].as_array().unwrap()) {
        assert_eq!(entry[0].as_str().unwrap(), row[0]);
        for (j, k) in keys.iter().enumerate() {
            assert_eq!(entry[1][k].as_f64().unwrap(), num(&row[1 + j]));
        }
        let cells = format!(
            "| {}: thesis | {} |",
            row[0],
            row[1..].iter().map(|c| two(num(c))).collect::<Vec<_>>().join(" | ")
        );
        assert!(report.contains(&cells), "the report lacks Table 3's row {cells}");
    }
    let launch = [
        v["results"]["ledger_free"]["swing_launch_J"].as_f64().unwrap(),
        v["results"]["ledger_improved"]["swing_launch_J"].as_f64().unwrap(),
    ];
    for table in ["table3", "table3_transfer"] {
        for (i, entry) in p[table].as_array().unwrap().iter().enumerate() {
            let e = |k: &str| entry[1][k].as_f64().unwrap();
            assert_eq!(e("initial_energy_j"), launch[i]);
            let remained =
                e("initial_energy_j") - e("friction_loss_j") - e("knee_lock_loss_j") - e("heel_strike_loss_j");
            assert!((e("remained_energy_j") - remained).abs() < 1e-12);
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}
