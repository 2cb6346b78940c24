//! The energy ledger of one step (MODEL.md section 3): friction, impact losses, muscle work and
//! the closure check, with whole-body and swing-leg energies at toe-off and heel strike.

use crate::dynamics::{Swing, SwingState, TangentState};
use crate::impact::ImpactEvent;
use crate::shooting::Trajectory;
use crate::walker::{Angles, Walker, SHANK, SWING_LINKS, THIGH};
use nalgebra::{SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

/// Every energy of one step, J. Potential energies are zero at the stance ankle's height.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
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
    /// Work of the anti-gravity (muscle) forces over the swing, `E(T) - E(0) + friction - W_h`.
    #[serde(rename = "muscle_work_J")]
    pub muscle_work: f64,
    /// Work of the hip spring on the swing, `W_h = integral of tau_h (phi' - theta') dt`, the
    /// drop of its potential `1/2 kappa (phi - theta)^2` over the swing (MODEL.md section 12);
    /// signed, positive when the spring drives the legs. 0 for a passive swing.
    #[serde(rename = "hip_spring_work_J")]
    pub hip_spring_work: f64,
    /// The largest hip-spring torque over the swing, `kappa max |phi - theta|`, N m (the
    /// angle's largest magnitude over the swing's ends and [`HIP_PEAK_SAMPLES`] - 1 evenly spaced
    /// interior times).
    #[serde(rename = "hip_spring_peak_torque_N_m")]
    pub hip_spring_peak_torque: f64,
    /// The swing time, s.
    #[serde(rename = "swing_time_s")]
    pub swing_time: f64,
    /// Positive work of the anti-gravity forces over the swing, summed per link (each link's
    /// muscle delivers `-k_i w_i sin q_i q_i'`; only its positive part counts): the mechanical
    /// work the muscles must supply, which negative work elsewhere cannot refund. `>= muscle_work`.
    /// NaN in a step completed with [`PositiveWork::Skipped`].
    #[serde(rename = "anti_gravity_positive_work_J")]
    pub anti_gravity_positive_work: f64,
    /// `|E_k(0) - E_k(T) + W_h - friction|`: must sit at the integrator's tolerance.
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

/// Intervals of the swing over which [`hip_angle_peak`] samples the hip angle: its ends and the
/// `HIP_PEAK_SAMPLES - 1` times between.
pub const HIP_PEAK_SAMPLES: usize = 32;

/// The interior times (s) of a swing of `duration` s at which [`hip_angle_peak`] samples the
/// hip angle: `k T / HIP_PEAK_SAMPLES` for `k = 1 .. HIP_PEAK_SAMPLES - 1`.
pub fn hip_peak_times(duration: f64) -> impl Iterator<Item = f64> {
    (1..HIP_PEAK_SAMPLES).map(move |k| duration * k as f64 / HIP_PEAK_SAMPLES as f64)
}

/// The largest `|phi - theta|` (rad) over the swing `trajectory` that starts at angles `q0` and
/// ends at `q1`: its ends and the [`hip_peak_times`] (NaN if a time lies outside it).
pub fn hip_angle_peak<S: AsRef<SwingState<SWING_LINKS>>>(
    trajectory: &Trajectory<SWING_LINKS, S>,
    q0: &Angles<f64>,
    q1: &Angles<f64>,
) -> f64 {
    let interior = hip_peak_times(trajectory.duration())
        .map(|t| trajectory.at(t).map_or(f64::NAN, |(q, _, _)| Walker::hip_angle(&q)));
    largest_magnitude(
        [Walker::hip_angle(q0), Walker::hip_angle(q1)]
            .into_iter()
            .chain(interior),
    )
}

/// The largest magnitude of `angles` (NaN if any is NaN).
pub fn largest_magnitude(angles: impl Iterator<Item = f64>) -> f64 {
    angles.fold(0.0, |m: f64, a| {
        if a.is_nan() || m.is_nan() {
            f64::NAN
        } else {
            m.max(a.abs())
        }
    })
}

/// Whether completing a step integrates the anti-gravity muscles' positive work over its swing
/// ([`anti_gravity_positive_work`]: a quadrature along the dense swing, about a twentieth of a
/// periodic step's evaluation). A search whose cost does not charge that work can skip it; a
/// step that is reported must have it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PositiveWork {
    /// Integrated into the ledger.
    Integrated,
    /// Not integrated: the ledger's `anti_gravity_positive_work` is NaN, so that a cost which
    /// reads it anyway fails loudly rather than charging a wrong number.
    Skipped,
}

