//! Duplicate keys in a JSON object: serde_json keeps the last silently, so a run file that says
//! `"knee_friction": 0.05` twice would run with whichever came last. Found here, with the path.

use serde::de::{DeserializeSeed, Deserializer, Error, MapAccess, SeqAccess, Visitor};
use std::collections::BTreeSet;
use std::fmt;

/// The field path of the first key that appears twice in one object of the JSON `text`
/// (`variants[1].cost`), or `None`. Text that is not JSON is `None` too: serde's own error
/// says why.
pub fn first_duplicate_key(text: &str) -> Option<String> {
    let mut de = serde_json::Deserializer::from_str(text);
    match (Unique { path: String::new() }).deserialize(&mut de) {
        Err(e) => e.to_string().strip_prefix(DUPLICATE).map(|p| {
            // serde_json appends the position: keep the path alone.
            p.rsplit_once(" at line ").map_or(p, |(path, _)| path).to_string()
        }),
        Ok(()) => None,
    }
}

const DUPLICATE: &str = "duplicate key: ";

/// Walks one JSON value at `path`, failing at the first duplicate key.
struct Unique {
    path: String,
}

impl Unique {
    fn child(&self, key: &str) -> Unique {
        let path = if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        };
        Unique { path }
    }
}

impl<'de> DeserializeSeed<'de> for Unique {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Unique {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any JSON value")
    }

    fn visit_bool<E: Error>(self, _: bool) -> Result<(), E> {
        Ok(())
    }
    fn visit_i64<E: Error>(self, _: i64) -> Result<(), E> {
        Ok(())
    }
    fn visit_u64<E: Error>(self, _: u64) -> Result<(), E> {
        Ok(())
    }
    fn visit_f64<E: Error>(self, _: f64) -> Result<(), E> {
        Ok(())
    }
    fn visit_str<E: Error>(self, _: &str) -> Result<(), E> {
        Ok(())
    }
    fn visit_unit<E: Error>(self) -> Result<(), E> {
        Ok(())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let mut i = 0;
        while seq
            .next_element_seed(Unique {
                path: format!("{}[{i}]", self.path),
            })?
            .is_some()
        {
            i += 1;
        }
        Ok(())
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut seen = BTreeSet::new();
        while let Some(key) = map.next_key::<String>()? {
            let child = self.child(&key);
            if !seen.insert(key) {
                return Err(A::Error::custom(format!("{DUPLICATE}{}", child.path)));
            }
            map.next_value_seed(child)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::first_duplicate_key;

    #[test]
    fn a_key_twice_is_found_with_its_path_and_nothing_else_is() {
        assert_eq!(first_duplicate_key(r#"{"a": 1, "b": 2, "a": 3}"#).as_deref(), Some("a"));
        assert_eq!(
            first_duplicate_key(r#"{"variants": [{}, {"cost": [], "x": {"k": 1, "k": 2}}]}"#).as_deref(),
            Some("variants[1].x.k")
        );
        // The same key in two objects, or twice in a list, is no duplicate.
        assert_eq!(
            first_duplicate_key(r#"{"v": [{"a": 1}, {"a": 2}], "w": {"a": [1, 1]}}"#),
            None
        );
        assert_eq!(first_duplicate_key("not json"), None);
    }
}
