//! Variants and parameter grids: each declared variant laid over the base, then every grid
//! combination laid over each variant, in a stable order.

use super::field_path::set_path;
use super::parse::{from_value, Loaded};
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
    /// The variants in file order: `(index, run)` with each variant's fields laid over the base.
    /// A file without variants has one, named `base`.
    pub fn variants(&self) -> Result<Vec<(usize, RunFile)>, GaitError> {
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
                let run = from_value(&located, &prefix, &Value::Object(merged))?;
                out.push((out.len(), run));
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
            if ["speeds_m_s", "variants", "name", "grid"].contains(&key.as_str()) {
                return Err(GaitError::field(
                    format!("grid.{key}"),
                    "a grid varies model fields; speeds, variants and names are set outside it",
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
            for key in ["variants", "speeds_m_s", "grid"] {
                if obj.contains_key(key) {
                    return Err(GaitError::field(format!("{field}.{key}"), "a variant may not set it"));
                }
            }
            let mut merged = base.clone();
            for (k, val) in obj {
                merged.insert(k.clone(), val.clone());
            }
            from_value(
                &format!("{} (variant {name})", self.path),
                &format!("{field}."),
                &Value::Object(merged.clone()),
            )?;
            out.push(merged);
        }
        Ok(out)
    }
}

/// One grid combination: its label (`key=value,...`) and the field assignments.
type Combination = (String, Vec<(String, Value)>);
