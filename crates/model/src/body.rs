//! Body segment parameters of the three-link walker (MODEL.md section 1), in SI units.
//!
//! A body is either given explicitly, segment by segment, or scaled from height and mass with
//! Dempster's segment data as tabulated by Winter (2009), *Biomechanics and Motor Control of
//! Human Movement*, 4th ed., Table 4.1 and Fig. 4.1 (segment lengths as fractions of height).

use crate::chain::Link;
use crate::error::{check_range, ModelError};
use serde::{Deserialize, Serialize};

/// Explicit segment data of the walker. Lengths in m, masses in kg, inertias in kg m^2 about
/// each link's own centre of mass. Field names are the run file's (`RUNFILE.md`) without units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Hip to knee, m.
    pub thigh_length: f64,
    /// Knee to sole (the foot lumped into the shank), m.
    pub shank_length: f64,
    /// Sole to toe along the rigid foot, perpendicular to the shank, m.
    pub foot_length: f64,
    /// Straight stance leg, kg.
    pub stance_leg_mass: f64,
    /// Head, arms and trunk, a point mass at the hip, kg.
    pub upper_body_mass: f64,
    /// Swing thigh, kg.
    pub thigh_mass: f64,
    /// Swing shank with the foot, kg.
    pub shank_mass: f64,
    /// Stance-leg centre of mass, distance from the hip, m.
    pub stance_leg_com_from_hip: f64,
    /// Thigh centre of mass, distance from the hip, m.
    pub thigh_com_from_hip: f64,
    /// Shank(+foot) centre of mass, distance from the knee, m.
    pub shank_com_from_knee: f64,
    /// Stance-leg inertia about its centre of mass, kg m^2.
    pub stance_leg_inertia: f64,
    /// Thigh inertia about its centre of mass, kg m^2.
    pub thigh_inertia: f64,
    /// Shank(+foot) inertia about its centre of mass, kg m^2.
    pub shank_inertia: f64,
}

/// Dempster/Winter fractions (Winter 2009, Table 4.1; lengths from Winter's Fig. 4.1).
mod dempster {
    /// Thigh mass / body mass (Table 4.1, "Thigh").
    pub const THIGH_MASS: f64 = 0.100;
    /// Thigh COM from the proximal (hip) end / thigh length.
    pub const THIGH_COM: f64 = 0.433;
    /// Thigh radius of gyration about its COM / thigh length.
    pub const THIGH_GYRATION: f64 = 0.323;
    /// Shank+foot mass / body mass (Table 4.1, "Foot and leg").
    pub const SHANK_FOOT_MASS: f64 = 0.061;
    /// Shank+foot COM from the knee / shank length.
    pub const SHANK_FOOT_COM: f64 = 0.606;
    /// Shank+foot radius of gyration about its COM / shank length.
    pub const SHANK_FOOT_GYRATION: f64 = 0.416;
    /// Whole leg mass / body mass (Table 4.1, "Total leg").
    pub const LEG_MASS: f64 = 0.161;
    /// Whole-leg COM from the hip / leg length (hip to ankle).
    pub const LEG_COM: f64 = 0.447;
    /// Whole-leg radius of gyration about its COM / leg length.
    pub const LEG_GYRATION: f64 = 0.326;
    /// Thigh length (hip to knee) / height (Fig. 4.1).
    pub const THIGH_LENGTH: f64 = 0.245;
    /// Shank length (knee to ankle) / height (Fig. 4.1).
    pub const SHANK_LENGTH: f64 = 0.246;
    /// Ankle height above the sole / height (Fig. 4.1).
    pub const ANKLE_HEIGHT: f64 = 0.039;
    /// Foot length / height (Fig. 4.1).
    pub const FOOT_LENGTH: f64 = 0.152;
}

impl Body {
    /// The WBDS young adults' mean body (Fukuchi et al. 2018: 1.72 m, 70.2 kg), scaled with
    /// Dempster's fractions: the canonical sweep's body, and the tests' usual one.
    pub fn wbds_young_adult() -> Result<Body, ModelError> {
        Body::from_height_mass(1.72, 70.2)
    }

    /// The run-file contract's example body (1.75 m, 70 kg), scaled with Dempster's fractions:
    /// the thesis example's, and the tests' other usual one.
    pub fn example_adult() -> Result<Body, ModelError> {
        Body::from_height_mass(1.75, 70.0)
    }

