//! `gait thesis`: the thesis's tables and figures that this model can produce, rebuilt from
//! `experiments/thesis/{free,improved}.json`, with `REPORT.md` setting them beside the thesis's
//! claims. Every verdict in the report is computed here, so the report cannot drift from the code.

use crate::error::GaitError;
use crate::output::{write_atomic, write_json};
use crate::plot::{self, Curve};
use crate::provenance::Provenance;
use crate::runfile::{deg_vec, Loaded, RunFile};
use crate::shoot;
use gait_model::dynamics::{Flow, SwingState};
use gait_model::energy::Ledger;
use gait_model::impact::HeelStrike;
use gait_model::integrate::integrate;
use gait_model::shooting::{shoot as newton, Boundary, CreepSettings, Trajectory};
use gait_model::step::{solve_step, Step};
use gait_model::walker::{SwingParameters, Walker};
use serde::Serialize;
use serde_json::json;
use std::path::Path;

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// One of the thesis's claims, checked against this model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Claim {
    /// Short key.
    pub key: &'static str,
    /// The claim as the thesis makes it.
    pub claim: &'static str,
    /// Whether it holds here.
    pub holds: bool,
    /// The numbers that decide it.
    pub evidence: String,
}

/// A swing's shank motion: its peak angular rate (the "kick") and how far its angle strays
/// beyond the straight path from toe-off to heel strike.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Shape {
    /// Peak shank angular rate over the swing, deg/s.
    pub kick_deg_s: f64,
    /// `max sigma - min sigma - |sigma(T) - sigma(0)|`, deg: 0 for a shank that swings
    /// monotonically from toe-off to heel strike, the flattest curve possible.
    pub excess_range_deg: f64,
}

/// Everything `make thesis` computes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ThesisResults {
    /// Shank shapes with the anti-gravity factor on all limbs, `(k, shape)`.
    pub k_all: Vec<(f64, Option<Shape>)>,
    /// Shank shapes with k = 0.6 on one limb at a time, `(limb, shape)`.
    pub k_one_limb: Vec<(String, Option<Shape>)>,
    /// Shank shapes against knee friction c (N m s/rad).
    pub knee_friction: Vec<(f64, Option<Shape>)>,
    /// Shank shapes against hip friction b (N m s/rad).
    pub hip_friction: Vec<(f64, Option<Shape>)>,
    /// Ledgers of the free and improved swings (Table 3).
    pub ledger_free: Ledger,
    /// Improved model's ledger.
    pub ledger_improved: Ledger,
    /// Heel-strike models on both swings: `(swing, model, loss J, hip speed after m/s)`.
    pub heel_strike_models: Vec<(String, String, f64, f64)>,
    /// The claims and verdicts.
    pub claims: Vec<Claim>,
    /// Figures written.
    pub figures: Vec<String>,
}

fn shape(step: &Step) -> Shape {
    let t_end = step.shot.trajectory.duration();
    let samples: Vec<(f64, f64)> = (0..=400)
        .filter_map(|k| {
            let (q, v, _) = step.shot.trajectory.at(t_end * k as f64 / 400.0)?;
            Some((q[2] * DEG, v[2] * DEG))
        })
        .collect();
    let max = samples.iter().map(|s| s.0).fold(f64::NEG_INFINITY, f64::max);
    let min = samples.iter().map(|s| s.0).fold(f64::INFINITY, f64::min);
    let kick = samples.iter().map(|s| s.1.abs()).fold(0.0, f64::max);
    Shape {
        kick_deg_s: kick,
        excess_range_deg: max
            - min
            - (samples.last().map_or(0.0, |s| s.0) - samples.first().map_or(0.0, |s| s.0)).abs(),
    }
}

