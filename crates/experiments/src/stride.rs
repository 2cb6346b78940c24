//! One stride of an optimal gait as joint angles over the gait cycle, and its exports: an
//! OpenSim Storage file (`.mot`, what OpenSim and Moco read) and a CSV over % of the gait cycle.
//!
//! The cycle starts at the right heel strike (0 %) and ends at the next (100 %): double support
//! with the right leg in front, the left swing, double support with the left leg in front, the
//! right swing. The model's gait is symmetric (period one), so the second step is the first with
//! the legs exchanged and the stance foot one step length further on.
//!
//! Conventions (OpenSim's, as in its gait2392 and Moco `2D_gait` models): x forward, y up;
//! `pelvis_tx`, `pelvis_ty` the hip joint centre (the model's pelvis; its stance foot at x = 0
//! at the first heel strike, the ground at y = 0); `hip_flexion` the thigh's angle from the
//! downward vertical, positive forward, with the trunk upright (the model's upper body is a
//! point mass at the hip); `knee_angle` negative in flexion (`-(phi - sigma)`). The CSV gives
//! `knee_flexion` positive in flexion, as gait plots show it.

use crate::error::GaitError;
use gait_model::body::Body;
use gait_model::double_support::{DoubleSupportPhase, RearLegPath};
use gait_optim::gait::Evaluation;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// A leg's segment angles at one instant, deg from the downward vertical, positive forward.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LegAngles {
    /// Thigh, deg.
    pub thigh_deg: f64,
    /// Shank, deg (equal to the thigh's when the knee is straight).
    pub shank_deg: f64,
    /// The foot's sole-to-toe direction from the horizontal, deg (positive toe up): 0 for the
    /// stance foot (drawn flat), the shank's angle for the swing foot (perpendicular to the
    /// shank), the rear foot of double support as its toe-pinned path turns it.
    pub foot_deg: f64,
    /// Whether the foot is on the ground.
    pub on_ground: bool,
}

impl LegAngles {
    /// Hip flexion, deg (positive forward, trunk upright).
    pub fn hip_flexion_deg(&self) -> f64 {
        self.thigh_deg
    }

    /// Knee flexion, deg (>= 0; 0 straight).
    pub fn knee_flexion_deg(&self) -> f64 {
        self.thigh_deg - self.shank_deg
    }
}

/// One instant of the stride.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StrideSample {
    /// Time from the right heel strike, s.
    pub time_s: f64,
    /// Percent of the gait cycle, 0 to 100.
    pub pct_gait_cycle: f64,
    /// Hip joint centre, `[x, y]`, m.
    pub hip_m: [f64; 2],
    /// The right leg.
    pub right: LegAngles,
    /// The left leg.
    pub left: LegAngles,
}

/// One stride sampled at evenly spaced times over the gait cycle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stride {
    /// The stride's duration (two steps), s.
    pub period_s: f64,
    /// Step length, m.
    pub step_length_m: f64,
    /// How double support was drawn: `dynamic` (the periodic closure's solved motion) or
    /// `kinematic` (the imposed closures, which do not model it: the hip moves at constant
    /// speed along MODEL.md section 9's toe-pinned rear-leg path).
    pub double_support: String,
    /// `n + 1` samples from 0 % to 100 %.
    pub samples: Vec<StrideSample>,
}

/// The configuration of one step at a time from its heel strike, in the step's own frame (its
/// stance foot at the origin): `[stance angle, the other leg's thigh, its shank]` and the other
/// leg's foot angle, rad, and whether the other foot is on the ground (in double support) or
/// not (in the swing).
type StepPose = (Vector3<f64>, f64, bool);

/// How one step's double support is traced.
enum Support<'a> {
    /// The solved motion: time as a function of the stance angle, inverted by bisection.
    Dynamic(&'a DoubleSupportPhase),
    /// The imposed closures: the hip at constant speed along the path (or, where the step has
    /// no hip travel, the rear leg's angles interpolated linearly in time).
    Kinematic(Option<RearLegPath>, Vector3<f64>, Vector3<f64>),
}

