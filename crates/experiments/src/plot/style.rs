//! How the figures tell hypotheses apart and name them: a colour family per model (the first
//! part of a variant's name), a shade per cost within it, a line style per timing closure, and
//! readable labels; the legend drawn beside the data rather than over it.

use crate::results::Summary;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;

const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Sixteen distinguishable colours (Tableau 10 and six more), for curves without a style.
pub const PALETTE: [RGBColor; 16] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 128),
    RGBColor(128, 0, 0),
    RGBColor(0, 128, 128),
    RGBColor(199, 21, 133),
    RGBColor(85, 107, 47),
    RGBColor(72, 61, 139),
];

/// Registers the bundled DejaVu Sans as `sans-serif`, once.
pub(crate) fn init_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in and valid; registering it cannot fail at run time.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// A drawing error of the figure at `path`.
pub(crate) fn err(path: &Path, e: impl std::fmt::Display) -> crate::error::GaitError {
    crate::error::GaitError::Plot {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// A line's dash pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dash {
    /// Unbroken.
    Solid,
    /// Dashes of `(length, gap)` pixels.
    Dashed(u32, u32),
}

/// How one curve is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// Line colour.
    pub colour: RGBColor,
    /// Dash pattern.
    pub dash: Dash,
}

/// Four shades of each of six hues (blue, orange, green, purple, brown, teal), the first the
/// hue itself, then darker, lighter and darkest (none so light that it fades on white): one
/// family per model, one shade per cost.
const FAMILIES: [[RGBColor; 4]; 6] = [
    [
        RGBColor(33, 113, 181),
        RGBColor(8, 69, 148),
        RGBColor(107, 174, 214),
        RGBColor(8, 48, 107),
    ],
    [
        RGBColor(230, 85, 13),
        RGBColor(166, 54, 3),
        RGBColor(253, 141, 60),
        RGBColor(127, 39, 4),
    ],
    [
        RGBColor(35, 139, 69),
        RGBColor(0, 109, 44),
        RGBColor(116, 196, 118),
        RGBColor(0, 68, 27),
    ],
    [
        RGBColor(117, 107, 177),
        RGBColor(84, 39, 143),
        RGBColor(158, 154, 200),
        RGBColor(63, 0, 125),
    ],
    [
        RGBColor(140, 81, 10),
        RGBColor(102, 51, 0),
        RGBColor(191, 129, 45),
        RGBColor(84, 48, 5),
    ],
    [
        RGBColor(1, 133, 113),
        RGBColor(1, 102, 94),
        RGBColor(90, 180, 172),
        RGBColor(0, 60, 48),
    ],
];

/// The dash of a timing closure (`closure` as the model record names it, `split` for the
/// periodic closure with the split push-off).
pub fn closure_dash(closure: &str) -> Dash {
    match closure {
        "hip-travel" => Dash::Dashed(12, 6),
        "mochon-mcmahon" => Dash::Dashed(3, 4),
        "periodic" => Dash::Dashed(18, 4),
        "periodic-split" => Dash::Dashed(6, 3),
        _ => Dash::Solid,
    }
}

/// Each variant's style: its model (the name up to the first `.`) picks the colour family in
/// order of first appearance, its cost (the second part) the shade, its closure the dash. With
/// more families than hues, or more costs in one than shades, the colours cycle.
pub fn styles(summary: &Summary) -> BTreeMap<String, Style> {
    let mut families: Vec<&str> = Vec::new();
    let mut costs: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    let mut out = BTreeMap::new();
    for v in &summary.variants {
        let mut parts = v.name.split('.');
        let family = parts.next().unwrap_or_default();
        let cost = parts.next().unwrap_or_default();
        if !families.contains(&family) {
            families.push(family);
        }
        let shades = costs.entry(family).or_default();
        if !shades.contains(&cost) {
            shades.push(cost);
        }
        let f = families.iter().position(|x| *x == family).unwrap_or(0);
        let c = shades.iter().position(|x| *x == cost).unwrap_or(0);
        let key = v.model.timing.closure().kind();
        out.insert(
            v.name.clone(),
            Style {
                colour: FAMILIES[f % FAMILIES.len()][c % 4],
                dash: closure_dash(key),
            },
        );
    }
    out
}

/// What a legend entry shows beside its label.
#[derive(Clone, Copy, Debug)]
pub enum Mark {
    /// A line in this style.
    Line(Style),
    /// A dot of this colour.
    Dot(RGBColor),
    /// A filled box of this colour.
    Box(RGBColor),
}

/// Pixels a legend needs for `labels` at the legend font: the widest label and the mark.
pub fn legend_width(labels: &[&str]) -> u32 {
    let widest = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as u32;
    (40 + 7 * widest).clamp(0, 460)
}

/// Draws a line of `style` from `a` to `b` (pixels of `area`), dashed as it says.
pub fn draw_segment(area: &DrawingArea<SVGBackend, Shift>, a: (i32, i32), b: (i32, i32), style: Style, width: u32) {
    let stroke = style.colour.stroke_width(width);
    match style.dash {
        Dash::Solid => {
            let _ = area.draw(&PathElement::new(vec![a, b], stroke));
        }
        Dash::Dashed(on, off) => {
            let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
            let length = dx.hypot(dy).max(1.0);
            let mut s = 0.0;
            while s < length {
                let e = (s + on as f64).min(length);
                let p = |t: f64| (a.0 + (dx * t / length) as i32, a.1 + (dy * t / length) as i32);
                let _ = area.draw(&PathElement::new(vec![p(s), p(e)], stroke));
                s = e + off as f64;
            }
        }
    }
}

/// The legend: one row per entry, top to bottom, in `area` (a panel beside the chart).
pub fn draw_legend(area: &DrawingArea<SVGBackend, Shift>, entries: &[(String, Mark)]) -> Result<(), String> {
    let font = ("sans-serif", 12).into_font().color(&BLACK);
    for (i, (label, mark)) in entries.iter().enumerate() {
        let y = 24 + 18 * i as i32;
        match mark {
            Mark::Line(style) => draw_segment(area, (6, y), (32, y), *style, 2),
            Mark::Dot(c) => {
                area.draw(&Circle::new((19, y), 4, c.filled()))
                    .map_err(|e| e.to_string())?;
            }
            Mark::Box(c) => {
                area.draw(&Rectangle::new([(8, y - 5), (30, y + 5)], c.filled()))
                    .map_err(|e| e.to_string())?;
            }
        }
        area.draw_text(label, &font, (38, y - 7)).map_err(|e| e.to_string())?;
    }
    Ok(())
}
