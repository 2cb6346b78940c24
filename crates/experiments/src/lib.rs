//! # gait-experiments: the `gait` command line
//!
//! Run files in, results out: [`runfile`] parses and validates them (unknown fields rejected,
//! every range checked, variants laid over the base), [`shoot`] solves one swing in the form of
//! the thesis's tables, [`optimize`] the optimal gait at one speed, [`sweep`] every (variant,
//! speed) point in parallel with continuation and resumption, [`observed`] the shipped human data
//! and the comparison metrics, [`plot`] the SVG figures, [`fit`] the swing parameters from a
//! measured swing, [`calibrate`] Kuo's swing-cost coefficient from observed cadence. Every JSON
//! output carries its
//! [`provenance`].
//!
//! ```
//! use gait_experiments::{runfile, shoot};
//! let run = runfile::parse("example.json", r#"{
//!     "body": {"height_m": 1.75, "mass_kg": 70.0},
//!     "anti_gravity": [0.0, 0.2, 0.7], "hip_friction": 0.02, "knee_friction": 0.015,
//!     "toe_off_deg": [10.0, -9.4, -55.0], "heel_strike_deg": [-22.02, 22.02, 22.02],
//!     "swing_time_s": 0.40
//! }"#)?;
//! let report = shoot::run(&run)?;
//! assert!(report.converged && report.ledger.closure < 1e-8);
//! # Ok::<(), gait_experiments::error::GaitError>(())
//! ```

pub mod calibrate;
pub mod cli;
pub mod error;
pub mod fit;
pub mod input;
pub mod label;
pub mod observed;
pub mod optimize;
pub mod output;
pub mod plot;
pub mod provenance;
pub mod record;
pub mod results;
pub mod runfile;
pub mod shoot;
pub mod stride;
pub mod sweep;
pub mod thesis;
