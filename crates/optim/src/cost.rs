//! Cost models: the energies of one step that an optimal gait minimises per unit distance
//! (MODEL.md section 7). The thesis's cost is heel strike + knee lock + friction; the library
//! adds the energy supplied at toe-off, the positive work of the anti-gravity muscles and Kuo's
//! (2001) swing-leg cost, so that each hypothesis about what people minimise can be tested
//! against measured gaits.

use crate::error::OptimError;
use gait_model::energy::{Ledger, PeriodicLedger};
use gait_model::walker::Walker;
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
    /// Positive mechanical work of the anti-gravity (muscle) forces over the swing, per link
    /// ([`gait_model::energy::anti_gravity_positive_work`]): the muscles that hold up a share
    /// `k` of each link's weight do work whenever they lift it. The anti-gravity muscle model is
    /// the thesis's (Choi, chapter 2); counting its positive work as a cost follows the
    /// mechanical-work hypotheses of gait energetics (e.g. Winter 2009, *Biomechanics and Motor
    /// Control of Human Movement*, 4th ed., chapter 6; Srinivasan & Ruina 2006, Nature 439:72).
    AntiGravityWork,
    /// Kuo's swing-leg cost (Kuo 2001, "A simple model of bipedal walking predicts the preferred
    /// speed-step length relationship", J Biomech Eng 123:264): moving the leg faster than its
    /// natural frequency takes a hip torque rising as `f^2`, and a force/time cost of that
    /// torque, paid once per step of period `1/f`, gives a rate proportional to `f^4` (measured
    /// by Doke, Donelan & Kuo 2005, J Exp Biol 208:439). Per step:
    /// `E = c M_leg g L (f sqrt(L/g))^3` with `f = v/S` the step frequency (Hz), `M_leg` the
    /// swing leg's mass (thigh + shank), `L` the leg length and `c` dimensionless; no paper
    /// fixes `c` for this model, so it is calibrated (`gait calibrate`).
    KuoSwing,
    /// The push-off's work: the pre-emptive impulse's `W_pre` (>= 0; MODEL.md section 11) plus
    /// the positive part of double support's `max(0, W_push)` ([`positive_part`], smoothed within
    /// 35 mJ; periodic closure only, section 9): the trailing leg's push that carries the body to
    /// toe-off, the step-to-step transition work of Donelan, Kram & Kuo (2002, J Biomech 35:117)
    /// in this model.
    PushOff,
    /// Positive part of the launch work at toe-off, `max(0, W_launch)` ([`positive_part`]; periodic
    /// closure only):
    /// the kinetic energy the swing leg must be given beyond what double support leaves it.
    ToeOffLaunch,
    /// The hip spring's force-rate cost (MODEL.md section 12; Kuo 2001, Doke, Donelan & Kuo 2005):
    /// per step `c_h |tau_h|max T_ref / T`, with `|tau_h|max` the largest hip-spring torque over
    /// the swing (N m), `T_ref = sqrt(L/g)`, `T` the swing time and `c_h` dimensionless
    /// (`hip_spring_coefficient`, calibrated by `gait calibrate`): the muscles pay for the
    /// torque they build and for building it fast.
    HipSpring,
    /// Positive part of the hip spring's work over the swing, `max(0, W_h)` ([`positive_part`]):
    /// the spring's share of the muscles' positive work under the `positive-work` cost.
    HipSpringWork,
}

impl CostTerm {
    /// Every term, in report order.
    pub const ALL: [CostTerm; 10] = [
        CostTerm::HeelStrike,
        CostTerm::KneeLock,
        CostTerm::Friction,
        CostTerm::SwingLaunch,
        CostTerm::AntiGravityWork,
        CostTerm::KuoSwing,
        CostTerm::PushOff,
        CostTerm::ToeOffLaunch,
        CostTerm::HipSpring,
        CostTerm::HipSpringWork,
    ];

    /// The thesis's cost: heel strike, knee lock and friction.
    pub const THESIS: [CostTerm; 3] = [CostTerm::HeelStrike, CostTerm::KneeLock, CostTerm::Friction];

    /// Whether the term is the smoothed positive part ([`positive_part`]) of a work that can
    /// change sign: the push-off, the toe-off launch and the hip spring's work.
    pub fn is_positive_part(self) -> bool {
        matches!(
            self,
            CostTerm::PushOff | CostTerm::ToeOffLaunch | CostTerm::HipSpringWork
        )
    }

