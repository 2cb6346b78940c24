//! How the swing is actuated (run-file `swing_actuation`): passive, or with the hip spring of
//! MODEL.md section 12 whose stiffness the optimiser chooses.

use super::closure::DesignVariable;
use serde::{Deserialize, Serialize};

/// The swing's actuation (run-file `swing_actuation`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SwingActuation {
    /// The swing of MODEL.md section 2: gravity, the anti-gravity muscles and friction only.
    #[default]
    Passive,
    /// A hip spring `tau_h = -kappa (phi - theta)` between the stance leg and the swing thigh
    /// (section 12), its stiffness a design variable after the closure's.
    HipSpring,
}

/// The hip spring's design variable: `kappa / (M_leg g L)`, dimensionless (about 100 N m/rad per
/// unit for an adult). Gravity's own stiffness on the swing leg, `M_leg g Z_leg`, is about 0.45
/// of the unit; the bound 5 swings a leg in a fifth of a second, beyond any walking step.
pub const HIP_SPRING: DesignVariable = DesignVariable {
    name: "hip_spring",
    lower: 0.0,
    upper: 5.0,
    start: Some(0.2),
};

impl SwingActuation {
    /// The design variables the actuation adds after the closure's.
    pub fn design_variables(self) -> &'static [DesignVariable] {
        match self {
            SwingActuation::Passive => &[],
            SwingActuation::HipSpring => std::slice::from_ref(&HIP_SPRING),
        }
    }

    /// The run-file name.
    pub fn name(self) -> &'static str {
        match self {
            SwingActuation::Passive => "passive",
            SwingActuation::HipSpring => "hip-spring",
        }
    }
}
