//! The gait's constraints: sampled along the dense swing and double support for the SQP, and
//! their tightest margins for the report.

use super::evaluation::{Gait, Margin, Measure};
use super::names::{
    DOUBLE_SUPPORT_CONSTRAINTS, DOUBLE_SUPPORT_SCALARS, DOUBLE_SUPPORT_SCALAR_UNITS, DOUBLE_SUPPORT_UNITS,
    END_CONSTRAINTS, PATH_CONSTRAINTS, PATH_UNITS, PRE_EMPTIVE_ANKLE, RELEASED_FOOT, TOE_REACH,
};
use super::problem::GaitProblem;
use super::sampling::{double_support_samples, SamplePoint, Sampling};
use crate::error::OptimError;
use gait_model::double_support::{DoubleSupportPhase, Sample};
use gait_model::impact::HeelStrike;
use gait_model::step::Step;
use gait_model::walker::{Walker, SHANK, STANCE, THIGH};
use nalgebra::{DVector, Vector3};
use std::borrow::Cow;

impl GaitProblem {
    /// The constraint margins along the swing, and the path constraints sampled for the SQP at
    /// `sampling`'s points; for a [`Measure::Search`] the sampled constraints only (no margins,
    /// the lowest foot height NaN).
    pub(super) fn margins(
        &self,
        sampling: &Sampling,
        gait: &Gait,
        step: &Step,
        measure: Measure,
    ) -> Result<Margins, OptimError> {
        let report = measure == Measure::Report;
        let w = &self.walker;
        let t_end = gait.swing_time;
        let traj = &step.shot.trajectory;
        // Each margin is scaled near the swing's ends (see `clearance_at`). Every sample lies inside the swing; a time outside it would be a NaN the SQP refuses.
        let clearance = |t: f64| traj.at(t).map_or(f64::NAN, |(q, _, _)| clearance_at(w, &q, t, t_end));
        let knee = |t: f64| traj.at(t).map_or(f64::NAN, |(q, _, _)| knee_at(&q, t, t_end));
        let reaction = |t: f64| traj.at(t).map_or(f64::NAN, |(q, v, _)| reaction_at(w, &q, &v));
        let times = sampling.swing_times(t_end);
        let n = times.len();
        let k = PATH_CONSTRAINTS.len();
        let mut path = vec![0.0; k * n + 2 + END_CONSTRAINTS.len()];
        let mut margins = Vec::new();
        let functions: [&dyn Fn(f64) -> f64; 3] = [&clearance, &knee, &reaction];
        for (c, f) in functions.iter().enumerate() {
            let values: Vec<f64> = times.iter().map(|&t| f(t)).collect();
            path[c * n..(c + 1) * n].copy_from_slice(&values);
            if !report {
                continue;
            }
            let h = t_end / sampling.per_constraint() as f64;
            let (value, time) = refine_minimum(*f, &times, &values, 1e-3 * h, t_end - 1e-3 * h);
            margins.push(Margin {
                name: Cow::Borrowed(PATH_CONSTRAINTS[c]),
                value,
                time_s: Some(time),
                units: Cow::Borrowed(PATH_UNITS[c]),
                sample: Some(SamplePoint::Swing(time / t_end)),
            });
        }
        path[k * n] = gait.double_support_travel;
        margins.push(Margin {
            name: Cow::Borrowed("double_support"),
            value: gait.double_support_travel,
            time_s: None,
            units: Cow::Borrowed("m"),
            sample: None,
        });
        let reach = w.toe_reach_margin(gait.boundary.start[STANCE], gait.step_length);
        path[k * n + 1] = reach;
        margins.push(Margin {
            name: Cow::Borrowed(TOE_REACH),
            value: reach,
            time_s: None,
            units: Cow::Borrowed("m"),
            sample: None,
        });
        // At the ends the margins above vanish; their rates decide: the toe must lift off, the
        // sole must come down onto the ground and the knee must be extending into the lock.
        let (q0, v0) = (gait.boundary.start, step.shot.initial_rates);
        let (q1, v1) = (step.shot.end.q, step.shot.end.v);
        let [toe_lift, heel_descent, knee_rate] = end_constraints(w, (&q0, &v0), (&q1, &v1));
        for (i, (value, units)) in [(toe_lift, "m/s"), (heel_descent, "m/s"), (knee_rate, "rad/s")]
            .into_iter()
            .enumerate()
        {
            path[k * n + 2 + i] = value;
            margins.push(Margin {
                name: Cow::Borrowed(END_CONSTRAINTS[i]),
                value,
                time_s: None,
                units: Cow::Borrowed(units),
                sample: None,
            });
        }
        // After a `transfer` heel strike the old stance foot must leave the ground, not enter it
        // (MODEL.md section 5).
        if let (HeelStrike::Transfer, Some(h)) = (self.heel_strike, step.heel_strike()) {
            path.push(h.released_foot_vertical_velocity);
            margins.push(Margin {
                name: Cow::Borrowed(RELEASED_FOOT),
                value: h.released_foot_vertical_velocity,
                time_s: None,
                units: Cow::Borrowed("m/s"),
                sample: None,
            });
        }
        if let Some(end) = step.periodic() {
            if report {
                self.double_support_margins(&end.phase, sampling, &mut margins, &mut path)?;
            } else {
                path.extend(self.double_support_values(&end.phase, sampling)?);
            }
        }
        if !report {
            return Ok((Vec::new(), (f64::NAN, f64::NAN), DVector::from_vec(path)));
        }
        let height = |t: f64| traj.at(t).map_or(f64::NAN, |(q, _, _)| foot_height(w, &q));
        let lowest = lowest_interior_minimum(&height, &times, t_end);
        Ok((margins, lowest, DVector::from_vec(path)))
    }