fn angle_curves(label: &str, traj: &Trajectory<3>, which: &[usize]) -> Vec<Curve> {
    let names = ["theta", "phi", "sigma"];
    let t_end = traj.duration();
    which
        .iter()
        .map(|&j| Curve {
            label: format!("{label} {}", names[j]),
            runs: vec![(0..=120)
                .filter_map(|k| {
                    let t = t_end * k as f64 / 120.0;
                    Some((t, traj.at(t)?.0[j] * DEG))
                })
                .collect()],
        })
        .collect()
}

/// The swing of `run` with `params`, solved from the constant-rate guess (creeping if needed).
fn swing(run: &RunFile, params: SwingParameters) -> Result<(Walker, Step), GaitError> {
    let walker = Walker::new(run.body()?, params)?;
    let b = boundary(run)?;
    let step = solve_step(
        &walker,
        &b,
        run.heel_strike,
        &b.straight_guess(),
        &run.shooting_settings()?,
        &CreepSettings::default(),
    )?;
    Ok((walker, step))
}

fn boundary(run: &RunFile) -> Result<Boundary<3>, GaitError> {
    let missing = |f: &str| GaitError::field(f, "required by `gait thesis`");
    Ok(Boundary {
        start: deg_vec(run.toe_off_deg.ok_or_else(|| missing("toe_off_deg"))?),
        target: deg_vec(run.heel_strike_deg.ok_or_else(|| missing("heel_strike_deg"))?),
        duration: run.swing_time_s.ok_or_else(|| missing("swing_time_s"))?,
    })
}

