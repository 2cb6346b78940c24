//! The rear leg's toe-pinned path `q(s)` with its exact derivatives (MODEL.md section 9).

use crate::body::Body;
use crate::chain::link_direction;
use crate::error::ModelError;
use crate::walker::{SHANK, STANCE, THIGH};
use nalgebra::{Vector2, Vector3};
use num_dual::{Dual2_64, DualNum};

/// A value with its first and second derivatives along the path (num-dual's second-order dual
/// number: `re`, `v1 = d/ds`, `v2 = d2/ds2`): the loop closure evaluated on it gives `q(s)`,
/// `dq/ds` and `d2q/ds2` exactly.
type Jet = Dual2_64;

/// `f(x)` on a jet from `f`'s value, slope and curvature at `x.re`: the chain rule to second
/// order.
fn chain(x: Jet, (f0, f1, f2): (f64, f64, f64)) -> Jet {
    Jet::new(f0, f1 * x.v1, f1 * x.v2 + f2 * x.v1 * x.v1)
}

/// `(sin x, cos x)` on a jet, by [`crate::scalar::sin_cos`] (num-dual's call glibc's, which is
/// slower; the loop closure takes two per right-hand side of double support).
fn jet_sin_cos(x: Jet) -> (Jet, Jet) {
    let (s, c) = crate::scalar::sin_cos(x.re);
    (chain(x, (s, c, -s)), chain(x, (c, -s, -c)))
}

/// `acos x` on a jet (|x.re| < 1), by libm's `acos`.
fn jet_acos(x: Jet) -> Jet {
    let d = 1.0 - x.re * x.re;
    let f1 = -1.0 / d.sqrt();
    chain(x, (libm::acos(x.re), f1, f1 * x.re / d))
}

/// `atan2(y, x)` on jets, by libm's `atan2` for the value: the angle's slope is
/// `(x y' - y x') / r^2` and its curvature `(x y'' - y x'') / r^2 - 2 (x y' - y x')(x x' + y y') / r^4`
/// (num-dual's divides the jets and takes glibc's `atan` as well).
fn jet_atan2(y: Jet, x: Jet) -> Jet {
    let r2 = x.re * x.re + y.re * y.re;
    let cross = x.re * y.v1 - y.re * x.v1;
    let radial = x.re * x.v1 + y.re * y.v1;
    Jet::new(
        libm::atan2(y.re, x.re),
        cross / r2,
        (x.re * y.v2 - y.re * x.v2) / r2 - 2.0 * cross * radial / (r2 * r2),
    )
}

/// The rear leg's toe-pinned path of one step (MODEL.md section 9): B's sole at the origin, A's
/// toe pinned at `x = d - S` on the ground, A's knee flexion linear in the stance angle `s`, from
/// 0 at the landing angle `s+ = asin(S / 2L)` to the toe-off flexion `phi_i - sigma_i` at
/// `s = theta_i`. A's foot angle is free: it is flat at `s+` and perpendicular to the shank at
/// toe-off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RearLegPath {
    /// Thigh length `Lt`, m.
    pub thigh_length: f64,
    /// Shank length (knee to sole) `Ls`, m.
    pub shank_length: f64,
    /// Foot length `d`, m.
    pub foot_length: f64,
    /// Step length `S`, m.
    pub step_length: f64,
    /// `s+ = asin(S / 2L)`, rad: the new stance leg's angle at heel strike (hip behind it).
    pub landing_angle: f64,
    /// `theta_i`, rad: the stance angle at toe-off, where double support ends.
    pub toe_off_angle: f64,
    /// `phi_i - sigma_i`, rad: the rear knee's flexion at toe-off.
    pub toe_off_flexion: f64,
}

