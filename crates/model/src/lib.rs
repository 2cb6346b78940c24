//! placeholder
pub mod body;
pub mod chain;
pub mod dynamics;
pub mod error;
pub mod integrate;
pub mod walker;
pub mod shooting;
pub mod energy;
pub mod impact;
pub mod step;
