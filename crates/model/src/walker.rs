//! The thesis's three-link walker: stance leg, swing thigh and swing shank (foot lumped in),
//! upper body as a point mass at the hip (MODEL.md section 1). Geometry, the swing dynamics of
//! this chain, the toe-off and heel-strike configurations and the stance foot's ground reaction.

use crate::body::{Body, Segment};
use crate::chain::{link_direction, link_direction_rate, position, Chain};
use crate::dynamics::{Damper, Spring, Swing, MAX_FRICTION, MAX_GRAVITY, MAX_STIFFNESS, MIN_GRAVITY};
use crate::error::{check_range, ModelError};
use crate::scalar::Scalar;
use nalgebra::{SVector, Vector2, Vector3};

/// Index of the stance leg's angle `theta` in `q`.
pub const STANCE: usize = 0;
/// Index of the swing thigh's angle `phi` in `q`.
pub const THIGH: usize = 1;
/// Index of the swing shank's angle `sigma` in `q`.
pub const SHANK: usize = 2;

/// Links of the swing chain (stance leg, thigh, shank): the length of every angle vector `q`.
/// A fourth link (a foot) starts here, as a type change the compiler then follows.
pub const SWING_LINKS: usize = 3;
/// Degrees of freedom of the chain on a floating base (hip position, then the link angles),
/// as the impacts use it.
pub const FLOATING_BASE_DOF: usize = SWING_LINKS + 2;
/// The swing chain's angles, rates or accelerations (rad, rad/s, rad/s^2), in `T`.
pub type Angles<T = f64> = SVector<T, SWING_LINKS>;

/// Muscle and friction parameters of the swing (run-file names in brackets).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingParameters {
    /// `[k_stance, k_thigh, k_shank]`, each in [0, 1) (`anti_gravity`).
    pub anti_gravity: [f64; 3],
    /// Hip damping `b`, N m s/rad, on the thigh's rate (`hip_friction`).
    pub hip_friction: f64,
    /// Knee damping `c`, N m s/rad, on `sigma' - phi'` (`knee_friction`).
    pub knee_friction: f64,
    /// Gravity, m/s^2 (`gravity_m_s2`).
    pub gravity: f64,
    /// The hip spring's stiffness `kappa`, N m/rad (`hip_spring_N_m_per_rad`; MODEL.md section
    /// 12): torque `-kappa (phi - theta)` on the swing thigh, its reaction on the stance leg,
    /// during the swing only. 0 is the passive swing.
    pub hip_spring: f64,
}

impl SwingParameters {
    /// Mochon & McMahon's free ballistic swing: no muscle, no friction, g = 9.81 m/s^2.
    pub fn free() -> Self {
        SwingParameters {
            anti_gravity: [0.0; 3],
            hip_friction: 0.0,
            knee_friction: 0.0,
            gravity: 9.81,
            hip_spring: 0.0,
        }
    }

    /// The one range check of each parameter, naming its run-file field: each anti-gravity
    /// factor in [0, 1), each friction in [0, [`MAX_FRICTION`]] N m s/rad, gravity in
    /// [[`MIN_GRAVITY`], [`MAX_GRAVITY`]] m/s^2, the hip spring in [0, [`MAX_STIFFNESS`]] N m/rad.
    pub fn validate(&self) -> Result<(), ModelError> {
        const K: [&str; 3] = ["anti_gravity[0]", "anti_gravity[1]", "anti_gravity[2]"];
        for (field, &k) in K.iter().zip(&self.anti_gravity) {
            if !(k.is_finite() && (0.0..1.0).contains(&k)) {
                return Err(ModelError::InvalidInput {
                    field,
                    value: k,
                    reason: "must lie in [0, 1)".into(),
                });
            }
        }
        check_range("hip_friction", self.hip_friction, 0.0, MAX_FRICTION)?;
        check_range("knee_friction", self.knee_friction, 0.0, MAX_FRICTION)?;
        check_range("gravity_m_s2", self.gravity, MIN_GRAVITY, MAX_GRAVITY)?;
        check_range("hip_spring_N_m_per_rad", self.hip_spring, 0.0, MAX_STIFFNESS)
    }

    /// The thesis's improved model of its Figure 14: k_thigh 0.2, k_shank 0.7, b 0.02, c 0.015.
    pub fn thesis_improved() -> Self {
        SwingParameters {
            anti_gravity: [0.0, 0.2, 0.7],
            hip_friction: 0.02,
            knee_friction: 0.015,
            gravity: 9.81,
            hip_spring: 0.0,
        }
    }
}

