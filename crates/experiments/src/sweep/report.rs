//! `REPORT.md`: what one sweep found, in one file: the hypotheses ranked by their error against
//! the observed cadence, the figures, the constraints the optima sit on, the points without a
//! gait and why, and what produced it.

use crate::results::Summary;
use std::collections::BTreeMap;

/// The data set the hypotheses are ranked against.
pub const RANKED_AGAINST: &str = "wbds_young_treadmill";

/// How many of the best hypotheses the lead figure shows.
pub const LEAD_CURVES: usize = 3;

/// Variant `i`'s cadence relative RMSE against [`RANKED_AGAINST`], if it has a compared
/// observation.
pub fn ranking_error(summary: &Summary, i: usize) -> Option<f64> {
    summary.variants[i]
        .against
        .get(RANKED_AGAINST)
        .and_then(|c| c.cadence_rel_rmse)
}

/// The variants (indices) in order of their cadence relative RMSE against [`RANKED_AGAINST`],
/// lowest first, run-file order on ties; variants without a compared observation last.
pub fn ranked(summary: &Summary) -> Vec<usize> {
    let error = |i: usize| ranking_error(summary, i).unwrap_or(f64::INFINITY);
    let mut order: Vec<usize> = (0..summary.variants.len()).collect();
    order.sort_by(|&a, &b| error(a).total_cmp(&error(b)).then(a.cmp(&b)));
    order
}

fn number(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".to_string(), |v| format!("{v:.digits$}"))
}

/// A table cell: no pipes or line breaks.
fn cell(text: &str) -> String {
    text.replace('|', "/").replace('\n', " ")
}

/// The report's text.
pub fn render(summary: &Summary) -> String {
    let p = &summary.provenance;
    let total = summary.points.len();
    let optimal = summary.points.iter().filter(|x| x.is_optimal()).count();
    let speeds = &summary.speeds_m_s;
    let mut s = String::from("# What this sweep found\n\n");
    if let Some(d) = p.run.get("description").and_then(|d| d.as_str()) {
        s += &format!("{}\n\n", cell(d));
    }
    s += &format!(
        "{} variant(s) at {} speed(s) from {} to {} m/s: {optimal} of {total} points have an optimal gait.\n\n",
        summary.variants.len(),
        speeds.len(),
        speeds.first().copied().unwrap_or(f64::NAN),
        speeds.last().copied().unwrap_or(f64::NAN),
    );
    s += &ranking(summary);
    s += &own_data_sets(summary);
    s += &super::timing::render(summary, RANKED_AGAINST);
    s += &figures(summary);
    s += &active_constraints(summary);
    s += &unsolved(summary);
    s += "## Provenance\n\n";
    s += &format!("- made by `{}` (`gait {}`) from `{}`\n", p.tool, p.command, p.run_file);
    if let Some(git) = &p.git {
        s += &format!("- built from git commit `{}`\n", git.describe());
    }
    if !p.overrides.is_empty() {
        let sets: Vec<String> = p.overrides.iter().map(|o| format!("`--set {o}`")).collect();
        s += &format!("- with {}\n", sets.join(", "));
    }
    for d in &summary.data_sets {
        s += &format!(
            "- data `{}` ({} observations): {}\n",
            d.name,
            d.observations,
            cell(&d.citation)
        );
    }
    s += "- every number here is in `summary.json` beside this file, with the whole run file and each variant's resolved model\n";
    s
}

