//! # gait-model: the ballistic swing of a three-link walker, exactly and fast
//!
//! The physics of the thesis "An Improved Human Gait Model Incorporating the Effects of Muscle
//! Activity and Joint Friction" (an extension of Mochon & McMahon 1980, "Ballistic walking"), as
//! the project's `MODEL.md` states it: a straight stance leg, a swing thigh and shank, per-link
//! anti-gravity factors `k`, viscous hip and knee friction `b`, `c`.
//!
//! - [`body`]: segment data, explicit or scaled from height and mass (Dempster/Winter).
//! - [`chain`]: any planar chain in absolute angles -> mass and gravity coefficients.
//! - [`dynamics`]: the swing equations and their exact Jacobian (variational equations), and
//!   the sensitivities to the whole initial state ([`dynamics::TangentFlow`]).
//! - [`integrate`]: fixed-step RK4 and adaptive Dormand-Prince 8(5,3) and 5(4), dense output.
//! - [`shooting`]: damped Newton shooting with an iteration log, creeping in swing time, and a
//!   converged swing replayed with its tangents for design sensitivities.
//! - [`double_support`]: the periodic step's heel strike onto double support, its 1-dof
//!   motion with a push-off force, the feet's reactions and the toe-off launch.
//! - [`impact`]: the floating-base plastic impact: knee lock and three heel-strike models.
//! - [`energy`]: the energy ledger of a step, with the anti-gravity muscles' positive work;
//!   [`step`]: a whole step, swing and impacts.
//! - [`walker`]: the three-link walker's geometry and parameters.
//! - [`scalar`]: the number type of the closed-form mechanics, `f64` or a dual number for exact
//!   derivatives.
//!
//! Angles are radians from the downward vertical, positive forward; SI units throughout.
//!
//! ```
//! use gait_model::{body::Body, impact::HeelStrike, shooting::*, step::solve_step};
//! use gait_model::walker::{SwingParameters, Walker};
//! use nalgebra::Vector3;
//!
//! let deg = std::f64::consts::PI / 180.0;
//! let walker = Walker::new(Body::example_adult()?, SwingParameters::thesis_improved())?;
//! // The thesis's example swing: toe-off (10, -9.4, -55) deg to heel strike (-22.02, 22.02, 22.02) deg.
//! let boundary = Boundary {
//!     start: Vector3::new(10.0, -9.4, -55.0) * deg,
//!     target: Vector3::new(-22.02, 22.02, 22.02) * deg,
//!     duration: 0.40,
//! };
//! let step = solve_step(&walker, &boundary, HeelStrike::Transfer, &boundary.straight_guess(),
//!                       &ShootingSettings::default(), &CreepSettings::default())?;
//! assert!((step.shot.end.q - boundary.target).amax() < 1e-10);
//! assert!(step.ledger.closure < 1e-8 && step.ledger.heel_strike > 0.0);
//! # Ok::<(), gait_model::error::ModelError>(())
//! ```

pub mod body;
pub mod chain;
pub mod double_support;
pub mod dynamics;
pub mod energy;
pub mod error;
pub mod impact;
pub mod integrate;
pub mod scalar;
pub mod shooting;
pub mod step;
pub mod walker;

pub use error::ModelError;
