//! The choice of how the SQP differentiates the gait problem.

use serde::{Deserialize, Serialize};

/// How the SQP differentiates the gait problem (run-file field `gradients`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Gradients {
    /// Exact sensitivities from the swing's variational equations ([`super::sensitivity`]),
    /// for every closure (the periodic one through its period's root as well). The default.
    #[default]
    Exact,
    /// Central differences of whole evaluations for every closure (`2n` more swing solves per
    /// derivative): kept to check the exact ones, and to reproduce results made with them.
    CentralDifferences,
}

impl Gradients {
    /// The run-file name: `exact` or `central-differences`.
    pub fn name(self) -> &'static str {
        match self {
            Gradients::Exact => "exact",
            Gradients::CentralDifferences => "central-differences",
        }
    }
}
