//! The heel strike onto double support (MODEL.md section 9).

use super::path::RearLegPath;
use crate::body::{Body, Segment};
use crate::chain::Chain;
use crate::error::ModelError;
use crate::walker::{Walker, SHANK, STANCE, THIGH};
use nalgebra::{Vector2, Vector4, Vector5, Vector6};

/// The heel strike onto double support (MODEL.md section 9): the pre-impact floating-base
/// velocity projected, in the whole body's mass metric, onto the one-dimensional tangent of the
/// double-support motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landing {
    /// `s'+`, rad/s (negative: the hip keeps moving forward).
    pub rate: f64,
    /// Kinetic energy lost, J (>= 0).
    pub loss: f64,
    /// Kinetic energy just before, J.
    pub kinetic_before: f64,
    /// The hip's velocity just after the impact, m/s (x forward, y up).
    pub hip_velocity_after: Vector2<f64>,
}

/// Both legs as thigh and shank, hanging from the hip in floating-base coordinates
/// `Q = (x_hip, y_hip, B shank, B thigh, A thigh, A shank)`: B pivots on its sole at the origin.
fn both_legs(body: &Body) -> (Chain<4>, Vector4<f64>) {
    let links = vec![
        body.link(Segment::Shank, None, true),
        body.link(Segment::Thigh, Some(0), true),
        body.link(Segment::Thigh, Some(1), false),
        body.link(Segment::Shank, Some(2), false),
    ];
    let chain = Chain::<4>::new(links, &[(1, body.thigh_length, body.upper_body_mass)]);
    let hip = chain.point(1, body.thigh_length);
    (chain, hip)
}

/// The heel strike of a swing that ends at the heel-strike angles of `path`'s step with
/// floating-base velocity `before` (`(x_hip', y_hip', theta', phi', sigma')` after the knee
/// lock, MODEL.md section 5) onto the double-support motion of `path`.
pub fn land(walker: &Walker, path: &RearLegPath, before: &Vector5<f64>) -> Result<Landing, ModelError> {
    let (chain, hip) = both_legs(&walker.body);
    let start = path.at(path.landing_angle)?;
    let s = path.landing_angle;
    let q = Vector4::new(s, s, start.q[THIGH], start.q[SHANK]);
    let w = chain.floating_mass_matrix::<_, 6>(&hip, &q);
    // Before: A (the old stance leg) straight, B (the old swing leg) locked straight.
    let pre = Vector6::new(
        before[0],
        before[1],
        before[2 + SHANK],
        before[2 + THIGH],
        before[2 + STANCE],
        before[2 + STANCE],
    );
    let tangent =
        Chain::<4>::floating_velocity::<_, 6>(&hip, &q, &Vector4::new(1.0, 1.0, start.g[THIGH], start.g[SHANK]));
    let wt = w * tangent;
    let norm = tangent.dot(&wt);
    if norm.is_nan() || norm <= 0.0 {
        return Err(ModelError::Singular {
            stage: "heel strike onto double support",
        });
    }
    let projected = wt.dot(&pre);
    let rate = projected / norm;
    let kinetic_before = 0.5 * pre.dot(&(w * pre));
    Ok(Landing {
        rate,
        loss: kinetic_before - 0.5 * projected * projected / norm,
        kinetic_before,
        hip_velocity_after: Vector2::new(tangent[0], tangent[1]) * rate,
    })
}
