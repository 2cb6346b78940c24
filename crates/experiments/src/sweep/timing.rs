//! The periodic step's timing against people (MODEL.md sections 9 and 11): for every periodic
//! variant of a sweep, the swing's share of the stride against Kirtley, Whittle & Jefferson
//! (1985), double support per step, the duty factor, the cadence's slope in speed and the step
//! length's exponent, and the cadence error against a data set (the report's, the WBDS trials)
//! at the speeds *every* periodic variant covers, so that the variants are ranked on the same
//! observations.

use crate::observed::{compare, data_sets};
use crate::results::{curve_of, Point, Summary};

/// Kirtley, Whittle & Jefferson (1985, J Biomed Eng 7:282), the swing's share of the stride
/// against speed `v` (m/s): `0.358 + 0.035 v`.
pub fn kirtley_swing_fraction(v: f64) -> f64 {
    0.358 + 0.035 * v
}

/// The timing of one periodic variant's optimal gaits.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicTiming {
    /// The variant's name.
    pub variant: String,
    /// Its optimal speeds, m/s.
    pub speeds: Vec<f64>,
    /// The largest `|T / (2 (T + T_ds)) - Kirtley|` over them.
    pub swing_fraction_error_max: Option<f64>,
    /// Double support per step at 1.2 m/s, s (if optimal there).
    pub double_support_at_1_2: Option<f64>,
    /// The duty factor's range.
    pub duty_factor: Option<(f64, f64)>,
    /// The least-squares slope of cadence in speed, steps/min per m/s.
    pub cadence_slope: Option<f64>,
    /// The least-squares exponent `b` of `S ~ v^b`.
    pub step_length_exponent: Option<f64>,
    /// The cadence relative RMSE against the compared data set at the speeds every periodic
    /// variant covers.
    pub cadence_rel_rmse_common: Option<f64>,
}

/// The least-squares slope of `y` on `x`, if there are two distinct `x`.
pub fn slope(points: &[(f64, f64)]) -> Option<f64> {
    let n = points.len() as f64;
    let (mx, my) = points.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let sxx: f64 = points.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    (points.len() >= 2 && sxx > 0.0).then(|| sxy / sxx)
}

/// The periodic variants of `summary` (those whose points carry a periodic record) and the
/// speeds where all of them are optimal.
fn periodic_variants(summary: &Summary) -> (Vec<&str>, Vec<f64>) {
    let names: Vec<&str> = summary
        .variants
        .iter()
        .map(|v| v.name.as_str())
        .filter(|n| summary.points_of(n).any(|p| p.optimum.periodic.is_some()))
        .collect();
    let common = summary
        .speeds_m_s
        .iter()
        .copied()
        .filter(|&s| {
            names
                .iter()
                .all(|n| summary.optimal_points_of(n).any(|p| p.speed() == s))
        })
        .collect();
    (names, common)
}

/// The timing of every periodic variant of `summary`, its cadence compared with the data set
/// named `against`, and the speeds common to them (m/s).
pub fn periodic_timing(summary: &Summary, against: &str) -> (Vec<PeriodicTiming>, Vec<f64>) {
    let (names, common) = periodic_variants(summary);
    let wbds = data_sets().into_iter().find(|d| d.name == against);
    let rows = names
        .iter()
        .map(|&name| {
            let optimal: Vec<&Point> = summary.optimal_points_of(name).collect();
            let gaits: Vec<(f64, f64, f64, f64)> = optimal
                .iter()
                .filter_map(|p| {
                    let o = &p.optimum;
                    Some((p.speed(), o.step_length_m?, o.swing_time_s?, o.double_support_s?))
                })
                .collect();
            let fraction_error = gaits
                .iter()
                .map(|&(v, _, t, ds)| (t / (2.0 * (t + ds)) - kirtley_swing_fraction(v)).abs())
                .fold(None, |m: Option<f64>, e| Some(m.map_or(e, |m| m.max(e))));
            let duty: Vec<f64> = optimal
                .iter()
                .filter_map(|p| p.optimum.periodic.as_ref().map(|r| r.duty_factor))
                .collect();
            let restricted: Vec<&Point> = summary
                .points_of(name)
                .filter(|p| common.contains(&p.speed()))
                .collect();
            let common_error = wbds
                .as_ref()
                .and_then(|d| compare(&curve_of(&restricted), d).cadence_rel_rmse);
            PeriodicTiming {
                variant: name.to_string(),
                speeds: gaits.iter().map(|g| g.0).collect(),
                swing_fraction_error_max: fraction_error,
                double_support_at_1_2: gaits.iter().find(|g| (g.0 - 1.2).abs() < 1e-9).map(|g| g.3),
                duty_factor: duty.iter().copied().fold(None, |r: Option<(f64, f64)>, d| {
                    Some(r.map_or((d, d), |(a, b)| (a.min(d), b.max(d))))
                }),
                cadence_slope: slope(&gaits.iter().map(|g| (g.0, 60.0 * g.0 / g.1)).collect::<Vec<_>>()),
                step_length_exponent: slope(&gaits.iter().map(|g| (g.0.ln(), g.1.ln())).collect::<Vec<_>>()),
                cadence_rel_rmse_common: common_error,
            }
        })
        .collect();
    (rows, common)
}

