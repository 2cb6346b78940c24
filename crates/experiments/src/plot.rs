//! SVG figures: gait against speed beside observed data, cost by term, swing angles over time
//! (the form of thesis Figure 4) and a stick-figure strip of one step. Text is measured with the
//! bundled DejaVu Sans, so no system fonts are needed.

use crate::error::GaitError;
use crate::observed::DataSet;
use crate::record::OptimumRecord;
use crate::results::{Point, Summary};
use gait_model::walker::Walker;
use plotters::prelude::*;
use std::path::Path;

const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Sixteen distinguishable colours (Tableau 10 and six more).
const PALETTE: [RGBColor; 16] = [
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

fn init_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in and valid; registering it cannot fail at run time.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

fn err(path: &Path, e: impl std::fmt::Display) -> GaitError {
    GaitError::Plot {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// A named curve: `(x, y)` runs, broken where points are missing.
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// Consecutive runs of points.
    pub runs: Vec<Vec<(f64, f64)>>,
}

/// Observed points drawn as dots.
pub struct Scatter<'a> {
    /// Legend label.
    pub label: &'a str,
    /// `(x, y)` points.
    pub points: Vec<(f64, f64)>,
    /// Dot colour.
    pub colour: RGBColor,
}

/// One swing's angles: a label and samples `(t in s, [theta, phi, sigma] in deg)`.
pub type AngleSeries = (String, Vec<(f64, [f64; 3])>);

/// Draws `curves` with observed `scatter` points on one chart.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[Curve],
    scatter: &[Scatter],
) -> Result<(), GaitError> {
    init_font();
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    draw_chart(&root, path, title, x_label, y_label, curves, scatter)?;
    root.present().map_err(|e| err(path, e))
}

/// Coordinates beyond this magnitude (or not finite) are not drawn and do not set the axes: a
/// tampered or absurd value (a cadence of 1e300) must neither hang the tick layout nor hide the
/// rest.
const PLOT_LIMIT: f64 = 1e9;

/// Whether a point is drawn ([`PLOT_LIMIT`]).
fn drawable(&(x, y): &(f64, f64)) -> bool {
    x.is_finite() && y.is_finite() && x.abs() <= PLOT_LIMIT && y.abs() <= PLOT_LIMIT
}

/// Draws one chart on `area` (of the figure at `path`, named in errors).
fn draw_chart(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[Curve],
    scatter: &[Scatter],
) -> Result<(), GaitError> {
    let all: Vec<(f64, f64)> = curves
        .iter()
        .flat_map(|c| c.runs.iter().flatten().copied())
        .chain(scatter.iter().flat_map(|s| s.points.iter().copied()))
        .filter(drawable)
        .collect();
    if all.is_empty() {
        return Err(err(path, "nothing to draw"));
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in &all {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    let pad = |a: f64, b: f64| if b > a { 0.05 * (b - a) } else { 0.5 };
    let (px, py) = (pad(x0, x1), pad(y0, y1));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d((x0 - px)..(x1 + px), (y0 - py)..(y1 + py))
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(path, e))?;
    for Scatter {
        label,
        points: pts,
        colour,
    } in scatter
    {
        let c = *colour;
        chart
            .draw_series(
                pts.iter()
                    .copied()
                    .filter(drawable)
                    .map(|p| Circle::new(p, 3, c.mix(0.6).filled())),
            )
            .map_err(|e| err(path, e))?
            .label(*label)
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
    }
    for (i, c) in curves.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let mut first = true;
        for run in &c.runs {
            let s = chart
                .draw_series(LineSeries::new(
                    run.iter().copied().filter(drawable),
                    colour.stroke_width(2),
                ))
                .map_err(|e| err(path, e))?;
            if first {
                s.label(c.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
                first = false;
            }
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 11))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| err(path, e))?;
    Ok(())
}

