//! placeholder
pub mod body;
pub mod chain;
pub mod dynamics;
pub mod error;
pub mod integrate;
pub mod walker;
