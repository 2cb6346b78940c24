//! The heel strike onto double support (MODEL.md section 9), with the pre-emptive push-off
//! impulse just before it (section 11), and the ground impulses of both feet.

use super::path::RearLegPath;
use crate::body::{Body, Segment};
use crate::chain::{position, Chain};
use crate::error::ModelError;
use crate::walker::{Walker, SHANK, STANCE, THIGH};
use nalgebra::{Vector2, Vector4, Vector5, Vector6};

/// The heel strike onto double support (MODEL.md sections 9 and 11): an impulse `Pi` at the rear
/// ankle along the rear leg (0 under `push_off = "after-heel-strike"`), then the floating-base
/// velocity projected, in the whole body's mass metric, onto the one-dimensional tangent of the
/// double-support motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landing {
    /// `s'+`, rad/s (negative: the hip keeps moving forward).
    pub rate: f64,
    /// Kinetic energy lost at heel strike, J (>= 0).
    pub loss: f64,
    /// Kinetic energy just before heel strike (after the impulse), J.
    pub kinetic_before: f64,
    /// The hip's velocity just after the impact, m/s (x forward, y up).
    pub hip_velocity_after: Vector2<f64>,
    /// The hip's velocity just before the impulse (after the knee lock), m/s.
    pub hip_velocity_before: Vector2<f64>,
    /// The pre-emptive impulse `Pi`, N s (>= 0: the ground pushes A's ankle towards the hip).
    pub impulse: f64,
    /// Its work `W_pre = 1/2 Pi^2 n^T J_A W^-1 J_A^T n`, J (>= 0).
    pub impulse_work: f64,
    /// A's ankle's vertical velocity just after the impulse, m/s (>= 0: it does not enter the
    /// ground; exactly 0 without an impulse).
    pub rear_ankle_vertical_velocity: f64,
    /// The vertical ground impulse of the heel strike on B's sole, N s (>= 0: compressive).
    pub front_impulse: f64,
    /// The vertical ground impulse of the heel strike on A's toe, N s (>= 0: compressive).
    pub rear_impulse: f64,
}

/// Both legs as thigh and shank, hanging from the hip in floating-base coordinates
/// `Q = (x_hip, y_hip, B shank, B thigh, A thigh, A shank)`: B pivots on its sole at the origin.
/// Returns the chain, the hip's and A's ankle's position coefficients.
fn both_legs(body: &Body) -> (Chain<4>, Vector4<f64>, Vector4<f64>) {
    let links = vec![
        body.link(Segment::Shank, None, true),
        body.link(Segment::Thigh, Some(0), true),
        body.link(Segment::Thigh, Some(1), false),
        body.link(Segment::Shank, Some(2), false),
    ];
    let chain = Chain::<4>::new(links, &[(1, body.thigh_length, body.upper_body_mass)]);
    let hip = chain.point(1, body.thigh_length);
    let ankle = chain.point(3, body.shank_length);
    (chain, hip, ankle)
}

/// The heel strike of a swing that ends at the heel-strike angles of `path`'s step with
/// floating-base velocity `before` (`(x_hip', y_hip', theta', phi', sigma')` after the knee
/// lock, MODEL.md section 5, A's ankle at rest) onto the double-support motion of `path`, after a
/// pre-emptive impulse of `impulse` N s (>= 0, finite) at A's ankle along A's leg (section 11).
pub fn land(walker: &Walker, path: &RearLegPath, before: &Vector5<f64>, impulse: f64) -> Result<Landing, ModelError> {
    if !(impulse.is_finite() && impulse >= 0.0) {
        return Err(ModelError::InvalidInput {
            field: "push_off_impulse_N_s",
            value: impulse,
            reason: "the pre-emptive impulse must be finite and >= 0 (the foot only pushes)".into(),
        });
    }
    let singular = ModelError::Singular {
        stage: "heel strike onto double support",
    };
    let (chain, hip, ankle) = both_legs(&walker.body);
    let start = path.at(path.landing_angle)?;
    let s = path.landing_angle;
    let q = Vector4::new(s, s, start.q[THIGH], start.q[SHANK]);
    let w = chain.floating_mass_matrix::<_, 6>(&hip, &q);
    // Before: A (the old stance leg) straight, B (the old swing leg) locked straight.
    let mut pre = Vector6::new(
        before[0],
        before[1],
        before[2 + SHANK],
        before[2 + THIGH],
        before[2 + STANCE],
        before[2 + STANCE],
    );
    let hip_velocity_before = Vector2::new(pre[0], pre[1]);
    let hip_at = position(&hip, &q);
    let ankle_at = position(&ankle, &q);
    let mut impulse_work = 0.0;
    let mut rear_ankle_vertical_velocity = 0.0;
    // Without an impulse nothing is added: the step is section 9's bit for bit.
    if impulse > 0.0 {
        let n = (hip_at - ankle_at).normalize();
        let ja = Chain::<4>::floating_point_jacobian::<f64, 6>(&ankle, &hip, &q);
        let response = w.cholesky().ok_or(singular.clone())?.solve(&(ja.transpose() * n));
        let ankle_response = ja * response;
        // Exact since A's ankle is at rest before the impulse (`J_A Q'kl = 0`).
        impulse_work = 0.5 * impulse * impulse * n.dot(&ankle_response);
        rear_ankle_vertical_velocity = impulse * ankle_response.y;
        pre += response * impulse;
    }
    let tangent =
        Chain::<4>::floating_velocity::<_, 6>(&hip, &q, &Vector4::new(1.0, 1.0, start.g[THIGH], start.g[SHANK]));
    let wt = w * tangent;
    let norm = tangent.dot(&wt);
    if norm.is_nan() || norm <= 0.0 {
        return Err(singular);
    }
    let projected = wt.dot(&pre);
    let rate = projected / norm;
    let kinetic_before = 0.5 * pre.dot(&(w * pre));
    // The ground's impulses from the generalised impulse `W (Q'+ - Q'-)`: its vertical component
    // is their sum, and its moment about B's sole (the origin) is A's toe's alone, both contacts
    // lying on the ground; `xi` is the generator of a rotation about the origin.
    let generalised = w * (tangent * rate - pre);
    let xi = Vector6::new(-hip_at.y, hip_at.x, 1.0, 1.0, 1.0, 1.0);
    let rear_impulse = xi.dot(&generalised) / (path.foot_length - path.step_length);
    Ok(Landing {
        rate,
        loss: kinetic_before - 0.5 * projected * projected / norm,
        kinetic_before,
        hip_velocity_after: Vector2::new(tangent[0], tangent[1]) * rate,
        hip_velocity_before,
        impulse,
        impulse_work,
        rear_ankle_vertical_velocity,
        front_impulse: generalised[1] - rear_impulse,
        rear_impulse,
    })
}