    /// Double support's constraints (the periodic step, MODEL.md sections 9 and 11) as the SQP
    /// sees them at `sampling`'s points ([`Sampling::double_support_points`]): B's vertical
    /// ground reaction (body weights) at the nodes spanning `u = s+ - s` ends included, A's heel
    /// height (m, scaled near heel strike) at the cell centres, A's
    /// toe's vertical ground reaction (body weights) at the nodes, then the slowest stance rate
    /// (rad/s), the loop closure's smallest margin over the centres and both ends, the heel
    /// strike's vertical ground impulses on B's sole and A's toe (in `M sqrt(g L)`), and under
    /// the split push-off A's ankle's vertical velocity after the impulse (m/s).
    pub(super) fn double_support_values(
        &self,
        phase: &DoubleSupportPhase,
        sampling: &Sampling,
    ) -> Result<Vec<f64>, OptimError> {
        let w = &self.walker;
        let span = phase_span(phase);
        let (nodes, centres) = sampling.double_support_points(span);
        let mut values = Vec::with_capacity(2 * nodes.len() + centres.len() + 5);
        let nodes = nodes
            .into_iter()
            .map(|u| phase.sample(w, u))
            .collect::<Result<Vec<_>, _>>()?;
        values.extend(nodes.iter().map(|s| reaction_of(w, s)));
        let centres = centres
            .into_iter()
            .map(|u| Ok((u, phase.sample(w, u)?)))
            .collect::<Result<Vec<_>, OptimError>>()?;
        values.extend(centres.iter().map(|(u, s)| heel_of(s, *u, span)));
        values.extend(nodes.iter().map(|s| rear_reaction_of(w, s)));
        let mut slowest = (-phase.landing.rate).min(-phase.end_rate);
        let mut closure = f64::INFINITY;
        for (_, s) in &centres {
            slowest = slowest.min(-s.rate);
            closure = closure.min(s.path.closure_margin);
        }
        for angle in [phase.path.landing_angle, phase.path.toe_off_angle] {
            closure = closure.min(phase.path.at(angle)?.closure_margin);
        }
        let scale = self.impulse_scale();
        values.extend([
            slowest,
            closure,
            phase.landing.front_impulse / scale,
            phase.landing.rear_impulse / scale,
        ]);
        if self.timing.closure().pre_emptive_impulse().is_some() {
            values.push(phase.landing.rear_ankle_vertical_velocity);
        }
        Ok(values)
    }