/// Rebuilds the thesis's results into `out` (`REPORT.md`, `results.json`, figures).
pub fn run(free: &Loaded, improved: &Loaded, out: &Path) -> Result<ThesisResults, GaitError> {
    std::fs::create_dir_all(out).map_err(|e| GaitError::io(out, e))?;
    let (fr, ir) = (&free.run, &improved.run);
    let base = fr.parameters();
    let settings = fr.shooting_settings()?;
    let b = boundary(fr)?;
    let mut figures = Vec::new();
    let mut chart = |file: &str, title: &str, x: &str, y: &str, curves: &[Curve]| -> Result<(), GaitError> {
        plot::line_chart(&out.join(file), title, x, y, curves, &[])?;
        figures.push(file.to_string());
        Ok(())
    };

    // Table 1 and Figure 4: Newton from the constant-rate guess at the creeping start, 0.25 s.
    let walker = Walker::new(fr.body()?, base)?;
    let b25 = Boundary {
        duration: CreepSettings::default().start_s,
        ..b
    };
    let shot = newton(&walker.swing, &b25, &b25.straight_guess(), &settings)?;
    let mut curves = Vec::new();
    for (i, it) in shot.log.iter().enumerate() {
        let traj = Trajectory::simulate(
            &walker.swing,
            &b25.start,
            &it.initial_rates,
            b25.duration,
            &settings.integrator,
        )?;
        curves.extend(angle_curves(&format!("shot {i}"), &traj, &[1, 2]));
    }
    chart(
        "fig4_shots.svg",
        "Figure 4: thigh and shank angles of each shot (free model, T = 0.25 s)",
        "time (s)",
        "angle (deg)",
        &curves,
    )?;
    let table1 = shoot::table1(&shoot::rows(&shot));

    // Table 2 and Figure 7: creeping to 0.40 s; Table 3 from the same swing.
    let free_report = shoot::run(free)?;
    let (_, free_step) = swing(fr, base)?;
    let mut curves = Vec::new();
    for c in &free_report.creeping {
        let traj = Trajectory::simulate(
            &walker.swing,
            &b.start,
            &deg_vec(c.initial_rates_deg_s),
            c.swing_time_s,
            &settings.integrator,
        )?;
        curves.extend(angle_curves(&format!("T = {:.3} s", c.swing_time_s), &traj, &[2]));
    }
    chart(
        "fig7_creeping.svg",
        "Figure 7: shank angle at each creeping step (free model)",
        "time (s)",
        "shank angle (deg)",
        &curves,
    )?;

    // Figure 5: a converged swing that is not a gait (the foot passes below the ground).
    let t_end = free_step.shot.trajectory.duration();
    let heights: Vec<(f64, f64, f64)> = (0..=200)
        .filter_map(|k| {
            let t = t_end * k as f64 / 200.0;
            let lm = walker.landmarks(&free_step.shot.trajectory.at(t)?.0);
            Some((t, lm.toe.y, lm.sole.y))
        })
        .collect();
    let lowest = heights.iter().map(|h| h.1.min(h.2)).fold(f64::INFINITY, f64::min);
    chart(
        "fig5_infeasible.svg",
        "Figure 5: the converged free swing at 0.40 s puts the foot below the ground",
        "time (s)",
        "height above ground (m)",
        &[
            Curve {
                label: "toe".into(),
                runs: vec![heights.iter().map(|h| (h.0, h.1)).collect()],
            },
            Curve {
                label: "sole".into(),
                runs: vec![heights.iter().map(|h| (h.0, h.2)).collect()],
            },
            Curve {
                label: "ground".into(),
                runs: vec![vec![(0.0, 0.0), (t_end, 0.0)]],
            },
        ],
    )?;

    // Figure 6: a blow-up, caught: rates ten times too large, integrated for 2 s.
    let mut knots = Vec::new();
    let flow = Flow {
        swing: &walker.swing,
        variational: false,
    };
    let wild = free_step.shot.initial_rates * 12.0;
    let blow = integrate(
        &flow,
        &settings.integrator,
        0.0,
        SwingState::start(b.start, wild),
        2.0,
        Some(&mut knots),
    );
    let blow_error = match &blow {
        Err(e) => e.to_string(),
        Ok(_) => "no blow-up within 2 s".to_string(),
    };
    let runs = |j: usize| vec![knots.iter().map(|k| (k.t, k.x.q[j] * DEG)).collect::<Vec<_>>()];
    chart(
        "fig6_blowup.svg",
        "Figure 6: a swing from rates 12 times the solution's, stopped where it blows up",
        "time (s)",
        "angle (deg)",
        &[
            Curve {
                label: "theta".into(),
                runs: runs(0),
            },
            Curve {
                label: "phi".into(),
                runs: runs(1),
            },
            Curve {
                label: "sigma".into(),
                runs: runs(2),
            },
        ],
    )?;

    // Figures 8-11: anti-gravity and friction against the shank's swing.
    let with = |k: [f64; 3], b: f64, c: f64| SwingParameters {
        anti_gravity: k,
        hip_friction: b,
        knee_friction: c,
        ..base
    };
    let mut family =
        |file: &str, title: &str, cases: Vec<(String, SwingParameters)>| -> Result<Vec<Option<Shape>>, GaitError> {
            let mut curves = Vec::new();
            let mut shapes = Vec::new();
            for (label, p) in cases {
                match swing(fr, p) {
                    Ok((_, step)) => {
                        curves.extend(angle_curves(&label, &step.shot.trajectory, &[2]));
                        shapes.push(Some(shape(&step)));
                    }
                    Err(_) => shapes.push(None),
                }
            }
            chart(file, title, "time (s)", "shank angle (deg)", &curves)?;
            Ok(shapes)
        };
    let ks = [0.0, 0.2, 0.4, 0.6, 0.8];
    let k_all: Vec<(f64, Option<Shape>)> = ks
        .iter()
        .copied()
        .zip(family(
            "fig8_k_all_limbs.svg",
            "Figure 8: anti-gravity k on all limbs",
            ks.iter()
                .map(|&k| (format!("k = {k}"), with([k; 3], 0.0, 0.0)))
                .collect(),
        )?)
        .collect();
    let limbs = ["none", "stance", "thigh", "shank"];
    let limb_cases = limbs
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let mut k = [0.0; 3];
            if i > 0 {
                k[i - 1] = 0.6;
            }
            (format!("k = 0.6 on {l}"), with(k, 0.0, 0.0))
        })
        .collect();
    let k_one_limb: Vec<(String, Option<Shape>)> = limbs
        .iter()
        .map(|l| l.to_string())
        .zip(family(
            "fig9_k_one_limb.svg",
            "Figure 9: anti-gravity k = 0.6 on one limb at a time",
            limb_cases,
        )?)
        .collect();
    let cs = [0.0, 0.015, 0.03, 0.06];
    let knee_friction: Vec<(f64, Option<Shape>)> = cs
        .iter()
        .copied()
        .zip(family(
            "fig10_knee_friction.svg",
            "Figure 10: knee friction c",
            cs.iter()
                .map(|&c| (format!("c = {c}"), with([0.0; 3], 0.0, c)))
                .collect(),
        )?)
        .collect();
    let bs = [0.0, 0.02, 0.04, 0.08];
    let hip_friction: Vec<(f64, Option<Shape>)> = bs
        .iter()
        .copied()
        .zip(family(
            "fig11_hip_friction.svg",
            "Figure 11: hip friction b",
            bs.iter()
                .map(|&b| (format!("b = {b}"), with([0.0; 3], b, 0.0)))
                .collect(),
        )?)
        .collect();

    // Figures 13, 14 and Table 3: the free pendulum against the improved model.
    let (iw, improved_step) = swing(ir, ir.parameters())?;
    let mut curves = angle_curves("free", &free_step.shot.trajectory, &[0, 1, 2]);
    curves.extend(angle_curves("improved", &improved_step.shot.trajectory, &[0, 1, 2]));
    chart(
        "fig13_14_free_vs_improved.svg",
        "Figures 13 and 14: free pendulum against the improved model",
        "time (s)",
        "angle (deg)",
        &curves,
    )?;

    // Figure 15: where the energy goes, as pie charts of the losses.
    let pie = |l: &Ledger| {
        (
            vec![l.heel_strike, l.knee_lock, l.friction],
            vec![
                "heel strike".to_string(),
                "knee lock".to_string(),
                "friction".to_string(),
            ],
        )
    };
    let (fs, fl) = pie(&free_step.ledger);
    let (is, il) = pie(&improved_step.ledger);
    plot::pie_figure(
        &out.join("fig15_losses.svg"),
        "Figure 15: the losses of one step",
        &[
            (format!("free pendulum, {:.1} J", free_step.ledger.total_loss), fs, fl),
            (
                format!("improved model, {:.1} J", improved_step.ledger.total_loss),
                is,
                il,
            ),
        ],
    )?;
    figures.push("fig15_losses.svg".to_string());

    // The heel-strike models on both swings.
    let mut heel_strike_models = Vec::new();
    for (name, w, step) in [("free", &walker, &free_step), ("improved", &iw, &improved_step)] {
        for model in [
            HeelStrike::Transfer,
            HeelStrike::DoubleSupport,
            HeelStrike::ThesisEuclidean,
        ] {
            let ev = w.heel_strike(model, &step.shot.end.q, &step.knee_lock.after)?;
            heel_strike_models.push((
                name.to_string(),
                model.name().to_string(),
                ev.loss,
                ev.after[0].hypot(ev.after[1]),
            ));
        }
    }

    let claims = claims(&k_all, &k_one_limb, &free_step, &improved_step, &heel_strike_models);
    let results = ThesisResults {
        k_all,
        k_one_limb,
        knee_friction,
        hip_friction,
        ledger_free: free_step.ledger,
        ledger_improved: improved_step.ledger,
        heel_strike_models,
        claims,
        figures,
    };
    let report = render(&results, &table1, &free_report, lowest, &blow_error);
    write_atomic(&out.join("REPORT.md"), &report)?;
    let record = json!({"provenance": [Provenance::new("thesis", free), Provenance::new("thesis", improved)], "results": results});
    write_json(&out.join("results.json"), &record)?;
    Ok(results)
}

