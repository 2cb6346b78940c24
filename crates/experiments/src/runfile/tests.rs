use super::*;
use gait_model::body::Body;
use gait_model::impact::HeelStrike;
use gait_optim::cost::CostTerm;

const BASE: &str = r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}}"#;

fn err(text: &str) -> String {
    parse("t.json", text).unwrap_err().to_string()
}

#[test]
fn defaults_and_speed_ranges() {
    let l = parse("t.json", BASE).unwrap();
    assert_eq!(l.run.heel_strike, HeelStrike::Transfer);
    assert_eq!(l.run.cost, CostTerm::THESIS.to_vec());
    let s = speeds(&SpeedsSpec::Range(SpeedRange {
        from: 0.6,
        to: 2.0,
        step: 0.05,
    }))
    .unwrap();
    assert_eq!(s.len(), 29);
    assert_eq!(s[28], 2.0);
}

#[test]
fn errors_name_the_field() {
    assert!(err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "knee_fricton": 1}"#).contains("knee_fricton"));
    assert!(err(r#"{"body": {"height_m": 1.75, "mass_kg": -70.0}}"#).contains("body.mass_kg"));
    assert!(
        err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "anti_gravity": [0, 1.0, 0]}"#).contains("anti_gravity")
    );
    assert!(err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "hip_friction": -1}"#).contains("hip_friction"));
    assert!(err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0, "legs": 2}}"#).contains("legs"));
    // A key twice: serde_json would keep the last silently.
    let e = err(
        r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "variants": [{"name": "a", "cost": ["friction"], "cost": ["heel_strike"]}]}"#,
    );
    assert!(e.contains("variants[0].cost") && e.contains("twice"), "{e}");
    assert!(err(r#"{"body": {"thigh_length_m": 0.4}}"#).contains("explicit"));
    assert!(err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "speeds_m_s": [1.0, -1.0]}"#).contains("speeds_m_s"));
    assert!(
        err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "integrator": {"method": "euler"}}"#).contains("euler")
    );
    assert!(err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "toe_off_deg": [30, 0, 0]}"#).contains("toe_off_deg"));
    assert!(
        err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "variants": [{"name": "a", "hip_friction": -2}]}"#)
            .contains("variants[0]")
    );
    assert!(
        err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "variants": [{"name": "a"}, {"name": "a"}]}"#)
            .contains("twice")
    );
    assert!(err("{").contains("JSON"));
}

