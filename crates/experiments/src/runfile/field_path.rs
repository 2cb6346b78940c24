//! Field paths into a run file (`knee_friction`, `anti_gravity[2]`, `body.height_m`,
//! `variants[1].cost`), as grids and `--set` name them.

use serde_json::{Map, Value};

/// One step of a path: a key, then optionally an index into the list under it.
fn step(part: &str) -> Result<(&str, Option<usize>), String> {
    match part.split_once('[') {
        Some((name, rest)) => {
            let i: usize = rest
                .strip_suffix(']')
                .and_then(|x| x.parse().ok())
                .ok_or(format!("bad index in `{part}`"))?;
            Ok((name, Some(i)))
        }
        None => Ok((part, None)),
    }
}

/// Sets the field at `path` of a run-file object to `value`. Objects on the way are created
/// empty; a list must exist (with the element) to be indexed. Setting a timing closure
/// (`timing.closure`) replaces the whole `timing` object, since the other closures' fields do
/// not apply to it.
pub fn set_path(obj: &mut Map<String, Value>, path: &str, value: Value) -> Result<(), String> {
    set_path_with_defaults(obj, path, value, None)
}

/// [`set_path`], taking a list the file leaves out from `defaults` (the run's fields with their
/// defaults, if known).
pub fn set_path_with_defaults(
    obj: &mut Map<String, Value>,
    path: &str,
    value: Value,
    defaults: Option<&Value>,
) -> Result<(), String> {
    if path.is_empty() {
        return Err("empty field path".into());
    }
    if let Some(prefix) = path.strip_suffix("timing.closure") {
        let mut timing = Map::new();
        timing.insert("closure".into(), value);
        return set_path_with_defaults(obj, &format!("{prefix}timing"), Value::Object(timing), defaults);
    }
    let parts: Vec<&str> = path.split('.').collect();
    let mut current: &mut Map<String, Value> = obj;
    let mut default = defaults;
    for (k, part) in parts.iter().enumerate() {
        let (name, index) = step(part)?;
        let last = k + 1 == parts.len();
        default = default.and_then(|d| d.get(name));
        match index {
            None if last => {
                current.insert(name.to_string(), value);
                return Ok(());
            }
            None => {
                // A missing object starts empty, not from its default: a default's fields
                // (a closure's `swing_fraction`) need not suit what is set in it.
                current = current
                    .entry(name.to_string())
                    .or_insert_with(|| Value::Object(Map::new()))
                    .as_object_mut()
                    .ok_or(format!("`{name}` is not an object"))?;
            }
            Some(i) => {
                if !current.contains_key(name) {
                    if let Some(d) = default.filter(|d| d.is_array()) {
                        current.insert(name.to_string(), d.clone());
                    }
                }
                let slot = current
                    .get_mut(name)
                    .and_then(Value::as_array_mut)
                    .and_then(|a| a.get_mut(i))
                    .ok_or(format!(
                        "`{name}` has no element {i} to set (state the whole list in the file)"
                    ))?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                default = default.and_then(|d| d.get(i));
                current = slot.as_object_mut().ok_or(format!("`{name}[{i}]` is not an object"))?;
            }
        }
    }
    Err("empty field path".into())
}

/// Parses `FIELD=VALUE` (`--set`): the value as JSON, or as a string if it is not JSON
/// (`timing.closure=hip-travel`).
pub fn parse_assignment(text: &str) -> Result<(String, Value), String> {
    let (field, value) = text.split_once('=').ok_or(format!("`{text}`: write FIELD=VALUE"))?;
    let field = field.trim();
    if field.is_empty() {
        return Err(format!("`{text}`: no field before `=`"));
    }
    let value = serde_json::from_str(value.trim()).unwrap_or_else(|_| Value::String(value.trim().to_string()));
    Ok((field.to_string(), value))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn paths_set_keys_list_elements_and_nested_fields() {
        let mut obj = json!({"a": [1, 2, 3], "v": [{"x": 1}]}).as_object().unwrap().clone();
        set_path(&mut obj, "a[1]", json!(9)).unwrap();
        set_path(&mut obj, "b.c", json!("s")).unwrap();
        set_path(&mut obj, "v[0].x", json!(5)).unwrap();
        assert_eq!(
            Value::Object(obj.clone()),
            json!({"a": [1, 9, 3], "b": {"c": "s"}, "v": [{"x": 5}]})
        );
        assert!(set_path(&mut obj, "a[7]", json!(0))
            .unwrap_err()
            .contains("no element 7"));
        assert!(set_path(&mut obj, "a[x]", json!(0)).unwrap_err().contains("bad index"));
        // A list the file leaves out comes from the defaults.
        let defaults = json!({"k": [0.0, 0.0, 0.0]});
        set_path_with_defaults(&mut obj, "k[2]", json!(0.6), Some(&defaults)).unwrap();
        assert_eq!(obj["k"], json!([0.0, 0.0, 0.6]));
        // A closure replaces the whole timing block, at the base or in a variant.
        let mut obj = json!({"timing": {"closure": "fixed-fraction", "swing_fraction": 0.7}, "variants": [{}]})
            .as_object()
            .unwrap()
            .clone();
        set_path(&mut obj, "timing.closure", json!("hip-travel")).unwrap();
        set_path(&mut obj, "variants[0].timing.closure", json!("periodic")).unwrap();
        assert_eq!(obj["timing"], json!({"closure": "hip-travel"}));
        assert_eq!(obj["variants"][0]["timing"], json!({"closure": "periodic"}));
    }

    #[test]
    fn assignments_parse_json_or_fall_back_to_a_string() {
        assert_eq!(
            parse_assignment("knee_friction=0.05").unwrap(),
            ("knee_friction".into(), json!(0.05))
        );
        assert_eq!(
            parse_assignment("timing.closure=hip-travel").unwrap().1,
            json!("hip-travel")
        );
        assert_eq!(parse_assignment("toe_off_deg=[1, 2, 3]").unwrap().1, json!([1, 2, 3]));
        assert!(parse_assignment("knee_friction").is_err());
        assert!(parse_assignment("=3").is_err());
    }
}