fn claims(
    k_all: &[(f64, Option<Shape>)],
    k_one_limb: &[(String, Option<Shape>)],
    free: &Step,
    improved: &Step,
    heel: &[(String, String, f64, f64)],
) -> Vec<Claim> {
    let (sf, si) = (shape(free), shape(improved));
    let mut out = vec![Claim {
        key: "shank_kick",
        claim: "Without muscle activity and friction the shank kicks hard; the improved model tames it.",
        holds: sf.kick_deg_s > si.kick_deg_s,
        evidence: format!(
            "peak shank rate {:.0} deg/s free vs {:.0} deg/s improved; shank strays {:.1} vs {:.1} deg beyond its straight path",
            sf.kick_deg_s, si.kick_deg_s, sf.excess_range_deg, si.excess_range_deg
        ),
    }];
    let excess: Vec<f64> = k_all
        .iter()
        .filter_map(|(_, s)| s.map(|s| s.excess_range_deg))
        .collect();
    out.push(Claim {
        key: "k_flattens",
        claim: "More anti-gravity k gives a flatter shank curve.",
        holds: excess.len() == k_all.len()
            && excess.windows(2).all(|w| w[1] <= w[0] + 1e-6)
            && excess.last() < excess.first(),
        evidence: format!(
            "the shank strays {} deg beyond its straight path for k = {} on all limbs",
            excess.iter().map(|r| format!("{r:.2}")).collect::<Vec<_>>().join(", "),
            k_all.iter().map(|(k, _)| format!("{k}")).collect::<Vec<_>>().join(", ")
        ),
    });
    let excess_of = |limb: &str| {
        k_one_limb
            .iter()
            .find(|(l, _)| l == limb)
            .and_then(|(_, s)| s.map(|s| s.excess_range_deg))
    };
    let cases = ["none", "stance", "thigh", "shank"].map(excess_of);
    let text = cases
        .iter()
        .map(|c| c.map_or("no solution".to_string(), |v| format!("{v:.2}")))
        .collect::<Vec<_>>()
        .join(" / ");
    out.push(Claim {
        key: "shank_k_tames",
        claim: "k on the shank is the one that tames the kick.",
        holds: matches!(cases, [Some(n), Some(a), Some(t), Some(s)] if s < n && s < a && s < t),
        evidence: format!(
            "the shank strays {text} deg beyond its straight path with k = 0.6 on none / stance / thigh / shank"
        ),
    });
    let dominant = |l: &Ledger| l.heel_strike > l.knee_lock.max(l.friction);
    out.push(Claim {
        key: "heel_strike_dominant",
        claim: "The heel-strike loss is the dominant loss.",
        holds: dominant(&free.ledger) && dominant(&improved.ledger),
        evidence: format!(
            "heel strike {:.2} J vs knee lock {:.2} J, friction {:.3} J (free); {:.2} vs {:.2}, {:.3} J (improved)",
            free.ledger.heel_strike,
            free.ledger.knee_lock,
            free.ledger.friction,
            improved.ledger.heel_strike,
            improved.ledger.knee_lock,
            improved.ledger.friction
        ),
    });
    let launch = improved.ledger.swing_launch;
    out.push(Claim {
        key: "initial_energy_9J",
        claim: "About 9 J is supplied at the beginning of the swing phase (Table 3).",
        holds: (launch - 9.0).abs() <= 0.4 * 9.0,
        evidence: format!(
            "swing-leg kinetic energy relative to the hip at toe-off (the launch energy) {:.2} J improved, {:.2} J free (within 40 % of 9 J counts); in the ground frame {:.2} J; whole body {:.1} J",
            launch, free.ledger.swing_launch, improved.ledger.swing_leg_initial_kinetic, improved.ledger.initial_kinetic
        ),
    });
    let euclid = heel.iter().filter(|h| h.1 == "thesis-euclidean").map(|h| h.2);
    let physical = heel.iter().filter(|h| h.1 == "double-support").map(|h| h.2);
    let diffs: Vec<f64> = euclid.zip(physical).map(|(e, p)| e - p).collect();
    out.push(Claim {
        key: "euclidean_projection",
        claim: "The thesis's Euclidean heel-strike projection gives the impact loss (Appendix D).",
        holds: diffs.iter().all(|d| d.abs() < 1e-6),
        evidence: format!(
            "Euclidean minus mass-weighted projection of the same double-support constraints: {} J (free, improved)",
            diffs.iter().map(|d| format!("{d:+.2}")).collect::<Vec<_>>().join(", ")
        ),
    });
    out
}

