//! `gait merge DIR... --out DIR`.

use crate::error::GaitError;
use crate::sweep;
use std::path::{Path, PathBuf};

/// Arguments of `gait merge`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The shards' output folders.
    #[arg(required = true)]
    pub dirs: Vec<String>,
    /// Output folder of the merged result.
    #[arg(long)]
    pub out: String,
}

/// Merges the shards; the summary table.
pub fn run(args: Args) -> Result<String, GaitError> {
    let dirs: Vec<PathBuf> = args.dirs.iter().map(PathBuf::from).collect();
    let summary = sweep::merge(&dirs, Path::new(&args.out))?;
    Ok(format!(
        "{}\nmerged {} shards into {}/summary.json",
        summary.render(),
        dirs.len(),
        args.out
    ))
}
