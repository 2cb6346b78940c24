//! `gait optimize --mot`: one stride of the optimal gait as an OpenSim Storage file and a CSV
//! over % of the gait cycle, parsed back and checked against what the gait must satisfy: the
//! hip advances two step lengths per stride at the walking speed, each heel lands one step on
//! with a straight knee, no sole goes below the ground, and the left leg repeats the right half
//! a cycle later.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A parsed `.mot`: the header's `key=value` lines, the column names and the rows.
struct Storage {
    header: Vec<(String, String)>,
    columns: Vec<String>,
    rows: Vec<Vec<f64>>,
}

fn parse_mot(text: &str) -> Storage {
    let mut lines = text.lines();
    let mut header = Vec::new();
    for line in lines.by_ref() {
        if line == "endheader" {
            break;
        }
        if let Some((k, v)) = line.split_once('=') {
            header.push((k.to_string(), v.to_string()));
        }
    }
    let columns: Vec<String> = lines.next().unwrap().split('\t').map(str::to_string).collect();
    let rows = lines
        .map(|l| l.split('\t').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    Storage { header, columns, rows }
}

/// `gait optimize experiments/optimal-gait.json --variant VARIANT --speed 1.3 --json --mot`
/// into a fresh folder: the JSON report, the `.mot` and the CSV's text.
fn export(variant: &str, name: &str) -> (Value, String, String) {
    let dir = std::env::temp_dir().join(format!("gaitopt-stride-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_gait"))
        .current_dir(repo())
        .args([
            "optimize",
            "experiments/optimal-gait.json",
            "--variant",
            variant,
            "--speed",
            "1.3",
            "--json",
            "--mot",
        ])
        .arg(dir.join("stride.mot"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let mot = std::fs::read_to_string(dir.join("stride.mot")).unwrap();
    let csv = std::fs::read_to_string(dir.join("stride.csv")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    (report, mot, csv)
}

/// A sole's position from the hip `(x, y)` and the thigh and shank angles (deg from the downward
/// vertical, positive forward): MODEL.md section 1's chain.
fn sole(hip: (f64, f64), thigh: f64, shank: f64, lt: f64, ls: f64) -> (f64, f64) {
    let (a, b) = (thigh.to_radians(), shank.to_radians());
    (hip.0 + lt * a.sin() + ls * b.sin(), hip.1 - lt * a.cos() - ls * b.cos())
}

/// The files' numbers have 8 decimals: a few roundings of 5e-9 each.
const TOL: f64 = 5e-8;

fn check_stride(variant: &str, name: &str, double_support: &str) {
    let (report, mot, csv) = export(variant, name);
    assert_eq!(report["status"], "optimal", "{variant}");
    assert_eq!(report["stride"]["double_support"], double_support);
    let s = parse_mot(&mot);
    let get = |k: &str| s.header.iter().find(|(key, _)| key == k).map(|(_, v)| v.as_str());
    assert_eq!(get("version"), Some("1"));
    assert_eq!(get("inDegrees"), Some("yes"));
    assert_eq!(get("nRows"), Some(s.rows.len().to_string().as_str()));
    assert_eq!(get("nColumns"), Some(s.columns.len().to_string().as_str()));
    assert_eq!(get("gaitopt_variant"), Some(variant));
    assert_eq!(
        s.columns,
        [
            "time",
            "pelvis_tx",
            "pelvis_ty",
            "hip_flexion_r",
            "knee_angle_r",
            "hip_flexion_l",
            "knee_angle_l"
        ]
    );
    assert!(s.rows.iter().all(|r| r.len() == s.columns.len()));
    let n = s.rows.len() - 1;
    assert_eq!(n % 2, 0, "the half-cycle is a sample");
    // The CSV: the same instants over % of the gait cycle, knee flexion positive.
    let csv_rows: Vec<Vec<&str>> = csv
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(csv_rows.len(), s.rows.len());
    let body = &report["model"]["body"];
    let (lt, ls) = (
        body["thigh_length"].as_f64().unwrap(),
        body["shank_length"].as_f64().unwrap(),
    );
    let step = report["step_length_m"].as_f64().unwrap();
    let speed = report["speed_m_s"].as_f64().unwrap();
    let period = s.rows[n][0];
    let hip = |r: &Vec<f64>| (r[1], r[2]);
    for (r, c) in s.rows.iter().zip(&csv_rows) {
        let num = |i: usize| c[i].parse::<f64>().unwrap();
        assert!((num(0) - 100.0 * r[0] / period).abs() < 1e-6, "% of the cycle");
        assert!((num(5) + r[4]).abs() < TOL && (num(7) + r[6]).abs() < TOL, "knee signs");
        assert!(r[4] <= TOL && r[6] <= TOL, "a knee hyperextended: {r:?}");
        // No sole below the ground (the optimum's clearance constraint, 1e-6 m).
        for (thigh, knee) in [(r[3], r[4]), (r[5], r[6])] {
            let (_, y) = sole(hip(r), thigh, thigh + knee, lt, ls);
            assert!(y >= -1e-6, "a sole at {y} m at {} s", r[0]);
        }
        assert_eq!(c[8], if num(0) <= 50.0 { "stance" } else { c[8] });
    }
    // A stride is two steps at the walking speed, each step's period S / v.
    assert!((period - 2.0 * step / speed).abs() < TOL, "period {period} s");
    assert!((s.rows[n][1] - s.rows[0][1] - 2.0 * step).abs() < TOL);
    // Heel strikes at 0, 50 and 100 %: both knees straight, the hip midway between the feet,
    // the landing sole one step on from the last.
    for (k, front) in [(0, 0.0), (n / 2, step), (n, 2.0 * step)] {
        let r = &s.rows[k];
        assert!(r[4].abs() < TOL && r[6].abs() < TOL, "knees at heel strike: {r:?}");
        assert!((r[1] - (front - step / 2.0)).abs() < TOL, "hip at heel strike: {r:?}");
        let (right, left) = (sole(hip(r), r[3], r[3], lt, ls), sole(hip(r), r[5], r[5], lt, ls));
        let (lead, trail) = if k == n / 2 { (left, right) } else { (right, left) };
        assert!(
            (lead.0 - front).abs() < TOL && lead.1.abs() < TOL,
            "landing sole {lead:?}"
        );
        assert!(
            (trail.0 - (front - step)).abs() < TOL && trail.1.abs() < TOL,
            "trailing sole {trail:?}"
        );
    }
    // Symmetry: the left leg does what the right did half a cycle before.
    for k in 0..=n / 2 {
        let (a, b) = (&s.rows[k], &s.rows[k + n / 2]);
        assert!((b[5] - a[3]).abs() < TOL && (b[6] - a[4]).abs() < TOL);
        assert!((b[1] - a[1] - step).abs() < TOL && (b[2] - a[2]).abs() < TOL);
    }
}

#[test]
fn the_periodic_stride_is_exported_as_opensim_reads_it_and_holds_the_gaits_geometry() {
    check_stride("improved.thesis+kuo.periodic", "periodic", "dynamic");
}

#[test]
fn an_imposed_timing_stride_draws_its_double_support_on_the_rear_leg_path() {
    check_stride("improved.thesis+kuo.fixed-fraction", "fixed", "kinematic");
}

#[test]
fn mot_is_refused_where_there_is_no_gait_or_the_file_is_a_csv() {
    let dir = std::env::temp_dir().join(format!("gaitopt-stride-{}-refused", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |args: &[&str], file: &str| {
        Command::new(env!("CARGO_BIN_EXE_gait"))
            .current_dir(repo())
            .args(["optimize", "experiments/optimal-gait.json"])
            .args(args)
            .arg("--mot")
            .arg(dir.join(file))
            .output()
            .unwrap()
    };
    let out = run(
        &["--variant", "free.thesis.fixed-fraction", "--speed", "0.05"],
        "slow.mot",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("--mot") && err.contains("no gait to export"),
        "{err}"
    );
    assert!(!dir.join("slow.mot").exists());
    let out = run(
        &["--variant", "free.thesis.fixed-fraction", "--speed", "1.3"],
        "stride.csv",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("--mot") && err.contains("name the .mot file"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
