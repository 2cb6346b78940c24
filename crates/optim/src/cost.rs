//! Cost terms: the energies of one step that an optimal gait minimises per unit distance
//! (MODEL.md section 7). The thesis's cost is heel strike + knee lock + friction.

use gait_model::energy::Ledger;
use serde::{Deserialize, Serialize};

/// One named term of the cost, in J per step (run-file names in `cost`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CostTerm {
    /// Kinetic energy lost at heel strike (the thesis's dominant loss).
    HeelStrike,
    /// Kinetic energy lost when the swing knee locks.
    KneeLock,
    /// Energy dissipated by hip and knee friction over the swing.
    Friction,
    /// Energy supplied at toe-off to launch the swing leg: its kinetic energy relative to the
    /// hip (the thesis's "energy supplied at the beginning of the swing phase").
    SwingLaunch,
}

impl CostTerm {
    /// Every term, in report order.
    pub const ALL: [CostTerm; 4] = [
        CostTerm::HeelStrike,
        CostTerm::KneeLock,
        CostTerm::Friction,
        CostTerm::SwingLaunch,
    ];

    /// The thesis's cost: heel strike, knee lock and friction.
    pub const THESIS: [CostTerm; 3] = [CostTerm::HeelStrike, CostTerm::KneeLock, CostTerm::Friction];

    /// The run-file name.
    pub fn name(self) -> &'static str {
        match self {
            CostTerm::HeelStrike => "heel_strike",
            CostTerm::KneeLock => "knee_lock",
            CostTerm::Friction => "friction",
            CostTerm::SwingLaunch => "swing_launch",
        }
    }

    /// The term's value for a step's ledger, J per step.
    pub fn per_step(self, ledger: &Ledger) -> f64 {
        match self {
            CostTerm::HeelStrike => ledger.heel_strike,
            CostTerm::KneeLock => ledger.knee_lock,
            CostTerm::Friction => ledger.friction,
            CostTerm::SwingLaunch => ledger.swing_launch,
        }
    }
}
