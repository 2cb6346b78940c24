//! Reading a run file: JSON to the typed [`RunFile`], every serde error naming its whole field
//! path, the linked files read, the base and every variant validated.

use super::field_path::{parse_assignment, set_path_with_defaults};
use super::schema::{ExplicitBody, RunFile, ScaledBody};
use super::unique_keys::first_duplicate_key;
use crate::error::GaitError;
use crate::observed::DataSet;
use gait_optim::gait::{DoubleSupport, Timing};
use serde_json::{Map, Value};
use std::path::Path;

/// A parsed run file with its source, for provenance.
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    /// The file's path as given.
    pub path: String,
    /// The JSON as read, with the `--set` assignments applied.
    pub source: Value,
    /// The parsed base run.
    pub run: RunFile,
    /// The `--set FIELD=VALUE` assignments applied, in order.
    pub overrides: Vec<String>,
    /// The variant `run` is, when a single-model command chose one by name
    /// ([`Loaded::single`]); `None`: the base.
    pub variant: Option<String>,
    /// The observed data sets predictions are compared with: the shipped ones, then the run's
    /// own `data_sets`, read from their CSV files.
    pub data_sets: Vec<DataSet>,
}

/// Reads and validates the run file at `path` (the base and every variant).
pub fn load(path: &str) -> Result<Loaded, GaitError> {
    load_with(path, &[])
}

/// Reads the run file at `path`, applies the `FIELD=VALUE` assignments of `--set` to it in
/// order, and validates the result exactly as if the file said so.
pub fn load_with(path: &str, assignments: &[String]) -> Result<Loaded, GaitError> {
    let text = crate::input::read_text(path, crate::input::MAX_INPUT_BYTES)?;
    parse_with(path, &text, assignments)
}

/// Parses and validates run-file text; `path` names it in errors.
pub fn parse(path: &str, text: &str) -> Result<Loaded, GaitError> {
    parse_with(path, text, &[])
}

/// Parses run-file text, applies the `FIELD=VALUE` assignments (JSON values, or strings where
/// a value is not JSON) and validates the result; `path` names the file in errors, and its
/// folder is where the run's relative paths are read from.
pub fn parse_with(path: &str, text: &str, assignments: &[String]) -> Result<Loaded, GaitError> {
    let folder = Path::new(path).parent().unwrap_or(Path::new(""));
    parse_in(folder, path, text, assignments)
}

/// [`parse_with`], the run's relative paths read from `folder`.
pub(crate) fn parse_in(folder: &Path, path: &str, text: &str, assignments: &[String]) -> Result<Loaded, GaitError> {
    let mut source: Value = serde_json::from_str(text).map_err(|e| GaitError::RunFile {
        path: path.into(),
        reason: format!("not valid JSON: {e}"),
    })?;
    if let Some(key) = first_duplicate_key(text) {
        return Err(GaitError::RunFile {
            path: path.into(),
            reason: format!("{key}: appears twice in one object (JSON would keep only the last); remove one"),
        });
    }
    if !assignments.is_empty() {
        // A list the file leaves out (`anti_gravity[2]=0.6`) starts from its default.
        let defaults = from_value(folder, path, "", &source)
            .ok()
            .and_then(|r| serde_json::to_value(r).ok());
        let obj = source.as_object_mut().ok_or_else(|| GaitError::RunFile {
            path: path.into(),
            reason: "the run must be a JSON object".into(),
        })?;
        for a in assignments {
            let bad = |reason: String| GaitError::field(format!("--set {a}"), reason);
            let (field, value) = parse_assignment(a).map_err(bad)?;
            set_path_with_defaults(obj, &field, value, defaults.as_ref()).map_err(bad)?;
        }
    }
    let run = from_value(folder, path, "", &source)?;
    run.validate("")?;
    let data_sets = super::data_sets::read(&run).map_err(|e| located(path, e))?;
    let loaded = Loaded {
        path: path.into(),
        source,
        run,
        overrides: assignments.to_vec(),
        variant: None,
        data_sets,
    };
    for (i, run) in loaded.variants()? {
        let name = run.name.clone().unwrap_or_default();
        run.validate(&format!("variants[{i}]."))
            .map_err(|e| located(&format!("{path} (variant {name})"), e))?;
    }
    Ok(loaded)
}

/// A field error as an error of the file (and variant) `location`, which it then names first.
fn located(location: &str, e: GaitError) -> GaitError {
    match e {
        GaitError::Field { field, reason } => GaitError::RunFile {
            path: location.into(),
            reason: format!("{field}: {reason}"),
        },
        other => other,
    }
}

