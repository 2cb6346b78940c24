//! The names (and units) of the gait's constraints, as the SQP, the margins and the reports
//! call them.

/// Constraints on the rates at the swing's ends: toe vertical velocity at toe-off, minus the
/// sole's at heel strike, knee extension rate at the lock.
pub const END_CONSTRAINTS: [&str; 3] = ["toe_lift_off", "heel_descent", "knee_lock_rate"];

/// The toe-off configuration's reach (m, [`gait_model::walker::Walker::toe_reach_margin`]): the
/// design must put the toe where the rear leg can reach it. Beyond, no gait can be evaluated, so
/// the optimiser needs the edge as a constraint, not only as a failed evaluation.
pub const TOE_REACH: &str = "toe_reach";

/// The `transfer` heel strike's constraint: the released foot's vertical velocity (m/s) after the
/// impact, >= 0.
pub const RELEASED_FOOT: &str = "released_foot";

/// Double support's sampled constraints (periodic step): the new stance foot's vertical ground
/// reaction (body weights), the rear heel's height (m, scaled near heel strike) and the rear
/// toe's vertical ground reaction (body weights: both feet only push, MODEL.md section 11).
pub const DOUBLE_SUPPORT_CONSTRAINTS: [&str; 3] = [
    "double_support_front_reaction",
    "double_support_rear_heel",
    "double_support_rear_reaction",
];
pub(super) const DOUBLE_SUPPORT_UNITS: [&str; 3] = ["body weights", "m", "body weights"];
/// Double support's scalar constraints: the slowest stance rate `-s'` (rad/s, > 0: no stall),
/// the rear leg's loop-closure margin (> 0: it reaches its toe all along), and the heel strike's
/// vertical ground impulses on the front sole and the rear toe (in `M sqrt(g L)`, >= 0:
/// compressive).
pub const DOUBLE_SUPPORT_SCALARS: [&str; 4] = [
    "double_support_stance_rate",
    "double_support_loop",
    "heel_strike_front_impulse",
    "heel_strike_rear_impulse",
];
pub(super) const DOUBLE_SUPPORT_SCALAR_UNITS: [&str; 4] = ["rad/s", "1", "M sqrt(gL)", "M sqrt(gL)"];

/// The split push-off's constraint: the rear ankle's vertical velocity just after the
/// pre-emptive impulse (m/s, >= 0: the impulse does not drive it into the ground).
pub const PRE_EMPTIVE_ANKLE: &str = "pre_emptive_rear_ankle";

/// Path constraints, each sampled at the cell centres of the swing for the SQP.
pub const PATH_CONSTRAINTS: [&str; 3] = ["foot_clearance", "knee_extension", "stance_reaction"];
pub(super) const PATH_UNITS: [&str; 3] = ["m", "rad", "body weights"];