/// What a swing's ledger takes from its whole path besides its ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingIntegrals {
    /// Friction over the swing, J.
    pub friction: f64,
    /// Positive work of the anti-gravity muscles over the swing, J (NaN where
    /// [`PositiveWork::Skipped`]).
    pub anti_gravity_positive_work: f64,
    /// The largest `|phi - theta|` over the swing, rad ([`hip_angle_peak`]).
    pub hip_angle_peak: f64,
    /// The swing time, s.
    pub duration: f64,
}

impl Ledger {
    /// The ledger of a swing from `(q0, v0)` to `(q1, v1)` with the path's `integrals`,
    /// followed by the knee-lock event and a heel strike that loses `heel_strike_loss` J.
    pub fn of_step(
        walker: &Walker,
        start: (&Vector3<f64>, &Vector3<f64>),
        end: (&Vector3<f64>, &Vector3<f64>),
        integrals: SwingIntegrals,
        knee_lock: &ImpactEvent,
        heel_strike_loss: f64,
    ) -> Ledger {
        let s = &walker.swing;
        let (q0, v0) = start;
        let (q1, v1) = end;
        let friction = integrals.friction;
        let leg = [THIGH, SHANK];
        let hip = walker.hip_point();
        let e0 = s.mechanical_energy(q0, v0);
        let e1 = s.mechanical_energy(q1, v1);
        // The spring is conservative: its work is its potential's drop, in closed form.
        let spring_work = s.spring_energy(q0) - s.spring_energy(q1);
        let closure = (s.effective_energy(q0, v0) - s.effective_energy(q1, v1) + spring_work - friction).abs();
        Ledger {
            friction,
            knee_lock: knee_lock.loss,
            heel_strike: heel_strike_loss,
            muscle_work: e1 - e0 + friction - spring_work,
            hip_spring_work: spring_work,
            hip_spring_peak_torque: walker.hip_spring() * integrals.hip_angle_peak,
            swing_time: integrals.duration,
            anti_gravity_positive_work: integrals.anti_gravity_positive_work,
            closure,
            initial_energy: e0,
            initial_kinetic: s.kinetic_energy(q0, v0),
            final_energy: e1,
            swing_leg_initial_kinetic: walker.chain.kinetic_energy_of(&leg, q0, v0, None),
            swing_launch: walker.chain.kinetic_energy_of(&leg, q0, v0, Some(&hip)),
            swing_leg_initial_potential: walker.chain.potential_energy_of(&leg, q0, walker.parameters.gravity),
            swing_leg_final_kinetic: walker.chain.kinetic_energy_of(&leg, q1, v1, None),
            total_loss: friction + knee_lock.loss + heel_strike_loss,
        }
    }
}

/// The energies of a whole periodic step (MODEL.md section 9), J, beyond the swing's [`Ledger`]
/// (whose `heel_strike_J` is then the heel strike onto double support). Over one period, with
/// true gravity, `W_pre + W_push + W_launch + W_k + W_h = E_heelstrike + E_kneelock +
/// friction_swing + friction_ds`: `balance_residual_J` is the difference, computed from independently obtained
/// parts (the impact projection, the integrated double-support friction and muscle work, the
/// launch's kinetic-energy jump), so it tests them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PeriodicLedger {
    /// Work of the pre-emptive push-off impulse just before heel strike, `W_pre` (>= 0; 0 under
    /// `push_off = "after-heel-strike"`, MODEL.md section 11).
    #[serde(rename = "pre_emptive_push_off_J")]
    pub pre_emptive_push_off: f64,
    /// Double support's push-off work `W_push = tau (theta_i - s+)`, signed (positive: the push accelerates the
    /// body forward).
    #[serde(rename = "push_off_J")]
    pub push_off: f64,
    /// Launch work at toe-off `W_launch`: the kinetic energy of the swing's start minus that of
    /// the double-support motion arriving there, signed.
    #[serde(rename = "toe_off_launch_J")]
    pub toe_off_launch: f64,
    /// Friction over double support.
    #[serde(rename = "friction_double_support_J")]
    pub friction_double_support: f64,
    /// Friction over the whole step, swing and double support.
    #[serde(rename = "friction_step_J")]
    pub friction_step: f64,
    /// Net work of the anti-gravity forces over double support.
    #[serde(rename = "anti_gravity_double_support_J")]
    pub anti_gravity_double_support: f64,
    /// Net work of the anti-gravity forces over the step, `W_k` (0 when every k is equal).
    #[serde(rename = "anti_gravity_step_J")]
    pub anti_gravity_step: f64,
    /// `W_pre + W_push + W_launch + W_k + W_h` (`W_h` the hip spring's work over the swing).
    #[serde(rename = "supplied_J")]
    pub supplied: f64,
    /// `E_heelstrike + E_kneelock + friction_swing + friction_ds`.
    #[serde(rename = "dissipated_J")]
    pub dissipated: f64,
    /// `supplied - dissipated`: zero to the solvers' tolerance for a periodic step.
    #[serde(rename = "balance_residual_J")]
    pub balance_residual: f64,
    /// Double support's own energy closure, `|E_end - E_start - (W_push + W_k,ds - friction_ds)|`.
    #[serde(rename = "double_support_closure_J")]
    pub double_support_closure: f64,
}

