//! Run files (JSON): the [`schema`], its [`validate`]ion (every range, unit and cross-field
//! rule), the [`linked`] calibration and fit files, the user's own observed [`data_sets`], and the [`grid`] of variants and parameter
//! combinations. The names are the contract in the project's `RUNFILE.md`: angles in degrees,
//! rates in deg/s, SI units everywhere else. Every error names its field's whole path. This
//! module depends on no command module: every command depends on it.

pub mod data_sets;
pub mod field_path;
pub mod grid;
pub mod linked;
pub mod model;
pub mod parse;
pub mod schema;
pub mod unique_keys;
pub mod validate;

pub use model::deg_vec;
pub use parse::{load, load_with, parse, parse_with, Loaded};
pub use schema::*;
pub use validate::{speeds, MAX_POINTS, MAX_SPEEDS, MAX_VARIANTS};

#[cfg(test)]
mod tests;
