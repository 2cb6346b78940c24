//! Writing output files: atomically (a reader never sees half a file, and an interrupted run
//! leaves no torn file behind), JSON pretty-printed with a final newline, and the fingerprints
//! that label what produced them.

use crate::error::GaitError;
use serde::Serialize;
use std::path::Path;

/// FNV-1a, 64 bit, as 16 hex digits: a stable key for resumable point files and a content hash
/// of linked files (not a security hash).
pub fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

/// A fingerprint of the build: the hash of its compiled sources, compiler and target that
/// `build.rs` records (`GAITOPT_SOURCE_HASH`), so that a rebuilt tool never resumes from points
/// an older build computed. It is the same from the `gait` binary and from the Python extension
/// (a hash of the running executable would be the interpreter's there).
pub fn build() -> &'static str {
    env!("GAITOPT_SOURCE_HASH")
}

/// Writes `text` to `path` atomically: a temporary file in the same folder, then a rename. The
/// temporary name carries the process and a per-process counter, so no two writers share one.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), GaitError> {
    static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!("{name}.tmp.{}.{n}", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| GaitError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| GaitError::io(path, e))
}

/// `value` as JSON with every object's keys in alphabetical order: the form of every file the
/// project writes (and of `--json`), whatever the order of a struct's fields.
pub fn sorted(value: &impl Serialize) -> Result<serde_json::Value, GaitError> {
    serde_json::to_value(value).map_err(|e| GaitError::field("output", e.to_string()))
}

/// Writes `value` as pretty JSON with a final newline to `path`, atomically (fields in the
/// order `value` serialises them).
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<(), GaitError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| GaitError::field("output", e.to_string()))?;
    write_atomic(path, &(text + "\n"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn concurrent_writers_never_share_a_temporary_file() {
        let dir = std::env::temp_dir().join(format!("gaitopt-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("same.json");
        std::thread::scope(|s| {
            for i in 0..8 {
                let path = &path;
                s.spawn(move || write_atomic(path, &format!("{i}")).unwrap());
            }
        });
        assert!(std::fs::read_to_string(&path).unwrap().parse::<u32>().unwrap() < 8);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        // From the FNV reference (draft-eastlake-fnv): "" and "a".
        assert_eq!(fnv1a(b""), "cbf29ce484222325");
        assert_eq!(fnv1a(b"a"), "af63dc4c8601ec8c");
    }
}