    /// The run-file name.
    pub fn name(self) -> &'static str {
        match self {
            CostTerm::HeelStrike => "heel_strike",
            CostTerm::KneeLock => "knee_lock",
            CostTerm::Friction => "friction",
            CostTerm::SwingLaunch => "swing_launch",
            CostTerm::AntiGravityWork => "anti_gravity_work",
            CostTerm::KuoSwing => "kuo_swing",
            CostTerm::PushOff => "push_off",
            CostTerm::ToeOffLaunch => "toe_off_launch",
            CostTerm::HipSpring => "hip_spring",
            CostTerm::HipSpringWork => "hip_spring_work",
        }
    }

    /// Whether the term exists only for the periodic step (it needs double support).
    pub fn needs_double_support(self) -> bool {
        matches!(self, CostTerm::PushOff | CostTerm::ToeOffLaunch)
    }

    /// Whether the term exists only for a swing with a hip spring.
    pub fn needs_hip_spring(self) -> bool {
        matches!(self, CostTerm::HipSpring | CostTerm::HipSpringWork)
    }
}

/// The hip spring's force-rate cost of one step, J ([`CostTerm::HipSpring`]): `c_h tau_max
/// sqrt(L/g) / T` for dimensionless coefficient `c_h`, largest hip torque `tau_max` (N m), leg
/// length `leg_length_m`, gravity `gravity_m_s2` and swing time `swing_time_s`.
pub fn hip_spring_per_step(
    coefficient: f64,
    peak_torque_n_m: f64,
    leg_length_m: f64,
    gravity_m_s2: f64,
    swing_time_s: f64,
) -> f64 {
    coefficient * peak_torque_n_m * (leg_length_m / gravity_m_s2).sqrt() / swing_time_s
}

/// Kuo's swing-leg cost of one step, J ([`CostTerm::KuoSwing`]): `c M_leg g L (f sqrt(L/g))^3`
/// for dimensionless coefficient `c`, swing-leg mass `leg_mass_kg`, leg length `leg_length_m`,
/// gravity `gravity_m_s2` and step frequency `step_frequency_hz` (= speed / step length). Its
/// rate, this times `f`, rises as `f^4`.
pub fn kuo_swing_per_step(
    coefficient: f64,
    leg_mass_kg: f64,
    leg_length_m: f64,
    gravity_m_s2: f64,
    step_frequency_hz: f64,
) -> f64 {
    let dimensionless_frequency = step_frequency_hz * (leg_length_m / gravity_m_s2).sqrt();
    coefficient * leg_mass_kg * gravity_m_s2 * leg_length_m * dimensionless_frequency.powi(3)
}

/// The smoothing energy of [`positive_part`], J.
pub const POSITIVE_PART_SMOOTHING_J: f64 = 0.05;

/// The positive part `max(0, w)` of a work `w` (J), smoothed as `e ln(1 + exp(w / e))` with
/// `e` = [`POSITIVE_PART_SMOOTHING_J`]: within `e ln 2` (35 mJ) of `max(0, w)` everywhere and
/// equal to it to rounding beyond 2 J of zero, but differentiable (with curvature the finite
/// differences of the SQP resolve), so that an optimum where a
/// work changes sign (the launch often does) is a KKT point the SQP can converge to.
pub fn positive_part(w: f64) -> f64 {
    let e = POSITIVE_PART_SMOOTHING_J;
    let x = w / e;
    if x > 40.0 {
        w
    } else if x < -40.0 {
        0.0
    } else {
        e * x.exp().ln_1p()
    }
}

/// The derivative of [`positive_part`] with respect to the work `w` (J): the logistic function
/// `1 / (1 + exp(-w / e))`, with the same cut-offs.
pub fn positive_part_slope(w: f64) -> f64 {
    let x = w / POSITIVE_PART_SMOOTHING_J;
    if x > 40.0 {
        1.0
    } else if x < -40.0 {
        0.0
    } else {
        1.0 / (1.0 + (-x).exp())
    }
}

/// A cost model: the terms summed and the coefficients Kuo's and the hip spring's terms need.
#[derive(Clone, Debug, PartialEq)]
pub struct CostModel {
    /// The terms summed, each at most once.
    pub terms: Vec<CostTerm>,
    /// Kuo's dimensionless coefficient `c` (>= 0), needed when `terms` has [`CostTerm::KuoSwing`].
    pub kuo_coefficient: Option<f64>,
    /// The hip spring's dimensionless coefficient `c_h` (>= 0), needed when `terms` has
    /// [`CostTerm::HipSpring`].
    pub hip_spring_coefficient: Option<f64>,
}

