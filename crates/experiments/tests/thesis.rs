//! `gait thesis`: every verdict REPORT.md states follows from the numbers it reports, every
//! figure it embeds exists, and the physics behind the claims holds.

use gait_model::impact::HeelStrike;
use gait_model::shooting::CreepSettings;
use gait_model::step::{solve_step, Step};
use gait_model::walker::Walker;
use serde_json::Value;
use std::path::Path;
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

#[test]
fn the_report_states_what_the_numbers_say() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = std::env::temp_dir().join(format!("gaitopt-thesis-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = Command::new(env!("CARGO_BIN_EXE_gait"))
        .current_dir(&repo)
        .arg("thesis")
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    let v: Value = serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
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