/// Runs of `(speed m/s, field(optimum))` over the optimal points of `variant` in the sweep's
/// `points`: a point without an optimal gait, or without the field, ends a run.
pub fn runs(points: &[Point], variant: &str, field: impl Fn(&OptimumRecord) -> Option<f64>) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for p in points.iter().filter(|p| p.variant == variant) {
        match (p.is_optimal(), field(&p.optimum)) {
            (true, Some(y)) => out.last_mut().into_iter().for_each(|r| r.push((p.speed(), y))),
            _ => {
                if !out.last().is_some_and(Vec::is_empty) {
                    out.push(Vec::new());
                }
            }
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

/// `(name, error over the speeds it covers, error at the common speeds)` of every variant with a
/// compared observation of `data`, lowest first, run-file order on ties: the rows of
/// [`error_figure`], top to bottom.
pub fn ranked_errors(summary: &Summary, data: &str) -> Vec<(String, f64, Option<f64>)> {
    let mut rows: Vec<(String, f64, Option<f64>)> = summary
        .variants
        .iter()
        .filter_map(|v| {
            let all = v.against.get(data)?.cadence_rel_rmse?;
            let common = v.against_at_common_speeds.get(data).and_then(|c| c.cadence_rel_rmse);
            Some((v.name.clone(), all, common))
        })
        .collect();
    // A stable sort keeps the run file's order among equal errors.
    rows.sort_by(|a, b| a.1.total_cmp(&b.1));
    rows
}

/// The hypotheses ranked: each variant's cadence relative RMSE against the data set `data`, over
/// the speeds it covers and at the speeds every variant covers (`errors.svg`), the lowest error
/// over the covered speeds at the top (run-file order on ties). Variants without a compared
/// observation are left out; nothing is drawn if none has one.
pub fn error_figure(path: &Path, summary: &Summary, data: &str) -> Result<bool, GaitError> {
    init_font();
    let rows = ranked_errors(summary, data);
    if rows.is_empty() {
        return Ok(false);
    }
    let top = rows.iter().map(|r| r.1.max(r.2.unwrap_or(0.0))).fold(0.0, f64::max) * 1.1;
    let n = rows.len();
    let root = SVGBackend::new(path, (900, 140 + 32 * n as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("Cadence relative RMSE against {data}"), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(330)
        .build_cartesian_2d(0.0..top.max(1e-6), -0.5..(n as f64 - 0.5))
        .map_err(|e| err(path, e))?;
    let label_of = |y: &f64| {
        let i = y.round();
        if (y - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < n {
            rows[n - 1 - i as usize].0.clone()
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .x_desc("cadence relative RMSE")
        .y_labels(n)
        .y_label_formatter(&label_of)
        .disable_y_mesh()
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| err(path, e))?;
    let (covered, common) = (PALETTE[0], PALETTE[1]);
    // The first variant at the top.
    let y = |i: usize| (n - 1 - i) as f64;
    chart
        .draw_series(
            rows.iter()
                .enumerate()
                .map(|(i, r)| Rectangle::new([(0.0, y(i) + 0.02), (r.1, y(i) + 0.38)], covered.filled())),
        )
        .map_err(|e| err(path, e))?
        .label("over the speeds the variant covers")
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], covered.filled()));
    chart
        .draw_series(rows.iter().enumerate().filter_map(|(i, r)| {
            r.2.map(|c| Rectangle::new([(0.0, y(i) - 0.38), (c, y(i) - 0.02)], common.filled()))
        }))
        .map_err(|e| err(path, e))?
        .label("at the speeds every variant covers")
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], common.filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 11))
        .draw()
        .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))?;
    Ok(true)
}

/// A quantity read off an optimum.
pub type Field = fn(&OptimumRecord) -> Option<f64>;

/// Step length, cadence and swing time against speed for every variant, with the data sets.
pub fn speed_figures(dir: &Path, summary: &Summary, sets: &[DataSet]) -> Result<Vec<String>, GaitError> {
    let fields: [(Field, &str, &str, usize); 3] = [
        (|o| o.step_length_m, "step_length.svg", "step length (m)", 0),
        (|o| o.cadence_steps_min, "cadence.svg", "cadence (steps/min)", 1),
        (|o| o.swing_time_s, "swing_time.svg", "swing time (s)", 2),
    ];
    let names: Vec<&str> = summary.variants.iter().map(|v| v.name.as_str()).collect();
    let mut written = Vec::new();
    for (field, file, label, observed) in fields {
        let title = format!("Optimal {label} against speed");
        speed_figure(&dir.join(file), &title, summary, &names, (field, label, observed), sets)?;
        written.push(file.to_string());
    }
    Ok(written)
}

