//! How the swing time follows from the step: the timing closures.

use crate::cost::CostModel;
use crate::error::OptimError;
use serde::{Deserialize, Serialize};

/// How the swing time follows from the step (run-file `timing.closure`). Every closure assumes
/// the hip advances at the walking speed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "closure", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Timing {
    /// Mochon & McMahon (1980, eq. 8): the hip travels `0.9 d` in double support, which fixes
    /// the stance angle at toe-off; `T = S / v - T_ds`. Only the step length is free.
    MochonMcmahon,
    /// Stance angle at toe-off free; `T_ds = D_ds / v`, `T = (S/2 + L sin theta_i) / v`.
    HipTravel,
    /// Stance angle free; `T = f S / v`.
    FixedFraction {
        /// `f`, the swing's share of the step period (0.8 unless stated).
        #[serde(default = "default_fraction")]
        swing_fraction: f64,
    },
    /// The periodic step (MODEL.md section 9): stance angle free; the swing time `T` and the
    /// push-off force `tau` follow from the step's two equalities, the speed
    /// `v = S / (T + T_ds)` (a root solve in `T`) and the stance rate's continuity at toe-off
    /// (a root solve in `tau` inside double support). Nothing about the timing is imposed.
    Periodic,
}

fn default_fraction() -> f64 {
    0.8
}

impl Timing {
    /// Refuses what the closure cannot honour, naming the field: under `periodic` a body whose
    /// stance leg is not its straight thigh + shank (both legs are the same leg); under the
    /// others a cost term that needs double support.
    pub fn check(&self, body: &gait_model::body::Body, cost: &CostModel) -> Result<(), OptimError> {
        if *self == Timing::Periodic {
            if let Some((field, value, expected)) = body.stance_leg_mismatch() {
                return Err(OptimError::InvalidInput {
                    field,
                    value,
                    reason: format!(
                        "differs from the straight thigh + shank ({expected:.6}): the periodic closure needs both legs alike (a height/mass body gets it derived)"
                    ),
                });
            }
        } else if let Some(t) = cost.terms.iter().find(|t| t.needs_double_support()) {
            return Err(OptimError::InvalidInput {
                field: "cost",
                value: f64::NAN,
                reason: format!(
                    "the term `{}` needs double support: use timing.closure = \"periodic\"",
                    t.name()
                ),
            });
        }
        Ok(())
    }

    /// Whether the swing time is a closed-form function of the design (every closure but
    /// `periodic`, whose swing time is solved for with double support).
    pub fn closed_form_swing_time(&self) -> bool {
        !matches!(self, Timing::Periodic)
    }

    /// The run-file name of the closure.
    pub fn name(&self) -> &'static str {
        match self {
            Timing::MochonMcmahon => "mochon-mcmahon",
            Timing::HipTravel => "hip-travel",
            Timing::FixedFraction { .. } => "fixed-fraction",
            Timing::Periodic => "periodic",
        }
    }
}