    /// Scales a body from its height `height_m` (m) and mass `mass_kg` (kg) with Dempster's
    /// fractions; the upper body takes the mass the two legs do not.
    pub fn from_height_mass(height_m: f64, mass_kg: f64) -> Result<Body, ModelError> {
        use dempster::*;
        check_range("body.height_m", height_m, 0.3, 3.0)?;
        check_range("body.mass_kg", mass_kg, 1.0, 500.0)?;
        let (h, m) = (height_m, mass_kg);
        let thigh = THIGH_LENGTH * h;
        let shank_anatomical = SHANK_LENGTH * h;
        let leg_anatomical = thigh + shank_anatomical;
        let thigh_mass = THIGH_MASS * m;
        let shank_mass = SHANK_FOOT_MASS * m;
        let leg_mass = LEG_MASS * m;
        let body = Body {
            thigh_length: thigh,
            shank_length: shank_anatomical + ANKLE_HEIGHT * h,
            foot_length: FOOT_LENGTH * h,
            stance_leg_mass: leg_mass,
            upper_body_mass: m - 2.0 * leg_mass,
            thigh_mass,
            shank_mass,
            stance_leg_com_from_hip: LEG_COM * leg_anatomical,
            thigh_com_from_hip: THIGH_COM * thigh,
            shank_com_from_knee: SHANK_FOOT_COM * shank_anatomical,
            stance_leg_inertia: leg_mass * (LEG_GYRATION * leg_anatomical).powi(2),
            thigh_inertia: thigh_mass * (THIGH_GYRATION * thigh).powi(2),
            shank_inertia: shank_mass * (SHANK_FOOT_GYRATION * shank_anatomical).powi(2),
        };
        body.validate()?;
        Ok(body)
    }

    /// Stance-leg length `L = thigh_length + shank_length`, m.
    pub fn leg_length(&self) -> f64 {
        self.thigh_length + self.shank_length
    }

    /// Total mass `MT = Ml + Mu + Mt + Ms`, kg.
    pub fn total_mass(&self) -> f64 {
        self.stance_leg_mass + self.upper_body_mass + self.thigh_mass + self.shank_mass
    }

    /// Checks every field: finite, positive lengths and masses (the upper body may be 0),
    /// non-negative inertias, each centre of mass inside its link.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_range("body.thigh_length_m", self.thigh_length, 1e-3, 2.0)?;
        check_range("body.shank_length_m", self.shank_length, 1e-3, 2.0)?;
        check_range("body.foot_length_m", self.foot_length, 0.0, 1.0)?;
        check_range("body.stance_leg_mass_kg", self.stance_leg_mass, 1e-3, 500.0)?;
        check_range("body.upper_body_mass_kg", self.upper_body_mass, 0.0, 500.0)?;
        check_range("body.thigh_mass_kg", self.thigh_mass, 1e-3, 500.0)?;
        check_range("body.shank_mass_kg", self.shank_mass, 1e-3, 500.0)?;
        let l = self.leg_length();
        check_com("body.stance_leg_com_from_hip_m", self.stance_leg_com_from_hip, l)?;
        check_com("body.thigh_com_from_hip_m", self.thigh_com_from_hip, self.thigh_length)?;
        check_com(
            "body.shank_com_from_knee_m",
            self.shank_com_from_knee,
            self.shank_length,
        )?;
        check_range("body.stance_leg_inertia_kg_m2", self.stance_leg_inertia, 0.0, 1e3)?;
        check_range("body.thigh_inertia_kg_m2", self.thigh_inertia, 0.0, 1e3)?;
        check_range("body.shank_inertia_kg_m2", self.shank_inertia, 0.0, 1e3)?;
        Ok(())
    }
}

impl Body {
    /// The same body with the stance leg made of the straight thigh and shank(+foot): mass
    /// `Mt + Ms`, centre of mass `(Mt Zt + Ms (Lt + Zs)) / (Mt + Ms)` from the hip, inertia about it
    /// by the parallel-axis theorem. The periodic step needs it (MODEL.md section 9: both legs are
    /// the same leg), since each leg is the stance leg in turn.
    pub fn with_stance_leg_from_thigh_and_shank(&self) -> Body {
        let (mass, com, inertia) = self.thigh_and_shank_as_one();
        Body {
            stance_leg_mass: mass,
            stance_leg_com_from_hip: com,
            stance_leg_inertia: inertia,
            ..self.clone()
        }
    }

