//! The energy ledger of one step (MODEL.md section 3): friction, impact losses, muscle work and
//! the closure check, with whole-body and swing-leg energies at toe-off and heel strike.

use crate::impact::ImpactEvent;
use crate::walker::{Walker, SHANK, THIGH};
use nalgebra::Vector3;
use serde::Serialize;

/// Every energy of one step, J. Potential energies are zero at the stance ankle's height.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Ledger {
    /// Energy dissipated by joint friction over the swing, `integral of D dt`.
    #[serde(rename = "friction_J")]
    pub friction: f64,
    /// Kinetic energy lost in the knee-lock impact.
    #[serde(rename = "knee_lock_J")]
    pub knee_lock: f64,
    /// Kinetic energy lost at heel strike (negative if the model created energy).
    #[serde(rename = "heel_strike_J")]
    pub heel_strike: f64,
    /// Work of the anti-gravity (muscle) forces over the swing, `E(T) - E(0) + friction`.
    #[serde(rename = "muscle_work_J")]
    pub muscle_work: f64,
    /// `|E_k(0) - E_k(T) - friction|`: must sit at the integrator's tolerance.
    #[serde(rename = "closure_J")]
    pub closure: f64,
    /// Whole-body mechanical energy (kinetic + potential, true gravity) at toe-off.
    #[serde(rename = "initial_energy_J")]
    pub initial_energy: f64,
    /// Whole-body kinetic energy at toe-off.
    #[serde(rename = "initial_kinetic_J")]
    pub initial_kinetic: f64,
    /// Whole-body mechanical energy just before the knee locks.
    #[serde(rename = "final_energy_J")]
    pub final_energy: f64,
    /// Swing leg (thigh and shank) kinetic energy at toe-off, ground frame.
    #[serde(rename = "swing_leg_initial_kinetic_J")]
    pub swing_leg_initial_kinetic: f64,
    /// Swing leg kinetic energy at toe-off relative to the hip: the energy supplied to launch
    /// the swing (the thesis's "energy supplied at the beginning of the swing phase").
    #[serde(rename = "swing_launch_J")]
    pub swing_launch: f64,
    /// Swing leg potential energy at toe-off.
    #[serde(rename = "swing_leg_initial_potential_J")]
    pub swing_leg_initial_potential: f64,
    /// Swing leg kinetic energy just before the knee locks, ground frame.
    #[serde(rename = "swing_leg_final_kinetic_J")]
    pub swing_leg_final_kinetic: f64,
    /// Friction plus both impact losses: the energy the step costs under the thesis's cost.
    #[serde(rename = "total_loss_J")]
    pub total_loss: f64,
}

impl Ledger {
    /// The ledger of a swing from `(q0, v0)` to `(q1, v1)` with friction integral `friction`
    /// (J), followed by the knee-lock and heel-strike events.
    pub fn of_step(
        walker: &Walker,
        start: (&Vector3<f64>, &Vector3<f64>),
        end: (&Vector3<f64>, &Vector3<f64>),
        friction: f64,
        knee_lock: &ImpactEvent,
        heel_strike: &ImpactEvent,
    ) -> Ledger {
        let s = &walker.swing;
        let (q0, v0) = start;
        let (q1, v1) = end;
        let leg = [THIGH, SHANK];
        let hip = walker.hip_point();
        let e0 = s.mechanical_energy(q0, v0);
        let e1 = s.mechanical_energy(q1, v1);
        let closure = (s.effective_energy(q0, v0) - s.effective_energy(q1, v1) - friction).abs();
        Ledger {
            friction,
            knee_lock: knee_lock.loss,
            heel_strike: heel_strike.loss,
            muscle_work: e1 - e0 + friction,
            closure,
            initial_energy: e0,
            initial_kinetic: s.kinetic_energy(q0, v0),
            final_energy: e1,
            swing_leg_initial_kinetic: walker.chain.kinetic_energy_of(&leg, q0, v0, None),
            swing_launch: walker.chain.kinetic_energy_of(&leg, q0, v0, Some(&hip)),
            swing_leg_initial_potential: walker.chain.potential_energy_of(&leg, q0, walker.parameters.gravity),
            swing_leg_final_kinetic: walker.chain.kinetic_energy_of(&leg, q1, v1, None),
            total_loss: friction + knee_lock.loss + heel_strike.loss,
        }
    }
}
