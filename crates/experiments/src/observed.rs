//! Observed human gait data shipped in the repository (`data/observed/`, compiled in) and the
//! comparison of predictions with them: bias, RMSE and relative RMSE of cadence, step length and
//! swing time at the observed speeds, the prediction interpolated linearly in speed.

use serde::{Deserialize, Serialize};

/// One observed trial.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Observation {
    /// The subject's number in the data set, if it has a `subject` column.
    pub subject: Option<u32>,
    /// m/s.
    pub speed_m_s: f64,
    /// m.
    pub step_length_m: f64,
    /// steps/min.
    pub cadence_steps_min: f64,
    /// s, where published.
    pub swing_time_s: Option<f64>,
}

/// A data set with its citation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DataSet {
    /// Short name used in summaries.
    pub name: &'static str,
    /// The source to cite.
    pub citation: &'static str,
    /// The trials.
    pub observations: Vec<Observation>,
}

const WBDS: &str = include_str!("../../../data/observed/wbds_young_treadmill.csv");
const WINTER: &str = include_str!("../../../data/observed/winter_table_a1.csv");

/// Parses a CSV with a header naming `speed_m_s`, `step_length_m`, `cadence_steps_min` and
/// optionally `swing_time_s`; `#` lines are comments.
pub fn parse_csv(text: &str) -> Result<Vec<Observation>, String> {
    let mut lines = text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header: Vec<&str> = lines.next().ok_or("empty file")?.split(',').map(str::trim).collect();
    let col = |name: &str| header.iter().position(|h| *h == name);
    let (s, l, c) = (
        col("speed_m_s").ok_or("no speed_m_s column")?,
        col("step_length_m").ok_or("no step_length_m column")?,
        col("cadence_steps_min").ok_or("no cadence_steps_min column")?,
    );
    let sw = col("swing_time_s");
    let subject = col("subject");
    let mut out = Vec::new();
    for (i, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let num = |k: usize| -> Result<f64, String> {
            cells
                .get(k)
                .and_then(|x| x.parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or(format!("row {}: column {} is not a number", i + 1, header[k]))
        };
        // A subject column of labels (not numbers) just has no number to split folds by.
        let subject = subject.and_then(|k| cells.get(k)).and_then(|x| x.parse::<u32>().ok());
        out.push(Observation {
            subject,
            speed_m_s: num(s)?,
            step_length_m: num(l)?,
            cadence_steps_min: num(c)?,
            swing_time_s: sw.map(num).transpose()?,
        });
    }
    Ok(out)
}

/// The shipped data sets.
pub fn data_sets() -> Vec<DataSet> {
    vec![
        DataSet {
            name: "wbds_young_treadmill",
            citation: "Fukuchi CA, Fukuchi RK, Duarte M (2018) A public dataset of overground and treadmill walking kinematics and kinetics in healthy individuals. PeerJ 6:e4640 (young adults, treadmill, 6 speeds each)",
            observations: parse_csv(WBDS).expect("the shipped WBDS table parses (checked by a test)"),
        },
        DataSet {
            name: "winter_table_a1",
            citation: "Winter DA (2009) Biomechanics and Motor Control of Human Movement, 4th ed., Wiley, Appendix Table A.1 (one trial; derived from the raw markers)",
            observations: parse_csv(WINTER).expect("the shipped Winter table parses (checked by a test)"),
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
            len.push((l, o.step_length_m));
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
            assert!((implied - o.step_length_m).abs() < 0.03 * o.step_length_m, "{o:?}");
        }
        assert_eq!(sets[1].observations[0].swing_time_s, Some(0.386));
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
            name: "t",
            citation: "",
            observations: vec![
                Observation {
                    subject: None,
                    speed_m_s: 1.0,
                    step_length_m: 0.6,
                    cadence_steps_min: 100.0,
                    swing_time_s: None,
                },
                Observation {
                    subject: None,
                    speed_m_s: 1.5,
                    step_length_m: 0.7,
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
