//! # gait-bench: criterion's benchmarks of gaitopt
//!
//! No library code: the benchmarks are in `benches/` (`make bench` runs them, then
//! `experiments/bench/sweeps.sh`; docs/BENCHMARKS.md has the figures).
//!
//! - `benches/shoot.rs`: the thesis example's shooting solve (improved model; the free model
//!   with creeping) and one variational integration of its swing.
//! - `benches/optimize.rs`: one optimisation at 1.3 m/s with exact gradients and with central
//!   differences.
//!
//! What they time, as a plain program (the thesis example's swing solved once):
//!
//! ```
//! use gait_model::{body::Body, shooting::*, walker::{SwingParameters, Walker}};
//! use nalgebra::Vector3;
//!
//! let deg = std::f64::consts::PI / 180.0;
//! let walker = Walker::new(Body::example_adult()?, SwingParameters::thesis_improved())?;
//! let b = Boundary {
//!     start: Vector3::new(10.0, -9.4, -55.0) * deg,
//!     target: Vector3::new(-22.02, 22.02, 22.02) * deg,
//!     duration: 0.40,
//! };
//! let shot = shoot(&walker.swing, &b, &b.straight_guess(), &ShootingSettings::default())?;
//! assert!(shot.newton_iterations() <= 10);
//! # Ok::<(), gait_model::error::ModelError>(())
//! ```
