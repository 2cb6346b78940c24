//! One function per table and figure of the thesis that this model rebuilds.

use super::published::{self, CreepRates};
use super::{angle_curves, boundary, shape, swing, Charts, Published, Shape, DEG};
use crate::error::GaitError;
use crate::plot::{self, Curve};
use crate::runfile::{deg_vec, RunFile};
use crate::shoot;
use gait_model::dynamics::{Flow, SwingState};
use gait_model::energy::Ledger;
use gait_model::impact::HeelStrike;
use gait_model::integrate::integrate;
use gait_model::shooting::{shoot as newton, Boundary, CreepSettings, Trajectory};
use gait_model::step::Step;
use gait_model::walker::{SwingParameters, Walker};

/// Table 1 and Figure 4: Newton from the constant-rate guess at the creeping start, 0.25 s
/// (free model). Returns the table as text.
pub fn table1_and_figure4(charts: &mut Charts, run: &RunFile, walker: &Walker) -> Result<String, GaitError> {
    let settings = run.shooting_settings()?;
    let b25 = Boundary {
        duration: CreepSettings::default().start_s,
        ..boundary(run)?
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
    charts.line(
        "fig4_shots.svg",
        "Figure 4: thigh and shank angles of each shot (free model, T = 0.25 s)",
        "time (s)",
        "angle (deg)",
        &curves,
    )?;
    Ok(shoot::table1(&shoot::rows(&shot)))
}

/// Figure 7: the shank angle at each creeping step to 0.40 s (free model).
pub fn figure7_creeping(
    charts: &mut Charts,
    run: &RunFile,
    walker: &Walker,
    free: &shoot::ShootReport,
) -> Result<(), GaitError> {
    let settings = run.shooting_settings()?;
    let b = boundary(run)?;
    let mut curves = Vec::new();
    for c in &free.creeping {
        let rates = deg_vec(c.initial_rates_deg_s);
        let traj = Trajectory::simulate(&walker.swing, &b.start, &rates, c.swing_time_s, &settings.integrator)?;
        curves.extend(angle_curves(&format!("T = {:.3} s", c.swing_time_s), &traj, &[2]));
    }
    charts.line(
        "fig7_creeping.svg",
        "Figure 7: shank angle at each creeping step (free model)",
        "time (s)",
        "shank angle (deg)",
        &curves,
    )
}

/// Figure 5: a converged swing that is not a gait (the foot passes below the ground). Returns
/// the lowest toe or sole height, m.
pub fn figure5_infeasible(charts: &mut Charts, walker: &Walker, free: &Step) -> Result<f64, GaitError> {
    let t_end = free.shot.trajectory.duration();
    let heights: Vec<(f64, f64, f64)> = (0..=200)
        .filter_map(|k| {
            let t = t_end * k as f64 / 200.0;
            let lm = walker.landmarks(&free.shot.trajectory.at(t)?.0);
            Some((t, lm.toe.y, lm.sole.y))
        })
        .collect();
    let lowest = heights.iter().map(|h| h.1.min(h.2)).fold(f64::INFINITY, f64::min);
    charts.line(
        "fig5_infeasible.svg",
        "Figure 5: the converged free swing at 0.40 s puts the foot below the ground",
        "time (s)",
        "height above ground (m)",
        &[
            Curve {
                label: "toe".into(),
                style: None,
                runs: vec![heights.iter().map(|h| (h.0, h.1)).collect()],
            },
            Curve {
                label: "sole".into(),
                style: None,
                runs: vec![heights.iter().map(|h| (h.0, h.2)).collect()],
            },
            Curve {
                label: "ground".into(),
                style: None,
                runs: vec![vec![(0.0, 0.0), (t_end, 0.0)]],
            },
        ],
    )?;
    Ok(lowest)
}

/// Figure 6: a blow-up, caught: rates twelve times the solution's, integrated for 2 s. Returns
/// the integrator's error (or that there was none).
pub fn figure6_blowup(charts: &mut Charts, run: &RunFile, walker: &Walker, free: &Step) -> Result<String, GaitError> {
    let settings = run.shooting_settings()?;
    let mut knots = Vec::new();
    let flow = Flow {
        swing: &walker.swing,
        variational: false,
    };
    let wild = free.shot.initial_rates * 12.0;
    let start = SwingState::start(boundary(run)?.start, wild);
    let blow = integrate(&flow, &settings.integrator, 0.0, start, 2.0, Some(&mut knots));
    let error = match &blow {
        Err(e) => e.to_string(),
        Ok(_) => "no blow-up within 2 s".to_string(),
    };
    let curve = |label: &str, j: usize| Curve {
        label: label.into(),
        style: None,
        runs: vec![knots.iter().map(|k| (k.t, k.x.q[j] * DEG)).collect()],
    };
    charts.line(
        "fig6_blowup.svg",
        "Figure 6: a swing from rates 12 times the solution's, stopped where it blows up",
        "time (s)",
        "angle (deg)",
        &[curve("theta", 0), curve("phi", 1), curve("sigma", 2)],
    )?;
    Ok(error)
}

/// The shank shapes of Figures 8-11.
pub struct Families {
    /// `(k, shape)` with k on all limbs (Figure 8).
    pub k_all: Vec<(f64, Option<Shape>)>,
    /// `(limb, shape)` with k = 0.6 on one limb (Figure 9).
    pub k_one_limb: Vec<(String, Option<Shape>)>,
    /// `(c, shape)` (Figure 10).
    pub knee_friction: Vec<(f64, Option<Shape>)>,
    /// `(b, shape)` (Figure 11).
    pub hip_friction: Vec<(f64, Option<Shape>)>,
}

/// One figure of shank angles, one curve per case; the cases' shapes (`None`: no solution).
fn shank_family(
    charts: &mut Charts,
    run: &RunFile,
    file: &str,
    title: &str,
    cases: Vec<(String, SwingParameters)>,
) -> Result<Vec<Option<Shape>>, GaitError> {
    let mut curves = Vec::new();
    let mut shapes = Vec::new();
    for (label, p) in cases {
        match swing(run, p) {
            Ok((_, step)) => {
                curves.extend(angle_curves(&label, &step.shot.trajectory, &[2]));
                shapes.push(Some(shape(&step)));
            }
            Err(_) => shapes.push(None),
        }
    }
    charts.line(file, title, "time (s)", "shank angle (deg)", &curves)?;
    Ok(shapes)
}

/// Figures 8-11: anti-gravity and friction against the shank's swing.
pub fn figures8_to_11(charts: &mut Charts, run: &RunFile) -> Result<Families, GaitError> {
    let base = run.parameters();
    let with = |k: [f64; 3], b: f64, c: f64| SwingParameters {
        anti_gravity: k,
        hip_friction: b,
        knee_friction: c,
        ..base
    };
    let ks = [0.0, 0.2, 0.4, 0.6, 0.8];
    let cases = ks
        .iter()
        .map(|&k| (format!("k = {k}"), with([k; 3], 0.0, 0.0)))
        .collect();
    let shapes = shank_family(
        charts,
        run,
        "fig8_k_all_limbs.svg",
        "Figure 8: anti-gravity k on all limbs",
        cases,
    )?;
    let k_all = ks.iter().copied().zip(shapes).collect();
    let limbs = ["none", "stance", "thigh", "shank"];
    let cases = limbs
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
    let title = "Figure 9: anti-gravity k = 0.6 on one limb at a time";
    let shapes = shank_family(charts, run, "fig9_k_one_limb.svg", title, cases)?;
    let k_one_limb = limbs.iter().map(|l| l.to_string()).zip(shapes).collect();
    let cs = [0.0, 0.015, 0.03, 0.06];
    let cases = cs
        .iter()
        .map(|&c| (format!("c = {c}"), with([0.0; 3], 0.0, c)))
        .collect();
    let shapes = shank_family(
        charts,
        run,
        "fig10_knee_friction.svg",
        "Figure 10: knee friction c",
        cases,
    )?;
    let knee_friction = cs.iter().copied().zip(shapes).collect();
    let bs = [0.0, 0.02, 0.04, 0.08];
    let cases = bs
        .iter()
        .map(|&b| (format!("b = {b}"), with([0.0; 3], b, 0.0)))
        .collect();
    let shapes = shank_family(
        charts,
        run,
        "fig11_hip_friction.svg",
        "Figure 11: hip friction b",
        cases,
    )?;
    let hip_friction = bs.iter().copied().zip(shapes).collect();
    Ok(Families {
        k_all,
        k_one_limb,
        knee_friction,
        hip_friction,
    })
}

/// Figures 13 and 14: the free pendulum's angles against the improved model's.
pub fn figures13_14(charts: &mut Charts, free: &Step, improved: &Step) -> Result<(), GaitError> {
    let mut curves = angle_curves("free", &free.shot.trajectory, &[0, 1, 2]);
    curves.extend(angle_curves("improved", &improved.shot.trajectory, &[0, 1, 2]));
    charts.line(
        "fig13_14_free_vs_improved.svg",
        "Figures 13 and 14: free pendulum against the improved model",
        "time (s)",
        "angle (deg)",
        &curves,
    )
}

/// Figure 15: where the energy goes, as pie charts of the losses.
pub fn figure15_losses(charts: &mut Charts, free: &Step, improved: &Step) -> Result<(), GaitError> {
    let pie = |title: &str, l: &Ledger| {
        (
            format!("{title}, {:.1} J", l.total_loss),
            vec![l.heel_strike, l.knee_lock, l.friction],
            vec![
                "heel strike".to_string(),
                "knee lock".to_string(),
                "friction".to_string(),
            ],
        )
    };
    let file = "fig15_losses.svg";
    plot::pie_figure(
        &charts.out.join(file),
        "Figure 15: the losses of one step",
        &[
            pie("free pendulum", &free.ledger),
            pie("improved model", &improved.ledger),
        ],
    )?;
    charts.files.push(file.to_string());
    Ok(())
}

/// The thesis's Tables 1-3 beside this model's: Table 1 from the thesis's own first guess at
/// 0.40 s, Table 2 from the free swing's creeping, Table 3 from both swings (`swings`: free,
/// then improved) in the swing leg's terms.
pub fn published_tables(
    run: &RunFile,
    walker: &Walker,
    free: &shoot::ShootReport,
    swings: [(&Walker, &Step); 2],
) -> Result<Published, GaitError> {
    let table1_thesis = published::thesis_table1()?;
    let b = boundary(run)?;
    let guess = table1_thesis
        .first()
        .map(|s| deg_vec(s.initial_rates_deg_s))
        .ok_or_else(|| GaitError::field("data/thesis", "Table 1 has no shot"))?;
    let (table1, table1_failure) = match newton(&walker.swing, &b, &guess, &run.shooting_settings()?) {
        Ok(shot) => (
            shoot::rows(&shot)
                .iter()
                .map(|r| published::Shot {
                    shot: r.shot + 1,
                    initial_rates_deg_s: r.initial_rates_deg_s,
                    final_angles_deg: r.final_angles_deg,
                })
                .collect(),
            None,
        ),
        Err(e) => (Vec::new(), Some(e.to_string())),
    };
    let table2 = free
        .creeping
        .iter()
        .map(|c| CreepRates {
            swing_time_s: c.swing_time_s,
            initial_rates_deg_s: c.initial_rates_deg_s,
        })
        .collect();
    let energies = |model: HeelStrike| -> Result<Vec<_>, GaitError> {
        ["free_pendulum", "improved"]
            .iter()
            .zip(swings)
            .map(|(name, (w, step))| Ok((name.to_string(), published::swing_leg_energy(w, step, model)?)))
            .collect()
    };
    Ok(Published {
        table1_thesis,
        table1,
        table1_failure,
        table2_thesis: published::thesis_table2()?,
        table2,
        table3_thesis: published::thesis_table3()?,
        table3: energies(HeelStrike::ThesisEuclidean)?,
        table3_transfer: energies(HeelStrike::Transfer)?,
    })
}
