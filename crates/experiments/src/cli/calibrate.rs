//! `gait calibrate RUN [--out DIR]`.

use crate::error::GaitError;
use crate::{calibrate, runfile};
use std::path::Path;

/// Arguments of `gait calibrate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run file (JSON) with a `calibrate` block, one model and speeds_m_s.
    pub run: String,
    /// Override a run-file field, as if the file said so: `FIELD=VALUE` with the grid's field
    /// paths (`knee_friction=0.05`, `anti_gravity[2]=0.6`, `body.height_m=1.8`,
    /// `timing.closure=hip-travel`); VALUE is JSON, or a string. Repeatable; recorded in the
    /// output's provenance.
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    pub set: Vec<String>,
    /// Output folder (kuo.json, calibration.svg; sweeps cached under work/).
    #[arg(long, default_value = "results/calibration")]
    pub out: String,
}

/// Calibrates the Kuo coefficient; the result in short.
pub fn run(args: Args) -> Result<String, GaitError> {
    let r = calibrate::run(&runfile::load_with(&args.run, &args.set)?, Path::new(&args.out))?;
    Ok(r.render() + &format!("wrote {0}/kuo.json and {0}/calibration.svg", args.out))
}
