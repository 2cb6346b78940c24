//! placeholder
pub mod error;
pub mod qp;
pub mod sqp;
