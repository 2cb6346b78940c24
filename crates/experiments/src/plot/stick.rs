//! The walker drawn: a strip of stick figures over one step, and one whole stride as an SVG
//! animation that plays in a browser.

use super::style::{err, init_font, PALETTE};
use crate::error::GaitError;
use crate::stride::Stride;
use gait_model::body::Body;
use gait_model::walker::Walker;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// One frame of a stick-figure strip: the walker's angles (rad) at a time, with the stance leg
/// drawn from the origin and the other leg in the swing role. `foot_angle` is the other leg's
/// foot angle from the horizontal (rad) when its foot is not perpendicular to its shank (the rear
/// foot pivoting on its toe in double support), `None` in the swing.
pub struct StickFrame {
    /// Caption, e.g. `swing 0.120 s`.
    pub label: String,
    /// `(theta, phi, sigma)`, rad.
    pub q: nalgebra::Vector3<f64>,
    /// The other leg's foot angle, rad, if free.
    pub foot_angle: Option<f64>,
}

/// A stick-figure strip of one step: the walker at each frame, side by side so the strip reads
/// left to right; double-support frames (with a free rear foot) in grey.
pub fn stick_figure(path: &Path, walker: &Walker, frames: &[StickFrame]) -> Result<(), GaitError> {
    init_font();
    let l = walker.body.leg_length();
    let spread = 1.6 * l;
    let width = spread * frames.len() as f64;
    let root = SVGBackend::new(path, (150 * frames.len().max(8) as u32, 360)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .margin(10)
        .build_cartesian_2d(-0.6 * l..width, -0.1..1.2 * l)
        .map_err(|e| err(path, e))?;
    chart
        .draw_series(LineSeries::new(
            vec![(-0.6 * l, 0.0), (width, 0.0)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| err(path, e))?;
    for (i, f) in frames.iter().enumerate() {
        let x0 = i as f64 * spread;
        let lm = walker.landmarks(&f.q);
        let p = |v: nalgebra::Vector2<f64>| (x0 + v.x, v.y);
        let (colour, toe) = match f.foot_angle {
            None => (PALETTE[i % PALETTE.len()], lm.toe),
            Some(a) => (
                RGBColor(120, 120, 120),
                lm.sole + walker.body.foot_length * nalgebra::Vector2::new(a.cos(), a.sin()),
            ),
        };
        let stance = vec![(x0, 0.0), p(lm.hip)];
        let other = vec![p(lm.hip), p(lm.knee), p(lm.sole), p(toe)];
        chart
            .draw_series(LineSeries::new(stance, BLACK.stroke_width(3)))
            .map_err(|e| err(path, e))?;
        chart
            .draw_series(LineSeries::new(other, colour.stroke_width(3)))
            .map_err(|e| err(path, e))?;
        chart
            .draw_series(std::iter::once(Text::new(
                f.label.clone(),
                (x0 - 0.45 * l, 1.12 * l),
                ("sans-serif", 12),
            )))
            .map_err(|e| err(path, e))?;
    }
    root.present().map_err(|e| err(path, e))
}

/// The stride as an animated SVG (SMIL, played by every current browser), looping in real time:
/// the right leg blue, the left orange, the upper body a dot at the hip, the ground a line.
/// Renderers without animation show the first instant (the right heel strike).
pub fn animated_stride(path: &Path, body: &Body, stride: &Stride) -> Result<(), GaitError> {
    let (lt, ls, d) = (body.thigh_length, body.shank_length, body.foot_length);
    let l = lt + ls;
    let scale = 320.0;
    let xs = stride.samples.iter().map(|p| p.hip_m[0]);
    let x_min = xs.clone().fold(f64::INFINITY, f64::min) - 0.7 * l;
    let x_max = xs.fold(f64::NEG_INFINITY, f64::max) + 0.7 * l;
    let top = 1.35 * l;
    let (w, h) = ((x_max - x_min) * scale, (top + 0.08) * scale);
    if !(w.is_finite() && h.is_finite() && w > 0.0 && stride.samples.len() > 1) {
        return Err(err(path, "no stride to animate"));
    }
    let px = |x: f64, y: f64| format!("{:.1},{:.1}", (x - x_min) * scale, (top - y) * scale);
    // One leg's polyline (hip, knee, sole, toe) at one instant.
    let leg = |hip: [f64; 2], a: &crate::stride::LegAngles| {
        let (t, s, f) = (
            a.thigh_deg.to_radians(),
            a.shank_deg.to_radians(),
            a.foot_deg.to_radians(),
        );
        let knee = (hip[0] + lt * t.sin(), hip[1] - lt * t.cos());
        let sole = (knee.0 + ls * s.sin(), knee.1 - ls * s.cos());
        let toe = (sole.0 + d * f.cos(), sole.1 + d * f.sin());
        [
            px(hip[0], hip[1]),
            px(knee.0, knee.1),
            px(sole.0, sole.1),
            px(toe.0, toe.1),
        ]
        .join(" ")
    };
    let values =
        |f: &dyn Fn(&crate::stride::StrideSample) -> String| stride.samples.iter().map(f).collect::<Vec<_>>().join(";");
    let first = &stride.samples[0];
    let dur = format!("{:.6}s", stride.period_s);
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.1} {h:.1}\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <line x1=\"0\" y1=\"{g:.1}\" x2=\"{w:.1}\" y2=\"{g:.1}\" stroke=\"black\" stroke-width=\"1.5\"/>\n",
        g = top * scale
    );
    for (side, colour) in [("right", "#1f77b4"), ("left", "#ff7f0e")] {
        let pick = |p: &crate::stride::StrideSample| if side == "right" { p.right } else { p.left };
        let _ = writeln!(
            s,
            "<polyline fill=\"none\" stroke=\"{colour}\" stroke-width=\"5\" stroke-linejoin=\"round\" stroke-linecap=\"round\" points=\"{}\">\
             <animate attributeName=\"points\" dur=\"{dur}\" repeatCount=\"indefinite\" calcMode=\"linear\" values=\"{}\"/></polyline>",
            leg(first.hip_m, &pick(first)),
            values(&|p| leg(p.hip_m, &pick(p)))
        );
    }
    // The hip's pixel x and y, as `px` writes them.
    let coordinate = |p: &crate::stride::StrideSample, i: usize| match i {
        0 => format!("{:.1}", (p.hip_m[0] - x_min) * scale),
        _ => format!("{:.1}", (top - p.hip_m[1]) * scale),
    };
    let _ = writeln!(
        s,
        "<circle r=\"9\" fill=\"black\" cx=\"{}\" cy=\"{}\">\
         <animate attributeName=\"cx\" dur=\"{dur}\" repeatCount=\"indefinite\" values=\"{}\"/>\
         <animate attributeName=\"cy\" dur=\"{dur}\" repeatCount=\"indefinite\" values=\"{}\"/></circle>",
        coordinate(first, 0),
        coordinate(first, 1),
        values(&|p| coordinate(p, 0)),
        values(&|p| coordinate(p, 1))
    );
    s += "</svg>\n";
    crate::output::write_atomic(path, &s)
}
