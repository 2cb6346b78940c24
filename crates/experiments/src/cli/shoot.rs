//! `gait shoot RUN [--json]`.

use crate::error::GaitError;
use crate::shoot;

/// Arguments of `gait shoot`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run file and its `--set` overrides.
    #[command(flatten)]
    pub run: super::RunArgs,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// Solves the run file's swing; the tables, or the report as JSON.
pub fn run(args: Args) -> Result<String, GaitError> {
    let report = shoot::run(&args.run.load()?)?;
    if args.json {
        super::json(&report)
    } else {
        Ok(shoot::render(&report))
    }
}
