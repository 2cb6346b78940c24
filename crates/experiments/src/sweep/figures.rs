//! A sweep's figures, drawn from its [`Summary`]: the curves against speed beside the data, the
//! ranked errors, the cost by term per variant, the best hypotheses' joint angles over the gait
//! cycle beside Winter's measured swing, the best variant's swings, step and animated stride,
//! the periodic step's timing, and a two-field study's cadence map. No figure has a title: the
//! captions are REPORT.md's ([`super::report::caption`]).

use super::report;
use crate::error::GaitError;
use crate::observed::{data_sets, DataSet};
use crate::optimize::problem;
use crate::plot;
use crate::results::{Point, Summary};
use crate::runfile::{Loaded, RunFile};
use gait_optim::gait::{DoubleSupport, Evaluation, GaitState};
use std::path::Path;

/// The data set the featured variants are chosen against.
const LEAD_DATA: &str = "wbds_young_treadmill";

/// The most variants whose cost figures (`cost_<variant>.svg`, one each) a sweep draws: the
/// canonical sweep's 27, a readable folder; a grid study's hundreds are read from `points.csv`.
const MAX_COST_FIGURES: usize = 32;

/// Every figure of a sweep into `out`; returns their file names in the order drawn.
pub fn draw(
    out: &Path,
    loaded: &Loaded,
    variants: &[(usize, RunFile)],
    summary: &Summary,
) -> Result<Vec<String>, GaitError> {
    // Curves against speed need two speeds at least; a figure per variant, a readable number.
    let many_speeds = summary.speeds_m_s.len() > 1;
    let mut files = if many_speeds {
        let mut f = lead_figure(out, summary, &loaded.data_sets)?;
        f.extend(plot::speed_figures(out, summary, &loaded.data_sets)?);
        f
    } else {
        Vec::new()
    };
    if many_speeds && variants.len() <= 40 && plot::error_figure(&out.join("errors.svg"), summary, LEAD_DATA)? {
        files.push("errors.svg".into());
    }
    if many_speeds && variants.len() <= MAX_COST_FIGURES {
        files.extend(cost_figures(out, variants, summary)?);
    }
    files.extend(joint_angle_figure(out, variants, summary)?);
    if let Some(vi) = summary.best_against(LEAD_DATA) {
        files.extend(featured_figures(out, &variants[vi].1, summary)?);
    }
    files.extend(periodic_figures(out, variants, summary)?);
    files.extend(study_figure(out, loaded, summary)?);
    Ok(files)
}

/// `cadence_best.svg`: the observed cadence with only the few best hypotheses (fourteen curves
/// on one axis hide the answer; `cadence.svg` has them all).
fn lead_figure(out: &Path, summary: &Summary, sets: &[DataSet]) -> Result<Vec<String>, GaitError> {
    let best: Vec<&str> = report::ranked(summary)
        .into_iter()
        .filter(|&i| report::ranking_error(summary, i).is_some())
        .take(report::LEAD_CURVES)
        .map(|i| summary.variants[i].name.as_str())
        .collect();
    if best.is_empty() {
        return Ok(Vec::new());
    }
    let file = "cadence_best.svg";
    let quantity: (plot::Field, &str, usize) = (|o| o.cadence_steps_min, "cadence (steps/min)", 1);
    plot::speed_figure(&out.join(file), summary, &best, quantity, sets)?;
    Ok(vec![file.to_string()])
}

/// `cost_{variant}.svg` for every variant with an optimal gait.
fn cost_figures(out: &Path, variants: &[(usize, RunFile)], summary: &Summary) -> Result<Vec<String>, GaitError> {
    let mut files = Vec::new();
    for (_, run) in variants {
        let name = run.name.clone().unwrap_or_default();
        if plot::runs(&summary.points, &name, |o| o.cost_per_m).is_empty() {
            continue;
        }
        let file = format!("cost_{name}.svg");
        plot::cost_figure(&out.join(&file), summary, &name)?;
        files.push(file);
    }
    Ok(files)
}

/// The optimal point of `name` whose speed is closest to `target` m/s (the first on ties).
fn nearest<'a>(summary: &'a Summary, name: &'a str, target: f64) -> Option<&'a Point> {
    summary
        .optimal_points_of(name)
        .min_by(|a, b| (a.speed() - target).abs().total_cmp(&(b.speed() - target).abs()))
}

