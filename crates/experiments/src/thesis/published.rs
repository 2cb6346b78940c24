//! The thesis's own Tables 1-3 (`data/thesis/`, transcribed from the thesis) and this model's
//! in the same form: the shooting iterations at 0.40 s from the thesis's first guess, the
//! creeping rates at 0.25-0.40 s, and the energy table in the thesis's terms, the swing leg's
//! own energy.

use crate::error::GaitError;
use gait_model::impact::HeelStrike;
use gait_model::step::Step;
use gait_model::walker::{Walker, SHANK, THIGH};
use nalgebra::{Vector3, Vector5};
use serde::Serialize;

const TABLE1: &str = include_str!("../../../../data/thesis/table1_shooting.csv");
const TABLE2: &str = include_str!("../../../../data/thesis/table2_creeping.csv");
const TABLE3: &str = include_str!("../../../../data/thesis/table3_energy.csv");

/// Where the thesis's tables come from.
pub const CITATION: &str = "T. H. Choi, \"An Improved Human Gait Model Incorporating the Effects of Muscle Activity and Joint Friction\" (thesis), Tables 1-3; transcribed in data/thesis/";

/// One shot of Table 1: the initial rates tried (deg/s) and the angles they reach at `T` (deg).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Shot {
    /// 1-based, as the thesis numbers them.
    pub shot: usize,
    /// `(theta', phi', sigma')` at toe-off, deg/s.
    pub initial_rates_deg_s: [f64; 3],
    /// `(theta, phi, sigma)` at `T`, deg.
    pub final_angles_deg: [f64; 3],
}

/// One row of Table 2: the converged initial rates (deg/s) at swing time `T` (s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CreepRates {
    /// s.
    pub swing_time_s: f64,
    /// `(theta', phi', sigma')`, deg/s.
    pub initial_rates_deg_s: [f64; 3],
}

/// One row of Table 3, J: the swing leg's energy at toe-off and its losses; `remained` is the
/// initial energy less the losses (the thesis's definition).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SwingLegEnergy {
    /// Joint friction over the swing.
    pub friction_loss_j: f64,
    /// The swing leg's kinetic energy (relative to the hip) lost at knee lock.
    pub knee_lock_loss_j: f64,
    /// The swing leg's kinetic energy (relative to the hip) lost at heel strike.
    pub heel_strike_loss_j: f64,
    /// `initial - friction - knee lock - heel strike`.
    pub remained_energy_j: f64,
    /// The swing leg's kinetic energy relative to the hip at toe-off: the energy supplied at the
    /// beginning of the swing phase.
    pub initial_energy_j: f64,
}

/// The data lines of a table (its header skipped).
fn data_lines(text: &str) -> impl Iterator<Item = &str> {
    text.lines().skip(1).filter(|l| !l.trim().is_empty())
}

/// The `n` numbers of a comma-separated line.
fn numbers(line: &str, n: usize) -> Result<Vec<f64>, GaitError> {
    let bad = |reason: String| GaitError::field("data/thesis", format!("`{line}`: {reason}"));
    let r = line
        .split(',')
        .map(|c| c.trim().parse::<f64>())
        .collect::<Result<Vec<f64>, _>>()
        .map_err(|e| bad(e.to_string()))?;
    if r.len() != n {
        return Err(bad(format!("{} columns, expected {n}", r.len())));
    }
    Ok(r)
}

/// The thesis's Table 1: its shots at 0.40 s, first guess first.
pub fn thesis_table1() -> Result<Vec<Shot>, GaitError> {
    data_lines(TABLE1)
        .map(|l| {
            let r = numbers(l, 7)?;
            Ok(Shot {
                shot: r[0] as usize,
                initial_rates_deg_s: [r[1], r[2], r[3]],
                final_angles_deg: [r[4], r[5], r[6]],
            })
        })
        .collect()
}

/// The thesis's Table 2: its converged rates while creeping from 0.25 to 0.40 s.
pub fn thesis_table2() -> Result<Vec<CreepRates>, GaitError> {
    data_lines(TABLE2)
        .map(|l| {
            let r = numbers(l, 4)?;
            Ok(CreepRates {
                swing_time_s: r[0],
                initial_rates_deg_s: [r[1], r[2], r[3]],
            })
        })
        .collect()
}

/// The thesis's Table 3: `(model, energies)` for the free pendulum and the improved model.
pub fn thesis_table3() -> Result<Vec<(String, SwingLegEnergy)>, GaitError> {
    data_lines(TABLE3)
        .map(|l| {
            let (name, rest) = l
                .split_once(',')
                .ok_or_else(|| GaitError::field("data/thesis", format!("`{l}`: no model name")))?;
            let r = numbers(rest, 5)?;
            let energy = SwingLegEnergy {
                friction_loss_j: r[0],
                knee_lock_loss_j: r[1],
                heel_strike_loss_j: r[2],
                remained_energy_j: r[3],
                initial_energy_j: r[4],
            };
            Ok((name.to_string(), energy))
        })
        .collect()
}

/// The swing leg's (thigh and shank) kinetic energy relative to the hip, J, at angles `q` with
/// floating-base velocities `v` (`x_hip', y_hip', theta', phi', sigma'`): the hip's own motion
/// and the stance rate do not enter.
fn swing_leg_relative(walker: &Walker, q: &Vector3<f64>, v: &Vector5<f64>) -> f64 {
    let rates = Vector3::new(v[2], v[3], v[4]);
    walker
        .chain
        .kinetic_energy_of(&[THIGH, SHANK], q, &rates, Some(&walker.hip_point()))
}

/// This model's Table 3 row for `step`, in the thesis's terms, with the heel strike of `model`
/// (`thesis-euclidean` is the thesis's own).
pub fn swing_leg_energy(walker: &Walker, step: &Step, model: HeelStrike) -> Result<SwingLegEnergy, GaitError> {
    let q = &step.shot.end.q;
    let lock = &step.knee_lock;
    let knee = swing_leg_relative(walker, q, &lock.before) - swing_leg_relative(walker, q, &lock.after);
    let strike = walker.heel_strike(model, q, &lock.after)?;
    let heel = swing_leg_relative(walker, q, &strike.before) - swing_leg_relative(walker, q, &strike.after);
    let initial = step.ledger.swing_launch;
    let friction = step.ledger.friction;
    Ok(SwingLegEnergy {
        friction_loss_j: friction,
        knee_lock_loss_j: knee,
        heel_strike_loss_j: heel,
        remained_energy_j: initial - friction - knee - heel,
        initial_energy_j: initial,
    })
}