/// One quantity against speed for the variants named `names`, with the data sets:
/// `quantity` is the field, its axis label and which observed column (0 step length,
/// 1 cadence, 2 swing time) goes beside it.
pub fn speed_figure(
    path: &Path,
    title: &str,
    summary: &Summary,
    names: &[&str],
    (field, label, observed): (Field, &str, usize),
    sets: &[DataSet],
) -> Result<(), GaitError> {
    let curves: Vec<Curve> = names
        .iter()
        .map(|n| Curve {
            label: n.to_string(),
            runs: runs(&summary.points, n, field),
        })
        .filter(|c| !c.runs.is_empty())
        .collect();
    // The shipped sets in grey and black, a run's own in colours the curves do not use.
    let colours = [
        RGBColor(150, 150, 150),
        RGBColor(0, 0, 0),
        RGBColor(204, 121, 167),
        RGBColor(86, 180, 233),
        RGBColor(230, 159, 0),
        RGBColor(0, 158, 115),
    ];
    let scatter: Vec<Scatter> = sets
        .iter()
        .zip(colours.iter().copied().cycle())
        .map(|(d, c)| {
            let pts = d
                .observations
                .iter()
                .filter_map(|o| {
                    let y = match observed {
                        0 => o.step_length_m,
                        1 => Some(o.cadence_steps_min),
                        _ => o.swing_time_s,
                    };
                    y.map(|y| (o.speed_m_s, y))
                })
                .collect();
            Scatter {
                label: &d.name,
                points: pts,
                colour: c,
            }
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    line_chart(path, title, "speed (m/s)", label, &curves, &scatter)
}

/// Cost per metre against speed, split by term, for one variant.
pub fn cost_figure(path: &Path, summary: &Summary, variant: &str) -> Result<(), GaitError> {
    let points = &summary.points;
    let mut curves = vec![Curve {
        label: "total (the cost)".into(),
        runs: runs(points, variant, |o| o.cost_per_m),
    }];
    for term in [
        "heel_strike",
        "knee_lock",
        "friction",
        "swing_launch",
        "push_off",
        "toe_off_launch",
    ] {
        let rs = runs(points, variant, |o| o.terms_per_m.get(term).copied());
        let in_cost = points
            .iter()
            .find(|p| p.variant == variant)
            .is_some_and(|p| p.optimum.cost_terms.iter().any(|t| t == term));
        let note = if in_cost { "" } else { ", not in this cost" };
        curves.push(Curve {
            label: format!("{term} (J/m{note})"),
            runs: rs,
        });
    }
    line_chart(
        path,
        &format!("Cost per metre by term: {variant}"),
        "speed (m/s)",
        "J/m",
        &curves,
        &[],
    )
}

/// Swing angles over time (thesis Figure 4 form): `series` of (label, samples `(t, [theta, phi, sigma])` in deg).
pub fn angle_figure(path: &Path, title: &str, series: &[AngleSeries]) -> Result<(), GaitError> {
    let names = ["theta (stance)", "phi (thigh)", "sigma (shank)"];
    let mut curves = Vec::new();
    for (label, samples) in series {
        for (j, n) in names.iter().enumerate() {
            curves.push(Curve {
                label: format!("{label}: {n}"),
                runs: vec![samples.iter().map(|(t, q)| (*t, q[j])).collect()],
            });
        }
    }
    line_chart(
        path,
        title,
        "time from toe-off (s)",
        "angle from vertical (deg)",
        &curves,
        &[],
    )
}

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
pub fn stick_figure(path: &Path, title: &str, walker: &Walker, frames: &[StickFrame]) -> Result<(), GaitError> {
    init_font();
    let l = walker.body.leg_length();
    let spread = 1.6 * l;
    let width = spread * frames.len() as f64;
    let root = SVGBackend::new(path, (150 * frames.len().max(8) as u32, 360)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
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

/// The periodic step's timing against speed (two panels): swing and double-support times, and
/// the duty factor, for `curves` of each kind, beside the observed `scatter` points of each.
pub fn timing_figure(
    path: &Path,
    title: &str,
    times: (&[Curve], &[Scatter]),
    duty: (&[Curve], &[Scatter]),
) -> Result<(), GaitError> {
    init_font();
    let root = SVGBackend::new(path, (1400, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let root = root.titled(title, ("sans-serif", 20)).map_err(|e| err(path, e))?;
    let panels = root.split_evenly((1, 2));
    draw_chart(
        &panels[0],
        path,
        "Swing and double-support time",
        "speed (m/s)",
        "time (s)",
        times.0,
        times.1,
    )?;
    draw_chart(
        &panels[1],
        path,
        "Duty factor (stance / stride)",
        "speed (m/s)",
        "duty factor",
        duty.0,
        duty.1,
    )?;
    root.present().map_err(|e| err(path, e))
}

/// Pie charts side by side: each `(title, shares, labels)`; shares need not sum to one.
pub fn pie_figure(path: &Path, title: &str, pies: &[(String, Vec<f64>, Vec<String>)]) -> Result<(), GaitError> {
    init_font();
    let root = SVGBackend::new(path, (500 * pies.len().max(1) as u32, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let root = root.titled(title, ("sans-serif", 20)).map_err(|e| err(path, e))?;
    for (area, (name, sizes, labels)) in root.split_evenly((1, pies.len().max(1))).iter().zip(pies) {
        let area = area.titled(name, ("sans-serif", 16)).map_err(|e| err(path, e))?;
        let (w, h) = area.dim_in_pixel();
        // The pie is placed in the backend's pixels, so offset it to its own panel.
        let (x0, y0) = area.get_base_pixel();
        let center = (x0 + w as i32 / 2, y0 + h as i32 / 2);
        let radius = 0.33 * w.min(h) as f64;
        let colours: Vec<RGBColor> = (0..sizes.len()).map(|i| PALETTE[i % PALETTE.len()]).collect();
        let mut pie = Pie::new(&center, &radius, sizes, &colours, labels);
        pie.start_angle(-90.0);
        pie.label_style(("sans-serif", 13).into_font().color(&BLACK));
        pie.percentages(("sans-serif", 12).into_font().color(&WHITE));
        area.draw(&pie).map_err(|e| err(path, e))?;
    }
    root.present().map_err(|e| err(path, e))
}
