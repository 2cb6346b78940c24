//! Fuzzing run-file parsing and validation with proptest: arbitrary JSON built from the run
//! file's own field names (and strangers), and random byte strings. Parsing either succeeds with
//! a file whose model can be built, or fails with an error naming a field or the file; it never
//! panics. `make fuzz` runs it with many more cases.

use gait_experiments::runfile::parse;
use proptest::prelude::*;
use serde_json::{json, Map, Value};

fn cases() -> u32 {
    std::env::var("GAIT_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(512)
}

const FIELDS: [&str; 27] = [
    "body",
    "anti_gravity",
    "hip_friction",
    "knee_friction",
    "gravity_m_s2",
    "toe_off_deg",
    "heel_strike_deg",
    "swing_time_s",
    "heel_strike",
    "integrator",
    "speed_m_s",
    "timing",
    "cost",
    "speeds_m_s",
    "variants",
    "name",
    "description",
    "height_m",
    "mass_kg",
    "method",
    "tolerance",
    "kuo_coefficient",
    "kuo_calibration",
    "parameters_from_fit",
    "calibrate",
    "coefficient_range",
    "bogus",
];

fn number() -> impl Strategy<Value = Value> {
    prop_oneof![
        (-1e3f64..1e3).prop_map(|x| json!(x)),
        (0.0f64..2.0).prop_map(|x| json!(x)),
        Just(json!(0)),
        Just(json!(1e308)),
        Just(json!(-1e-300)),
        (-5i64..5).prop_map(|x| json!(x)),
    ]
}

fn leaf() -> impl Strategy<Value = Value> {
    prop_oneof![
        number(),
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        prop_oneof![
            Just("transfer"),
            Just("double-support"),
            Just("thesis-euclidean"),
            Just("adaptive"),
            Just("rk4"),
            Just("hip-travel"),
            Just("heel_strike"),
            Just("kuo_swing"),
            Just("anti_gravity_work"),
            Just("results/fit/fit.json"),
            Just("results/calibration/kuo.json"),
            Just("x"),
            Just("")
        ]
        .prop_map(|s| json!(s)),
        prop::collection::vec(number(), 0..5).prop_map(Value::Array),
    ]
}

fn value() -> impl Strategy<Value = Value> {
    leaf().prop_recursive(3, 24, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::vec((prop::sample::select(FIELDS.to_vec()), inner), 0..6)
                .prop_map(|kv| Value::Object(kv.into_iter().map(|(k, v)| (k.to_string(), v)).collect())),
        ]
    })
}

/// A valid base run file with some fields replaced by arbitrary values.
fn mutated() -> impl Strategy<Value = Value> {
    prop::collection::vec((prop::sample::select(FIELDS.to_vec()), value()), 0..4).prop_map(|edits| {
        let mut base: Map<String, Value> = serde_json::from_str(
            r#"{"body": {"height_m": 1.75, "mass_kg": 70.0}, "toe_off_deg": [10, -9.4, -55],
                "heel_strike_deg": [-22.02, 22.02, 22.02], "swing_time_s": 0.4, "speeds_m_s": [1.0, 1.3]}"#,
        )
        .unwrap();
        for (k, v) in edits {
            base.insert(k.to_string(), v);
        }
        Value::Object(base)
    })
}

fn check(text: &str) -> Result<(), TestCaseError> {
    match parse("fuzz.json", text) {
        Ok(loaded) => {
            // Accepted files resolve to a model, for the base and every variant.
            prop_assert!(loaded.run.walker().is_ok());
            for (_, v) in loaded.variants().unwrap() {
                prop_assert!(v.walker().is_ok() && v.shooting_settings().is_ok());
            }
        }
        Err(e) => {
            let msg = e.to_string();
            let non_finite = msg
                .split(|c: char| !c.is_alphanumeric())
                .any(|w| w == "NaN" || w.eq_ignore_ascii_case("inf") || w.eq_ignore_ascii_case("infinity"));
            prop_assert!(!msg.is_empty() && !non_finite, "{msg}");
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn mutated_run_files_never_panic(v in mutated()) {
        check(&v.to_string())?;
    }

    #[test]
    fn arbitrary_json_never_panics(v in value()) {
        check(&v.to_string())?;
    }

    #[test]
    fn arbitrary_text_never_panics(s in "\\PC{0,200}") {
        check(&s)?;
    }
}