impl PeriodicLedger {
    /// The balance of a step whose swing has ledger `swing` (heel strike onto double support
    /// included), followed by double support `phase` and a launch of `launch` J.
    pub fn of_step(swing: &Ledger, phase: &crate::double_support::DoubleSupportPhase, launch: f64) -> Self {
        let anti_gravity_step = swing.muscle_work + phase.anti_gravity_work;
        let pre = phase.landing.impulse_work;
        let supplied = pre + phase.push_off_work + launch + anti_gravity_step + swing.hip_spring_work;
        let dissipated = swing.heel_strike + swing.knee_lock + swing.friction + phase.friction;
        PeriodicLedger {
            pre_emptive_push_off: pre,
            push_off: phase.push_off_work,
            toe_off_launch: launch,
            friction_double_support: phase.friction,
            friction_step: swing.friction + phase.friction,
            anti_gravity_double_support: phase.anti_gravity_work,
            anti_gravity_step,
            supplied,
            dissipated,
            balance_residual: supplied - dissipated,
            double_support_closure: phase.closure,
        }
    }
}

/// Positive work of the anti-gravity (muscle) forces along a swing, J: for each link the
/// integral of `max(0, P_i)` with `P_i = -k_i w_i sin q_i q_i'` ([`Swing::anti_gravity_powers`]),
/// summed over links. Each link's muscle is its own actuator, so one link's negative work cannot
/// pay for another's positive work.
///
/// The power has kinks where it changes sign, which would cost an integrated quadrature state its
/// order; instead each integrator step of the dense trajectory is sampled at its quarters, a link
/// whose power keeps one sign there is integrated over the whole step by 5-point Gauss-Legendre,
/// and a quarter where it changes sign is split at the root (Illinois regula falsi) and each
/// piece integrated alone.
pub fn anti_gravity_positive_work<const N: usize, S: AsRef<SwingState<N>>>(
    swing: &Swing<N>,
    trajectory: &Trajectory<N, S>,
) -> f64 {
    let powers = |t: f64| dense_powers(swing, trajectory, t);
    positive_pieces(swing, trajectory)
        .into_iter()
        .map(|(i, from, to)| gauss_legendre(|t| SVector::<f64, 1>::new(powers(t)[i]), from, to)[0])
        // A fold from +0: an empty sum is no work, not -0.
        .fold(0.0, |total, piece| total + piece)
}

/// Sensitivities of [`anti_gravity_positive_work`] to the swing's initial angles and rates and
/// to its spring's stiffness at a fixed swing time, `(d W / d q(0), d W / d v(0), d W / d kappa)`
/// in J/rad, J s/rad and J per (N m/rad), along a swing replayed with its tangents
/// ([`crate::shooting::replay_with_tangents`]). The pieces'
/// ends where a power changes sign add nothing (the integrand vanishes there); a change of the
/// swing time `T` adds `sum_i max(0, P_i(T))` per second, which the caller applies.
pub fn anti_gravity_positive_work_tangent<const N: usize>(
    swing: &Swing<N>,
    trajectory: &Trajectory<N, TangentState<N>>,
) -> (SVector<f64, N>, SVector<f64, N>, f64) {
    // Row 0: d P_i / d q(0); row 1: d P_i / d v(0); row 2, column 0: d P_i / d kappa, along the
    // exact tangent of the swing.
    let gradient = |i: usize, t: f64| -> SMatrix<f64, 3, N> {
        let (Some((q, v, _)), Some(tangent)) = (trajectory.at(t), trajectory.tangent_at(t)) else {
            return SMatrix::repeat(f64::NAN);
        };
        let c = -swing.k[i] * swing.w[i];
        let (dp_dq, dp_dv) = (c * q[i].cos() * v[i], c * q[i].sin());
        let mut g = SMatrix::<f64, 3, N>::zeros();
        g.set_row(0, &(tangent.q_q0.row(i) * dp_dq + tangent.v_q0.row(i) * dp_dv));
        g.set_row(1, &(tangent.q_v0.row(i) * dp_dq + tangent.v_v0.row(i) * dp_dv));
        g[(2, 0)] = tangent.q_k[i] * dp_dq + tangent.v_k[i] * dp_dv;
        g
    };
    let total = positive_pieces(swing, trajectory)
        .into_iter()
        .fold(SMatrix::<f64, 3, N>::zeros(), |acc, (i, from, to)| {
            acc + gauss_legendre(|t| gradient(i, t), from, to)
        });
    (total.row(0).transpose(), total.row(1).transpose(), total[(2, 0)])
}

