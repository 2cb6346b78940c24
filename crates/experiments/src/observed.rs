//! Observed human gait data: the data sets shipped in the repository (`data/observed/`,
//! compiled in) and a run file's own `data_sets` (CSV files read at load time), and the
//! comparison of predictions with them: bias, RMSE and relative RMSE of cadence, step length and
//! swing time at the observed speeds, the prediction interpolated linearly in speed.

use serde::{Deserialize, Serialize};

/// One observed trial.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Observation {
    /// The subject's number in the data set, if it has a `subject` column of whole numbers.
    pub subject: Option<u32>,
    /// m/s.
    pub speed_m_s: f64,
    /// m, where the data set gives it.
    pub step_length_m: Option<f64>,
    /// steps/min.
    pub cadence_steps_min: f64,
    /// s, where the data set gives it.
    pub swing_time_s: Option<f64>,
}

/// A data set with its citation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DataSet {
    /// Short name used in summaries.
    pub name: String,
    /// Its label in figures.
    pub label: String,
    /// The source to cite.
    pub citation: String,
    /// The trials.
    pub observations: Vec<Observation>,
    /// The CSV file as the run file names it, for a run's own data set; `None` for a shipped one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub csv: Option<String>,
}

const WBDS: &str = include_str!("../../../data/observed/wbds_young_treadmill.csv");
const WINTER: &str = include_str!("../../../data/observed/winter_table_a1.csv");

/// The columns a data set's CSV may have: the two required, then the optional ones.
pub const COLUMNS: [&str; 5] = [
    "speed_m_s",
    "cadence_steps_min",
    "step_length_m",
    "swing_time_s",
    "subject",
];

/// Parses a data set's CSV: a header naming `speed_m_s` and `cadence_steps_min` and optionally
/// `step_length_m`, `swing_time_s` and `subject` (other columns are ignored); `#` lines and
/// blank lines are skipped. Every error names the line (1-based, as an editor counts them) and
/// the column by name and number. Speeds, cadences, step lengths and swing times must be
/// positive numbers; a `subject` that is not a whole number is kept as no number.
pub fn parse_csv(text: &str) -> Result<Vec<Observation>, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim_start().starts_with('#') && !l.trim().is_empty());
    let (header_line, header) = lines.next().ok_or("no header line (the file has no data)")?;
    let header: Vec<&str> = header
        .split(',')
        .map(|h| h.trim().trim_start_matches('\u{feff}'))
        .collect();
    for (k, h) in header.iter().enumerate() {
        if header[..k].contains(h) {
            return Err(format!(
                "line {header_line}, column {}: `{h}` appears twice in the header",
                k + 1
            ));
        }
    }
    let col = |name: &str| header.iter().position(|h| *h == name);
    let required = |name: &str| {
        col(name).ok_or(format!(
            "line {header_line}: no `{name}` column (the header has {}; needs speed_m_s and cadence_steps_min)",
            header.join(", ")
        ))
    };
    let (s, c) = (required("speed_m_s")?, required("cadence_steps_min")?);
    let (l, sw, subject) = (col("step_length_m"), col("swing_time_s"), col("subject"));
    let mut out = Vec::new();
    for (line, text) in lines {
        let cells: Vec<&str> = text.split(',').map(str::trim).collect();
        if cells.len() != header.len() {
            return Err(format!(
                "line {line}: {} cells where the header has {} columns",
                cells.len(),
                header.len()
            ));
        }
        let num = |k: usize| -> Result<f64, String> {
            let cell = cells[k];
            cell.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && *x > 0.0)
                .ok_or(format!(
                    "line {line}, column {} ({}): `{cell}` is not a positive number",
                    k + 1,
                    header[k]
                ))
        };
        out.push(Observation {
            subject: subject.and_then(|k| cells[k].parse::<u32>().ok()),
            speed_m_s: num(s)?,
            step_length_m: l.map(num).transpose()?,
            cadence_steps_min: num(c)?,
            swing_time_s: sw.map(num).transpose()?,
        });
    }
    if out.is_empty() {
        return Err(format!("no data rows after the header (line {header_line})"));
    }
    Ok(out)
}

const WINTER_SWING: &str = include_str!("../../../data/swing/winter_tableA1_swing_mean_resampled.csv");

