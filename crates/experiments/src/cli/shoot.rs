//! `gait shoot RUN [--variant NAME] [--json]`.

use crate::error::GaitError;
use crate::shoot;

/// Arguments of `gait shoot`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run file and its `--set` overrides.
    #[command(flatten)]
    pub run: super::RunArgs,
    /// The variant (or grid combination) of the run file to solve, by name: required when the
    /// file has variants.
    #[arg(long)]
    pub variant: Option<String>,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// Solves the run file's swing; the tables, or the report as JSON.
pub fn run(args: Args) -> Result<String, GaitError> {
    let report = shoot::run(&args.run.load_single(args.variant.as_deref())?)?;
    if args.json {
        super::json(&report)
    } else {
        Ok(shoot::render(&report))
    }
}
