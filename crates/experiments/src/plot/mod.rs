//! SVG figures: gait against speed beside observed data, cost by term, swing angles over time
//! (the form of thesis Figure 4), joint angles over the gait cycle, and the walker itself
//! ([`stick`]). Figures carry no titles (captions go in the reports) and their legends sit
//! beside the data ([`style`]). Text is measured with the bundled DejaVu Sans, so no system
//! fonts are needed.

pub mod stick;
pub mod style;

pub use stick::{animated_stride, stick_figure, StickFrame};
pub use style::{Dash, Mark, Style};

use crate::error::GaitError;
use crate::observed::DataSet;
use crate::record::OptimumRecord;
use crate::results::{Point, Summary};
use plotters::prelude::*;
use std::path::Path;

use style::{err, init_font, PALETTE};

/// A named curve: `(x, y)` runs, broken where points are missing.
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// How it is drawn; `None`: the next colour of the palette, solid.
    pub style: Option<Style>,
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

/// Draws `curves` with observed `scatter` points on one chart, the legend beside it, and
/// `title` above it if given (the thesis's figures, the fit's and the calibration's, which have
/// no report to carry a caption; a sweep's figures have none).
pub fn line_chart(
    path: &Path,
    title: Option<&str>,
    x_label: &str,
    y_label: &str,
    curves: &[Curve],
    scatter: &[Scatter],
) -> Result<(), GaitError> {
    init_font();
    let height = legend_height(curves.len() + scatter.len(), 560);
    let root = SVGBackend::new(path, (760 + legend_width(curves, scatter), height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let root = match title {
        Some(t) => root.titled(t, ("sans-serif", 18)).map_err(|e| err(path, e))?,
        None => root,
    };
    let (chart, legend) = root.split_horizontally(760);
    let entries = draw_chart(&chart, path, x_label, y_label, curves, scatter)?;
    style::draw_legend(&legend, &entries).map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}

/// A figure's height, pixels: `least`, or more where a legend of `rows` entries needs it.
fn legend_height(rows: usize, least: u32) -> u32 {
    least.max(48 + 18 * rows as u32)
}

/// The legend panel's width for these curves and scatter sets, pixels.
fn legend_width(curves: &[Curve], scatter: &[Scatter]) -> u32 {
    let labels: Vec<&str> = scatter
        .iter()
        .map(|s| s.label)
        .chain(curves.iter().map(|c| c.label.as_str()))
        .collect();
    style::legend_width(&labels)
}

/// Coordinates beyond this magnitude (or not finite) are not drawn and do not set the axes: a
/// tampered or absurd value (a cadence of 1e300) must neither hang the tick layout nor hide the
/// rest.
const PLOT_LIMIT: f64 = 1e9;

/// Whether a point is drawn ([`PLOT_LIMIT`]).
fn drawable(&(x, y): &(f64, f64)) -> bool {
    x.is_finite() && y.is_finite() && x.abs() <= PLOT_LIMIT && y.abs() <= PLOT_LIMIT
}

/// Draws one chart on `area` (of the figure at `path`, named in errors); returns its legend's
/// entries, for the caller to draw beside it.
fn draw_chart(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    path: &Path,
    x_label: &str,
    y_label: &str,
    curves: &[Curve],
    scatter: &[Scatter],
) -> Result<Vec<(String, Mark)>, GaitError> {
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
    let mut legend = Vec::new();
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
            .map_err(|e| err(path, e))?;
        legend.push((label.to_string(), Mark::Dot(c)));
    }
    for (i, c) in curves.iter().enumerate() {
        let style = c.style.unwrap_or(Style {
            colour: PALETTE[i % PALETTE.len()],
            dash: Dash::Solid,
        });
        for run in &c.runs {
            let points: Vec<(f64, f64)> = run.iter().copied().filter(drawable).collect();
            let stroke = style.colour.stroke_width(2);
            match style.dash {
                Dash::Solid => chart.draw_series(LineSeries::new(points, stroke)).map(|_| ()),
                Dash::Dashed(on, off) => chart
                    .draw_series(DashedLineSeries::new(points, on as i32, off as i32, stroke))
                    .map(|_| ()),
            }
            .map_err(|e| err(path, e))?;
        }
        legend.push((c.label.clone(), Mark::Line(style)));
    }
    Ok(legend)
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
    let labels: Vec<String> = rows.iter().map(|r| variant_label(summary, &r.0)).collect();
    let label_room = (24 + 7 * labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as u32).min(520);
    let root = SVGBackend::new(path, (600 + label_room, 150 + 32 * n as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let height = root.dim_in_pixel().1;
    let (plot_area, legend_area) = root.split_vertically(height.saturating_sub(56));
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(label_room)
        .build_cartesian_2d(0.0..top.max(1e-6), -0.5..(n as f64 - 0.5))
        .map_err(|e| err(path, e))?;
    let label_of = |y: &f64| {
        let i = y.round();
        if (y - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < n {
            labels[n - 1 - i as usize].clone()
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .x_desc(format!("cadence relative RMSE against {data}"))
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
        .map_err(|e| err(path, e))?;
    chart
        .draw_series(rows.iter().enumerate().filter_map(|(i, r)| {
            r.2.map(|c| Rectangle::new([(0.0, y(i) - 0.38), (c, y(i) - 0.02)], common.filled()))
        }))
        .map_err(|e| err(path, e))?;
    let legend = [
        ("over the speeds the variant covers".to_string(), Mark::Box(covered)),
        ("at the speeds every variant covers".to_string(), Mark::Box(common)),
    ];
    style::draw_legend(&legend_area.margin(0, 0, label_room as i32, 0), &legend).map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))?;
    Ok(true)
}

/// The label the summary gives the variant `name` (the name itself if it has none).
pub fn variant_label(summary: &Summary, name: &str) -> String {
    summary
        .variants
        .iter()
        .find(|v| v.name == name)
        .map_or(name.to_string(), |v| v.label.clone())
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
        speed_figure(&dir.join(file), summary, &names, (field, label, observed), sets)?;
        written.push(file.to_string());
    }
    Ok(written)
}

/// One quantity against speed for the variants named `names`, with the data sets:
/// `quantity` is the field, its axis label and which observed column (0 step length,
/// 1 cadence, 2 swing time) goes beside it.
pub fn speed_figure(
    path: &Path,
    summary: &Summary,
    names: &[&str],
    (field, label, observed): (Field, &str, usize),
    sets: &[DataSet],
) -> Result<(), GaitError> {
    let styles = style::styles(summary);
    let curves: Vec<Curve> = names
        .iter()
        .map(|n| Curve {
            label: variant_label(summary, n),
            style: styles.get(*n).copied(),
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
                label: &d.label,
                points: pts,
                colour: c,
            }
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    line_chart(path, None, "speed (m/s)", label, &curves, &scatter)
}

/// Cost per metre against speed, split by term, for one variant.
pub fn cost_figure(path: &Path, summary: &Summary, variant: &str) -> Result<(), GaitError> {
    let points = &summary.points;
    let mut curves = vec![Curve {
        label: "total (the cost)".into(),
        style: None,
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
            style: None,
            runs: rs,
        });
    }
    line_chart(path, None, "speed (m/s)", "J/m", &curves, &[])
}

/// Swing angles over time (thesis Figure 4 form): `series` of (label, samples `(t, [theta, phi, sigma])` in deg).
pub fn angle_figure(path: &Path, series: &[AngleSeries]) -> Result<(), GaitError> {
    let names = ["theta (stance)", "phi (thigh)", "sigma (shank)"];
    let mut curves = Vec::new();
    for (label, samples) in series {
        for (j, n) in names.iter().enumerate() {
            curves.push(Curve {
                label: format!("{label}: {n}"),
                style: None,
                runs: vec![samples.iter().map(|(t, q)| (*t, q[j])).collect()],
            });
        }
    }
    line_chart(
        path,
        None,
        "time from toe-off (s)",
        "angle from vertical (deg)",
        &curves,
        &[],
    )
}

/// The periodic step's timing against speed (two panels): swing and double-support times, and
/// the duty factor, for `curves` of each kind, beside the observed `scatter` points of each.
pub fn timing_figure(
    path: &Path,
    times: (&[Curve], &[Scatter]),
    duty: (&[Curve], &[Scatter]),
) -> Result<(), GaitError> {
    panels_figure(
        path,
        ("speed (m/s)", "swing and double-support time (s)", times.0, times.1),
        ("speed (m/s)", "duty factor (stance / stride)", duty.0, duty.1),
    )
}

/// One panel of [`panels_figure`]: its x and y axis labels, curves and observed points.
pub type Panel<'a> = (&'a str, &'a str, &'a [Curve], &'a [Scatter<'a>]);

/// Two charts side by side, one legend on their right with every entry of either (once).
pub fn panels_figure(path: &Path, left: Panel, right: Panel) -> Result<(), GaitError> {
    init_font();
    let width = legend_width(left.2, left.3).max(legend_width(right.2, right.3));
    let rows = left.2.len() + left.3.len() + right.2.len() + right.3.len();
    let root = SVGBackend::new(path, (1240 + width, legend_height(rows, 520))).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let (charts, legend) = root.split_horizontally(1240);
    let (a, b) = charts.split_horizontally(620);
    let mut entries = draw_chart(&a, path, left.0, left.1, left.2, left.3)?;
    for e in draw_chart(&b, path, right.0, right.1, right.2, right.3)? {
        if !entries.iter().any(|x| x.0 == e.0) {
            entries.push(e);
        }
    }
    style::draw_legend(&legend, &entries).map_err(|e| err(path, e))?;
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
