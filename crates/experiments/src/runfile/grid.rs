//! Variants and parameter grids: each declared variant laid over the base, then every grid
//! combination laid over each variant, in a stable order.

use super::field_path::set_path;
use super::linked::LINKS;
use super::parse::{from_value, parse_in, Loaded};
use super::schema::RunFile;
use super::validate::MAX_VARIANTS;
use crate::error::GaitError;
use serde_json::{Map, Value};

/// The longest variant name, characters: it names a folder, and file systems allow 255 bytes.
const MAX_NAME: usize = 120;

/// Run-file fields no sweep reads (`gait shoot` reads the single swing's, `optimize` its speed):
/// refused as grid keys.
const IGNORED_BY_SWEEPS: [&str; 6] = [
    "speed_m_s",
    "swing_time_s",
    "toe_off_deg",
    "heel_strike_deg",
    "initial_rates_guess_deg_s",
    "description",
];

impl Loaded {
    /// The one model a single-model command (`gait shoot`, `optimize`) solves, with the
    /// `FIELD=VALUE` assignments of `--set` applied to it: the base of a file without variants
    /// or grid, else the variant (or grid combination) named `name`, the assignments laid over
    /// it after the variant is laid over the base (they edit the model solved). Only that model
    /// is validated with them. A file with variants is refused without a name, and a name it
    /// does not have is refused; both errors list the names.
    pub fn single(&self, name: Option<&str>, assignments: &[String]) -> Result<Loaded, GaitError> {
        let many = !self.run.variants.is_empty() || self.run.grid.is_some();
        let (located, object) = match (many, name) {
            (false, None) => (self.path.clone(), self.source.clone()),
            (false, Some(n)) => {
                return Err(GaitError::field(
                    "--variant",
                    format!("`{n}`: {} has no variants or grid; leave --variant out", self.path),
                ))
            }
            (true, name) => {
                let variants = self.expanded()?;
                let names = || variants.iter().map(|v| v.name.as_str()).collect::<Vec<_>>().join(", ");
                let Some(name) = name else {
                    let n = variants.len();
                    let what = match (self.run.variants.is_empty(), self.run.grid.is_some()) {
                        (false, true) => format!("its variants and grid make {n} models"),
                        (true, _) => format!("its grid makes {n} models"),
                        (false, false) => format!("it has {n} variants"),
                    };
                    return Err(GaitError::field(
                        "--variant",
                        format!("{}: {what}: choose one by name ({})", self.path, names()),
                    ));
                };
                let chosen = variants.iter().find(|v| v.name == name).ok_or_else(|| {
                    GaitError::field(
                        "--variant",
                        format!("`{name}` is not a variant of {}: use one of {}", self.path, names()),
                    )
                })?;
                (
                    format!("{} (variant {name})", self.path),
                    Value::Object(chosen.object.clone()),
                )
            }
        };
        let mut one = parse_in(&self.run.folder, &located, &object.to_string(), assignments)?;
        one.path = self.path.clone();
        one.variant = name.map(str::to_string);
        Ok(one)
    }

    /// The variants in file order: `(index, run)` with each variant's fields laid over the base.
    /// A file without variants has one, named `base`.
    pub fn variants(&self) -> Result<Vec<(usize, RunFile)>, GaitError> {
        self.expanded()?
            .into_iter()
            .enumerate()
            .map(|(i, v)| {
                let run = from_value(&self.run.folder, &v.located, &v.prefix, &Value::Object(v.object))?;
                Ok((i, run))
            })
            .collect()
    }

    /// Each variant's name with the grid's values it was made with (field path to value, in
    /// the grid's key order; empty without a grid), in file order.
    pub fn grid_values(&self) -> Result<Vec<(String, Assignments)>, GaitError> {
        Ok(self.expanded()?.into_iter().map(|v| (v.name, v.assignments)).collect())
    }

    /// The variants in file order as JSON objects, each with its own `name`.
    fn expanded(&self) -> Result<Vec<Expanded>, GaitError> {
        let combos = self.grid_combinations()?;
        let declared_variants = self.declared_variants()?;
        // Counted before anything is expanded: a large grid must not allocate its variants.
        let count = combos.len().saturating_mul(declared_variants.len());
        if count > MAX_VARIANTS {
            return Err(GaitError::field(
                if self.run.grid.is_some() { "grid" } else { "variants" },
                format!(
                    "{count} variants ({} declared x {} grid combinations): at most {MAX_VARIANTS}",
                    declared_variants.len(),
                    combos.len()
                ),
            ));
        }
        let mut out = Vec::new();
        let declared = !self.run.variants.is_empty();
        for (i, base) in declared_variants.into_iter().enumerate() {
            let prefix = if declared {
                format!("variants[{i}].")
            } else {
                String::new()
            };
            for (label, assignments) in &combos {
                let mut merged = base.clone();
                for (path, value) in assignments {
                    set_path(&mut merged, path, value.clone())
                        .map_err(|r| GaitError::field(format!("grid.{path}"), r))?;
                }
                let name = match (label.is_empty(), base.get("name").and_then(Value::as_str)) {
                    (true, Some(n)) => n.to_string(),
                    (true, None) => "base".to_string(),
                    (false, Some(n)) if !self.run.variants.is_empty() => format!("{n}/{label}"),
                    (false, _) => label.clone(),
                };
                merged.insert("name".into(), Value::String(name.clone()));
                let located = if label.is_empty() {
                    self.path.clone()
                } else {
                    format!("{} (grid combination {label})", self.path)
                };
                out.push(Expanded {
                    name,
                    located,
                    prefix: prefix.clone(),
                    object: merged,
                    assignments: assignments.clone(),
                });
            }
        }
        Ok(out)
    }