/// Winter's (2009, Table A.1) measured right-leg swing, the mean of its two swings: `(% of the
/// swing, thigh angle from the downward vertical (deg, positive forward), knee flexion (deg))`.
/// With its trial's swing time 0.386 s and cadence 121.58 steps/min it spans the last 39.1 % of
/// the gait cycle.
pub fn winter_swing() -> Vec<(f64, f64, f64)> {
    let mut lines = WINTER_SWING
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = |n: &str| header.iter().position(|h| h.trim() == n);
    let (Some(p), Some(t), Some(s)) = (col("pct_swing"), col("thigh_deg"), col("shank_deg")) else {
        return Vec::new();
    };
    lines
        .filter_map(|l| {
            let cells: Vec<f64> = l.split(',').map(|c| c.trim().parse().unwrap_or(f64::NAN)).collect();
            let (pct, thigh, shank) = (*cells.get(p)?, *cells.get(t)?, *cells.get(s)?);
            Some((pct, thigh, thigh - shank))
        })
        .collect()
}

/// The shipped data sets: the names every summary compares with.
pub fn data_sets() -> Vec<DataSet> {
    vec![
        DataSet {
            name: "wbds_young_treadmill".into(),
            label: "young adults, treadmill (WBDS; Fukuchi et al. 2018)".into(),
            citation: "Fukuchi CA, Fukuchi RK, Duarte M (2018) A public dataset of overground and treadmill walking kinematics and kinetics in healthy individuals. PeerJ 6:e4640 (young adults, treadmill, 6 speeds each)".into(),
            observations: parse_csv(WBDS).expect("the shipped WBDS table parses (checked by a test)"),
            csv: None,
        },
        DataSet {
            name: "winter_table_a1".into(),
            label: "one adult, overground (Winter 2009, Table A.1)".into(),
            citation: "Winter DA (2009) Biomechanics and Motor Control of Human Movement, 4th ed., Wiley, Appendix Table A.1 (one trial; derived from the raw markers)".into(),
            observations: parse_csv(WINTER).expect("the shipped Winter table parses (checked by a test)"),
            csv: None,
        },
    ]
}

/// Bias (predicted - observed, mean), RMSE and RMSE relative to the mean observation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Errors {
    /// Mean of predicted - observed.
    pub bias: f64,
    /// Root mean square of predicted - observed.
    pub rmse: f64,
    /// `rmse / mean(observed)`.
    pub rel_rmse: f64,
}

fn errors(pairs: &[(f64, f64)]) -> Option<Errors> {
    if pairs.is_empty() {
        return None;
    }
    let n = pairs.len() as f64;
    let bias = pairs.iter().map(|(p, o)| p - o).sum::<f64>() / n;
    let rmse = (pairs.iter().map(|(p, o)| (p - o).powi(2)).sum::<f64>() / n).sqrt();
    let mean = pairs.iter().map(|(_, o)| o).sum::<f64>() / n;
    Some(Errors {
        bias,
        rmse,
        rel_rmse: rmse / mean,
    })
}

/// A variant's predictions compared with one data set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// Observations in the data set.
    pub observations: usize,
    /// Observations whose speed the prediction covers (both neighbouring speeds optimal).
    pub compared: usize,
    /// Cadence RMSE, steps/min.
    pub cadence_rmse_steps_min: Option<f64>,
    /// Cadence RMSE relative to the mean observed cadence.
    pub cadence_rel_rmse: Option<f64>,
    /// Mean predicted - observed cadence, steps/min.
    pub cadence_bias_steps_min: Option<f64>,
    /// Step-length RMSE, m.
    pub step_length_rmse_m: Option<f64>,
    /// Step-length RMSE relative to the mean observed step length.
    pub step_length_rel_rmse: Option<f64>,
    /// Mean predicted - observed step length, m.
    pub step_length_bias_m: Option<f64>,
    /// Swing-time RMSE, s (data sets that publish it).
    pub swing_time_rmse_s: Option<f64>,
    /// Swing-time RMSE relative to the mean observed swing time.
    pub swing_time_rel_rmse: Option<f64>,
    /// Mean predicted - observed swing time, s.
    pub swing_time_bias_s: Option<f64>,
}

/// One grid speed of a predicted curve: `(speed, Some((step length, cadence, swing time)))`,
/// `None` where the point is not optimal.
pub type CurvePoint = (f64, Option<(f64, f64, f64)>);

/// A predicted curve at consecutive grid speeds.
pub type Curve = [CurvePoint];