/// The featured (closest to the data) variant's swing angles near 0.8, 1.2 and 1.6 m/s
/// (`swing_angles.svg`) and one step near 1.3 m/s (`stick_figure.svg`).
fn featured_figures(out: &Path, run: &RunFile, summary: &Summary) -> Result<Vec<String>, GaitError> {
    let name = run.name.clone().unwrap_or_default();
    let mut files = Vec::new();
    let mut series = Vec::new();
    let mut picked: Vec<f64> = Vec::new();
    for target in [0.8, 1.2, 1.6] {
        let Some(p) = nearest(summary, &name, target) else {
            continue;
        };
        if picked.contains(&p.speed()) {
            continue;
        }
        picked.push(p.speed());
        if let Some(e) = re_evaluate(run, p) {
            let n = 60;
            let samples = (0..=n)
                .filter_map(|k| {
                    let t = e.gait.swing_time * k as f64 / n as f64;
                    let q = e.step.shot.trajectory.at(t)?.0 * (180.0 / std::f64::consts::PI);
                    Some((t, [q[0], q[1], q[2]]))
                })
                .collect();
            series.push((format!("{:.2} m/s", p.speed()), samples));
        }
    }
    if !series.is_empty() {
        let file = "swing_angles.svg".to_string();
        plot::angle_figure(&out.join(&file), &series)?;
        files.push(file);
    }
    if let Some(p) = nearest(summary, &name, 1.3) {
        if let (Some(e), Ok(walker)) = (re_evaluate(run, p), run.walker()) {
            let file = "stick_figure.svg".to_string();
            plot::stick_figure(&out.join(&file), &walker, &swing_frames(&e, 8, "t ="))?;
            files.push(file);
            let body = &walker.body;
            if let Ok(stride) = crate::stride::Stride::of(body, &e, crate::optimize::STRIDE_INTERVALS) {
                plot::animated_stride(&out.join("stride.svg"), body, &stride)?;
                files.push("stride.svg".into());
            }
        }
    }
    Ok(files)
}

/// The periodic variants' figures: swing time, double-support time and duty factor against speed
/// beside Winter's trial (`periodic_timing.svg`; the WBDS table has no stance times), and one
/// whole optimal step, swing and double support, of the periodic variant closest to the WBDS
/// cadences (`periodic_step.svg`).
fn periodic_figures(out: &Path, variants: &[(usize, RunFile)], summary: &Summary) -> Result<Vec<String>, GaitError> {
    let periodic: Vec<(usize, &RunFile)> = variants
        .iter()
        .enumerate()
        .filter(|(_, (_, r))| r.timing.closure().double_support() == DoubleSupport::Dynamic)
        .map(|(i, (_, r))| (i, r))
        .collect();
    let points = &summary.points;
    let mut times = Vec::new();
    let mut duty = Vec::new();
    let styles = plot::style::styles(summary);
    for (_, run) in &periodic {
        let name = run.name.clone().unwrap_or_default();
        let label = plot::variant_label(summary, &name);
        let style = styles.get(&name).copied();
        // Swing solid, double support dashed, in the variant's colour.
        let solid = style.map(|s| plot::Style {
            dash: plot::Dash::Solid,
            ..s
        });
        let dashed = style.map(|s| plot::Style {
            dash: plot::Dash::Dashed(8, 5),
            ..s
        });
        times.push(plot::Curve {
            label: format!("{label}: swing"),
            style: solid,
            runs: plot::runs(points, &name, |o| o.swing_time_s),
        });
        times.push(plot::Curve {
            label: format!("{label}: double support"),
            style: dashed,
            runs: plot::runs(points, &name, |o| o.double_support_s),
        });
        duty.push(plot::Curve {
            label,
            style,
            runs: plot::runs(points, &name, |o| o.periodic.as_ref().map(|r| r.duty_factor)),
        });
    }
    times.retain(|c| !c.runs.is_empty());
    duty.retain(|c| !c.runs.is_empty());
    if duty.is_empty() {
        return Ok(Vec::new());
    }
    let mut files = vec!["periodic_timing.svg".to_string()];
    timing_figure(&out.join(&files[0]), &times, &duty)?;
    // The periodic variant closest to the WBDS cadences, near 1.1 m/s.
    let error = |i: usize| {
        summary.variants[i]
            .against
            .get(LEAD_DATA)
            .and_then(|c| c.cadence_rel_rmse)
            .unwrap_or(f64::INFINITY)
    };
    let Some((_, run)) = periodic.iter().min_by(|a, b| error(a.0).total_cmp(&error(b.0))) else {
        return Ok(files);
    };
    if periodic_step_figure(&out.join("periodic_step.svg"), run, summary)? {
        files.push("periodic_step.svg".into());
    }
    Ok(files)
}

