//! `gait fit RUN [--swing CSV] [--out DIR]`.

use crate::error::GaitError;
use crate::{fit, runfile};
use std::path::Path;

/// Arguments of `gait fit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run file (JSON) with a `fit` block.
    pub run: String,
    /// Override a run-file field, as if the file said so: `FIELD=VALUE` with the grid's field
    /// paths (`knee_friction=0.05`, `anti_gravity[2]=0.6`, `body.height_m=1.8`,
    /// `timing.closure=hip-travel`); VALUE is JSON, or a string. Repeatable; recorded in the
    /// output's provenance.
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    pub set: Vec<String>,
    /// The measured swing CSV (default: the fit block's `swing`).
    #[arg(long)]
    pub swing: Option<String>,
    /// Output folder (fit.json, fit.svg).
    #[arg(long, default_value = "results/fit")]
    pub out: String,
}

/// Fits the swing; the fit report as JSON.
pub fn run(args: Args) -> Result<String, GaitError> {
    let report = fit::run(
        &runfile::load_with(&args.run, &args.set)?,
        args.swing.as_deref(),
        Path::new(&args.out),
    )?;
    super::json(&report)
}