/// Deserialises `v` as a `T`, naming the failing field in the error by its whole path: `prefix`
/// (e.g. `variants[3].`) and the path inside `v` (e.g. `cost[1]`), for every kind of serde
/// failure (unknown variant, wrong length, wrong type, missing or unknown field).
pub(crate) fn typed<T: serde::de::DeserializeOwned>(path: &str, prefix: &str, v: &Value) -> Result<T, GaitError> {
    serde_path_to_error::deserialize(v.clone()).map_err(|e| {
        let inner = e.path().to_string();
        let field = match inner.as_str() {
            "." | "" => prefix.trim_end_matches('.').to_string(),
            p => format!("{prefix}{p}"),
        };
        GaitError::RunFile {
            path: path.into(),
            reason: if field.is_empty() {
                e.inner().to_string()
            } else {
                format!("{field}: {}", e.inner())
            },
        }
    })
}

/// Refuses a field of the run's `timing` object that its closure does not take, naming it (the
/// closure is read from `timing.closure` alone; an unknown closure is left to serde's error).
fn check_timing_fields(prefix: &str, timing: &Map<String, Value>) -> Result<(), GaitError> {
    let Some(name) = timing.get("closure") else {
        return Ok(());
    };
    let mut alone = Map::new();
    alone.insert("closure".into(), name.clone());
    let Ok(t) = serde_json::from_value::<Timing>(Value::Object(alone)) else {
        return Ok(());
    };
    let closure = t.closure();
    match timing
        .keys()
        .find(|k| k.as_str() != "closure" && !closure.fields().contains(&k.as_str()))
    {
        Some(key) => Err(GaitError::field(
            format!("{prefix}timing.{key}"),
            format!("the `{}` closure takes no `{key}`", closure.name()),
        )),
        None => Ok(()),
    }
}

/// The run of the JSON object `v` read from `path`, its relative paths in `folder`; `prefix`
/// locates it in that file (`variants[3].` for a variant, empty for the base) in every error.
pub(crate) fn from_value(folder: &Path, path: &str, prefix: &str, v: &Value) -> Result<RunFile, GaitError> {
    let obj = v.as_object().ok_or_else(|| GaitError::RunFile {
        path: path.into(),
        reason: format!("{prefix}the run must be a JSON object"),
    })?;
    if let Some(body) = obj.get("body") {
        check_body_form(path, prefix, body)?;
    }
    if let Some(timing) = obj.get("timing").and_then(Value::as_object) {
        check_timing_fields(prefix, timing)?;
    }
    let mut run: RunFile = typed(path, prefix, v)?;
    run.folder = folder.to_path_buf();
    let closure = run.timing.closure();
    if closure.double_support() == DoubleSupport::Dynamic && obj.contains_key("heel_strike") {
        return Err(GaitError::field(
            format!("{prefix}heel_strike"),
            "the periodic closure lands onto double support (MODEL.md section 9): heel_strike applies to the other closures; remove it",
        ));
    }
    // A linked file's error names the run file, the variant and the field linking it.
    let prefixed = |e: GaitError| match e {
        GaitError::Field { field, reason } => GaitError::field(format!("{prefix}{field}"), reason),
        other => other,
    };
    run.read_linked_files(obj).map_err(|e| located(path, prefixed(e)))?;
    Ok(run)
}

/// Gives the body's form errors their field path (serde's untagged enums cannot): the form is
/// the height/mass one if either of its fields is present, else the explicit one.
pub(crate) fn check_body_form(path: &str, prefix: &str, body: &Value) -> Result<(), GaitError> {
    let field = format!("{prefix}body");
    let Some(obj) = body.as_object() else {
        return Err(GaitError::RunFile {
            path: path.into(),
            reason: format!("{field}: must be an object"),
        });
    };
    let inner = format!("{field}.");
    let scaled = obj.contains_key("height_m") || obj.contains_key("mass_kg");
    if scaled {
        typed::<ScaledBody>(path, &inner, body).map(|_| ())
    } else {
        typed::<ExplicitBody>(path, &inner, body).map(|_| ())
    }
    .map_err(|e| match e {
        GaitError::RunFile { path, reason } => GaitError::RunFile {
            path,
            reason: format!(
                "{reason} (the {} body form)",
                if scaled { "height/mass" } else { "explicit" }
            ),
        },
        other => other,
    })
}
