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
    /// Worker threads of the parallel commands (`sweep`, `calibrate`), 1 to 256 (default:
    /// `RAYON_NUM_THREADS`, else one per core). The results are the same whatever it is.
    #[arg(long, global = true, value_name = "N")]
    pub threads: Option<usize>,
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

/// The most worker threads a run may ask for with `RAYON_NUM_THREADS`: a sweep's points are
/// independent and CPU-bound, so threads beyond the cores only cost their stacks and their
/// start-up (99,999 of them turned a 0.8 s sweep into a minute).
pub const MAX_THREADS: usize = 256;

/// Refuses a `RAYON_NUM_THREADS` (read by rayon when the first parallel loop starts) that is not
/// a count in `0..=MAX_THREADS` (0: one per core, rayon's default).
pub fn check_thread_count(value: Option<&str>) -> Result<(), GaitError> {
    let Some(v) = value.filter(|v| !v.trim().is_empty()) else {
        return Ok(());
    };
    match v.trim().parse::<usize>() {
        Ok(n) if n <= MAX_THREADS => Ok(()),
        _ => Err(GaitError::field(
            "RAYON_NUM_THREADS",
            format!("`{v}`: give a thread count from 1 to {MAX_THREADS} (0 or unset: one per core)"),
        )),
    }
}

impl Cli {
    /// Runs the subcommand; returns what it prints on success.
    pub fn run(self) -> Result<String, GaitError> {
        check_thread_count(std::env::var("RAYON_NUM_THREADS").ok().as_deref())?;
        if let Some(n) = self.threads {
            if !(1..=MAX_THREADS).contains(&n) {
                return Err(GaitError::field(
                    "--threads",
                    format!("{n}: give a thread count from 1 to {MAX_THREADS}"),
                ));
            }
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build_global()
                .map_err(|e| GaitError::field("--threads", e.to_string()))?;
        }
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

/// The run file a command reads, and the `--set` assignments that override its fields.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The run file (JSON).
    pub run: String,
    /// Override a run-file field, as if the file said so: `FIELD=VALUE` with the grid's field
    /// paths (`knee_friction=0.05`, `anti_gravity[2]=0.6`, `body.height_m=1.8`,
    /// `timing.closure=hip-travel`); VALUE is JSON, or a string. Repeatable; recorded in the
    /// output's provenance.
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    pub set: Vec<String>,
}

impl RunArgs {
    /// The run file read with the assignments applied and validated.
    pub fn load(&self) -> Result<crate::runfile::Loaded, GaitError> {
        crate::runfile::load_with(&self.run, &self.set)
    }

    /// The one model of the run file a single-model command solves: the base, or the variant
    /// `variant`, with the assignments applied to it ([`crate::runfile::Loaded::single`]).
    pub fn load_single(&self, variant: Option<&str>) -> Result<crate::runfile::Loaded, GaitError> {
        crate::runfile::load(&self.run)?.single(variant, &self.set)
    }
}

/// `value` as pretty JSON with every object's keys sorted (the form of the project's files).
fn json<T: serde::Serialize>(value: &T) -> Result<String, GaitError> {
    serde_json::to_string_pretty(&crate::output::sorted(value)?).map_err(|e| GaitError::field("output", e.to_string()))
}