fn ranking(summary: &Summary) -> String {
    let mut s = format!(
        "## The hypotheses ranked\n\nBy the cadence relative RMSE against `{RANKED_AGAINST}` over the speeds each variant covers; also at the speed(s) every variant covers ({} of them), so that all are judged on the same observations.\n\n| rank | variant | optimal points | cadence rel. RMSE | at the common speeds | step length rel. RMSE | cadence bias vs Winter (steps/min) |\n|---|---|---|---|---|---|---|\n",
        summary.common_speeds_m_s.len()
    );
    for (rank, i) in ranked(summary).into_iter().enumerate() {
        let v = &summary.variants[i];
        let w = v.against.get(RANKED_AGAINST);
        let common = v.against_at_common_speeds.get(RANKED_AGAINST);
        s += &format!(
            "| {} | `{}` | {}/{} | {} | {} | {} | {} |\n",
            rank + 1,
            v.name,
            v.optimal_points,
            v.optimal_points + v.other_points.len(),
            number(w.and_then(|c| c.cadence_rel_rmse), 3),
            number(common.and_then(|c| c.cadence_rel_rmse), 3),
            number(w.and_then(|c| c.step_length_rel_rmse), 3),
            number(
                v.against.get("winter_table_a1").and_then(|c| c.cadence_bias_steps_min),
                1
            ),
        );
    }
    s + "\n"
}

/// The run's own `data_sets`, each a table of the hypotheses (in the ranking's order) against it.
fn own_data_sets(summary: &Summary) -> String {
    let mut s = String::new();
    for d in summary.data_sets.iter().filter(|d| d.csv.is_some()) {
        s += &format!(
            "## Against `{}` (the run's own data, {} observations, `{}`)\n\n| variant | observations compared | cadence rel. RMSE | cadence bias (steps/min) | step length rel. RMSE | swing time rel. RMSE |\n|---|---|---|---|---|---|\n",
            d.name,
            d.observations,
            cell(d.csv.as_deref().unwrap_or_default())
        );
        for i in ranked(summary) {
            let v = &summary.variants[i];
            let c = v.against.get(&d.name);
            s += &format!(
                "| `{}` | {} | {} | {} | {} | {} |\n",
                v.name,
                c.map_or(0, |c| c.compared),
                number(c.and_then(|c| c.cadence_rel_rmse), 3),
                number(c.and_then(|c| c.cadence_bias_steps_min), 1),
                number(c.and_then(|c| c.step_length_rel_rmse), 3),
                number(c.and_then(|c| c.swing_time_rel_rmse), 3),
            );
        }
        s += "\n";
    }
    s
}

/// The caption of the sweep's figure `file` (the figures have no titles of their own).
pub fn caption(file: &str, summary: &Summary) -> String {
    let best = |i: usize| {
        ranked(summary)
            .get(i)
            .map_or(String::new(), |&v| summary.variants[v].label.clone())
    };
    let data = "dots: the observed trials";
    match file {
        "cadence_best.svg" => format!(
            "Cadence against speed: the {LEAD_CURVES} hypotheses closest to the observed cadence ({data}); colour: the model, shade: the cost, line style: the timing closure."
        ),
        "cadence.svg" => format!("Optimal cadence against speed, every hypothesis ({data})."),
        "step_length.svg" => format!("Optimal step length against speed, every hypothesis ({data})."),
        "swing_time.svg" => "Optimal swing time against speed, every hypothesis (dots: Winter's measured trial).".into(),
        "errors.svg" => format!("The hypotheses ranked by their cadence relative RMSE against `{RANKED_AGAINST}`, the lowest at the top: over the speeds each covers, and at the speeds every one covers."),
        "joint_angles.svg" => format!(
            "Hip flexion (the thigh's angle from the vertical, the trunk upright) and knee flexion of the right leg over the gait cycle from its heel strike, for the {LEAD_CURVES} hypotheses closest to the data at the speed nearest Winter's trial, beside Winter's measured swing (black) placed at its trial's share of the cycle. The model's stance knee is straight."
        ),
        "swing_angles.svg" => format!("The swing's segment angles from the vertical over time near 0.8, 1.2 and 1.6 m/s, for the hypothesis closest to the data ({})." , best(0)),
        "stick_figure.svg" => format!("One optimal swing near 1.3 m/s of the hypothesis closest to the data ({}), frame by frame; the stance leg black.", best(0)),
        "stride.svg" => format!("One stride near 1.3 m/s of the hypothesis closest to the data ({}), animated in real time (open it in a browser): right leg blue, left orange.", best(0)),
        "periodic_timing.svg" => "The periodic step's timing, predicted (MODEL.md section 9): swing and double-support time, and the duty factor, against speed, beside Winter's trial.".into(),
        "periodic_step.svg" => "One whole periodic step near 1.1 m/s of the periodic hypothesis closest to the data: the swing, then double support (the rear leg grey) to the next toe-off.".into(),
        "study.svg" => "Optimal cadence over the grid's first field, one line per value of the second.".into(),
        f => match f.strip_prefix("cost_").and_then(|r| r.strip_suffix(".svg")) {
            Some(name) => format!(
                "Cost per metre by term against speed: {}.",
                crate::plot::variant_label(summary, name)
            ),
            None => f.to_string(),
        },
    }
}

