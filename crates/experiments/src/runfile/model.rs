//! The model a run file describes: its body, swing parameters, walker and shooting settings.

use super::schema::{BodySpec, RunFile};
use crate::error::GaitError;
use gait_model::body::Body;
use gait_model::integrate::{IntegratorSettings, Method};
use gait_model::shooting::ShootingSettings;
use gait_model::walker::{SwingParameters, Walker};
use gait_optim::gait::DoubleSupport;

impl RunFile {
    /// The body in explicit SI form. Under a dynamic double support (the periodic closure) a height/mass body's stance leg
    /// is its straight thigh + shank (MODEL.md section 9: both legs are the same leg), not
    /// Dempster's whole-leg segment.
    pub fn body(&self) -> Result<Body, gait_model::ModelError> {
        match self.body {
            BodySpec::Scaled(s) if self.timing.closure().double_support() == DoubleSupport::Dynamic => {
                Ok(Body::from_height_mass(s.height_m, s.mass_kg)?.with_stance_leg_from_thigh_and_shank())
            }
            BodySpec::Scaled(s) => Body::from_height_mass(s.height_m, s.mass_kg),
            BodySpec::Explicit(e) => {
                let b = Body {
                    thigh_length: e.thigh_length_m,
                    shank_length: e.shank_length_m,
                    foot_length: e.foot_length_m,
                    stance_leg_mass: e.stance_leg_mass_kg,
                    upper_body_mass: e.upper_body_mass_kg,
                    thigh_mass: e.thigh_mass_kg,
                    shank_mass: e.shank_mass_kg,
                    stance_leg_com_from_hip: e.stance_leg_com_from_hip_m,
                    thigh_com_from_hip: e.thigh_com_from_hip_m,
                    shank_com_from_knee: e.shank_com_from_knee_m,
                    stance_leg_inertia: e.stance_leg_inertia_kg_m2,
                    thigh_inertia: e.thigh_inertia_kg_m2,
                    shank_inertia: e.shank_inertia_kg_m2,
                };
                b.validate()?;
                Ok(b)
            }
        }
    }

    /// The muscle and friction parameters.
    pub fn parameters(&self) -> SwingParameters {
        SwingParameters {
            anti_gravity: self.anti_gravity,
            hip_friction: self.hip_friction,
            knee_friction: self.knee_friction,
            gravity: self.gravity_m_s2,
            hip_spring: self.hip_spring_n_m_per_rad,
        }
    }

    /// The walker this file describes.
    pub fn walker(&self) -> Result<Walker, gait_model::ModelError> {
        Walker::new(self.body()?, self.parameters())
    }

    /// Shooting settings: the tolerance is the shooting residual; an adaptive integrator runs
    /// at a tenth of it.
    pub fn shooting_settings(&self) -> Result<ShootingSettings, GaitError> {
        let tolerance = self.integrator.tolerance.unwrap_or(1e-10);
        let step = self.integrator.step_s;
        let method = match (self.integrator.method.as_str(), step) {
            ("adaptive", None) => Method::Adaptive {
                tolerance: 0.1 * tolerance,
            },
            ("dopri5", None) => Method::Dopri5 {
                tolerance: 0.1 * tolerance,
            },
            ("adaptive" | "dopri5", Some(_)) => {
                return Err(GaitError::field(
                    "integrator.step_s",
                    "only the rk4 method takes a step",
                ));
            }
            ("rk4", Some(step_s)) => Method::Rk4 { step_s },
            ("rk4", None) => return Err(GaitError::field("integrator.step_s", "the rk4 method needs step_s (s)")),
            (other, _) => {
                return Err(GaitError::field(
                    "integrator.method",
                    format!("unknown method `{other}`: use `adaptive` (DOP853), `dopri5` or `rk4`"),
                ));
            }
        };
        if !(1e-13..=1e-3).contains(&tolerance) {
            return Err(GaitError::field(
                "integrator.tolerance",
                format!("{tolerance} must lie in [1e-13, 1e-3] rad"),
            ));
        }
        let integrator = IntegratorSettings {
            method,
            ..Default::default()
        };
        integrator.validate()?;
        Ok(ShootingSettings {
            tolerance,
            integrator,
            ..Default::default()
        })
    }
}

/// Degrees to a radian vector.
pub fn deg_vec(a: [f64; 3]) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(a[0], a[1], a[2]) * (std::f64::consts::PI / 180.0)
}