    /// Double support's constraints into the SQP's vector `path` (see
    /// [`GaitProblem::double_support_values`]), and their tightest margins: each sampled one
    /// refined between its samples.
    fn double_support_margins(
        &self,
        phase: &DoubleSupportPhase,
        sampling: &Sampling,
        margins: &mut Vec<Margin>,
        path: &mut Vec<f64>,
    ) -> Result<(), OptimError> {
        let w = &self.walker;
        let (span, m) = (phase_span(phase), sampling.double_support_count());
        let values = self.double_support_values(phase, sampling)?;
        let (nodes, centres) = sampling.double_support_points(span);
        let reaction = |u: f64| phase.sample(w, u).map_or(f64::NAN, |s| reaction_of(w, &s));
        let heel = |u: f64| phase.sample(w, u).map_or(f64::NAN, |s| heel_of(&s, u, span));
        let rear = |u: f64| phase.sample(w, u).map_or(f64::NAN, |s| rear_reaction_of(w, &s));
        let h = span / double_support_samples(sampling.per_constraint()) as f64;
        // The reactions do not vanish at either end, so their samples include both; the heel is
        // on the ground at heel strike, so its samples are the cell centres.
        let functions: [&dyn Fn(f64) -> f64; 3] = [&reaction, &heel, &rear];
        let points = [(&nodes, 0.0), (&centres, 1e-3 * h), (&nodes, 0.0)];
        for (c, (f, (us, end))) in functions.into_iter().zip(points).enumerate() {
            let (value, u) = refine_minimum(f, us, &values[c * m..(c + 1) * m], end, span - end);
            margins.push(Margin {
                name: Cow::Borrowed(DOUBLE_SUPPORT_CONSTRAINTS[c]),
                value,
                time_s: phase.at(u).map(|x| x.0),
                units: Cow::Borrowed(DOUBLE_SUPPORT_UNITS[c]),
                sample: Some(SamplePoint::DoubleSupport(u / span)),
            });
        }
        let scalars = DOUBLE_SUPPORT_SCALARS.iter().zip(DOUBLE_SUPPORT_SCALAR_UNITS);
        let pre_emptive = std::iter::once((&PRE_EMPTIVE_ANKLE, "m/s"));
        let k = DOUBLE_SUPPORT_CONSTRAINTS.len() * m;
        for (i, (name, units)) in scalars.chain(pre_emptive).take(values.len() - k).enumerate() {
            margins.push(Margin {
                name: Cow::Borrowed(name),
                value: values[k + i],
                time_s: None,
                units: Cow::Borrowed(units),
                sample: None,
            });
        }
        path.extend(values);
        Ok(())
    }
}

/// Double support's span `s+ - theta_i`, rad.
fn phase_span(phase: &DoubleSupportPhase) -> f64 {
    phase.path.landing_angle - phase.path.toe_off_angle
}

/// B's vertical ground reaction at a double-support sample, body weights.
fn reaction_of(w: &Walker, s: &Sample) -> f64 {
    s.front_reaction / (w.chain.total_mass() * w.parameters.gravity)
}

/// A's toe's vertical ground reaction at a double-support sample, body weights.
fn rear_reaction_of(w: &Walker, s: &Sample) -> f64 {
    s.rear_reaction / (w.chain.total_mass() * w.parameters.gravity)
}

/// A's heel height at the sample at `u` of a phase spanning `span` (rad), m: the heel is on the
/// ground at heel strike, so it is scaled like the swing's clearance near there.
fn heel_of(s: &Sample, u: f64, span: f64) -> f64 {
    s.path.rear_heel_height * span / (u + END * span)
}

/// The lower of the swing foot's sole and toe heights at angles `q`, m.
fn foot_height(w: &Walker, q: &Vector3<f64>) -> f64 {
    let lm = w.landmarks(q);
    lm.sole.y.min(lm.toe.y)
}

// Each path margin is scaled so that it does not vanish at the swing's ends, where the toe
// (t = 0) and the sole (t = T) touch the ground and the knee locks (t = T): a foot that leaves or
// meets the ground from below shows as a negative margin there. The scale is capped (END) so
// that interpolation error near the ends is not amplified without bound.

/// The `ground_clearance` margin at angles `q`, time `t` of a swing of `t_end` s (m, scaled).
pub(super) fn clearance_at(w: &Walker, q: &Vector3<f64>, t: f64, t_end: f64) -> f64 {
    foot_height(w, q) * t_end * t_end / (4.0 * (t * (t_end - t) + END * t_end * t_end))
}

/// The `knee_extension` margin `phi - sigma` at angles `q`, time `t` (rad, scaled).
pub(super) fn knee_at(q: &Vector3<f64>, t: f64, t_end: f64) -> f64 {
    (q[THIGH] - q[SHANK]) * t_end / (t_end - t + END * t_end)
}

/// The `stance_reaction` margin: the stance foot's vertical ground reaction over the weight at
/// angles `q` and rates `v`.
pub(super) fn reaction_at(w: &Walker, q: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    let weight = w.chain.total_mass() * w.parameters.gravity;
    let a = w.swing.accelerations(q, v).unwrap_or_else(|| Vector3::repeat(f64::NAN));
    w.ground_reaction(q, v, &a).y / weight
}

/// The end-rate constraints ([`END_CONSTRAINTS`]) of a swing from `(q0, v0)` to `(q1, v1)`: the
/// toe's lift-off speed and the sole's descent speed (m/s), and the knee's extension rate
/// (rad/s). At the swing's ends the path margins vanish and these rates decide.
pub(super) fn end_constraints(
    w: &Walker,
    (q0, v0): (&Vector3<f64>, &Vector3<f64>),
    (q1, v1): (&Vector3<f64>, &Vector3<f64>),
) -> [f64; 3] {
    [
        w.foot_vertical_velocities(q0, v0).1,
        -w.foot_vertical_velocities(q1, v1).0,
        v1[SHANK] - v1[THIGH],
    ]
}

