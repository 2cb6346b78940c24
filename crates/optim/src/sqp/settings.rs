//! The SQP's settings, a plain struct with documented defaults.

/// SQP settings with their defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SqpSettings {
    /// Iteration budget (default 60).
    pub max_iterations: u64,
    /// Initial trust-region half-width, in design units (default 0.05).
    pub initial_radius: f64,
    /// The trust region may not shrink below this (default 1e-9).
    pub min_radius: f64,
    /// Converged when the KKT residual, relative to `1 + |grad f|_inf`, falls below this
    /// (default 1e-6).
    pub kkt_tolerance: f64,
    /// When the steps stall (trust region collapse), a feasible point still counts as optimal if
    /// its relative KKT residual is below this: the noise floor of the finite differences
    /// (default 1e-4).
    pub acceptable_kkt: f64,
    /// Converged when the step falls below this in every coordinate (default 1e-9).
    pub step_tolerance: f64,
    /// A point is feasible when its total violation is below this (default 1e-7).
    pub feasibility_tolerance: f64,
    /// Central-difference step, relative to `max(1, |x_i|)` (default 1e-5).
    pub difference_step: f64,
    /// Initial l1 penalty (default 10; raised as the multipliers demand).
    pub initial_penalty: f64,
    /// A constraint within this of zero, or with a positive multiplier, is active (default 1e-5).
    pub active_tolerance: f64,
}

impl Default for SqpSettings {
    fn default() -> Self {
        SqpSettings {
            max_iterations: 60,
            initial_radius: 0.05,
            min_radius: 1e-9,
            kkt_tolerance: 1e-6,
            acceptable_kkt: 1e-4,
            step_tolerance: 1e-9,
            feasibility_tolerance: 1e-7,
            difference_step: 1e-5,
            initial_penalty: 10.0,
            active_tolerance: 1e-5,
        }
    }
}
