//! `gait merge`: joins the shards of a sweep run as `gait sweep --shard K/N` into the result the
//! unsharded sweep writes, byte for byte.

use super::finalise::{finalise, linked_file_hashes, Ending};
use crate::error::GaitError;
use crate::results::{Point, Summary};
use std::path::{Path, PathBuf};

/// Reads the shard summary in `dir`.
fn read_shard(dir: &Path) -> Result<(PathBuf, Summary), GaitError> {
    let path = dir.join("summary.json");
    let text = crate::input::read_text(&path, crate::input::MAX_SUMMARY_BYTES)?;
    let summary: Summary = serde_json::from_str(&text).map_err(|e| GaitError::RunFile {
        path: path.display().to_string(),
        reason: format!("not a sweep summary of this version: {e}"),
    })?;
    Ok((path, summary))
}

/// Joins the shards' `summary.json` files in `dirs` into one result set in `out`, byte-identical
/// to the unsharded sweep. Refuses shards of different run files, tool versions, builds or linked
/// files, and names the variants no shard holds.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Summary, GaitError> {
    // The merged result must not overwrite a shard it reads.
    let target = out.canonicalize().ok();
    if let Some(d) = dirs
        .iter()
        .find(|d| target.is_some() && d.canonicalize().ok() == target)
    {
        return Err(GaitError::field(
            "--out",
            format!(
                "{} is one of the shards merged: write the result elsewhere",
                d.display()
            ),
        ));
    }
    let shards = dirs.iter().map(|d| read_shard(d)).collect::<Result<Vec<_>, _>>()?;
    let Some((first_path, first)) = shards.first() else {
        return Err(GaitError::field("merge", "name at least one folder"));
    };
    let Some(first_shard) = &first.shard else {
        return Err(not_a_shard(first_path));
    };
    for (path, s) in &shards {
        let Some(shard) = &s.shard else {
            return Err(not_a_shard(path));
        };
        for (field, same) in [
            ("provenance.tool", s.provenance.tool == first.provenance.tool),
            (
                "provenance.run_file",
                s.provenance.run_file == first.provenance.run_file,
            ),
            ("provenance.run", s.provenance.run == first.provenance.run),
            (
                "provenance.overrides",
                s.provenance.overrides == first.provenance.overrides,
            ),
            ("provenance.command", s.provenance.command == first.provenance.command),
            ("shard.build", shard.build == first_shard.build),
            ("shard.linked_files", shard.linked_files == first_shard.linked_files),
        ] {
            if !same {
                return Err(GaitError::field(
                    format!("merge: {}", path.display()),
                    format!(
                        "its {field} differs from {}'s: shards of different sweeps, builds or linked files",
                        first_path.display()
                    ),
                ));
            }
        }
    }
    let run_file = &first.provenance.run_file;
    let text = serde_json::to_string(&first.provenance.run).map_err(|e| GaitError::field("merge", e.to_string()))?;
    let mut loaded = crate::runfile::parse(run_file, &text)?;
    // The run already has the shards' `--set` assignments applied; keep their record.
    loaded.overrides = first.provenance.overrides.clone();
    let variants = loaded.variants()?;
    // The merged result is labelled with the linked files as they are now: they must be the
    // ones the shards were computed with.
    let now = linked_file_hashes(&variants)?;
    if now != first_shard.linked_files {
        return Err(GaitError::field(
            "merge",
            format!(
                "the linked files (kuo_calibration, hip_spring_calibration, parameters_from_fit) have changed since the shards were computed: shards {:?}, now {now:?}",
                first_shard.linked_files
            ),
        ));
    }
    let grid = &first.speeds_m_s;
    let run_grid = match &loaded.run.speeds_m_s {
        Some(s) => crate::runfile::speeds(s).map_err(|r| GaitError::field("speeds_m_s", r))?,
        None => Vec::new(),
    };
    for (path, s) in &shards {
        if s.speeds_m_s != run_grid {
            return Err(GaitError::field(
                format!("merge: {}", path.display()),
                "its speeds_m_s are not the run file's",
            ));
        }
        check_points(path, s, &variants, grid)?;
    }
    let mut points: Vec<Point> = Vec::new();
    let mut missing = Vec::new();
    for (_, run) in &variants {
        let name = run.name.clone().unwrap_or_default();
        let mine: Vec<&Point> = shards.iter().flat_map(|(_, s)| s.points_of(&name)).collect();
        if mine.len() != grid.len() {
            missing.push(name);
            continue;
        }
        points.extend(mine.into_iter().cloned());
    }
    if !missing.is_empty() {
        return Err(GaitError::field(
            "merge",
            format!("no shard holds every point of: {}", missing.join(", ")),
        ));
    }
    let ending = Ending {
        shard: None,
        skip_figures: false,
        command: &first.provenance.command,
    };
    finalise(&loaded, &variants, grid, points, out, &ending)
}

/// Refuses a shard whose points do not belong to the run (a variant it does not have, a speed
/// off its grid) or carry values no optimisation writes (not finite, or a cadence, step length,
/// swing time or cost beyond any gait's).
fn check_points(
    path: &Path,
    shard: &Summary,
    variants: &[(usize, crate::runfile::RunFile)],
    grid: &[f64],
) -> Result<(), GaitError> {
    let bad = |what: String| GaitError::field(format!("merge: {}", path.display()), what);
    for p in &shard.points {
        if !variants
            .iter()
            .any(|(_, r)| r.name.as_deref() == Some(p.variant.as_str()))
        {
            return Err(bad(format!(
                "a point of variant `{}`, which the run does not have",
                p.variant
            )));
        }
        if !grid.contains(&p.speed()) {
            return Err(bad(format!("a point at {} m/s, off the run's speeds", p.speed())));
        }
        let o = &p.optimum;
        for (field, value, limit) in [
            ("cadence_steps_min", o.cadence_steps_min, 1e3),
            ("step_length_m", o.step_length_m, 10.0),
            ("swing_time_s", o.swing_time_s, 10.0),
            ("cost_J_per_m", o.cost_per_m, 1e7),
        ] {
            if let Some(v) = value.filter(|v| !(v.is_finite() && v.abs() <= limit)) {
                return Err(bad(format!(
                    "{} at {} m/s has {field} = {v:.3e}, beyond any gait's (|x| <= {limit:.0e})",
                    p.variant,
                    p.speed()
                )));
            }
        }
    }
    Ok(())
}

fn not_a_shard(path: &Path) -> GaitError {
    GaitError::field(
        format!("merge: {}", path.display()),
        "not a shard of `gait sweep --shard K/N` (no build record)",
    )
}