/// `periodic_timing.svg`: the predicted `times` and `duty` curves beside Winter's trial, whose
/// swing time is measured and whose double support and duty factor follow from it and the cadence.
fn timing_figure(path: &Path, times: &[plot::Curve], duty: &[plot::Curve]) -> Result<(), GaitError> {
    let winter: Vec<(f64, f64, f64, f64)> = data_sets()
        .iter()
        .flat_map(|d| d.observations.clone())
        .filter_map(|o| {
            let t = o.swing_time_s?;
            let period = 60.0 / o.cadence_steps_min;
            Some((
                o.speed_m_s,
                t,
                period - t,
                gait_model::double_support::duty_factor(t, period - t),
            ))
        })
        .collect();
    let grey = plotters::style::RGBColor(0, 0, 0);
    let scatter_times = [
        plot::Scatter {
            label: "Winter: swing",
            points: winter.iter().map(|w| (w.0, w.1)).collect(),
            colour: grey,
        },
        plot::Scatter {
            label: "Winter: double support",
            points: winter.iter().map(|w| (w.0, w.2)).collect(),
            colour: plotters::style::RGBColor(150, 150, 150),
        },
    ];
    let scatter_duty = [plot::Scatter {
        label: "Winter",
        points: winter.iter().map(|w| (w.0, w.3)).collect(),
        colour: grey,
    }];
    plot::timing_figure(path, (times, &scatter_times), (duty, &scatter_duty))
}

/// One whole periodic step of `run` near 1.1 m/s, swing then double support, as a stick
/// figure; `false` if the variant has no such step to draw.
fn periodic_step_figure(path: &Path, run: &RunFile, summary: &Summary) -> Result<bool, GaitError> {
    let name = run.name.clone().unwrap_or_default();
    let Some(p) = nearest(summary, &name, 1.1) else {
        return Ok(false);
    };
    let (Some(e), Ok(walker)) = (re_evaluate(run, p), run.walker()) else {
        return Ok(false);
    };
    let Some(end) = e.step.periodic() else { return Ok(false) };
    let mut frames = swing_frames(&e, 5, "swing");
    let span = end.phase.path.landing_angle - end.phase.path.toe_off_angle;
    for k in 0..4 {
        let s = end.phase.sample(&walker, span * k as f64 / 3.0)?;
        frames.push(plot::StickFrame {
            label: format!("double support {:.3} s", s.time),
            q: s.path.q,
            foot_angle: Some(s.path.foot_angle),
        });
    }
    plot::stick_figure(path, &walker, &frames)?;
    Ok(true)
}