fn render(r: &ThesisResults, table1: &str, free: &shoot::ShootReport, lowest: f64, blow: &str) -> String {
    let mut s = String::from("# The thesis's results under this model\n\n");
    s += "Rebuilt by `make thesis` from `experiments/thesis/free.json` and `improved.json` (the thesis's example swing: toe-off (10, -9.4, -55) deg, heel strike (-22.02, 22.02, 22.02) deg; Dempster/Winter body of 1.75 m and 70 kg; shooting tolerance 1e-10 rad). Every number and verdict below is computed by `crates/experiments/src/thesis.rs`; a test checks the verdicts against the computed values.\n\n";
    s += "**About the thesis's own numbers.** The thesis's tables are not in this repository; the numbers it quotes that `docs/MODEL.md` records are the example's angles, the 0.25-0.40 s creeping range, the improved model's k and friction values and the about 9 J of Table 3. Elsewhere the comparison is with the thesis's claims. Our numbers differ from the thesis's for three stated reasons: the body (Dempster/Winter scaling of 1.75 m, 70 kg; the thesis's own segment data are not given here), the impacts (the floating-base plastic projection of MODEL.md section 5, which includes the ground's impulse and never creates energy, where the thesis uses momentum conservation and a Euclidean projection), and the exact mass matrix with inertias (MODEL.md section 2).\n\n";
    s += "## Claims\n\n| claim | holds here | evidence |\n|---|---|---|\n";
    for c in &r.claims {
        s += &format!(
            "| {} | **{}** | {} |\n",
            c.claim,
            if c.holds { "yes" } else { "no" },
            c.evidence
        );
    }
    s += "\n## Table 1: shooting iterations (free model, T = 0.25 s, constant-rate guess)\n\n```\n";
    s += table1;
    s += "```\n\n![Figure 4](fig4_shots.svg)\n\n";
    s += "## Table 2: creeping in swing time (free model, to 0.40 s)\n\nPlain Newton from the constant-rate guess fails at 0.40 s; creeping from 0.25 s reaches it.\n\n| T (s) | initial rates (deg/s) | Newton iterations |\n|---|---|---|\n";
    for c in &free.creeping {
        let v = c.initial_rates_deg_s;
        s += &format!(
            "| {:.3} | {:.2}, {:.2}, {:.2} | {} |\n",
            c.swing_time_s, v[0], v[1], v[2], c.newton_iterations
        );
    }
    s += "\n![Figure 7](fig7_creeping.svg)\n\n";
    s += &format!("## Figures 5 and 6: an infeasible solution and a blow-up\n\nThe converged free swing at 0.40 s is a solution of the boundary value problem but not a gait: its foot reaches {lowest:.4} m relative to the ground. ");
    s += &format!("Integrating from rates twelve times the solution's ends in an error value, not a panic: \"{blow}\".\n\n![Figure 5](fig5_infeasible.svg)\n\n![Figure 6](fig6_blowup.svg)\n\n");
    let shapes = |rows: Vec<(String, Option<Shape>)>| {
        let mut t = String::from(
            "| case | peak shank rate (deg/s) | shank strays beyond its straight path (deg) |\n|---|---|---|\n",
        );
        for (c, sh) in rows {
            match sh {
                Some(sh) => t += &format!("| {c} | {:.0} | {:.2} |\n", sh.kick_deg_s, sh.excess_range_deg),
                None => t += &format!("| {c} | no solution | - |\n"),
            }
        }
        t
    };
    s += "## Figures 8 and 9: anti-gravity k (free of friction)\n\n";
    s += &shapes(
        r.k_all
            .iter()
            .map(|(k, sh)| (format!("k = {k} on all limbs"), *sh))
            .collect(),
    );
    s += "\n";
    s += &shapes(
        r.k_one_limb
            .iter()
            .map(|(l, sh)| (format!("k = 0.6 on {l}"), *sh))
            .collect(),
    );
    s += "\n![Figure 8](fig8_k_all_limbs.svg)\n\n![Figure 9](fig9_k_one_limb.svg)\n\n";
    s += "## Figures 10 and 11: knee and hip friction (no muscle activity)\n\n";
    s += &shapes(
        r.knee_friction
            .iter()
            .map(|(c, sh)| (format!("c = {c} N m s/rad"), *sh))
            .collect(),
    );
    s += "\n";
    s += &shapes(
        r.hip_friction
            .iter()
            .map(|(b, sh)| (format!("b = {b} N m s/rad"), *sh))
            .collect(),
    );
    s += "\n![Figure 10](fig10_knee_friction.svg)\n\n![Figure 11](fig11_hip_friction.svg)\n\n";
    s += "## Figures 13, 14, Table 3 and Figure 15: free pendulum against the improved model\n\n![Figures 13 and 14](fig13_14_free_vs_improved.svg)\n\nTable 3 (J):\n\n| energy | free | improved |\n|---|---|---|\n";
    let (f, i) = (&r.ledger_free, &r.ledger_improved);
    for (name, a, b) in [
        (
            "swing-leg kinetic energy at toe-off",
            f.swing_leg_initial_kinetic,
            i.swing_leg_initial_kinetic,
        ),
        ("swing launch (relative to the hip)", f.swing_launch, i.swing_launch),
        (
            "whole-body kinetic energy at toe-off",
            f.initial_kinetic,
            i.initial_kinetic,
        ),
        ("friction loss", f.friction, i.friction),
        ("knee-lock loss", f.knee_lock, i.knee_lock),
        ("heel-strike loss (transfer)", f.heel_strike, i.heel_strike),
        ("total loss", f.total_loss, i.total_loss),
        ("muscle (anti-gravity) work", f.muscle_work, i.muscle_work),
        ("ledger closure", f.closure, i.closure),
    ] {
        s += &format!("| {name} | {a:.4} | {b:.4} |\n");
    }
    s += "\nShares of the total loss (Figure 15): ";
    for (label, l) in [("free", f), ("improved", i)] {
        let t = l.total_loss;
        s += &format!(
            "{label}: heel strike {:.0} %, knee lock {:.0} %, friction {:.1} %. ",
            100.0 * l.heel_strike / t,
            100.0 * l.knee_lock / t,
            100.0 * l.friction / t
        );
    }
    s += "\n\n![Figure 15](fig15_losses.svg)\n\n## The three heel-strike models on the same swings\n\n| swing | model | loss (J) | hip speed after (m/s) |\n|---|---|---|---|\n";
    for (swing, model, loss, hip) in &r.heel_strike_models {
        s += &format!("| {swing} | {model} | {loss:.3} | {hip:.4} |\n");
    }
    s += "\n`double-support` stops the hip (both straight legs pinned); `thesis-euclidean` projects the same constraints in the Euclidean metric, so its loss differs from the mass-weighted projection's and is not coordinate invariant (and can be negative: see the model's tests).\n";
    s
}
