//! placeholder
pub mod error;
pub mod optimize;
pub mod provenance;
pub mod runfile;
pub mod shoot;