/// The walker: body, parameters, its chain and swing dynamics.
#[derive(Clone, Debug, PartialEq)]
pub struct Walker {
    /// Segment data.
    pub body: Body,
    /// Muscle and friction parameters.
    pub parameters: SwingParameters,
    /// The three-link chain (stance leg pivoting on the ankle, thigh, shank; upper body at hip).
    pub chain: Chain<SWING_LINKS>,
    /// The swing dynamics of that chain.
    pub swing: Swing<SWING_LINKS>,
}

/// Positions (m) of the walker's landmarks, stance ankle at the origin, x forward, y up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landmarks {
    /// Hip.
    pub hip: Vector2<f64>,
    /// Swing knee.
    pub knee: Vector2<f64>,
    /// Swing sole (the ankle point of the lumped shank).
    pub sole: Vector2<f64>,
    /// Swing toe.
    pub toe: Vector2<f64>,
}

impl Walker {
    /// Builds the walker after validating the body and the parameters.
    pub fn new(body: Body, parameters: SwingParameters) -> Result<Self, ModelError> {
        body.validate()?;
        parameters.validate()?;
        let l = body.leg_length();
        let links = vec![
            body.link(Segment::StanceLeg, None, true),
            body.link(Segment::Thigh, Some(STANCE), false),
            body.link(Segment::Shank, Some(THIGH), false),
        ];
        let chain = Chain::<SWING_LINKS>::new(links, &[(STANCE, l, body.upper_body_mass)]);
        let dampers = vec![
            Damper {
                from: None,
                to: THIGH,
                coefficient: parameters.hip_friction,
            },
            Damper {
                from: Some(THIGH),
                to: SHANK,
                coefficient: parameters.knee_friction,
            },
        ];
        let swing = Swing::new(
            &chain,
            parameters.gravity,
            Angles::from(parameters.anti_gravity),
            dampers,
        )?
        .with_spring(Spring {
            from: STANCE,
            to: THIGH,
            stiffness: parameters.hip_spring,
        })?;
        Ok(Walker {
            body,
            parameters,
            chain,
            swing,
        })
    }

    /// The walker with hip-spring stiffness `kappa` N m/rad (in [0, [`MAX_STIFFNESS`]]), all else
    /// the same.
    pub fn with_hip_spring(&self, kappa: f64) -> Result<Walker, ModelError> {
        check_range("hip_spring_N_m_per_rad", kappa, 0.0, MAX_STIFFNESS)?;
        let mut w = self.clone();
        w.parameters.hip_spring = kappa;
        if let Some(s) = w.swing.spring.as_mut() {
            s.stiffness = kappa;
        }
        Ok(w)
    }

    /// The hip spring's stiffness, N m/rad.
    pub fn hip_spring(&self) -> f64 {
        self.parameters.hip_spring
    }

    /// The hip angle `phi - theta` (rad) at angles `q`: the spring's deflection, positive with
    /// the swing thigh ahead of the stance leg.
    pub fn hip_angle(q: &Angles<f64>) -> f64 {
        q[THIGH] - q[STANCE]
    }

    /// `M_leg g L`, N m: the unit of the hip spring's stiffness (per rad) in the design, with
    /// `M_leg` the swing leg's mass (thigh + shank) and `L` the leg length.
    pub fn hip_spring_scale(&self) -> f64 {
        let b = &self.body;
        (b.thigh_mass + b.shank_mass) * self.parameters.gravity * b.leg_length()
    }

    /// Position coefficients of the hip.
    pub fn hip_point(&self) -> Angles<f64> {
        self.chain.point(STANCE, self.body.leg_length())
    }

    /// Position coefficients of the swing sole.
    pub fn sole_point(&self) -> Angles<f64> {
        self.chain.point(SHANK, self.body.shank_length)
    }

    /// The landmarks at angles `q` (rad).
    pub fn landmarks(&self, q: &Angles<f64>) -> Landmarks {
        let hip = position(&self.hip_point(), q);
        let knee = hip + self.body.thigh_length * link_direction(q[THIGH]);
        let sole = knee + self.body.shank_length * link_direction(q[SHANK]);
        let toe = sole + self.body.foot_length * link_direction_rate(q[SHANK]);
        Landmarks { hip, knee, sole, toe }
    }

    /// Vertical velocities (m/s) of the swing sole and toe at angles `q` and rates `v`.
    pub fn foot_vertical_velocities(&self, q: &Angles<f64>, v: &Angles<f64>) -> (f64, f64) {
        let b = &self.body;
        let hip_vy = -b.leg_length() * q[STANCE].sin() * v[STANCE];
        let sole_vy = hip_vy + b.thigh_length * q[THIGH].sin() * v[THIGH] + b.shank_length * q[SHANK].sin() * v[SHANK];
        (sole_vy, sole_vy + b.foot_length * q[SHANK].cos() * v[SHANK])
    }

