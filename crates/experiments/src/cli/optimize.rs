//! `gait optimize RUN [--variant NAME] [--speed V] [--json]`.

use crate::error::GaitError;
use crate::optimize;

/// Arguments of `gait optimize`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run file and its `--set` overrides.
    #[command(flatten)]
    pub run: super::RunArgs,
    /// The variant (or grid combination) of the run file to solve, by name: required when the
    /// file has variants.
    #[arg(long)]
    pub variant: Option<String>,
    /// Walking speed, m/s (default: the run file's speed_m_s).
    #[arg(long)]
    pub speed: Option<f64>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The optimal gait at one speed, as text or JSON.
pub fn run(args: Args) -> Result<String, GaitError> {
    let report = optimize::run(&args.run.load_single(args.variant.as_deref())?, args.speed)?;
    if args.json {
        super::json(&report)
    } else {
        Ok(optimize::render(&report.optimum))
    }
}
