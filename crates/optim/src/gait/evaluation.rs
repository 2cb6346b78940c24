//! What evaluating a design gives: the gait it describes, the solved step, the cost and the
//! constraints' margins.

use super::sampling::SamplePoint;
use crate::cost::CostTerm;
use crate::sqp::Point;
use gait_model::shooting::Boundary;
use gait_model::step::Step;
use gait_model::walker::SWING_LINKS;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// The gait a design point describes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gait {
    /// Step length `S`, m.
    pub step_length: f64,
    /// Swing time `T`, s.
    pub swing_time: f64,
    /// Double-support time, s.
    pub double_support_time: f64,
    /// Hip travel in double support `D_ds = S/2 - L sin theta_i`, m.
    pub double_support_travel: f64,
    /// The pre-emptive push-off impulse `Pi` just before heel strike, N s (0 unless the
    /// periodic closure's push-off is `split`).
    pub push_off_impulse: f64,
    /// The hip spring's stiffness `kappa`, N m/rad (0 for a passive swing; MODEL.md section 12).
    pub hip_spring: f64,
    /// Toe-off and heel-strike angles and the swing time.
    pub boundary: Boundary<SWING_LINKS>,
}

/// One constraint's tightest margin along the swing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Margin {
    /// The constraint's name.
    pub name: Cow<'static, str>,
    /// Its value (>= 0 when satisfied), in `units`.
    pub value: f64,
    /// Where it is tightest: s from toe-off along the swing, s from heel strike for the
    /// `double_support_*` constraints (`null` for a scalar constraint).
    pub time_s: Option<f64>,
    /// Units of `value`.
    pub units: Cow<'static, str>,
    /// Where a path constraint is tightest as a fraction of its phase (`None` for a scalar
    /// constraint): where the refined path check adds a sample. Not written to files.
    #[serde(skip)]
    pub sample: Option<SamplePoint>,
}

/// What an evaluation measures besides the cost and the sampled constraints that the SQP reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measure {
    /// Only what a search reads: no margins (each a minimum refined between samples), no lowest
    /// foot height, and the swing's positive anti-gravity work only if the cost charges it.
    Search,
    /// Everything a report reads.
    Report,
}

/// A design point evaluated: the gait, its step, the cost and the constraint margins.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// The gait.
    pub gait: Gait,
    /// The solved step (swing, impacts, ledger).
    pub step: Step,
    /// Cost terms selected, J per step.
    pub terms: Vec<(CostTerm, f64)>,
    /// Their sum divided by the step length, J/m.
    pub cost_per_m: f64,
    /// Every constraint's tightest margin: the path constraints, `double_support`, the end rates
    /// (none for a [`Measure::Search`] evaluation).
    pub margins: Vec<Margin>,
    /// The lowest foot height in mid-swing, m, and when (s): the lowest interior minimum of the
    /// samples, refined between its neighbours (NaN for a [`Measure::Search`] evaluation).
    pub min_foot_height: (f64, f64),
    /// The constraints the SQP sees: each path constraint at every sample, `double_support`,
    /// `toe_reach`, then the end rates ([`super::names::END_CONSTRAINTS`]).
    pub path: DVector<f64>,
}

impl Evaluation {
    /// What the SQP sees of it: the cost per metre and the sampled constraints.
    pub fn point(&self) -> Point {
        Point {
            objective: self.cost_per_m,
            constraints: self.path.clone(),
        }
    }
}
