//! placeholder
pub mod cost;
pub mod error;
pub mod gait;
pub mod optimum;
pub mod qp;
pub mod sqp;
