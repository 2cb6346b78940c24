//! Reading input files (run files, the files they link to, measured swings, shard summaries):
//! only regular files, and none larger than a cap, so that a FIFO cannot hang a run and a device
//! such as `/dev/zero` cannot fill the memory.

use crate::error::GaitError;
use std::io::Read;
use std::path::Path;

/// The largest run file, calibration, fit result or measured swing read, bytes (16 MiB). The
/// canonical run file is 7 kB and a fit result 3 kB; a run file with the largest speed list and
/// variant count allowed is below 2 MiB.
pub const MAX_INPUT_BYTES: u64 = 16 << 20;

/// The largest shard summary `gait merge` reads, bytes (512 MiB): the canonical sweep's summary
/// is 3.9 MB for 783 points, about 5 kB a point, so the largest sweep allowed
/// ([`crate::runfile::MAX_POINTS`], 20,000 points) writes about 100 MB.
pub const MAX_SUMMARY_BYTES: u64 = 512 << 20;

/// The text of the file at `path`, if it is a regular file (symbolic links followed) of at most
/// `cap` bytes and UTF-8; the error names the file and the reason.
pub fn read_text(path: impl AsRef<Path>, cap: u64) -> Result<String, GaitError> {
    let path = path.as_ref();
    let bad = |reason: String| GaitError::RunFile {
        path: path.display().to_string(),
        reason,
    };
    let meta = std::fs::metadata(path).map_err(|e| GaitError::io(path, e))?;
    if !meta.is_file() {
        return Err(bad(
            "not a regular file (a folder, FIFO or device cannot be read as one)".into(),
        ));
    }
    if meta.len() > cap {
        return Err(bad(format!("{} bytes: at most {cap} are read", meta.len())));
    }
    let file = std::fs::File::open(path).map_err(|e| GaitError::io(path, e))?;
    // The size may change between the check and the read: never read more than the cap.
    let mut bytes = Vec::new();
    file.take(cap + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| GaitError::io(path, e))?;
    if bytes.len() as u64 > cap {
        return Err(bad(format!("grew past {cap} bytes while it was read")));
    }
    String::from_utf8(bytes).map_err(|e| bad(format!("not UTF-8 text: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("gaitopt-input-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_regular_file_within_the_cap_is_read() {
        let dir = scratch("ok");
        let path = dir.join("a.json");
        std::fs::write(&path, "{}").unwrap();
        assert_eq!(read_text(&path, 2).unwrap(), "{}");
        let e = read_text(&path, 1).unwrap_err().to_string();
        assert!(e.contains("2 bytes: at most 1"), "{e}");
    }

    #[test]
    fn a_folder_a_fifo_and_a_device_are_refused_at_once() {
        let dir = scratch("kinds");
        let e = read_text(&dir, MAX_INPUT_BYTES).unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
        let fifo = dir.join("fifo");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            // Opening a FIFO with no writer would block: the check comes first.
            let e = read_text(&fifo, MAX_INPUT_BYTES).unwrap_err().to_string();
            assert!(e.contains("not a regular file"), "{e}");
        }
        if Path::new("/dev/zero").exists() {
            let e = read_text("/dev/zero", MAX_INPUT_BYTES).unwrap_err().to_string();
            assert!(e.contains("not a regular file"), "{e}");
        }
    }
}