/// The one range check of a cost coefficient (dimensionless, in [0, 1e6]), naming `field`.
fn check_coefficient(field: &'static str, c: Option<f64>) -> Result<(), OptimError> {
    match c {
        Some(c) if !(c.is_finite() && (0.0..=1e6).contains(&c)) => Err(OptimError::InvalidInput {
            field,
            value: c,
            reason: "must lie in [0, 1e6] (dimensionless)".into(),
        }),
        _ => Ok(()),
    }
}

impl CostModel {
    /// The model summing `terms` with Kuo coefficient `kuo_coefficient` and no hip-spring
    /// coefficient ([`CostModel::with_coefficients`]).
    pub fn new(terms: Vec<CostTerm>, kuo_coefficient: Option<f64>) -> Result<Self, OptimError> {
        Self::with_coefficients(terms, kuo_coefficient, None)
    }

    /// The model summing `terms` with Kuo coefficient `kuo_coefficient` and hip-spring
    /// coefficient `hip_spring_coefficient`. Fails, naming the field, on no terms, a repeated
    /// term, a negative or non-finite coefficient, or a `kuo_swing` or `hip_spring` term without
    /// its coefficient.
    pub fn with_coefficients(
        terms: Vec<CostTerm>,
        kuo_coefficient: Option<f64>,
        hip_spring_coefficient: Option<f64>,
    ) -> Result<Self, OptimError> {
        if terms.is_empty() {
            return Err(OptimError::InvalidInput {
                field: "cost",
                value: 0.0,
                reason: "name at least one cost term".into(),
            });
        }
        for (i, t) in terms.iter().enumerate() {
            if terms[..i].contains(t) {
                return Err(OptimError::InvalidInput {
                    field: "cost",
                    value: i as f64,
                    reason: format!("the term `{}` is named twice", t.name()),
                });
            }
        }
        check_coefficient("kuo_coefficient", kuo_coefficient)?;
        check_coefficient("hip_spring_coefficient", hip_spring_coefficient)?;
        if terms.contains(&CostTerm::KuoSwing) && kuo_coefficient.is_none() {
            return Err(OptimError::InvalidInput {
                field: "kuo_coefficient",
                value: f64::NAN,
                reason: "the kuo_swing term needs a coefficient: set kuo_coefficient or kuo_calibration".into(),
            });
        }
        if terms.contains(&CostTerm::HipSpring) && hip_spring_coefficient.is_none() {
            return Err(OptimError::InvalidInput {
                field: "hip_spring_coefficient",
                value: f64::NAN,
                reason: "the hip_spring term needs a coefficient: set hip_spring_coefficient or hip_spring_calibration"
                    .into(),
            });
        }
        Ok(CostModel {
            terms,
            kuo_coefficient,
            hip_spring_coefficient,
        })
    }

    /// The thesis's cost ([`CostTerm::THESIS`]).
    pub fn thesis() -> Self {
        CostModel {
            terms: CostTerm::THESIS.to_vec(),
            kuo_coefficient: None,
            hip_spring_coefficient: None,
        }
    }

    /// Term `t` of a step of `walker` at `speed_m_s` with step length `step_m`, swing ledger
    /// `ledger` and, for a periodic step, its whole-step ledger `periodic`; J per step. `None`
    /// for Kuo's term without a coefficient, and for the double-support terms of a step without
    /// double support. Friction covers double support too when there is one.
    pub fn term(
        &self,
        t: CostTerm,
        walker: &Walker,
        speed_m_s: f64,
        step_m: f64,
        ledger: &Ledger,
        periodic: Option<&PeriodicLedger>,
    ) -> Option<f64> {
        let w = self.term_work(t, walker, speed_m_s, step_m, ledger, periodic)?;
        Some(if t.is_positive_part() {
            positive_part(w) + Self::term_offset(t, periodic)
        } else {
            w
        })
    }

    /// What a [`CostTerm::is_positive_part`] term adds to the positive part of its work, J per
    /// step: the pre-emptive push-off's `W_pre` for [`CostTerm::PushOff`] (never negative, so
    /// not under the positive part), 0 otherwise.
    pub fn term_offset(t: CostTerm, periodic: Option<&PeriodicLedger>) -> f64 {
        match (t, periodic) {
            (CostTerm::PushOff, Some(p)) => p.pre_emptive_push_off,
            _ => 0.0,
        }
    }