fn figures(summary: &Summary) -> String {
    let mut s = String::new();
    let has = |f: &str| summary.figures.iter().any(|x| x == f);
    let figure = |f: &str| format!("![{f}]({f})\n\n*{}*\n\n", cell(&caption(f, summary)));
    if has("cadence_best.svg") {
        s += &figure("cadence_best.svg");
    }
    let rest: Vec<&String> = summary
        .figures
        .iter()
        .filter(|f| f.as_str() != "cadence_best.svg")
        .collect();
    if !rest.is_empty() {
        s += "## Every figure\n\n";
        for f in rest {
            s += &figure(f);
        }
    }
    s
}

fn active_constraints(summary: &Summary) -> String {
    let mut s = String::from(
        "## Where the optima sit\n\nThe constraints active at each variant's optimal points (how many of them), most frequent first: with physical impacts the optimum of a loss-per-distance cost usually sits on a constraint.\n\n| variant | active constraints |\n|---|---|\n",
    );
    for v in &summary.variants {
        let mut count: BTreeMap<&str, usize> = BTreeMap::new();
        for p in summary.optimal_points_of(&v.name) {
            for c in &p.optimum.active_constraints {
                *count.entry(c.as_str()).or_default() += 1;
            }
        }
        let mut list: Vec<(&str, usize)> = count.into_iter().collect();
        list.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(b.0)));
        let text: Vec<String> = list.iter().map(|(c, n)| format!("{c} ({n})")).collect();
        let text = if text.is_empty() {
            "-".to_string()
        } else {
            text.join(", ")
        };
        s += &format!("| `{}` | {text} |\n", v.name);
    }
    s + "\n"
}

fn unsolved(summary: &Summary) -> String {
    let others: Vec<_> = summary.points.iter().filter(|p| !p.is_optimal()).collect();
    if others.is_empty() {
        return "## Points without an optimal gait\n\nNone.\n\n".into();
    }
    let mut s = format!(
        "## Points without an optimal gait\n\n{} point(s), with the reason each status gives (`infeasible`: no design meets every constraint, with the grid's evidence in `summary.json`; `no walking gait`: a foot would have to pull on the ground; `failed`: a numerical failure; `max-iterations`: feasible when the budget ran out).\n\n",
        others.len()
    );
    // How many of each kind, per variant, before the list.
    let kinds = ["infeasible", "no walking gait", "failed", "max-iterations"];
    s += "| variant | infeasible | no walking gait | failed | max-iterations |\n|---|---|---|---|---|\n";
    for v in &summary.variants {
        let count = |kind: &str| {
            summary
                .points_of(&v.name)
                .filter(|p| !p.is_optimal() && p.optimum.status.kind() == kind)
                .count()
        };
        let counts: Vec<usize> = kinds.iter().map(|k| count(k)).collect();
        if counts.iter().sum::<usize>() > 0 {
            let cells: Vec<String> = counts.iter().map(|c| c.to_string()).collect();
            s += &format!("| `{}` | {} |\n", v.name, cells.join(" | "));
        }
    }
    s += "\n| variant | speed (m/s) | status |\n|---|---|---|\n";
    for p in others {
        s += &format!(
            "| `{}` | {} | {} |\n",
            p.variant,
            p.speed(),
            cell(&p.optimum.status.to_string())
        );
    }
    s + "\n"
}
