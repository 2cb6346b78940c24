//! The walker's mechanics reduced to the rear leg's toe-pinned path (MODEL.md section 9), and
//! the memo that keeps them between the double-support integrations of one design.

use super::path::RearLegPath;
use crate::dynamics::{Differences, Swing};
use crate::walker::SWING_LINKS;
use nalgebra::Vector3;
use std::cell::RefCell;

/// The walker's mechanics reduced to the path at one point: `m s'' = grav + quad s'^2 + damp s' +
/// tau` (MODEL.md section 9, with `m = G^T M G`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Reduced {
    /// `G^T M G`, kg m^2.
    pub(super) mass: f64,
    /// `G^T (1-k).*w.*sin q`, N m.
    pub(super) gravity: f64,
    /// `-G^T (M H + C G.^2)`, kg m^2 (times `s'^2`).
    pub(super) quadratic: f64,
    /// `G^T Q_f(G)`, N m s (times `s'`; <= 0: friction resists).
    pub(super) damping: f64,
    /// The power the dampers dissipate per `s'^2`, W s^2 (>= 0).
    pub(super) dissipation: f64,
    /// The anti-gravity (muscle) forces' power per `s'`, `-sum k_i w_i sin q_i G_i`, W s.
    pub(super) anti_gravity: f64,
}

impl Reduced {
    /// At the path point `(q, G, H)`.
    pub(super) fn at(swing: &Swing<SWING_LINKS>, (q, g, h): (&Vector3<f64>, &Vector3<f64>, &Vector3<f64>)) -> Reduced {
        let d = Differences::of(q);
        let m = swing.cb.component_mul(&d.cos);
        let c = swing.cb.component_mul(&d.sin);
        let sin = |i: usize| d.angle[i].0;
        let gravity: f64 = (0..3).map(|i| g[i] * (1.0 - swing.k[i]) * swing.w[i] * sin(i)).sum();
        Reduced {
            mass: g.dot(&(m * g)),
            gravity,
            quadratic: -g.dot(&(m * h + c * g.component_mul(g))),
            damping: g.dot(&swing.friction_forces(g)),
            dissipation: swing.dissipated_power(g),
            anti_gravity: (0..3).map(|i| -swing.k[i] * swing.w[i] * sin(i) * g[i]).sum(),
        }
    }

    /// `s''` (rad/s^2) at rate `rate` (rad/s) under push-off `tau` (N m).
    pub(super) fn acceleration(&self, rate: f64, tau: f64) -> f64 {
        (self.gravity + self.quadratic * rate * rate + self.damping * rate + tau) / self.mass
    }
}

/// The reduced mechanics at one `u` (rad): all the right-hand side takes from the rear leg's
/// loop closure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct PathSample {
    pub(super) u: f64,
    pub(super) reduced: Reduced,
}

/// The double-support integrations of one design, remembered for the next: the rear leg's path
/// is fixed by the design alone (the step length and the toe-off configuration), not by the
/// push-off force nor by the landing rate, so every push-off trial of [`super::solve`]'s Newton
/// iteration, and every swing time the periodic step's root solve tries, integrates along the
/// same path. The memo keeps the mesh of the first adaptive integration and the path at each of
/// its right-hand-side evaluations; later integrations on that mesh read the path back instead
/// of solving the loop closure again, and keep the adaptive error control: a step whose error
/// estimate exceeds the tolerance sends the integration back to adaptive steps and a new mesh.
/// A memo used on another path forgets what it holds.
#[derive(Debug, Default)]
pub struct PathMemo(pub(super) RefCell<MemoContents>);

#[derive(Debug, Default)]
pub(super) struct MemoContents {
    /// The path the rest belongs to.
    pub(super) path: Option<RearLegPath>,
    /// The mesh, `u` (rad) from 0 to the span, empty before the first integration.
    pub(super) mesh: Vec<f64>,
    /// The path at the right-hand-side evaluations of the last integration on `mesh`, in the
    /// order the integrator asked for them.
    pub(super) samples: Vec<PathSample>,
}

impl MemoContents {
    /// Forgets everything unless it belongs to `path`.
    pub(super) fn keep_for(&mut self, path: &RearLegPath) {
        if self.path.as_ref() != Some(path) {
            *self = MemoContents {
                path: Some(*path),
                ..MemoContents::default()
            };
        }
    }
}

/// Reads the memo's samples in call order while one integration runs, recording a sample where
/// the integrator asks for another `u` than the last integration did.
pub(super) struct Recorder<'m> {
    pub(super) samples: &'m mut Vec<PathSample>,
    pub(super) next: usize,
}

impl Recorder<'_> {
    pub(super) fn sample(&mut self, u: f64, compute: impl FnOnce() -> Option<PathSample>) -> Option<PathSample> {
        if let Some(s) = self.samples.get(self.next).filter(|s| s.u.to_bits() == u.to_bits()) {
            self.next += 1;
            return Some(*s);
        }
        let s = compute()?;
        self.samples.truncate(self.next);
        self.samples.push(s);
        self.next += 1;
        Some(s)
    }
}
