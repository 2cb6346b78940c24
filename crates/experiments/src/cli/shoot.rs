//! `gait shoot RUN [--json]`.

use crate::error::GaitError;
use crate::{runfile, shoot};

/// Arguments of `gait shoot`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run file (JSON).
    pub run: String,
    /// Override a run-file field, as if the file said so: `FIELD=VALUE` with the grid's field
    /// paths (`knee_friction=0.05`, `anti_gravity[2]=0.6`, `body.height_m=1.8`,
    /// `timing.closure=hip-travel`); VALUE is JSON, or a string. Repeatable; recorded in the
    /// output's provenance.
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    pub set: Vec<String>,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// Solves the run file's swing; the tables, or the report as JSON.
pub fn run(args: Args) -> Result<String, GaitError> {
    let report = shoot::run(&runfile::load_with(&args.run, &args.set)?)?;
    if args.json {
        super::json(&report)
    } else {
        Ok(shoot::render(&report))
    }
}