/// Linear interpolation of the curve at `speed`, if both neighbouring grid points are optimal.
pub fn interpolate(curve: &Curve, speed: f64) -> Option<(f64, f64, f64)> {
    let i = curve.iter().position(|p| p.0 >= speed - 1e-12)?;
    if (curve[i].0 - speed).abs() <= 1e-12 {
        return curve[i].1;
    }
    if i == 0 {
        return None;
    }
    let ((s0, a), (s1, b)) = ((curve[i - 1].0, curve[i - 1].1?), (curve[i].0, curve[i].1?));
    let w = (speed - s0) / (s1 - s0);
    Some((a.0 + w * (b.0 - a.0), a.1 + w * (b.1 - a.1), a.2 + w * (b.2 - a.2)))
}

/// Compares a predicted curve with a data set.
pub fn compare(curve: &Curve, data: &DataSet) -> Comparison {
    let (mut cad, mut len, mut sw) = (Vec::new(), Vec::new(), Vec::new());
    for o in &data.observations {
        if let Some((l, c, t)) = interpolate(curve, o.speed_m_s) {
            if let Some(ol) = o.step_length_m {
                len.push((l, ol));
            }
            cad.push((c, o.cadence_steps_min));
            if let Some(ts) = o.swing_time_s {
                sw.push((t, ts));
            }
        }
    }
    let (c, l, s) = (errors(&cad), errors(&len), errors(&sw));
    Comparison {
        observations: data.observations.len(),
        compared: cad.len(),
        cadence_rmse_steps_min: c.map(|e| e.rmse),
        cadence_rel_rmse: c.map(|e| e.rel_rmse),
        cadence_bias_steps_min: c.map(|e| e.bias),
        step_length_rmse_m: l.map(|e| e.rmse),
        step_length_rel_rmse: l.map(|e| e.rel_rmse),
        step_length_bias_m: l.map(|e| e.bias),
        swing_time_rmse_s: s.map(|e| e.rmse),
        swing_time_rel_rmse: s.map(|e| e.rel_rmse),
        swing_time_bias_s: s.map(|e| e.bias),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_data_parse_and_are_consistent() {
        let sets = data_sets();
        assert_eq!(sets[0].observations.len(), 132);
        // In the WBDS table step length is speed / step frequency: every row agrees within 3 %
        // (the published speeds are rounded to 0.01 m/s, the other columns are trial means).
        for o in &sets[0].observations {
            let implied = 60.0 * o.speed_m_s / o.cadence_steps_min;
            let l = o.step_length_m.unwrap();
            assert!((implied - l).abs() < 0.03 * l, "{o:?}");
        }
        assert_eq!(sets[1].observations[0].swing_time_s, Some(0.386));
        // Winter's swing: 21 samples over 0-100 % of the swing, the knee flexed most early on.
        let swing = winter_swing();
        assert_eq!(swing.len(), 21);
        assert_eq!((swing[0].0, swing[20].0), (0.0, 100.0));
        assert!((swing[0].2 - 43.85).abs() < 1e-9, "{:?}", swing[0]);
        // 22 young adults, numbered, 6 speeds each: the folds of the calibration's
        // cross-validation split them 11 and 11.
        let odd = sets[0]
            .observations
            .iter()
            .filter(|o| o.subject.is_some_and(|s| s % 2 == 1))
            .count();
        assert!(sets[0].observations.iter().all(|o| o.subject.is_some()));
        assert_eq!((odd, sets[0].observations.len() - odd), (66, 66));
    }

    #[test]
    fn metrics_of_a_known_offset() {
        // A prediction 10 steps/min above every observation: bias = RMSE = 10.
        let data = DataSet {
            name: "t".into(),
            label: "t".into(),
            citation: String::new(),
            csv: None,
            observations: vec![
                Observation {
                    subject: None,
                    speed_m_s: 1.0,
                    step_length_m: Some(0.6),
                    cadence_steps_min: 100.0,
                    swing_time_s: None,
                },
                Observation {
                    subject: None,
                    speed_m_s: 1.5,
                    step_length_m: Some(0.7),
                    cadence_steps_min: 120.0,
                    swing_time_s: None,
                },
            ],
        };
        let curve = vec![
            (0.5, Some((0.6, 90.0, 0.4))),
            (1.5, Some((0.7, 130.0, 0.4))),
            (2.0, None),
        ];
        let c = compare(&curve, &data);
        assert_eq!(c.compared, 2);
        assert!((c.cadence_bias_steps_min.unwrap() - 10.0).abs() < 1e-12);
        assert!((c.cadence_rmse_steps_min.unwrap() - 10.0).abs() < 1e-12);
        assert!((c.cadence_rel_rmse.unwrap() - 10.0 / 110.0).abs() < 1e-12);
        assert!(interpolate(&curve, 1.7).is_none(), "a failed neighbour leaves a gap");
    }
}
