//! The end of a sweep or a merge: `summary.json`, `points.csv`, the figures and `REPORT.md`
//! written from the points.

use super::{figures, report};
use crate::error::GaitError;
use crate::output::{build, fnv1a, write_atomic, write_json};
use crate::results::{Point, ShardRecord, Summary};
use crate::runfile::{Loaded, RunFile};
use std::collections::BTreeMap;
use std::path::Path;

/// Writes `summary.json`, `points.csv` and the figures of `points` (in variant, then speed
/// order) for `variants`; a shard's summary says which slice it is.
pub(super) fn finalise(
    loaded: &Loaded,
    variants: &[(usize, RunFile)],
    grid: &[f64],
    points: Vec<Point>,
    out: &Path,
    shard: Option<(usize, usize)>,
    skip_figures: bool,
) -> Result<Summary, GaitError> {
    std::fs::create_dir_all(out).map_err(|e| GaitError::io(out, e))?;
    let mut summary = Summary::new(loaded, variants, grid, points)?;
    write_atomic(&out.join("points.csv"), &summary.csv())?;
    if shard.is_none() && !skip_figures {
        summary.figures = figures::draw(out, loaded, variants, &summary)?;
    }
    if let Some((index, count)) = shard {
        // What `gait merge` must find equal in every shard, and equal to the linked files it
        // reads when it labels the merged result.
        summary.shard = Some(ShardRecord {
            index,
            count,
            build: build().to_string(),
            // Every variant's, not only this shard's: all shards record the same files.
            linked_files: linked_file_hashes(&loaded.variants()?)?,
        });
    }
    write_json(&out.join("summary.json"), &summary.to_json()?)?;
    if shard.is_none() && !skip_figures {
        write_atomic(&out.join("REPORT.md"), &report::render(&summary))?;
    }
    Ok(summary)
}

/// The content hash (FNV-1a) of every file the variants link to (`kuo_calibration`,
/// `parameters_from_fit`), by path.
pub(super) fn linked_file_hashes(variants: &[(usize, RunFile)]) -> Result<BTreeMap<String, String>, GaitError> {
    let mut out = BTreeMap::new();
    for (_, run) in variants {
        for file in [&run.kuo_calibration, &run.parameters_from_fit].into_iter().flatten() {
            if !out.contains_key(file) {
                let bytes = std::fs::read(file).map_err(|e| GaitError::io(file, e))?;
                out.insert(file.clone(), fnv1a(&bytes));
            }
        }
    }
    Ok(out)
}
