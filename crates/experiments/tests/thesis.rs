//! `gait thesis`: every verdict REPORT.md states follows from the numbers it reports, every
//! figure it embeds exists, and the physics behind the claims holds.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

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
    let dominant = |l: &Value| {
        let hs = l["heel_strike_J"].as_f64().unwrap();
        hs > l["knee_lock_J"].as_f64().unwrap() && hs > l["friction_J"].as_f64().unwrap()
    };
    let heel_dominant = dominant(&r["ledger_free"]) && dominant(&r["ledger_improved"]);
    let launch = r["ledger_improved"]["swing_launch_J"].as_f64().unwrap();
    let expected = [
        ("k_flattens", flattens),
        ("shank_k_tames", shank_tames),
        ("heel_strike_dominant", heel_dominant),
        ("initial_energy_9J", (launch - 9.0).abs() <= 3.6),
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