/// The path at one stance angle: configuration, its derivatives along the path and the rear
/// foot's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// `q = (s, phi_A, sigma_A)`, rad.
    pub q: Vector3<f64>,
    /// `G = dq/ds`.
    pub g: Vector3<f64>,
    /// `H = d2q/ds2`, 1/rad.
    pub h: Vector3<f64>,
    /// A's foot angle from the horizontal, rad (0 flat, negative with the heel raised): the toe
    /// sits at `ankle + d (cos, sin)` of it.
    pub foot_angle: f64,
    /// Height of A's ankle (heel) above the ground, m (>= 0: the foot does not enter the floor).
    pub rear_heel_height: f64,
    /// `1 - |cos|` of the loop's closing angle: > 0 while the loop closes, 0 where it just does.
    pub closure_margin: f64,
}

impl RearLegPath {
    /// The path of a step of length `step_m` (m) ending at the toe-off angles `toe_off` (rad,
    /// MODEL.md section 6) for `body`. Fails, naming the field, when the step has no double
    /// support (`theta_i >= s+`), the foot has no length, or the knee is hyperextended at toe-off.
    pub fn new(body: &Body, step_m: f64, toe_off: &Vector3<f64>) -> Result<Self, ModelError> {
        let l = body.leg_length();
        let landing = (step_m / (2.0 * l)).asin();
        if !(landing.is_finite() && toe_off[STANCE] < landing) {
            return Err(ModelError::InvalidInput {
                field: "toe_off",
                value: toe_off[STANCE],
                reason: format!(
                    "the stance angle at toe-off must be below the landing angle asin(S/2L) = {landing:.4} rad: the periodic step needs a double-support phase"
                ),
            });
        }
        if body.foot_length < 1e-3 {
            return Err(ModelError::InvalidInput {
                field: "body.foot_length_m",
                value: body.foot_length,
                reason: "the periodic step pins the rear toe: the foot needs a length of at least 1 mm".into(),
            });
        }
        let flexion = toe_off[THIGH] - toe_off[SHANK];
        if flexion.is_nan() || flexion < 0.0 {
            return Err(ModelError::InvalidInput {
                field: "toe_off",
                value: flexion,
                reason: "the rear knee is hyperextended at toe-off".into(),
            });
        }
        Ok(RearLegPath {
            thigh_length: body.thigh_length,
            shank_length: body.shank_length,
            foot_length: body.foot_length,
            step_length: step_m,
            landing_angle: landing,
            toe_off_angle: toe_off[STANCE],
            toe_off_flexion: flexion,
        })
    }

    /// The leg length `L`, m.
    pub fn leg_length(&self) -> f64 {
        self.thigh_length + self.shank_length
    }

    /// The path at stance angle `s` (rad), or an error where the rear leg cannot reach its toe.
    pub fn at(&self, s: f64) -> Result<PathPoint, ModelError> {
        let c = self.closure(s)?;
        let ankle = c.hip + c.reach * link_direction(c.gamma);
        let foot = c.toe - ankle;
        Ok(PathPoint {
            q: c.q,
            g: c.g,
            h: c.h,
            foot_angle: foot.y.atan2(foot.x),
            rear_heel_height: ankle.y,
            closure_margin: c.margin,
        })
    }

    /// `(q, G, H)` at stance angle `s` (rad), as [`RearLegPath::at`] gives them: what the motion
    /// needs at every right-hand side, without the rear foot's landmarks.
    pub fn motion_at(&self, s: f64) -> Result<PathMotion, ModelError> {
        self.closure(s).map(|c| (c.q, c.g, c.h))
    }