    /// Heel-strike angles for step length `step_m`: `theta = -asin(S / 2L)`, `phi = sigma = -theta`
    /// (straight swing leg, sole on the ground one step ahead). Any [`Scalar`]: a dual number
    /// gives their derivatives too.
    pub fn heel_strike_angles<T: Scalar>(&self, step_m: T) -> Result<Angles<T>, ModelError> {
        let l = self.body.leg_length();
        check_range("step_length_m", step_m.value(), 1e-6, 1.98 * l)?;
        let theta = -(step_m / T::of(2.0 * l)).asin();
        Ok(Vector3::new(theta, -theta, -theta))
    }

    /// Toe-off angles for stance angle `theta_rad` and step length `step_m`: the thigh and shank
    /// angles that put the trailing toe on the ground at `x = d - S` with the knee flexed
    /// (`phi >= sigma`). Fails, naming `toe_off`, if the toe cannot reach that point.
    pub fn toe_off_angles<T: Scalar>(&self, theta_rad: T, step_m: T) -> Result<Angles<T>, ModelError> {
        let b = &self.body;
        let (hip, toe, d, r) = self.toe_off_reach(theta_rad, step_m);
        let rho = b.shank_length.hypot(b.foot_length);
        let alpha = b.foot_length.atan2(b.shank_length);
        let cos_beta = (T::of(b.thigh_length.powi(2)) + r * r - T::of(rho * rho)) / (T::of(2.0 * b.thigh_length) * r);
        if !(-1.0..=1.0).contains(&cos_beta.value()) {
            return Err(ModelError::InvalidInput {
                field: "toe_off",
                value: r.value(),
                reason: format!(
                    "the toe cannot reach the ground {:.3} m behind the stance foot: hip-to-toe distance {:.3} m outside [{:.3}, {:.3}] m",
                    step_m.value(),
                    r.value(),
                    (b.thigh_length - rho).abs(),
                    b.thigh_length + rho
                ),
            });
        }
        let psi = d.x.atan2(-d.y);
        let phi = psi + cos_beta.acos();
        let knee = hip + link_direction(phi) * T::of(b.thigh_length);
        let kt = toe - knee;
        let sigma = kt.x.atan2(-kt.y) - T::of(alpha);
        Ok(Vector3::new(theta_rad, phi, sigma))
    }

    /// How far inside its reach the toe-off configuration of [`Walker::toe_off_angles`] is, m:
    /// the hip-to-toe distance's margin to the leg's longest reach (thigh plus the shank-to-toe
    /// line, straight) and to its shortest, the smaller of the two. Negative where no
    /// configuration puts the toe on the ground `step_m` behind the stance foot with the stance
    /// leg at `theta_rad`; zero on the edge.
    pub fn toe_reach_margin<T: Scalar>(&self, theta_rad: T, step_m: T) -> T {
        let b = &self.body;
        let r = self.toe_off_reach(theta_rad, step_m).3;
        let rho = b.shank_length.hypot(b.foot_length);
        (T::of(b.thigh_length + rho) - r).min(r - T::of((b.thigh_length - rho).abs()))
    }

    /// The toe-off geometry: the hip and the toe (m, stance foot at the origin), the hip-to-toe
    /// vector and its length.
    fn toe_off_reach<T: Scalar>(&self, theta_rad: T, step_m: T) -> (Vector2<T>, Vector2<T>, Vector2<T>, T) {
        let b = &self.body;
        let l = b.leg_length();
        let hip = Vector2::new(T::of(-l) * theta_rad.sin(), T::of(l) * theta_rad.cos());
        let toe = Vector2::new(T::of(b.foot_length) - step_m, T::zero());
        let d = toe - hip;
        (hip, toe, d, d.norm())
    }

