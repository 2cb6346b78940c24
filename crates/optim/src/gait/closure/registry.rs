//! The registry of timing closures: the run file's `timing` object, read by serde, and the one
//! place that maps it to its closure. Adding a closure is its own module beside this one plus
//! one variant here and its arm in [`Timing::closure`].

use super::fixed_fraction::FixedFraction;
use super::hip_travel::HipTravel;
use super::interface::{Closure, DoubleSupport};
use super::mochon_mcmahon::MochonMcmahon;
use super::periodic::Periodic;
use crate::cost::CostModel;
use crate::error::OptimError;
use gait_model::body::Body;
use serde::{Deserialize, Serialize};

/// How the swing time follows from the step (run-file `timing`, tagged by `timing.closure`).
/// Every closure assumes the hip advances at the walking speed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "closure", rename_all = "kebab-case")]
pub enum Timing {
    /// [`MochonMcmahon`].
    MochonMcmahon(MochonMcmahon),
    /// [`HipTravel`].
    HipTravel(HipTravel),
    /// [`FixedFraction`].
    FixedFraction(FixedFraction),
    /// [`Periodic`].
    Periodic(Periodic),
}

impl Default for Timing {
    /// `fixed-fraction` with the swing 0.8 of the step period.
    fn default() -> Self {
        Timing::FixedFraction(FixedFraction::default())
    }
}

impl Timing {
    /// The closure.
    pub fn closure(&self) -> &(dyn Closure + 'static) {
        match self {
            Timing::MochonMcmahon(c) => c,
            Timing::HipTravel(c) => c,
            Timing::FixedFraction(c) => c,
            Timing::Periodic(c) => c,
        }
    }

    /// Refuses what the closure cannot honour, naming the field: its own parameters out of
    /// range; under a dynamic double support a body whose stance leg is not its straight
    /// thigh and shank (both legs are the same leg); under an imposed one a cost term that
    /// needs double support.
    pub fn check(&self, body: &Body, cost: &CostModel) -> Result<(), OptimError> {
        let closure = self.closure();
        closure.validate()?;
        match closure.double_support() {
            DoubleSupport::Dynamic => {
                if let Some((field, value, expected)) = body.stance_leg_mismatch() {
                    return Err(OptimError::InvalidInput {
                        field,
                        value,
                        reason: format!(
                            "differs from the straight thigh + shank ({expected:.6}): the {} closure needs both legs alike (a height/mass body gets it derived)",
                            closure.name()
                        ),
                    });
                }
            }
            DoubleSupport::Imposed => {
                if let Some(t) = cost.terms.iter().find(|t| t.needs_double_support()) {
                    return Err(OptimError::InvalidInput {
                        field: "cost",
                        value: f64::NAN,
                        reason: format!(
                            "the term `{}` needs double support: use timing.closure = \"periodic\"",
                            t.name()
                        ),
                    });
                }
            }
        }
        Ok(())
    }
}