    /// The loop closure at stance angle `s` on second-order jets.
    fn closure(&self, s: f64) -> Result<Closure, ModelError> {
        let (lt, ls, d) = (self.thigh_length, self.shank_length, self.foot_length);
        let l = self.leg_length();
        let s = Jet::new(s, 1.0, 0.0);
        let (sin_s, cos_s) = jet_sin_cos(s);
        let hip = (sin_s * -l, cos_s * l);
        let toe = Vector2::new(d - self.step_length, 0.0);
        // Hip to toe: distance r, direction psi (angle from the downward vertical).
        let dx = -hip.0 + toe.x;
        let dy = -hip.1 + toe.y;
        let r = (dx * dx + dy * dy).sqrt();
        let psi = jet_atan2(dx, -dy);
        // Knee flexion, and the hip-to-ankle distance and its angle from the thigh it implies.
        let rate = -self.toe_off_flexion / (self.landing_angle - self.toe_off_angle);
        let kappa = Jet::new(rate * (s.re - self.landing_angle), rate, 0.0);
        let (sin_k, cos_k) = jet_sin_cos(kappa);
        let reach = (cos_k * (2.0 * lt * ls) + (lt * lt + ls * ls)).sqrt();
        let beta = jet_atan2(sin_k * -ls, cos_k * ls + lt);
        // The ankle lies at distance `reach` from the hip and `d` from the toe: the branch behind
        // the hip-toe line, where the flat foot of heel strike lies.
        let cos_angle = (reach * reach + r * r - d * d) / (reach * r * 2.0);
        let margin = 1.0 - cos_angle.re.abs();
        if margin.is_nan() || margin <= 0.0 {
            return Err(ModelError::DoubleSupport {
                reason: format!(
                    "the rear leg cannot reach its toe at s = {:.4} rad (hip-to-toe {:.4} m)",
                    s.re, r.re
                ),
            });
        }
        let gamma = psi - jet_acos(cos_angle);
        let phi = gamma - beta;
        let sigma = phi - kappa;
        Ok(Closure {
            q: Vector3::new(s.re, phi.re, sigma.re),
            g: Vector3::new(1.0, phi.v1, sigma.v1),
            h: Vector3::new(0.0, phi.v2, sigma.v2),
            hip: Vector2::new(hip.0.re, hip.1.re),
            toe,
            reach: reach.re,
            gamma: gamma.re,
            margin,
        })
    }
}

/// `(q, G, H)` of the path at one stance angle (rad, 1, 1/rad).
pub type PathMotion = (Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// The loop closure at one stance angle: the path's `q`, `G`, `H`, and what places the rear foot
/// (hip and toe, m; the hip-to-ankle distance, m, and its direction, rad; the closure margin).
struct Closure {
    q: Vector3<f64>,
    g: Vector3<f64>,
    h: Vector3<f64>,
    hip: Vector2<f64>,
    toe: Vector2<f64>,
    reach: f64,
    gamma: f64,
    margin: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jet_trigonometry_agrees_with_num_dual() {
        // Jets along a low-discrepancy walk, against num-dual's own sin_cos, acos and atan2
        // (value, slope and curvature), to rounding.
        let close = |a: Jet, b: Jet, what: &str| {
            for (p, q) in [(a.re, b.re), (a.v1, b.v1), (a.v2, b.v2)] {
                assert!((p - q).abs() <= 1e-13 * (1.0 + q.abs()), "{what}: {a:?} against {b:?}");
            }
        };
        let unit = |i: usize, k: f64| ((i as f64 + 1.0) * k) % 1.0;
        for i in 0..2_000 {
            let x = Jet::new(
                -3.0 + 6.0 * unit(i, 0.618_034),
                -2.0 + 4.0 * unit(i, 0.414_214),
                -5.0 + 10.0 * unit(i, 0.732_051),
            );
            let y = Jet::new(
                -3.0 + 6.0 * unit(i, 0.236_068),
                -2.0 + 4.0 * unit(i, 0.302_776),
                -5.0 + 10.0 * unit(i, 0.645_751),
            );
            let (s, c) = jet_sin_cos(x);
            let (s0, c0) = x.sin_cos();
            close(s, s0, "sin");
            close(c, c0, "cos");
            let inside = x * (0.99 / 3.0);
            close(jet_acos(inside), inside.acos(), "acos");
            // num-dual's atan2 differentiates atan(y / x), which loses digits as x nears 0.
            if x.re.abs() > 0.1 {
                close(jet_atan2(y, x), y.atan2(x), "atan2");
            }
        }
    }
}
