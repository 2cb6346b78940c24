//! The double-support phase of the periodic step (MODEL.md section 9): the heel strike onto it,
//! its one-degree-of-freedom motion with a constant push-off force, the ground reactions of both
//! feet and the toe-off launch into the next swing.
//!
//! Labels as in MODEL.md: B is the leg that has just landed (the new stance leg, angle `s`), A the
//! rear leg, whose toe stays pinned one step behind while its knee flexes. The motion uses the
//! walker's own 3-link coordinates with B in the stance role and A in the swing role, so
//! `q(s) = (s, phi_A(s), sigma_A(s))` and the swing's mass matrix, gravity, anti-gravity factors
//! and friction apply unchanged. That needs the stance leg to be the straight thigh + shank
//! ([`crate::body::Body::with_stance_leg_from_thigh_and_shank`]).
//!
//! The motion is integrated in `u = s+ - s` (it grows from 0 as the hip moves forward), with the
//! state `e = s'^2 / 2`: the end `s = theta_i` is then a fixed end of the integration, and a stall
//! (`s' -> 0`) shows as `e -> 0`.
//!
//! [`path`] is the rear leg's toe-pinned path, [`landing`] the heel strike onto double support,
//! [`motion`] the reduced motion, the push-off's root solve and the feet's reactions, and
//! `reduced` the mechanics reduced to the path with [`PathMemo`], which keeps them between the
//! integrations of one design.

pub mod landing;
pub mod motion;
pub mod path;
mod reduced;

pub use landing::{land, Landing};
pub use motion::{simulate, solve, DoubleSupportPhase, DoubleSupportState, PushOffSolve, Sample};
pub use path::{PathPoint, RearLegPath};
pub use reduced::PathMemo;

/// The share of a stride a foot spends on the ground (stance over stride) for a symmetric gait
/// of swing time `swing_s` and double-support time `double_support_s` (s): each foot stands
/// through the other's swing and both double supports, `(T + 2 T_ds) / (2 (T + T_ds))`.
pub fn duty_factor(swing_s: f64, double_support_s: f64) -> f64 {
    (swing_s + 2.0 * double_support_s) / (2.0 * (swing_s + double_support_s))
}
