//! placeholder
pub mod cost;
pub mod error;
pub mod gait;
pub mod qp;
pub mod sqp;
pub mod optimum;