    /// The grid's combinations in order: a label (`key=value,...`, empty without a grid) and the
    /// assignments.
    fn grid_combinations(&self) -> Result<Vec<Combination>, GaitError> {
        let Some(grid) = &self.run.grid else {
            return Ok(vec![(String::new(), Vec::new())]);
        };
        let mut combos: Vec<Combination> = vec![(String::new(), Vec::new())];
        for (key, values) in grid {
            if ["speeds_m_s", "variants", "name", "grid", "data_sets"].contains(&key.as_str()) {
                return Err(GaitError::field(
                    format!("grid.{key}"),
                    "a grid varies model fields; speeds, variants, names and data sets are set outside it",
                ));
            }
            // Fields a sweep never reads: varying them would make identical variants.
            let root = key.split(['.', '[']).next().unwrap_or(key);
            if IGNORED_BY_SWEEPS.contains(&root) {
                return Err(GaitError::field(
                    format!("grid.{key}"),
                    format!("`{root}` is read by `gait shoot` or `optimize`, not by a sweep: every variant would be the same"),
                ));
            }
            let list = values
                .as_array()
                .filter(|l| !l.is_empty())
                .ok_or_else(|| GaitError::field(format!("grid.{key}"), "must be a non-empty list of values"))?;
            let mut next = Vec::new();
            for (label, assignments) in &combos {
                for v in list {
                    let mut a = assignments.clone();
                    a.push((key.clone(), v.clone()));
                    let part = format!("{key}={v}");
                    next.push((
                        if label.is_empty() {
                            part
                        } else {
                            format!("{label},{part}")
                        },
                        a,
                    ));
                }
            }
            combos = next;
            if combos.len() > MAX_VARIANTS {
                return Err(GaitError::field(
                    "grid",
                    format!("more than {MAX_VARIANTS} combinations: at most {MAX_VARIANTS} variants"),
                ));
            }
        }
        Ok(combos)
    }

    /// The declared variants laid over the base, as JSON objects (the base alone if none).
    fn declared_variants(&self) -> Result<Vec<Map<String, Value>>, GaitError> {
        let mut base: Map<String, Value> = self.source.as_object().cloned().unwrap_or_default();
        base.remove("variants");
        base.remove("grid");
        if self.run.variants.is_empty() {
            return Ok(vec![base]);
        }
        let mut names = std::collections::BTreeSet::new();
        let mut out = Vec::new();
        for (i, v) in self.run.variants.iter().enumerate() {
            let field = format!("variants[{i}]");
            let obj = v
                .as_object()
                .ok_or_else(|| GaitError::field(&field, "must be an object"))?;
            let name = obj
                .get("name")
                .and_then(Value::as_str)
                .ok_or_else(|| GaitError::field(&field, "needs a `name` (string)"))?;
            if name.len() > MAX_NAME {
                return Err(GaitError::field(
                    format!("{field}.name"),
                    format!(
                        "{} characters: at most {MAX_NAME} (it names the variant's folder)",
                        name.len()
                    ),
                ));
            }
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.+".contains(c)) {
                return Err(GaitError::field(
                    format!("{field}.name"),
                    format!("`{name}`: use letters, digits and - _ . + only"),
                ));
            }
            if !names.insert(name.to_string()) {
                return Err(GaitError::field(
                    format!("{field}.name"),
                    format!("`{name}` is used twice"),
                ));
            }
            for key in ["variants", "speeds_m_s", "grid", "data_sets"] {
                if obj.contains_key(key) {
                    return Err(GaitError::field(
                        format!("{field}.{key}"),
                        "a variant may not set it (it belongs to the whole run: set it in the base)",
                    ));
                }
            }
            let mut merged = inherited(&base, obj);
            for (k, val) in obj {
                merged.insert(k.clone(), val.clone());
            }
            from_value(
                &self.run.folder,
                &format!("{} (variant {name})", self.path),
                &format!("{field}."),
                &Value::Object(merged.clone()),
            )?;
            out.push(merged);
        }
        Ok(out)
    }
}

/// What `variant` inherits of `base`: everything but the fields its own linked file sets
/// (a variant with `parameters_from_fit` takes k, b and c from the fit, not from the base, so
/// that a base value, e.g. from `--set`, does not collide with it), and but a calibration file
/// whose one coefficient the variant gives itself.
fn inherited(base: &Map<String, Value>, variant: &Map<String, Value>) -> Map<String, Value> {
    let mut out = base.clone();
    for (link, fields) in LINKS {
        if variant.contains_key(link) {
            for f in fields {
                out.remove(*f);
            }
        }
        if fields.len() == 1 && variant.contains_key(fields[0]) {
            out.remove(link);
        }
    }
    out
}

/// One variant of a file, expanded: its name, where errors locate it, the prefix of its fields
/// in errors, and its fields (the base's, the variant's and the grid combination's).
struct Expanded {
    name: String,
    located: String,
    prefix: String,
    object: Map<String, Value>,
    assignments: Assignments,
}

/// Field paths with the values a grid combination gives them, in the grid's key order.
pub type Assignments = Vec<(String, Value)>;

/// One grid combination: its label (`key=value,...`) and the field assignments.
type Combination = (String, Assignments);
