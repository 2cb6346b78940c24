//! The `gait` command line: one module per subcommand, each its arguments (clap) and a thin
//! `run` over the library function that does the work, returning the text to print.
//! `main.rs` parses, runs and prints.

pub mod calibrate;
pub mod fit;
pub mod merge;
pub mod optimize;
pub mod shoot;
pub mod sweep;
pub mod thesis;

use crate::error::GaitError;
use clap::{Parser, Subcommand};

/// `gait`: the command line.
#[derive(Debug, Parser)]
#[command(
    name = "gait",
    version,
    about = "Energy-optimal walking gaits of the ballistic swing model"
)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Solve one swing (toe_off_deg, heel_strike_deg, swing_time_s) by shooting.
    Shoot(shoot::Args),
    /// Find the energy-optimal gait at one speed.
    Optimize(optimize::Args),
    /// Optimise every (variant, speed) point of a run file, in parallel, and compare with data.
    Sweep(sweep::Args),
    /// Rebuild the thesis's tables and figures and write REPORT.md beside them.
    Thesis(thesis::Args),
    /// Calibrate Kuo's swing-cost coefficient on observed cadence (the run file's `calibrate` block).
    Calibrate(calibrate::Args),
    /// Identify k, b, c from a measured swing (the run file's `fit` block).
    Fit(fit::Args),
    /// Join the summaries of sharded sweeps into one result set, as the unsharded sweep writes it.
    Merge(merge::Args),
}

impl Cli {
    /// Runs the subcommand; returns what it prints on success.
    pub fn run(self) -> Result<String, GaitError> {
        match self.command {
            Command::Shoot(a) => shoot::run(a),
            Command::Optimize(a) => optimize::run(a),
            Command::Sweep(a) => sweep::run(a),
            Command::Thesis(a) => thesis::run(a),
            Command::Calibrate(a) => calibrate::run(a),
            Command::Fit(a) => fit::run(a),
            Command::Merge(a) => merge::run(a),
        }
    }
}

/// `value` as pretty JSON with every object's keys sorted (the form of the project's files).
fn json<T: serde::Serialize>(value: &T) -> Result<String, GaitError> {
    let sorted = serde_json::to_value(value).map_err(|e| GaitError::field("output", e.to_string()))?;
    serde_json::to_string_pretty(&sorted).map_err(|e| GaitError::field("output", e.to_string()))
}