    /// Ground reaction (N) on the stance foot at angles `q`, rates `v` and accelerations `a`:
    /// the rate of change of the total momentum plus the weight. Its `y` must stay >= 0.
    pub fn ground_reaction(&self, q: &Angles<f64>, v: &Angles<f64>, a: &Angles<f64>) -> Vector2<f64> {
        let moments = self.chain.mass_moments(&Angles::zeros());
        let mut r = Vector2::new(0.0, self.chain.total_mass() * self.parameters.gravity);
        for j in 0..3 {
            r += moments[j] * (link_direction_rate(q[j]) * a[j] - link_direction(q[j]) * v[j] * v[j]);
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_toe_reach_margin_is_positive_exactly_where_the_toe_off_configuration_exists() {
        let w = walker();
        let b = &w.body;
        let rho = b.shank_length.hypot(b.foot_length);
        for step in [0.4, 0.6, 0.8] {
            let mut crossings = 0;
            let mut last = None;
            for k in 0..=400 {
                let theta = -0.6 + 1.2 * k as f64 / 400.0;
                let m = w.toe_reach_margin(theta, step);
                assert_eq!(m > 0.0, w.toe_off_angles(theta, step).is_ok(), "{step} {theta} {m}");
                if let Some(l) = last {
                    crossings += usize::from((l > 0.0) != (m > 0.0));
                }
                last = Some(m);
            }
            // Where the configuration exists, the margin is the hip-to-toe distance's, measured
            // on the configuration itself: its toe lies on the ground `step` behind.
            for theta in [-0.2, 0.0, 0.2] {
                if let Ok(q) = w.toe_off_angles(theta, step) {
                    let lm = w.landmarks(&q);
                    assert!((lm.toe - Vector2::new(b.foot_length - step, 0.0)).norm() < 1e-12);
                    let r = (lm.toe - lm.hip).norm();
                    let expected = (b.thigh_length + rho - r).min(r - (b.thigh_length - rho).abs());
                    assert!((w.toe_reach_margin(theta, step) - expected).abs() < 1e-12);
                }
            }
            // Somewhere in the range the stance angle leaves the reach.
            assert!(crossings >= 1, "{step}");
        }
    }

    fn walker() -> Walker {
        Walker::new(Body::example_adult().unwrap(), SwingParameters::thesis_improved()).unwrap()
    }

    #[test]
    fn chain_reproduces_the_thesis_coefficients() {
        let w = walker();
        let b = &w.body;
        let (l, ml, mu, mt, ms) = (
            b.leg_length(),
            b.stance_leg_mass,
            b.upper_body_mass,
            b.thigh_mass,
            b.shank_mass,
        );
        let (zl, zt, zs, lt) = (
            b.stance_leg_com_from_hip,
            b.thigh_com_from_hip,
            b.shank_com_from_knee,
            b.thigh_length,
        );
        let total = ml + mu + mt + ms;
        let cb = w.chain.mass_coefficients();
        let expect = [
            (
                0,
                0,
                b.stance_leg_inertia + ml * (l - zl).powi(2) + (mu + mt + ms) * l * l,
            ),
            (0, 1, -l * (mt * zt + ms * lt)),
            (0, 2, -l * ms * zs),
            (1, 1, b.thigh_inertia + mt * zt * zt + ms * lt * lt),
            (1, 2, lt * ms * zs),
            (2, 2, b.shank_inertia + ms * zs * zs),
        ];
        for (i, j, v) in expect {
            assert!(
                (cb[(i, j)] - v).abs() < 1e-12 && (cb[(j, i)] - v).abs() < 1e-12,
                "cb[{i}{j}]"
            );
        }
        let g = 9.81;
        let wv = w.chain.gravity_coefficients(g);
        let we = [g * (total * l - ml * zl), -g * (mt * zt + ms * lt), -g * ms * zs];
        for i in 0..3 {
            assert!((wv[i] - we[i]).abs() < 1e-10, "w[{i}]");
        }
    }

    #[test]
    fn toe_off_puts_toe_on_ground_with_flexed_knee() {
        let w = walker();
        let q = w.toe_off_angles(0.2, 0.7).unwrap();
        let lm = w.landmarks(&q);
        assert!((lm.toe.x - (w.body.foot_length - 0.7)).abs() < 1e-12 && lm.toe.y.abs() < 1e-12);
        assert!(q[THIGH] > q[SHANK]);
        let hs = w.heel_strike_angles(0.7).unwrap();
        let lm = w.landmarks(&hs);
        assert!((lm.sole.x - 0.7).abs() < 1e-12 && lm.sole.y.abs() < 1e-12);
        assert!(w.toe_off_angles(0.2, 5.0).unwrap_err().to_string().contains("toe_off"));
    }

    #[test]
    fn foot_velocities_match_finite_differences() {
        let w = walker();
        let q = Vector3::new(0.1, -0.2, -0.9);
        let v = Vector3::new(-1.0, 3.0, -2.0);
        let h = 1e-6;
        let fd = (w.landmarks(&(q + h * v)), w.landmarks(&(q - h * v)));
        let (sv, tv) = w.foot_vertical_velocities(&q, &v);
        assert!((sv - (fd.0.sole.y - fd.1.sole.y) / (2.0 * h)).abs() < 1e-7);
        assert!((tv - (fd.0.toe.y - fd.1.toe.y) / (2.0 * h)).abs() < 1e-7);
    }

    #[test]
    fn ground_reaction_is_the_weight_at_rest() {
        let w = walker();
        let z = Angles::zeros();
        let r = w.ground_reaction(&z, &z, &z);
        assert!((r.y - 70.0 * 9.81).abs() < 1e-9 && r.x.abs() < 1e-12);
    }
}