    /// The first stance-leg field (run-file name) that differs from the straight thigh + shank
    /// by more than 1e-9 relative, with its value and the value it should have.
    pub fn stance_leg_mismatch(&self) -> Option<(&'static str, f64, f64)> {
        let (mass, com, inertia) = self.thigh_and_shank_as_one();
        [
            ("body.stance_leg_mass_kg", self.stance_leg_mass, mass),
            ("body.stance_leg_com_from_hip_m", self.stance_leg_com_from_hip, com),
            ("body.stance_leg_inertia_kg_m2", self.stance_leg_inertia, inertia),
        ]
        .into_iter()
        .find(|(_, value, expected)| (value - expected).abs() > 1e-9 * expected.abs().max(1e-9))
    }

    /// `(mass kg, COM from the hip m, inertia about the COM kg m^2)` of the straight thigh + shank.
    fn thigh_and_shank_as_one(&self) -> (f64, f64, f64) {
        let (mt, ms) = (self.thigh_mass, self.shank_mass);
        let (zt, zs) = (self.thigh_com_from_hip, self.thigh_length + self.shank_com_from_knee);
        let mass = mt + ms;
        let com = (mt * zt + ms * zs) / mass;
        let inertia = self.thigh_inertia + mt * (zt - com).powi(2) + self.shank_inertia + ms * (zs - com).powi(2);
        (mass, com, inertia)
    }
}

fn check_com(field: &'static str, value: f64, length: f64) -> Result<(), ModelError> {
    if !value.is_finite() || value < 0.0 || value > length {
        return Err(ModelError::InvalidInput {
            field,
            value,
            reason: format!("the centre of mass must lie inside its link, in [0, {length}] m"),
        });
    }
    Ok(())
}

/// A segment of the body, as a link of a chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Segment {
    /// The stance leg, one rigid segment from ankle to hip.
    StanceLeg,
    /// A thigh, hip to knee.
    Thigh,
    /// A shank with its foot lumped in, knee to sole.
    Shank,
}

impl Body {
    /// `segment` as a chain link hanging from `parent` (`None`: pivoting on the ground at the
    /// origin), traversed from its distal end when `upward` (the stance leg from its ankle, a
    /// thigh from its knee) or from its proximal end when hanging down. The one place a chain's
    /// link table is made from the body.
    pub fn link(&self, segment: Segment, parent: Option<usize>, upward: bool) -> Link {
        let (length, mass, com_from_proximal, inertia) = match segment {
            Segment::StanceLeg => (
                self.leg_length(),
                self.stance_leg_mass,
                self.stance_leg_com_from_hip,
                self.stance_leg_inertia,
            ),
            Segment::Thigh => (
                self.thigh_length,
                self.thigh_mass,
                self.thigh_com_from_hip,
                self.thigh_inertia,
            ),
            Segment::Shank => (
                self.shank_length,
                self.shank_mass,
                self.shank_com_from_knee,
                self.shank_inertia,
            ),
        };
        Link {
            parent,
            upward,
            length,
            mass,
            com: if upward {
                length - com_from_proximal
            } else {
                com_from_proximal
            },
            inertia,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaled_body_keeps_total_mass_and_leg_length() {
        let b = Body::example_adult().unwrap();
        assert!((b.total_mass() - 70.0).abs() < 1e-12);
        assert!((b.leg_length() - 0.530 * 1.75).abs() < 1e-12);
        assert!((b.shank_mass - 0.061 * 70.0).abs() < 1e-12);
    }

    #[test]
    fn com_outside_link_names_field() {
        let mut b = Body::example_adult().unwrap();
        b.thigh_com_from_hip = 1.0;
        let e = b.validate().unwrap_err().to_string();
        assert!(e.contains("body.thigh_com_from_hip_m"), "{e}");
        b.thigh_com_from_hip = 0.1;
        b.shank_mass = -1.0;
        assert!(b.validate().unwrap_err().to_string().contains("body.shank_mass_kg"));
    }
}
