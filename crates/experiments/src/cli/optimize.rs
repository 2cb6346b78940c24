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
    /// Also write one stride of the optimal gait to FILE as an OpenSim Storage file (`.mot`:
    /// time, pelvis_tx, pelvis_ty, hip_flexion_r/l, knee_angle_r/l in OpenSim's signs), and the
    /// same over % of the gait cycle to FILE with the extension `.csv`.
    #[arg(long, value_name = "FILE")]
    pub mot: Option<std::path::PathBuf>,
}

/// The optimal gait at one speed, as text or JSON.
pub fn run(args: Args) -> Result<String, GaitError> {
    let report = optimize::run(&args.run.load_single(args.variant.as_deref())?, args.speed)?;
    if let Some(mot) = &args.mot {
        optimize::export(&crate::output::sorted(&report)?, mot)?;
    }
    if args.json {
        super::json(&report)
    } else {
        Ok(optimize::render(&report.optimum))
    }
}
