//! `gait optimize RUN [--speed V] [--json]`.

use crate::error::GaitError;
use crate::{optimize, runfile};

/// Arguments of `gait optimize`.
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
    /// Walking speed, m/s (default: the run file's speed_m_s).
    #[arg(long)]
    pub speed: Option<f64>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The optimal gait at one speed, as text or JSON.
pub fn run(args: Args) -> Result<String, GaitError> {
    let report = optimize::run(&runfile::load_with(&args.run, &args.set)?, args.speed)?;
    if args.json {
        super::json(&report)
    } else {
        Ok(optimize::render(&report.optimum))
    }
}
