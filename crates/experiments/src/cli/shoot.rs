//! `gait shoot RUN [--json]`.

use crate::error::GaitError;
use crate::{runfile, shoot};

/// Arguments of `gait shoot`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run file (JSON).
    pub run: String,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// Solves the run file's swing; the tables, or the report as JSON.
pub fn run(args: Args) -> Result<String, GaitError> {
    let report = shoot::run(&runfile::load(&args.run)?)?;
    if args.json {
        super::json(&report)
    } else {
        Ok(shoot::render(&report))
    }
}