impl Stride {
    /// The stride of the evaluated optimal step `e` of a walker with `body`, `n` intervals
    /// (`n + 1` samples, n at least 2) over the cycle.
    pub fn of(body: &Body, e: &Evaluation, n: usize) -> Result<Stride, GaitError> {
        let n = n.max(2);
        let swing_time = e.gait.swing_time;
        let (support, ds_time) = match e.step.periodic() {
            Some(end) => (Support::Dynamic(&end.phase), end.phase.duration),
            None => {
                let b = &e.gait.boundary;
                let path = RearLegPath::new(body, e.gait.step_length, &b.start).ok();
                // A's angles at heel strike (the straight rear leg) and at toe-off.
                let landing = Vector3::new(-b.target[0], b.target[0], b.target[0]);
                (Support::Kinematic(path, landing, b.start), e.gait.double_support_time)
            }
        };
        let step_period = ds_time + swing_time;
        if !(step_period.is_finite() && step_period > 0.0 && swing_time > 0.0 && ds_time >= 0.0) {
            return Err(GaitError::field(
                "stride",
                format!("no stride to draw: swing {swing_time} s, double support {ds_time} s"),
            ));
        }
        let leg = body.leg_length();
        let pose = |t: f64| -> Result<StepPose, GaitError> {
            if t < ds_time {
                double_support_pose(&support, t, ds_time)
            } else {
                let (q, _, _) = e
                    .step
                    .shot
                    .trajectory
                    .at((t - ds_time).min(swing_time))
                    .ok_or_else(|| {
                        GaitError::field("stride", format!("the swing has no state at {} s", t - ds_time))
                    })?;
                Ok((q, q[2], false))
            }
        };
        let mut samples = Vec::with_capacity(n + 1);
        for k in 0..=n {
            let time = 2.0 * step_period * k as f64 / n as f64;
            // Step j of the cycle (j = 2 at 100 %: the next cycle's first instant) has its
            // stance foot j step lengths on, the right leg in stance when j is even.
            // Integer arithmetic places the steps' boundaries (0, 50 and 100 %) exactly.
            let j = 2 * k / n;
            let (q, foot, other_down) = pose(step_period * (2 * k - j * n) as f64 / n as f64)?;
            let stance = LegAngles {
                thigh_deg: q[0].to_degrees(),
                shank_deg: q[0].to_degrees(),
                foot_deg: 0.0,
                on_ground: true,
            };
            let other = LegAngles {
                thigh_deg: q[1].to_degrees(),
                shank_deg: q[2].to_degrees(),
                foot_deg: foot.to_degrees(),
                on_ground: other_down,
            };
            let (right, left) = if j.is_multiple_of(2) {
                (stance, other)
            } else {
                (other, stance)
            };
            let foot_x = j as f64 * e.gait.step_length;
            samples.push(StrideSample {
                time_s: time,
                pct_gait_cycle: 100.0 * k as f64 / n as f64,
                hip_m: [foot_x - leg * q[0].sin(), leg * q[0].cos()],
                right,
                left,
            });
        }
        Ok(Stride {
            period_s: 2.0 * step_period,
            step_length_m: e.gait.step_length,
            double_support: match support {
                Support::Dynamic(_) => "dynamic",
                Support::Kinematic(..) => "kinematic",
            }
            .into(),
            samples,
        })
    }
}

