//! `gait calibrate RUN [--out DIR]`.

use crate::calibrate;
use crate::error::GaitError;
use std::path::Path;

/// Arguments of `gait calibrate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run file and its `--set` overrides.
    #[command(flatten)]
    pub run: super::RunArgs,
    /// Output folder (kuo.json or hip_spring.json, calibration.svg; sweeps cached under work/).
    #[arg(long, default_value = "results/calibration")]
    pub out: String,
}

/// Calibrates the Kuo coefficient; the result in short.
pub fn run(args: Args) -> Result<String, GaitError> {
    let r = calibrate::run(&args.run.load()?, Path::new(&args.out))?;
    let file = if r.term == "hip_spring" {
        "hip_spring.json"
    } else {
        "kuo.json"
    };
    Ok(r.render() + &format!("wrote {0}/{file} and {0}/calibration.svg", args.out))
}