/// The link powers at time `t` of the dense swing (NaN outside it: every time asked lies inside).
fn dense_powers<const N: usize, S: AsRef<SwingState<N>>>(
    swing: &Swing<N>,
    trajectory: &Trajectory<N, S>,
    t: f64,
) -> SVector<f64, N> {
    match trajectory.at(t) {
        Some((q, v, _)) => swing.anti_gravity_powers(&q, &v),
        None => SVector::repeat(f64::NAN),
    }
}

/// The pieces `(link, from, to)` (s) of the swing on which a link's anti-gravity power is
/// positive, in the order the work sums them: per integrator step, per link, the whole step if
/// the power is positive at all its quarters, else each quarter's positive part.
fn positive_pieces<const N: usize, S: AsRef<SwingState<N>>>(
    swing: &Swing<N>,
    trajectory: &Trajectory<N, S>,
) -> Vec<(usize, f64, f64)> {
    let mut pieces = Vec::new();
    if swing.k.iter().all(|&k| k == 0.0) {
        return pieces;
    }
    const QUARTERS: usize = 4;
    for pair in trajectory.knots().windows(2) {
        let (a, b) = (pair[0].t, pair[1].t);
        let times: [f64; QUARTERS + 1] = std::array::from_fn(|j| a + (b - a) * j as f64 / QUARTERS as f64);
        let samples: [SVector<f64, N>; QUARTERS + 1] =
            std::array::from_fn(|j| dense_powers(swing, trajectory, times[j]));
        for i in (0..N).filter(|&i| swing.k[i] != 0.0) {
            let positive: [bool; QUARTERS + 1] = std::array::from_fn(|j| samples[j][i] > 0.0);
            if positive.iter().all(|&p| p) {
                pieces.push((i, a, b));
                continue;
            }
            let power = |t: f64| dense_powers(swing, trajectory, t)[i];
            for j in 0..QUARTERS {
                let (t0, t1) = (times[j], times[j + 1]);
                let piece = match (positive[j], positive[j + 1]) {
                    (true, true) => Some((t0, t1)),
                    (false, false) => None,
                    (up, _) => {
                        let root = sign_change(power, t0, t1, samples[j][i], samples[j + 1][i]);
                        Some(if up { (t0, root) } else { (root, t1) })
                    }
                };
                if let Some((from, to)) = piece {
                    pieces.push((i, from, to));
                }
            }
        }
    }
    pieces
}

/// The root of `f` in `[a, b]` where `f(a) = fa` and `f(b) = fb` have opposite signs, by the
/// Illinois variant of regula falsi (superlinear, and never leaves the bracket).
fn sign_change(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, mut fa: f64, mut fb: f64) -> f64 {
    let mut side = 0;
    for _ in 0..60 {
        let c = (a * fb - b * fa) / (fb - fa);
        if !c.is_finite() || (b - a).abs() <= 1e-13 * (1.0 + a.abs()) {
            break;
        }
        let fc = f(c);
        if fc == 0.0 {
            return c;
        }
        if (fc > 0.0) == (fb > 0.0) {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
        if (fa.abs().min(fb.abs())) < 1e-15 {
            break;
        }
    }
    if fa.abs() < fb.abs() {
        a
    } else {
        b
    }
}

/// 5-point Gauss-Legendre quadrature of `f` on `[a, b]` (exact for polynomials of degree 9).
fn gauss_legendre<const R: usize, const C: usize>(
    f: impl Fn(f64) -> SMatrix<f64, R, C>,
    a: f64,
    b: f64,
) -> SMatrix<f64, R, C> {
    const NODES: [(f64, f64); 5] = [
        (0.0, 0.568_888_888_888_888_9),
        (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
        (0.906_179_845_938_664, 0.236_926_885_056_189_1),
    ];
    let (m, r) = (0.5 * (a + b), 0.5 * (b - a));
    NODES
        .iter()
        .fold(SMatrix::zeros(), |acc, &(x, w)| acc + (r * w) * f(m + r * x))
}