    /// The work behind term `t` (J per step, arguments as [`Self::term`]): the term itself, or
    /// for a [`CostTerm::is_positive_part`] term the work whose positive part it is (for the
    /// push-off, double support's; the term adds [`Self::term_offset`]) (so that
    /// its derivative can be taken before the strongly curved smoothing, which is then
    /// differentiated exactly by [`positive_part_slope`]).
    pub fn term_work(
        &self,
        t: CostTerm,
        walker: &Walker,
        speed_m_s: f64,
        step_m: f64,
        ledger: &Ledger,
        periodic: Option<&PeriodicLedger>,
    ) -> Option<f64> {
        Some(match t {
            CostTerm::HeelStrike => ledger.heel_strike,
            CostTerm::KneeLock => ledger.knee_lock,
            CostTerm::Friction => periodic.map_or(ledger.friction, |p| p.friction_step),
            CostTerm::PushOff => periodic?.push_off,
            CostTerm::ToeOffLaunch => periodic?.toe_off_launch,
            CostTerm::SwingLaunch => ledger.swing_launch,
            CostTerm::AntiGravityWork => ledger.anti_gravity_positive_work,
            CostTerm::HipSpringWork => ledger.hip_spring_work,
            CostTerm::HipSpring => hip_spring_per_step(
                self.hip_spring_coefficient?,
                ledger.hip_spring_peak_torque,
                walker.body.leg_length(),
                walker.parameters.gravity,
                ledger.swing_time,
            ),
            CostTerm::KuoSwing => {
                let b = &walker.body;
                kuo_swing_per_step(
                    self.kuo_coefficient?,
                    b.thigh_mass + b.shank_mass,
                    b.leg_length(),
                    walker.parameters.gravity,
                    speed_m_s / step_m,
                )
            }
        })
    }

    /// The selected terms of a step, J per step, in `terms` order (arguments as [`Self::term`]).
    pub fn per_step(
        &self,
        walker: &Walker,
        speed_m_s: f64,
        step_m: f64,
        ledger: &Ledger,
        periodic: Option<&PeriodicLedger>,
    ) -> Vec<(CostTerm, f64)> {
        self.terms
            .iter()
            .filter_map(|&t| Some((t, self.term(t, walker, speed_m_s, step_m, ledger, periodic)?)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_positive_parts_slope_is_its_derivative() {
        // Central differences with a step far below the smoothing energy (0.05 J).
        for w in [-3.0, -0.2, -0.03, 0.0, 0.01, 0.07, 0.4, 2.5, 5.0] {
            let h = 1e-6;
            let fd = (positive_part(w + h) - positive_part(w - h)) / (2.0 * h);
            let slope = positive_part_slope(w);
            assert!((slope - fd).abs() < 1e-8, "w {w}: {slope} vs {fd}");
        }
        assert_eq!((positive_part_slope(-10.0), positive_part_slope(10.0)), (0.0, 1.0));
    }

    #[test]
    fn kuo_rate_scales_with_the_fourth_power_of_frequency() {
        let per_step = |f: f64| kuo_swing_per_step(0.1, 11.3, 0.9, 9.81, f);
        // Rate = per-step energy times steps per second.
        let ratio = (per_step(2.0) * 2.0) / (per_step(1.0) * 1.0);
        assert!((ratio - 16.0).abs() < 1e-12, "{ratio}");
        // Dimensionless form: E / (M g L) = c (f sqrt(L/g))^3.
        let f = 1.7;
        let e = per_step(f) / (11.3 * 9.81 * 0.9);
        assert!((e - 0.1 * (f * (0.9f64 / 9.81).sqrt()).powi(3)).abs() < 1e-15);
    }

    #[test]
    fn invalid_models_name_the_field() {
        let e = CostModel::new(vec![CostTerm::KuoSwing], None).unwrap_err();
        assert!(e.to_string().contains("kuo_coefficient"), "{e}");
        let e = CostModel::new(vec![CostTerm::Friction, CostTerm::Friction], None).unwrap_err();
        assert!(e.to_string().contains("named twice"), "{e}");
        let e = CostModel::new(vec![CostTerm::KuoSwing], Some(-1.0)).unwrap_err();
        assert!(e.to_string().contains("kuo_coefficient"), "{e}");
        assert!(CostModel::new(vec![], None).is_err());
        assert!(CostModel::new(vec![CostTerm::KuoSwing], Some(0.2)).is_ok());
    }
}