/// Every margin, the lowest mid-swing foot height `(m, s)` and the constraints the SQP sees.
type Margins = (Vec<Margin>, (f64, f64), DVector<f64>);

/// Caps the end scaling of the path margins at 1/END (see [`GaitProblem::evaluate_gait`]).
const END: f64 = 1e-3;

/// Sampled local minima at or below this value (in the constraint's units) are refined between
/// samples, besides the lowest sample: a constraint near activity can dip below zero between any
/// two samples, not only next to its lowest one.
const REFINE_BELOW: f64 = 0.05;

/// The minimum of `f` on `[lo, hi]` from its values at the increasing sample points `times`:
/// golden section between the neighbours of the lowest sample and of every other sampled local
/// minimum at or below [`REFINE_BELOW`] (an end sample counts, bracketed by `lo` or `hi`).
/// Returns `(value, where)`.
fn refine_minimum(f: &dyn Fn(f64) -> f64, times: &[f64], values: &[f64], lo: f64, hi: f64) -> (f64, f64) {
    let n = values.len();
    let lowest = (0..n).min_by(|&i, &j| values[i].total_cmp(&values[j])).unwrap_or(0);
    let mut best = (values[lowest], times[lowest]);
    for k in 0..n {
        let local = (k == 0 || values[k] <= values[k - 1]) && (k + 1 == n || values[k] <= values[k + 1]);
        if !(k == lowest || (local && values[k] <= REFINE_BELOW)) {
            continue;
        }
        let a = if k == 0 { lo } else { times[k - 1] };
        let b = if k + 1 == n { hi } else { times[k + 1] };
        let (v, t) = golden_section(f, a, b);
        if v < best.0 {
            best = (v, t);
        }
    }
    best
}

/// The minimum of `f` on `[a, b]` by 30 golden-section steps: `(value, where)`.
fn golden_section(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..30 {
        if f1 < f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2);
        }
    }
    // The bracket's ends themselves: the minimum of a monotone stretch sits on one.
    [(f1, x1), (f2, x2), (f(a), a), (f(b), b)]
        .into_iter()
        .min_by(|p, q| p.0.total_cmp(&q.0))
        .unwrap_or((f1, x1))
}

/// The lowest interior local minimum of `f` (the foot's mid-swing height) on `(0, t_end)` from
/// its values at the increasing sample times `times`, refined by golden section between the
/// sample's neighbours; the lowest sample if no sample is an interior minimum. `(value, where)`.
fn lowest_interior_minimum(f: &dyn Fn(f64) -> f64, times: &[f64], t_end: f64) -> (f64, f64) {
    let values: Vec<f64> = times.iter().map(|&t| f(t)).collect();
    let n = values.len();
    let lowest = |ks: &mut dyn Iterator<Item = usize>| ks.min_by(|&i, &j| values[i].total_cmp(&values[j]));
    let interior =
        lowest(&mut (1..n.saturating_sub(1)).filter(|&k| values[k] <= values[k - 1] && values[k] <= values[k + 1]));
    match interior {
        Some(k) => {
            let refined = golden_section(f, times[k - 1], times[k + 1]);
            if refined.0 < values[k] {
                refined
            } else {
                (values[k], times[k])
            }
        }
        None => lowest(&mut (0..n)).map_or((f64::NAN, 0.5 * t_end), |k| (values[k], times[k])),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dip_between_samples_is_found_near_any_near_active_minimum() {
        // Two local minima of the samples: the lowest sample (0.02 at t = 0.25) sits on a shallow
        // valley, while a narrow dip to -0.01 hides between the samples near t = 0.7, where the samples
        // read 0.04, not the lowest. Refining only around the lowest sample misses it.
        let f = |t: f64| {
            let shallow = 0.02 + 2.0 * (t - 0.25).powi(2);
            let dip = 0.04 - 0.05 * (-((t - 0.71) / 0.01).powi(2)).exp();
            shallow.min(dip)
        };
        let times: Vec<f64> = (0..10).map(|k| (k as f64 + 0.5) / 10.0).collect();
        let values: Vec<f64> = times.iter().map(|&t| f(t)).collect();
        let (value, at) = refine_minimum(&f, &times, &values, 1e-3, 1.0 - 1e-3);
        assert!(value < -0.009 && (at - 0.71).abs() < 0.005, "{value} at {at}");
        // A minimum at an end of a monotone stretch is found at the bracket's end.
        let g = |t: f64| t;
        let nodes: Vec<f64> = (0..5).map(|k| k as f64 / 4.0).collect();
        let gv: Vec<f64> = nodes.iter().map(|&t| g(t)).collect();
        assert_eq!(refine_minimum(&g, &nodes, &gv, 0.0, 1.0), (0.0, 0.0));
    }
}
