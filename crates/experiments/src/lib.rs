//! placeholder
pub mod error;
pub mod observed;
pub mod optimize;
pub mod plot;
pub mod provenance;
pub mod runfile;
pub mod shoot;
pub mod sweep;