#[test]
fn linked_calibration_and_fit_files_set_their_fields() {
    let dir = std::env::temp_dir().join(format!("gaitopt-linked-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let body = r#""body": {"height_m": 1.75, "mass_kg": 70.0}"#;
    assert!(err(&format!(r#"{{{body}, "cost": ["heel_strike", "kuo_swing"]}}"#)).contains("kuo_coefficient"));
    let kuo = file("kuo.json", r#"{"kuo_coefficient": 0.25}"#);
    let kuo_cost = r#""cost": ["heel_strike", "kuo_swing"]"#;
    let l = parse(
        "t.json",
        &format!(r#"{{{body}, {kuo_cost}, "kuo_calibration": "{kuo}"}}"#),
    )
    .unwrap();
    assert_eq!(l.run.kuo_coefficient, Some(0.25));
    // Parsed linked files are remembered by their text: a file rewritten between loads is read
    // anew, in the same thread.
    file("kuo.json", r#"{"kuo_coefficient": 0.5}"#);
    let again = parse(
        "t.json",
        &format!(r#"{{{body}, {kuo_cost}, "kuo_calibration": "{kuo}"}}"#),
    )
    .unwrap();
    assert_eq!(again.run.kuo_coefficient, Some(0.5));
    assert!(err(&format!(
        r#"{{{body}, {kuo_cost}, "kuo_calibration": "{kuo}", "kuo_coefficient": 1}}"#
    ))
    .contains("not both"));
    let missing = dir.join("none.json").display().to_string();
    let e = err(&format!(r#"{{{body}, {kuo_cost}, "kuo_calibration": "{missing}"}}"#));
    assert!(e.contains("kuo_calibration") && e.contains("none.json"), "{e}");
    // A fit to a body of half this mass and the same leg: frictions double, k is kept.
    let b = Body::example_adult().unwrap();
    let fit = file(
        "fit.json",
        &format!(
            r#"{{"body": {{"mass_kg": {}, "leg_length_m": {}, "gravity_m_s2": 9.81}},
            "parameters": {{"anti_gravity[2]": {{"value": 0.4}}, "hip_friction": {{"value": 0.5}}}}}}"#,
            0.5 * b.total_mass(),
            b.leg_length()
        ),
    );
    let l = parse("t.json", &format!(r#"{{{body}, "parameters_from_fit": "{fit}"}}"#)).unwrap();
    assert_eq!(l.run.anti_gravity, [0.0, 0.0, 0.4]);
    assert!((l.run.hip_friction - 1.0).abs() < 1e-12, "{}", l.run.hip_friction);
    assert_eq!(l.run.knee_friction, 0.0);
    let e = err(&format!(
        r#"{{{body}, "parameters_from_fit": "{fit}", "hip_friction": 0.1}}"#
    ));
    assert!(e.contains("hip_friction") && e.contains("parameters_from_fit"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn grids_expand_in_a_stable_order() {
    let l = parse(
        "t.json",
        r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "anti_gravity": [0, 0, 0],
        "grid": {"knee_friction": [0.0, 0.5], "anti_gravity[2]": [0.1, 0.2, 0.3]},
        "variants": [{"name": "a"}, {"name": "b", "hip_friction": 0.1}]}"#,
    )
    .unwrap();
    let v = l.variants().unwrap();
    assert_eq!(v.len(), 12);
    // Keys alphabetical (anti_gravity[2] before knee_friction), the last fastest.
    assert_eq!(v[0].1.name.as_deref(), Some("a/anti_gravity[2]=0.1,knee_friction=0.0"));
    assert_eq!(v[1].1.knee_friction, 0.5);
    assert_eq!(v[2].1.anti_gravity[2], 0.2);
    assert_eq!(v[6].1.hip_friction, 0.1);
    assert!(
        err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "grid": {"anti_gravity[5]": [0.1]}}"#)
            .contains("grid.anti_gravity[5]")
    );
    assert!(
        err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "grid": {"knee_friction": []}}"#)
            .contains("grid.knee_friction")
    );
    assert!(
        err(r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "grid": {"knee_friction": [-1]}}"#)
            .contains("knee_friction")
    );
}

#[test]
fn every_kind_of_serde_failure_names_the_whole_field_path() {
    let body = r#""body": {"height_m": 1.75, "mass_kg": 70.0}"#;
    // (fragment, field path, what serde says), at the top level and inside variants[1].
    let cases = [
        (r#""heel_strike": "bounce""#, "heel_strike", "unknown variant"),
        (r#""toe_off_deg": [10, -9.4]"#, "toe_off_deg", "invalid length 2"),
        (r#""cost": ["heel_strike", "bogus"]"#, "cost[1]", "unknown variant"),
        (r#""hip_friction": "a lot""#, "hip_friction", "invalid type"),
        (
            r#""timing": {"closure": "weekly"}"#,
            "timing.closure",
            "unknown variant",
        ),
        (r#""knee_fricton": 1"#, "knee_fricton", "unknown field"),
        (r#""body": {"height_m": 1.7}"#, "body", "missing field `mass_kg`"),
        (
            r#""body": {"height_m": 1.7, "mass_kg": 70, "legs": 2}"#,
            "body.legs",
            "unknown field",
        ),
        (
            r#""integrator": {"method": "adaptive", "tolerance": "tight"}"#,
            "integrator.tolerance",
            "invalid type",
        ),
        (r#""gradients": "approximate""#, "gradients", "unknown variant"),
    ];
    for (fragment, field, what) in cases {
        let base = if fragment.starts_with(r#""body""#) {
            format!("{{{fragment}}}")
        } else {
            format!("{{{body}, {fragment}}}")
        };
        let e = err(&base);
        assert!(e.contains(&format!(": {field}: ")) && e.contains(what), "{e}");
        let variant = format!(r#"{{{body}, "variants": [{{"name": "a"}}, {{"name": "b", {fragment}}}]}}"#);
        let e = err(&variant);
        assert!(e.contains(&format!("variants[1].{field}: ")) && e.contains(what), "{e}");
    }
    assert!(err(r#"{"anti_gravity": [0, 0, 0]}"#).contains("missing field `body`"));
}

#[test]
fn settings_that_would_be_ignored_or_bent_are_refused() {
    let base = r#""body": {"height_m": 1.75, "mass_kg": 70.0}"#;
    for key in ["speeds_m_s", "variants", "name"] {
        let e = err(&format!(r#"{{{base}, "grid": {{"{key}": [1, 2]}}}}"#));
        assert!(e.contains(&format!("grid.{key}")), "{e}");
    }
    for list in ["[1.4, 1.0, 1.2]", "[1.0, 1.0]"] {
        let e = err(&format!(r#"{{{base}, "speeds_m_s": {list}}}"#));
        assert!(e.contains("speeds_m_s") && e.contains("increasing"), "{e}");
    }
    let e = err(&format!(
        r#"{{{base}, "speeds_m_s": {{"from": 0.5, "to": 2.0, "step": 1e-300}}}}"#
    ));
    assert!(e.contains("speeds_m_s") && e.contains("at most"), "{e}");
    let e = err(&format!(r#"{{{base}, "gravity_m_s2": 0}}"#));
    assert!(e.contains("gravity_m_s2"), "{e}");
    let e = err(&format!(
        r#"{{{base}, "timing": {{"closure": "hip-travel", "swing_fraction": 0.5}}}}"#
    ));
    assert!(e.contains("timing.swing_fraction"), "{e}");
}

#[test]
fn variants_override_the_base() {
    let l = parse(
        "t.json",
        r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "knee_friction": 0.5,
        "variants": [{"name": "free", "knee_friction": 0.0}, {"name": "same"}]}"#,
    )
    .unwrap();
    let v = l.variants().unwrap();
    assert_eq!(v[0].1.knee_friction, 0.0);
    assert_eq!(v[1].1.knee_friction, 0.5);
    assert_eq!(v[1].1.name.as_deref(), Some("same"));
}

/// The third reliability review's findings on run files (one test each, failing before them).
mod limits {
    use super::*;

    #[test]
    fn a_speed_list_longer_than_the_cap_is_refused() {
        let list: Vec<String> = (0..=MAX_SPEEDS).map(|i| format!("{}", 0.5 + i as f64 * 1e-5)).collect();
        let e = err(&format!(
            r#"{{"body": {{"height_m": 1.75, "mass_kg": 70.0}}, "speeds_m_s": [{}]}}"#,
            list.join(", ")
        ));
        assert!(
            e.contains("speeds_m_s") && e.contains(&format!("at most {MAX_SPEEDS}")),
            "{e}"
        );
    }

    #[test]
    fn a_grid_with_more_variants_than_the_cap_is_refused_before_it_is_expanded() {
        let values: Vec<String> = (0..40).map(|i| format!("{}", i as f64 * 0.001)).collect();
        let v = values.join(", ");
        let text = format!(
            r#"{{"body": {{"height_m": 1.75, "mass_kg": 70.0}}, "grid": {{"knee_friction": [{v}], "hip_friction": [{v}]}}}}"#
        );
        let e = match parse("t.json", &text) {
            Err(e) => e.to_string(),
            Ok(l) => l.variants().unwrap_err().to_string(),
        };
        assert!(
            e.starts_with("grid") && e.contains(&format!("at most {MAX_VARIANTS}")),
            "{e}"
        );
    }

    #[test]
    fn grid_keys_no_sweep_reads_are_refused() {
        for key in [
            "speed_m_s",
            "swing_time_s",
            "toe_off_deg[0]",
            "initial_rates_guess_deg_s",
            "description",
        ] {
            let text = format!(r#"{{"body": {{"height_m": 1.75, "mass_kg": 70.0}}, "grid": {{"{key}": [1, 2]}}}}"#);
            let e = match parse("t.json", &text) {
                Err(e) => e.to_string(),
                Ok(l) => l.variants().unwrap_err().to_string(),
            };
            assert!(
                e.contains(&format!("grid.{key}")) && e.contains("not by a sweep"),
                "{e}"
            );
        }
    }

    #[test]
    fn a_coefficient_without_its_cost_term_is_refused() {
        let base = r#""body": {"height_m": 1.75, "mass_kg": 70.0}"#;
        let dir = std::env::temp_dir().join(format!("gaitopt-unused-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let kuo = dir.join("kuo.json");
        std::fs::write(&kuo, r#"{"kuo_coefficient": 0.25}"#).unwrap();
        let linked = format!("\"{}\"", kuo.display());
        for (field, value) in [
            ("kuo_coefficient", "0.3"),
            ("kuo_calibration", linked.as_str()),
            ("hip_spring_coefficient", "0.3"),
        ] {
            let e = err(&format!(r#"{{{base}, "{field}": {value}}}"#));
            assert!(e.contains(field) && e.contains("has no"), "{field}: {e}");
        }
    }

    #[test]
    fn a_run_file_that_is_not_a_regular_file_is_refused() {
        let e = load(std::env::temp_dir().to_str().unwrap()).unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
    }
}

/// Errors carry their context: the file and the variant, numbers in short form.
#[test]
fn a_variants_errors_name_the_file_the_variant_and_the_field() {
    let body = r#""body": {"height_m": 1.75, "mass_kg": 70.0}"#;
    let e = err(&format!(
        r#"{{{body}, "variants": [{{"name": "a"}}, {{"name": "b", "cost": ["heel_strike", "kuo_swing"], "kuo_calibration": "/nonexistent/kuo.json"}}]}}"#
    ));
    assert!(
        e.starts_with("t.json (variant b): variants[1].kuo_calibration:") && e.contains("/nonexistent/kuo.json"),
        "{e}"
    );
    let e = err(&format!(
        r#"{{{body}, "variants": [{{"name": "a"}}, {{"name": "b", "knee_friction": 1e300}}]}}"#
    ));
    assert!(
        e.starts_with("t.json (variant b): variants[1].knee_friction: 1e300 "),
        "{e}"
    );
    let long = "x".repeat(200);
    let e = err(&format!(r#"{{{body}, "variants": [{{"name": "{long}"}}]}}"#));
    assert!(e.contains("variants[0].name") && e.contains("at most 120"), "{e}");
}
