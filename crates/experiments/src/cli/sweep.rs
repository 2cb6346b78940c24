//! `gait sweep RUN --out DIR [--point-time-limit S] [--shard K/N]`.

use crate::error::GaitError;
use crate::sweep::{self, SweepOptions};
use std::path::Path;

/// Arguments of `gait sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run file and its `--set` overrides.
    #[command(flatten)]
    pub run: super::RunArgs,
    /// Output folder (summary.json, points.csv, points/, plots).
    #[arg(long)]
    pub out: String,
    /// Stop after computing this many new points (to test resumption).
    #[arg(long, hide = true)]
    pub stop_after: Option<usize>,
    /// Wall-clock limit per point and pass, s: a point past it is recorded as failed (results
    /// then depend on the machine's speed; by default there is no limit).
    #[arg(long)]
    pub point_time_limit: Option<f64>,
    /// Run only slice K of N (`K/N`, 1-based) of the variants; join the slices with `gait merge`.
    #[arg(long)]
    pub shard: Option<String>,
}

/// Parses `K/N` with 1 <= K <= N.
fn shard(text: &str) -> Result<(usize, usize), GaitError> {
    let bad = || GaitError::field("--shard", format!("`{text}`: write K/N with 1 <= K <= N"));
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// Runs the sweep; the summary table.
pub fn run(args: Args) -> Result<String, GaitError> {
    let loaded = args.run.load()?;
    if let Some(t) = args.point_time_limit {
        if !(t.is_finite() && t > 0.0 && t <= 1e7) {
            return Err(GaitError::field(
                "--point-time-limit",
                format!("{t} must be a number of seconds in (0, 1e7]"),
            ));
        }
    }
    let options = SweepOptions {
        stop_after: args.stop_after,
        point_time_limit_s: args.point_time_limit,
        shard: args.shard.as_deref().map(shard).transpose()?,
        skip_figures: false,
        cancel: None,
        screening: None,
    };
    let summary = sweep::run(&loaded, Path::new(&args.out), &options)?;
    let warnings: String = summary.warnings.iter().map(|w| format!("\nwarning: {w}")).collect();
    Ok(format!(
        "{}\nwrote {}/summary.json and {}/points.csv{warnings}",
        summary.render(),
        args.out,
        args.out
    ))
}
