//! `gait thesis [--free RUN] [--improved RUN] [--out DIR]`.

use crate::error::GaitError;
use crate::{runfile, thesis};
use std::path::Path;

/// Arguments of `gait thesis`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The free-pendulum run file (the thesis's example swing).
    #[arg(long, default_value = "experiments/thesis/free.json")]
    pub free: String,
    /// The improved-model run file (the same swing).
    #[arg(long, default_value = "experiments/thesis/improved.json")]
    pub improved: String,
    /// Output folder.
    #[arg(long, default_value = "results/thesis")]
    pub out: String,
}

/// Rebuilds the thesis's results; the verdicts.
pub fn run(args: Args) -> Result<String, GaitError> {
    let free = runfile::load(&args.free)?;
    let improved = runfile::load(&args.improved)?;
    let r = thesis::run(&free, &improved, Path::new(&args.out))?;
    let verdicts: Vec<String> = r
        .claims
        .iter()
        .map(|c| format!("  {:<22} {}", c.key, if c.holds { "holds" } else { "does not hold" }))
        .collect();
    Ok(format!(
        "{}\nwrote {}/REPORT.md and {} figures",
        verdicts.join("\n"),
        args.out,
        r.figures.len()
    ))
}
