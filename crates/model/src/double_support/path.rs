//! The rear leg's toe-pinned path `q(s)` with its exact derivatives (MODEL.md section 9).

use crate::body::Body;
use crate::chain::link_direction;
use crate::error::ModelError;
use crate::walker::{SHANK, STANCE, THIGH};
use nalgebra::{Vector2, Vector3};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A value with its first and second derivatives along the path (forward-mode, second order):
/// the loop closure evaluated on jets gives `q(s)`, `dq/ds` and `d2q/ds2` exactly.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Jet {
    v: f64,
    d: f64,
    dd: f64,
}

impl Jet {
    fn constant(v: f64) -> Jet {
        Jet { v, d: 0.0, dd: 0.0 }
    }
    /// The chain rule for `f(self)` with `f`, `f'`, `f''` at `self.v`.
    fn chain(self, f: f64, f1: f64, f2: f64) -> Jet {
        Jet {
            v: f,
            d: f1 * self.d,
            dd: f1 * self.dd + f2 * self.d * self.d,
        }
    }
    /// `(sin, cos)` from one `sin_cos`.
    fn sin_cos(self) -> (Jet, Jet) {
        let (s, c) = self.v.sin_cos();
        (self.chain(s, c, -s), self.chain(c, -s, -c))
    }
    #[cfg(test)]
    fn sin(self) -> Jet {
        self.sin_cos().0
    }
    #[cfg(test)]
    fn cos(self) -> Jet {
        self.sin_cos().1
    }
    fn sqrt(self) -> Jet {
        let r = self.v.sqrt();
        self.chain(r, 0.5 / r, -0.25 / (r * r * r))
    }
    fn acos(self) -> Jet {
        let w = 1.0 - self.v * self.v;
        self.chain(self.v.acos(), -1.0 / w.sqrt(), -self.v / (w * w.sqrt()))
    }
    /// `atan2(y, x)` on jets.
    fn atan2(y: Jet, x: Jet) -> Jet {
        let r2 = x.v * x.v + y.v * y.v;
        let n = x.v * y.d - y.v * x.d;
        let n1 = x.v * y.dd - y.v * x.dd;
        let r21 = 2.0 * (x.v * x.d + y.v * y.d);
        Jet {
            v: y.v.atan2(x.v),
            d: n / r2,
            dd: (n1 * r2 - n * r21) / (r2 * r2),
        }
    }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        Jet {
            v: self.v + o.v,
            d: self.d + o.d,
            dd: self.dd + o.dd,
        }
    }
}
impl Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        Jet {
            v: self.v - o.v,
            d: self.d - o.d,
            dd: self.dd - o.dd,
        }
    }
}
impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        Jet {
            v: -self.v,
            d: -self.d,
            dd: -self.dd,
        }
    }
}
impl Mul for Jet {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        Jet {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
            dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        }
    }
}
impl Mul<Jet> for f64 {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        Jet {
            v: self * o.v,
            d: self * o.d,
            dd: self * o.dd,
        }
    }
}
impl Div for Jet {
    type Output = Jet;
    fn div(self, o: Jet) -> Jet {
        let q = self.v / o.v;
        let q1 = (self.d - q * o.d) / o.v;
        Jet {
            v: q,
            d: q1,
            dd: (self.dd - 2.0 * q1 * o.d - q * o.dd) / o.v,
        }
    }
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
        let s = Jet { v: s, d: 1.0, dd: 0.0 };
        let (sin_s, cos_s) = s.sin_cos();
        let hip = (-l * sin_s, l * cos_s);
        let toe = Vector2::new(d - self.step_length, 0.0);
        // Hip to toe: distance r, direction psi (angle from the downward vertical).
        let dx = Jet::constant(toe.x) - hip.0;
        let dy = Jet::constant(toe.y) - hip.1;
        let r = (dx * dx + dy * dy).sqrt();
        let psi = Jet::atan2(dx, -dy);
        // Knee flexion, and the hip-to-ankle distance and its angle from the thigh it implies.
        let rate = -self.toe_off_flexion / (self.landing_angle - self.toe_off_angle);
        let kappa = Jet {
            v: rate * (s.v - self.landing_angle),
            d: rate,
            dd: 0.0,
        };
        let (sin_k, cos_k) = kappa.sin_cos();
        let reach = (Jet::constant(lt * lt + ls * ls) + (2.0 * lt * ls) * cos_k).sqrt();
        let beta = Jet::atan2(-ls * sin_k, Jet::constant(lt) + ls * cos_k);
        // The ankle lies at distance `reach` from the hip and `d` from the toe: the branch behind
        // the hip-toe line, where the flat foot of heel strike lies.
        let cos_angle = (reach * reach + r * r - Jet::constant(d * d)) / (Jet::constant(2.0) * reach * r);
        let margin = 1.0 - cos_angle.v.abs();
        if margin.is_nan() || margin <= 0.0 {
            return Err(ModelError::DoubleSupport {
                reason: format!(
                    "the rear leg cannot reach its toe at s = {:.4} rad (hip-to-toe {:.4} m)",
                    s.v, r.v
                ),
            });
        }
        let gamma = psi - cos_angle.acos();
        let phi = gamma - beta;
        let sigma = phi - kappa;
        Ok(Closure {
            q: Vector3::new(s.v, phi.v, sigma.v),
            g: Vector3::new(1.0, phi.d, sigma.d),
            h: Vector3::new(0.0, phi.dd, sigma.dd),
            hip: Vector2::new(hip.0.v, hip.1.v),
            toe,
            reach: reach.v,
            gamma: gamma.v,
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
    fn jets_differentiate_a_composition_exactly() {
        // f(s) = atan2(sin s, 2 + cos s) * sqrt(1 + s^2) / acos(s / 3), against finite differences.
        let f = |s: Jet| {
            Jet::atan2(s.sin(), Jet::constant(2.0) + s.cos()) * (Jet::constant(1.0) + s * s).sqrt()
                / (Jet::constant(1.0 / 3.0) * s).acos()
                - s.cos()
        };
        let x = 0.37;
        let j = f(Jet { v: x, d: 1.0, dd: 0.0 });
        let v = |s: f64| f(Jet::constant(s)).v;
        let h = 1e-4;
        let d1 = (v(x + h) - v(x - h)) / (2.0 * h);
        let d2 = (v(x + h) - 2.0 * v(x) + v(x - h)) / (h * h);
        assert!((j.d - d1).abs() < 1e-8, "{} vs {d1}", j.d);
        assert!((j.dd - d2).abs() < 1e-6, "{} vs {d2}", j.dd);
    }
}
