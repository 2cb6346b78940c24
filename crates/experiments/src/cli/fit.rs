//! `gait fit RUN [--swing CSV] [--out DIR]`.

use crate::error::GaitError;
use crate::fit;
use std::path::Path;

/// Arguments of `gait fit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run file and its `--set` overrides.
    #[command(flatten)]
    pub run: super::RunArgs,
    /// The measured swing CSV (default: the fit block's `swing`).
    #[arg(long)]
    pub swing: Option<String>,
    /// Output folder (fit.json, fit.svg).
    #[arg(long, default_value = "results/fit")]
    pub out: String,
}

/// Fits the swing; the fit report as JSON.
pub fn run(args: Args) -> Result<String, GaitError> {
    let report = fit::run(&args.run.load()?, args.swing.as_deref(), Path::new(&args.out))?;
    super::json(&report)
}
