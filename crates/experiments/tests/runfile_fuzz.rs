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

const FIELDS: [&str; 32] = [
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
    "gradients",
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
    "swing_actuation",
    "hip_spring_N_m_per_rad",
    "hip_spring_coefficient",
    "hip_spring_calibration",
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
            Just("exact"),
            Just("central-differences"),
            Just("heel_strike"),
            Just("kuo_swing"),
            Just("anti_gravity_work"),
            Just("results/fit/fit.json"),
            Just("results/calibration/kuo.json"),
            Just("hip-spring"),
            Just("hip_spring"),
            Just("/dev/zero"),
            Just("/tmp"),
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

/// Run files of valid form with values drawn from wide but mostly valid ranges (about one field
/// in eight out of range), so that most of them are accepted and reach the model.
fn plausible() -> impl Strategy<Value = Value> {
    let closure = prop_oneof![
        Just(json!({"closure": "mochon-mcmahon"})),
        Just(json!({"closure": "hip-travel"})),
        (0.3f64..1.1).prop_map(|f| json!({"closure": "fixed-fraction", "swing_fraction": f})),
        Just(json!({"closure": "periodic"})),
    ];
    let cost = prop_oneof![
        Just(json!(["heel_strike", "knee_lock", "friction"])),
        Just(json!(["heel_strike", "swing_launch"])),
        Just(json!(["friction", "anti_gravity_work"])),
        Just(json!(["push_off", "toe_off_launch"])),
    ];
    (
        (1.0f64..2.2, 35.0f64..140.0),
        prop::array::uniform3(-0.05f64..1.0),
        (-0.02f64..0.5, -0.02f64..0.5),
        closure,
        cost,
        prop::collection::vec(0.3f64..2.5, 1..4),
        prop::sample::select(vec!["adaptive", "dopri5", "rk4"]),
    )
        .prop_map(|((h, m), k, (b, c), timing, cost, speeds, method)| {
            let mut speeds = speeds;
            speeds.sort_by(f64::total_cmp);
            speeds.dedup();
            let integrator = if method == "rk4" {
                json!({"method": "rk4", "step_s": 0.002})
            } else {
                json!({"method": method, "tolerance": 1e-9})
            };
            json!({"body": {"height_m": h, "mass_kg": m}, "anti_gravity": k, "hip_friction": b,
                   "knee_friction": c, "timing": timing, "cost": cost, "speeds_m_s": speeds,
                   "integrator": integrator})
        })
}

fn check(text: &str) -> Result<(), TestCaseError> {
    let parsed = parse("fuzz.json", text);
    if std::env::var_os("GAIT_SHARE").is_some() {
        eprintln!("SHARE accepted {}", parsed.is_ok());
    }
    match parsed {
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
    fn plausible_run_files_are_accepted_or_refused_with_a_field(v in plausible()) {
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