/// `joint_angles.svg`: hip flexion (the thigh's angle, the trunk upright) and knee flexion of
/// the right leg over the gait cycle, for the [`report::LEAD_CURVES`] hypotheses closest to the
/// data at the speed nearest Winter's trial (1.43 m/s), beside Winter's measured swing placed at
/// its trial's share of the cycle.
fn joint_angle_figure(out: &Path, variants: &[(usize, RunFile)], summary: &Summary) -> Result<Vec<String>, GaitError> {
    const WINTER_SPEED: f64 = 1.4258;
    // Winter's trial: swing 0.386 s of a 2 * 60 / 121.58 s stride.
    let share = 0.386 / (120.0 / 121.58);
    let styles = plot::style::styles(summary);
    let (mut hip, mut knee) = (Vec::new(), Vec::new());
    let best = report::ranked(summary)
        .into_iter()
        .filter(|&i| report::ranking_error(summary, i).is_some())
        .take(report::LEAD_CURVES);
    for i in best {
        let (name, run) = (&summary.variants[i].name, &variants[i].1);
        let Some(p) = nearest(summary, name, WINTER_SPEED) else {
            continue;
        };
        let (Some(e), Ok(body)) = (re_evaluate(run, p), run.body()) else {
            continue;
        };
        let Ok(stride) = crate::stride::Stride::of(&body, &e, 100) else {
            continue;
        };
        let label = format!("{} ({:.2} m/s)", plot::variant_label(summary, name), p.speed());
        let curve = |f: fn(&crate::stride::LegAngles) -> f64| plot::Curve {
            label: label.clone(),
            style: styles.get(name).copied(),
            runs: vec![stride.samples.iter().map(|s| (s.pct_gait_cycle, f(&s.right))).collect()],
        };
        hip.push(curve(|l| l.hip_flexion_deg()));
        knee.push(curve(|l| l.knee_flexion_deg()));
    }
    if hip.is_empty() {
        return Ok(Vec::new());
    }
    let winter = crate::observed::winter_swing();
    let at = |pct: f64| 100.0 * (1.0 - share) + share * pct;
    let measured = |f: fn(&(f64, f64, f64)) -> f64| plot::Curve {
        label: "Winter (2009), measured swing, 1.43 m/s".into(),
        style: Some(plot::Style {
            colour: plotters::style::BLACK,
            dash: plot::Dash::Solid,
        }),
        runs: vec![winter.iter().map(|w| (at(w.0), f(w))).collect()],
    };
    hip.push(measured(|w| w.1));
    knee.push(measured(|w| w.2));
    let file = "joint_angles.svg";
    plot::panels_figure(
        &out.join(file),
        ("gait cycle from right heel strike (%)", "hip flexion (deg)", &hip, &[]),
        (
            "gait cycle from right heel strike (%)",
            "knee flexion (deg)",
            &knee,
            &[],
        ),
    )?;
    Ok(vec![file.to_string()])
}

/// `n` stick-figure frames evenly over the swing of `e`, captioned `"{caption} {t} s"`.
fn swing_frames(e: &Evaluation, n: usize, caption: &str) -> Vec<plot::StickFrame> {
    (0..n)
        .filter_map(|k| {
            let t = e.gait.swing_time * k as f64 / (n - 1) as f64;
            Some(plot::StickFrame {
                label: format!("{caption} {t:.3} s"),
                q: e.step.shot.trajectory.at(t)?.0,
                foot_angle: None,
            })
        })
        .collect()
}

/// The step of an optimal sweep point, solved again from its design and rates.
fn re_evaluate(run: &RunFile, p: &Point) -> Option<Evaluation> {
    let prob = problem(run, p.speed()).ok()?;
    let mut state = GaitState::default();
    if let Some(r) = p.initial_rates() {
        state.warm_start(r);
    }
    prob.evaluate_gait(&mut state, &p.design()?).ok()
}

/// For a single-speed grid over two fields: cadence against the first field, one line per
/// value of the second (`study.svg`).
fn study_figure(out: &Path, loaded: &Loaded, summary: &Summary) -> Result<Option<String>, GaitError> {
    let Some(grid) = &loaded.run.grid else { return Ok(None) };
    let speeds = &summary.speeds_m_s;
    if grid.len() != 2 || speeds.len() != 1 || !loaded.run.variants.is_empty() {
        return Ok(None);
    }
    let keys: Vec<&String> = grid.keys().collect();
    let values: Vec<Vec<f64>> = grid
        .values()
        .map(|v| {
            v.as_array()
                .into_iter()
                .flatten()
                .filter_map(serde_json::Value::as_f64)
                .collect()
        })
        .collect();
    let points = &summary.points;
    if values[0].len() * values[1].len() != points.len() {
        return Ok(None);
    }
    let mut curves = Vec::new();
    for (j, second) in values[1].iter().enumerate() {
        let mut run = Vec::new();
        for (i, first) in values[0].iter().enumerate() {
            let p = &points[i * values[1].len() + j];
            if let (true, Some(c)) = (p.is_optimal(), p.optimum.cadence_steps_min) {
                run.push((*first, c));
            }
        }
        curves.push(plot::Curve {
            label: format!("{} = {second}", keys[1]),
            style: None,
            runs: vec![run],
        });
    }
    let file = "study.svg".to_string();
    plot::line_chart(&out.join(&file), None, keys[0], "cadence (steps/min)", &curves, &[])?;
    Ok(Some(file))
}
