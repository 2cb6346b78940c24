//! The files a run file links to: `kuo_calibration` and `hip_spring_calibration` (`gait
//! calibrate` results) and
//! `parameters_from_fit` (a `gait fit` result), read into the fields they set.

use super::schema::RunFile;
use crate::error::GaitError;
use serde_json::{Map, Value};
use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;

/// Each run-file field that links a file, and the fields that file sets (the run may not set
/// them itself, and a variant that links its own does not inherit them from the base).
pub(super) const LINKS: [(&str, &[&str]); 3] = [
    (
        "parameters_from_fit",
        &["anti_gravity", "hip_friction", "knee_friction"],
    ),
    ("kuo_calibration", &["kuo_coefficient"]),
    ("hip_spring_calibration", &["hip_spring_coefficient"]),
];

/// How many parsed linked files [`read_linked`] keeps per thread.
const PARSED_KEPT: usize = 16;

thread_local! {
    /// The linked files this thread parsed last, by their text: loading a run file reads the
    /// same few calibration files once for every variant that links them, three times over
    /// (validation, the variant list, the variant chosen): 7 million of the 20 million
    /// instructions loading the canonical run file took, in a `gait optimize` of 349 million.
    /// Keyed by the text just read, so a changed file is parsed again.
    static PARSED: RefCell<Vec<(String, Rc<Value>)>> = const { RefCell::new(Vec::new()) };
}

/// A JSON file a run file links to, parsed; errors name `field`.
fn read_linked(field: &str, file: &Path) -> Result<Rc<Value>, GaitError> {
    let name = file.to_string_lossy();
    let text = crate::input::read_text(file, crate::input::MAX_INPUT_BYTES)
        .map_err(|e| GaitError::field(field, format!("cannot read {e}")))?;
    if let Some(v) = PARSED.with_borrow(|kept| kept.iter().find(|(t, _)| *t == text).map(|(_, v)| Rc::clone(v))) {
        return Ok(v);
    }
    let v: Rc<Value> = Rc::new(
        serde_json::from_str(&text).map_err(|e| GaitError::field(field, format!("{name} is not valid JSON: {e}")))?,
    );
    PARSED.with_borrow_mut(|kept| {
        if kept.len() == PARSED_KEPT {
            kept.remove(0);
        }
        kept.push((text, Rc::clone(&v)));
    });
    Ok(v)
}

/// The non-negative number `coefficient` of the calibration `file` that run-file field `link`
/// names; refused if the run also sets `coefficient` itself (`obj` is the run as written).
fn read_coefficient(obj: &Map<String, Value>, link: &str, coefficient: &str, file: &Path) -> Result<f64, GaitError> {
    if obj.contains_key(coefficient) {
        return Err(GaitError::field(
            coefficient,
            format!("set either {coefficient} or {link}, not both"),
        ));
    }
    let c = read_linked(link, file)?;
    c[coefficient].as_f64().filter(|x| *x >= 0.0).ok_or_else(|| {
        GaitError::field(
            link,
            format!("{} has no non-negative number `{coefficient}`", file.display()),
        )
    })
}

impl RunFile {
    /// Where the run's path `file` (a linked file, `fit.swing`) is: itself if absolute, else in
    /// the run file's folder, so that a run file works from any working folder.
    pub fn linked_path(&self, file: &str) -> std::path::PathBuf {
        self.folder.join(file)
    }

    /// Sets the fields that `kuo_calibration`, `hip_spring_calibration` and `parameters_from_fit`
    /// link to; `obj` is the run
    /// as written, to refuse fields set both ways.
    pub(crate) fn read_linked_files(&mut self, obj: &Map<String, Value>) -> Result<(), GaitError> {
        if let Some(file) = &self.kuo_calibration {
            let path = self.linked_path(file);
            self.kuo_coefficient = Some(read_coefficient(obj, "kuo_calibration", "kuo_coefficient", &path)?);
        }
        if let Some(file) = &self.hip_spring_calibration {
            let path = self.linked_path(file);
            self.hip_spring_coefficient = Some(read_coefficient(
                obj,
                "hip_spring_calibration",
                "hip_spring_coefficient",
                &path,
            )?);
        }
        if let Some(file) = self.parameters_from_fit.clone() {
            let fit = read_linked("parameters_from_fit", &self.linked_path(&file))?;
            let bad = |reason: String| GaitError::field("parameters_from_fit", format!("{file}: {reason}"));
            let params = fit["parameters"]
                .as_object()
                .ok_or_else(|| bad("no `parameters` object".into()))?;
            // Dynamic similarity: damping scales with M L^1.5 g^0.5; k is dimensionless.
            let scale = |m: f64, l: f64, g: f64| m * l.powf(1.5) * g.sqrt();
            let number = |k: &str| fit["body"][k].as_f64();
            let fitted = match (number("mass_kg"), number("leg_length_m"), number("gravity_m_s2")) {
                (Some(m), Some(l), Some(g)) => scale(m, l, g),
                _ => return Err(bad(
                    "no `body` with mass_kg, leg_length_m and gravity_m_s2 (write it with this version's `gait fit`)"
                        .into(),
                )),
            };
            let body = self.body().map_err(|e| GaitError::field("body", e.to_string()))?;
            let here = scale(body.total_mass(), body.leg_length(), self.gravity_m_s2);
            for (name, p) in params {
                let value = p["value"]
                    .as_f64()
                    .ok_or_else(|| bad(format!("parameter `{name}` has no number `value`")))?;
                let (key, slot) = match name.as_str() {
                    "hip_friction" => ("hip_friction", &mut self.hip_friction),
                    "knee_friction" => ("knee_friction", &mut self.knee_friction),
                    n => match n.strip_prefix("anti_gravity[").and_then(|r| r.strip_suffix(']')) {
                        Some(i) => match i.parse::<usize>().ok().filter(|&i| i < 3) {
                            Some(i) => ("anti_gravity", &mut self.anti_gravity[i]),
                            None => return Err(bad(format!("unknown parameter `{name}`"))),
                        },
                        None => return Err(bad(format!("unknown parameter `{name}`"))),
                    },
                };
                if obj.contains_key(key) {
                    return Err(GaitError::field(
                        key,
                        format!("set by parameters_from_fit ({file}): remove it from the run"),
                    ));
                }
                *slot = if key == "anti_gravity" {
                    value
                } else {
                    value * here / fitted
                };
            }
        }
        Ok(())
    }
}
