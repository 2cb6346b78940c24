//! The end of a sweep or a merge: `summary.json`, `points.csv`, the figures and `REPORT.md`
//! written from the points.

use super::{figures, report};
use crate::error::GaitError;
use crate::output::{build, fnv1a, write_atomic, write_json};
use crate::results::{Point, ShardRecord, Summary};
use crate::runfile::{Loaded, RunFile};
use std::collections::BTreeMap;
use std::path::Path;

/// How a sweep or a merge ends: the slice a shard is, whether to skip the figures, and the
/// command and options that decide its points, as its provenance records them.
pub(super) struct Ending<'a> {
    /// `(K, N)` for a shard.
    pub shard: Option<(usize, usize)>,
    /// Write no figures.
    pub skip_figures: bool,
    /// `sweep`, with `--point-time-limit S` where one was set.
    pub command: &'a str,
}

/// The provenance's command of a sweep with per-point wall-clock limit `limit_s`.
pub(super) fn sweep_command(limit_s: Option<f64>) -> String {
    match limit_s {
        Some(s) => format!("sweep --point-time-limit {s}"),
        None => "sweep".into(),
    }
}

/// Writes `summary.json`, `points.csv` and the figures of `points` (in variant, then speed
/// order) for `variants`; a shard's summary says which slice it is.
pub(super) fn finalise(
    loaded: &Loaded,
    variants: &[(usize, RunFile)],
    grid: &[f64],
    points: Vec<Point>,
    out: &Path,
    ending: &Ending,
) -> Result<Summary, GaitError> {
    let (shard, skip_figures) = (ending.shard, ending.skip_figures);
    std::fs::create_dir_all(out).map_err(|e| GaitError::io(out, e))?;
    let mut summary = Summary::new(loaded, variants, grid, points)?;
    summary.provenance.command = ending.command.into();
    write_atomic(&out.join("points.csv"), &summary.csv())?;
    if shard.is_none() && !skip_figures {
        // The earlier sweep's manifest is its summary.json, still on disk until written below.
        let earlier = earlier_figures(out);
        summary.figures = figures::draw(out, loaded, variants, &summary)?;
        summary.warnings = tidy(out, &earlier, &summary.figures)?;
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

/// The figures an earlier sweep into `out` wrote, as its `summary.json` lists them (its
/// manifest; none if there is no readable one).
fn earlier_figures(out: &Path) -> Vec<String> {
    crate::input::read_text(out.join("summary.json"), crate::input::MAX_SUMMARY_BYTES)
        .ok()
        .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
        .and_then(|v| {
            v["figures"]
                .as_array()
                .map(|a| a.iter().filter_map(|f| f.as_str().map(String::from)).collect())
        })
        .unwrap_or_default()
}

/// Makes `out` hold only what this sweep wrote: removes the figures of the `earlier` sweep's
/// manifest that this one (`now`) did not draw again, and returns a warning naming every other
/// file it did not write (left alone). Only plain `.svg` names are ever removed.
fn tidy(out: &Path, earlier: &[String], now: &[String]) -> Result<Vec<String>, GaitError> {
    for name in earlier.iter().filter(|n| !now.contains(n)) {
        let plain = Path::new(name).file_name().is_some_and(|f| f == name.as_str()) && name.ends_with(".svg");
        if plain {
            let path = out.join(name);
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(GaitError::io(&path, e)),
                _ => {}
            }
        }
    }
    let ours = ["summary.json", "points.csv", "REPORT.md", "points"];
    let mut others: Vec<String> = std::fs::read_dir(out)
        .map_err(|e| GaitError::io(out, e))?
        .filter_map(|entry| entry.ok()?.file_name().into_string().ok())
        .filter(|n| !ours.contains(&n.as_str()) && !now.contains(n) && !n.contains(".tmp."))
        .collect();
    others.sort();
    Ok(if others.is_empty() {
        Vec::new()
    } else {
        vec![format!(
            "{} holds files this sweep did not write, left alone: {}",
            out.display(),
            others.join(", ")
        )]
    })
}

/// The content hash (FNV-1a) of every file the variants link to (`kuo_calibration`,
/// `hip_spring_calibration`, `parameters_from_fit`), by path.
pub(super) fn linked_file_hashes(variants: &[(usize, RunFile)]) -> Result<BTreeMap<String, String>, GaitError> {
    let mut out = BTreeMap::new();
    for (_, run) in variants {
        let links = [
            &run.kuo_calibration,
            &run.hip_spring_calibration,
            &run.parameters_from_fit,
        ];
        for file in links.into_iter().flatten() {
            if !out.contains_key(file) {
                let path = run.linked_path(file);
                let text = crate::input::read_text(&path, crate::input::MAX_INPUT_BYTES)?;
                out.insert(file.clone(), fnv1a(text.as_bytes()));
            }
        }
    }
    Ok(out)
}
