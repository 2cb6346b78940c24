//! The timing closures: how the swing time and double support follow from the step (MODEL.md
//! sections 6 and 9). [`interface`] is the contract every closure fulfils, [`registry`] the run
//! file's `timing` and the one map from it to its closure; each closure is a module of its own.

pub mod design;
pub mod fixed_fraction;
pub mod hip_travel;
pub mod interface;
pub mod mochon_mcmahon;
pub mod periodic;
pub mod registry;

pub use fixed_fraction::FixedFraction;
pub use hip_travel::HipTravel;
pub use interface::{Closure, DesignVariable, DoubleSupport, Kinematics, SwingTime};
pub use mochon_mcmahon::MochonMcmahon;
pub use periodic::{Periodic, PushOff};
pub use registry::Timing;