/// The observed cadence slope (steps/min per m/s) and step-length exponent of the data set
/// named `against`, for comparison.
pub fn observed_trends(against: &str) -> Option<(f64, f64)> {
    let d = data_sets().into_iter().find(|d| d.name == against)?;
    let cadence: Vec<(f64, f64)> = d
        .observations
        .iter()
        .map(|o| (o.speed_m_s, o.cadence_steps_min))
        .collect();
    let length: Vec<(f64, f64)> = d
        .observations
        .iter()
        .filter_map(|o| Some((o.speed_m_s.ln(), o.step_length_m?.ln())))
        .collect();
    Some((slope(&cadence)?, slope(&length)?))
}

fn number(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".to_string(), |v| format!("{v:.digits$}"))
}

/// The report's section on the periodic step's timing, cadence compared with the data set named
/// `against` (empty without periodic variants).
pub fn render(summary: &Summary, against: &str) -> String {
    let (rows, common) = periodic_timing(summary, against);
    if rows.is_empty() {
        return String::new();
    }
    let mut s = String::from("## The periodic step's timing against people\n\n");
    s += &format!(
        "For every periodic variant: its optimal speeds; the largest error of the swing's share of the stride, `T / (2 (T + T_ds))`, against Kirtley et al. (1985), `0.358 + 0.035 v`; double support per step at 1.2 m/s (people: 0.10-0.12 s); the duty factor's range; the least-squares cadence slope (steps/min per m/s) and step-length exponent (`S ~ v^b`) over its optimal speeds; and the cadence relative RMSE against `{against}` at the {} speed(s) every periodic variant covers ({}).",
        common.len(),
        common.iter().map(|v| format!("{v:.2}")).collect::<Vec<_>>().join(", ")
    );
    if let Some((c, b)) = observed_trends(against) {
        s += &format!(" The trials themselves: cadence slope {c:.1}, step-length exponent {b:.2}.");
    }
    s += "\n\n| variant | optimal speeds (m/s) | swing fraction error, max | double support at 1.2 m/s (s) | duty factor | cadence slope | step-length exponent | cadence rel. RMSE, common speeds |\n|---|---|---|---|---|---|---|---|\n";
    for r in &rows {
        let range = match (r.speeds.first(), r.speeds.last()) {
            (Some(a), Some(b)) => format!("{a:.2}-{b:.2} ({})", r.speeds.len()),
            _ => "none".into(),
        };
        s += &format!(
            "| {} | {range} | {} | {} | {} | {} | {} | {} |\n",
            r.variant,
            number(r.swing_fraction_error_max, 3),
            number(r.double_support_at_1_2, 3),
            r.duty_factor.map_or("-".into(), |(a, b)| format!("{a:.2}-{b:.2}")),
            number(r.cadence_slope, 1),
            number(r.step_length_exponent, 2),
            number(r.cadence_rel_rmse_common, 3),
        );
    }
    s + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slopes_are_least_squares() {
        assert_eq!(slope(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]), Some(2.0));
        assert_eq!(slope(&[(1.0, 1.0)]), None);
        // A power law's exponent from logarithms.
        let p: Vec<(f64, f64)> = [0.6f64, 1.0, 1.7]
            .iter()
            .map(|v| (v.ln(), (0.7 * v.powf(0.42)).ln()))
            .collect();
        assert!((slope(&p).unwrap() - 0.42).abs() < 1e-12);
        assert!((kirtley_swing_fraction(1.2) - 0.4).abs() < 1e-12);
    }
}