/// The pose at time `t` in `[0, ds_time)` of double support.
fn double_support_pose(support: &Support, t: f64, ds_time: f64) -> Result<StepPose, GaitError> {
    let model = |e: gait_model::ModelError| GaitError::field("stride", e.to_string());
    match support {
        Support::Dynamic(phase) => {
            let span = phase.path.landing_angle - phase.path.toe_off_angle;
            // Time grows with u = s+ - s: bisect for the u reached at t.
            let time_at = |u: f64| phase.at(u).map_or(f64::NAN, |(time, _)| time);
            let (mut lo, mut hi) = (0.0, span);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if time_at(mid) < t {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let p = phase
                .path
                .at(phase.path.landing_angle - 0.5 * (lo + hi))
                .map_err(model)?;
            Ok((p.q, p.foot_angle, true))
        }
        Support::Kinematic(path, landing, toe_off) => {
            let w = t / ds_time;
            match path {
                Some(path) => {
                    // The hip's x = -L sin s moves at constant speed from s+ to theta_i.
                    let (a, b) = (path.landing_angle.sin(), path.toe_off_angle.sin());
                    let s = ((1.0 - w) * a + w * b).asin();
                    let p = path.at(s).map_err(model)?;
                    Ok((p.q, p.foot_angle, true))
                }
                None => {
                    let q = landing + (toe_off - landing) * w;
                    Ok((q, q[2], true))
                }
            }
        }
    }
}

/// `value` with its line breaks and tabs replaced, for one line of a file's header.
fn one_line(value: &str) -> String {
    value.replace(['\n', '\r', '\t'], " ")
}

/// The stride as an OpenSim Storage (`.mot`) file: a title, `version=1`, `nRows`,
/// `nColumns`, `inDegrees=yes`, `provenance` as `key=value` lines, `endheader`, then tab-
/// separated columns `time`, `pelvis_tx`, `pelvis_ty` (m), `hip_flexion_r`, `knee_angle_r`,
/// `hip_flexion_l`, `knee_angle_l` (deg, OpenSim's signs: knee negative in flexion).
pub fn to_mot(stride: &Stride, provenance: &[(&str, String)]) -> String {
    let columns = [
        "time",
        "pelvis_tx",
        "pelvis_ty",
        "hip_flexion_r",
        "knee_angle_r",
        "hip_flexion_l",
        "knee_angle_l",
    ];
    let mut s = String::from("gaitopt optimal stride\nversion=1\n");
    s += &format!(
        "nRows={}\nnColumns={}\ninDegrees=yes\n",
        stride.samples.len(),
        columns.len()
    );
    for (k, v) in provenance {
        s += &format!("gaitopt_{k}={}\n", one_line(v));
    }
    s += "endheader\n";
    s += &columns.join("\t");
    s += "\n";
    for p in &stride.samples {
        let row = [
            p.time_s,
            p.hip_m[0],
            p.hip_m[1],
            p.right.hip_flexion_deg(),
            -p.right.knee_flexion_deg(),
            p.left.hip_flexion_deg(),
            -p.left.knee_flexion_deg(),
        ];
        let cells: Vec<String> = row.iter().map(|x| format!("{x:.8}")).collect();
        s += &cells.join("\t");
        s += "\n";
    }
    s
}

/// The stride as CSV over % of the gait cycle: `#` lines with `provenance`, then columns
/// `pct_gait_cycle`, `time_s`, `pelvis_tx_m`, `pelvis_ty_m`, `hip_flexion_r_deg`,
/// `knee_flexion_r_deg`, `hip_flexion_l_deg`, `knee_flexion_l_deg` (knee positive in flexion),
/// `right_foot` and `left_foot` (`stance` or `swing`).
pub fn to_csv(stride: &Stride, provenance: &[(&str, String)]) -> String {
    let mut s = String::new();
    for (k, v) in provenance {
        s += &format!("# {k}: {}\n", one_line(v));
    }
    s += "pct_gait_cycle,time_s,pelvis_tx_m,pelvis_ty_m,hip_flexion_r_deg,knee_flexion_r_deg,hip_flexion_l_deg,knee_flexion_l_deg,right_foot,left_foot\n";
    let foot = |l: &LegAngles| if l.on_ground { "stance" } else { "swing" };
    for p in &stride.samples {
        s += &format!(
            "{:.4},{:.8},{:.8},{:.8},{:.8},{:.8},{:.8},{:.8},{},{}\n",
            p.pct_gait_cycle,
            p.time_s,
            p.hip_m[0],
            p.hip_m[1],
            p.right.hip_flexion_deg(),
            p.right.knee_flexion_deg(),
            p.left.hip_flexion_deg(),
            p.left.knee_flexion_deg(),
            foot(&p.right),
            foot(&p.left),
        );
    }
    s
}
