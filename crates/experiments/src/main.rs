//! The `gait` command line.

use clap::{Parser, Subcommand};
use gait_experiments::error::GaitError;
use gait_experiments::{calibrate, fit, optimize, runfile, shoot, sweep, thesis};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "gait",
    version,
    about = "Energy-optimal walking gaits of the ballistic swing model"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve one swing (toe_off_deg, heel_strike_deg, swing_time_s) by shooting.
    Shoot {
        /// The run file (JSON).
        run: String,
        /// Print one JSON object instead of tables.
        #[arg(long)]
        json: bool,
    },
    /// Find the energy-optimal gait at one speed.
    Optimize {
        /// The run file (JSON).
        run: String,
        /// Walking speed, m/s (default: the run file's speed_m_s).
        #[arg(long)]
        speed: Option<f64>,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Optimise every (variant, speed) point of a run file, in parallel, and compare with data.
    Sweep {
        /// The run file (JSON) with speeds_m_s and optional variants.
        run: String,
        /// Output folder (summary.json, points.csv, points/, plots).
        #[arg(long)]
        out: String,
        /// Stop after computing this many new points (to test resumption).
        #[arg(long, hide = true)]
        stop_after: Option<usize>,
        /// Wall-clock limit per point and pass, s: a point past it is recorded as failed (results
        /// then depend on the machine's speed; by default there is no limit).
        #[arg(long)]
        point_time_limit: Option<f64>,
        /// Run only slice K of N (`K/N`, 1-based) of the variants; join the slices with `gait merge`.
        #[arg(long)]
        shard: Option<String>,
    },
    /// Rebuild the thesis's tables and figures and write REPORT.md beside them.
    Thesis {
        /// The free-pendulum run file (the thesis's example swing).
        #[arg(long, default_value = "experiments/thesis/free.json")]
        free: String,
        /// The improved-model run file (the same swing).
        #[arg(long, default_value = "experiments/thesis/improved.json")]
        improved: String,
        /// Output folder.
        #[arg(long, default_value = "results/thesis")]
        out: String,
    },
    /// Calibrate Kuo's swing-cost coefficient on observed cadence (the run file's `calibrate` block).
    Calibrate {
        /// The run file (JSON) with a `calibrate` block, one model and speeds_m_s.
        run: String,
        /// Output folder (kuo.json, calibration.svg; sweeps cached under work/).
        #[arg(long, default_value = "results/calibration")]
        out: String,
    },
    /// Identify k, b, c from a measured swing (the run file's `fit` block).
    Fit {
        /// The run file (JSON) with a `fit` block.
        run: String,
        /// The measured swing CSV (default: the fit block's `swing`).
        #[arg(long)]
        swing: Option<String>,
        /// Output folder (fit.json, fit.svg).
        #[arg(long, default_value = "results/fit")]
        out: String,
    },
    /// Join the summaries of sharded sweeps into one result set, as the unsharded sweep writes it.
    Merge {
        /// The shards' output folders.
        #[arg(required = true)]
        dirs: Vec<String>,
        /// Output folder of the merged result.
        #[arg(long)]
        out: String,
    },
}

/// Parses `K/N` with 1 <= K <= N.
fn shard(text: &str) -> Result<(usize, usize), GaitError> {
    let bad = || GaitError::field("--shard", format!("`{text}`: write K/N with 1 <= K <= N"));
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

fn json<T: serde::Serialize>(value: &T) -> Result<String, GaitError> {
    serde_json::to_string_pretty(value).map_err(|e| GaitError::field("output", e.to_string()))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result =
        match cli.command {
            Command::Shoot { run, json: as_json } => runfile::load(&run).and_then(|l| shoot::run(&l)).and_then(|r| {
                if as_json {
                    json(&r)
                } else {
                    Ok(shoot::render(&r))
                }
            }),
            Command::Optimize {
                run,
                speed,
                json: as_json,
            } => runfile::load(&run)
                .and_then(|l| optimize::run(&l, speed))
                .and_then(|r| {
                    if as_json {
                        json(&r)
                    } else {
                        Ok(optimize::render(&r.optimum))
                    }
                }),
            Command::Sweep {
                run,
                out,
                stop_after,
                point_time_limit,
                shard: slice,
            } => runfile::load(&run).and_then(|l| {
                let slice = slice.as_deref().map(shard).transpose()?;
                if let Some(t) = point_time_limit {
                    if !(t.is_finite() && t > 0.0 && t <= 1e7) {
                        return Err(GaitError::field(
                            "--point-time-limit",
                            format!("{t} must be a number of seconds in (0, 1e7]"),
                        ));
                    }
                }
                let options = sweep::SweepOptions {
                    stop_after,
                    point_time_limit_s: point_time_limit,
                    shard: slice,
                    skip_figures: false,
                };
                let summary = sweep::run(&l, std::path::Path::new(&out), &options)?;
                Ok(format!(
                    "{}\nwrote {out}/summary.json and {out}/points.csv",
                    summary.render()
                ))
            }),
            Command::Thesis { free, improved, out } => runfile::load(&free).and_then(|f| {
                let i = runfile::load(&improved)?;
                let r = thesis::run(&f, &i, std::path::Path::new(&out))?;
                let verdicts: Vec<String> = r
                    .claims
                    .iter()
                    .map(|c| format!("  {:<22} {}", c.key, if c.holds { "holds" } else { "does not hold" }))
                    .collect();
                Ok(format!(
                    "{}\nwrote {out}/REPORT.md and {} figures",
                    verdicts.join("\n"),
                    r.figures.len()
                ))
            }),
            Command::Calibrate { run, out } => runfile::load(&run).and_then(|l| {
                let r = calibrate::run(&l, std::path::Path::new(&out))?;
                let rel = |v: &serde_json::Value| v.as_f64().map_or("-".to_string(), |x| format!("{x:.4}"));
                let mut text =
                    format!(
                "kuo_coefficient {} (cadence relative RMSE {} on {} observations of {}; without the term {}{})\n",
                r["kuo_coefficient"],
                rel(&r["cadence_rel_rmse"]),
                r["compared"],
                r["data"].as_str().unwrap_or_default(),
                rel(&r["without_kuo_term"]["cadence_rel_rmse"]),
                if r["at_bound"].as_bool() == Some(true) { "; at the end of the range" } else { "" }
            );
                for fold in r["cross_validation"].as_array().into_iter().flatten() {
                    text += &format!(
                        "  calibrated on the {}: c = {}, held-out error {} on the {} (without the term {})\n",
                        fold["calibrated_on"].as_str().unwrap_or_default(),
                        fold["kuo_coefficient"],
                        rel(&fold["held_out"]["cadence_rel_rmse"]),
                        fold["judged_on"].as_str().unwrap_or_default(),
                        rel(&fold["held_out_without_kuo_term"]["cadence_rel_rmse"]),
                    );
                }
                Ok(text + &format!("wrote {out}/kuo.json and {out}/calibration.svg"))
            }),
            Command::Fit { run, swing, out } => runfile::load(&run)
                .and_then(|l| fit::run(&l, swing.as_deref(), std::path::Path::new(&out)))
                .and_then(|r| json(&r)),
            Command::Merge { dirs, out } => {
                let dirs: Vec<std::path::PathBuf> = dirs.iter().map(std::path::PathBuf::from).collect();
                sweep::merge(&dirs, std::path::Path::new(&out)).map(|summary| {
                    format!(
                        "{}\nmerged {} shards into {out}/summary.json",
                        summary.render(),
                        dirs.len()
                    )
                })
            }
        };
    match result {
        Ok(text) => {
            println!("{}", text.trim_end());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
