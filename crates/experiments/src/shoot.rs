//! `gait shoot`: one swing solved by shooting, printed in the form of the thesis's Tables 1-3.

use crate::error::GaitError;
use crate::provenance::{ModelRecord, Provenance};
use crate::runfile::{deg_vec, Loaded};
use gait_model::energy::Ledger;
use gait_model::shooting::{Boundary, CreepSettings, Shot};
use gait_model::step::{solve_step, Step};
use nalgebra::Vector3;
use serde::Serialize;

const DEG: f64 = 180.0 / std::f64::consts::PI;

fn deg(v: &Vector3<f64>) -> [f64; 3] {
    [v[0] * DEG, v[1] * DEG, v[2] * DEG]
}

/// One row of the Newton log (thesis Table 1).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShotRow {
    /// Shot number, 0 for the initial guess.
    pub shot: usize,
    /// Initial rates tried, deg/s.
    pub initial_rates_deg_s: [f64; 3],
    /// Angles reached at the end of the swing, deg.
    pub final_angles_deg: [f64; 3],
    /// Residual max |q(T) - target|, rad.
    pub residual_rad: f64,
    /// Fraction of the Newton step taken.
    pub damping: f64,
}

/// One creeping step (thesis Table 2).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CreepRow {
    /// Swing time, s.
    pub swing_time_s: f64,
    /// Converged initial rates, deg/s.
    pub initial_rates_deg_s: [f64; 3],
    /// Newton iterations taken.
    pub newton_iterations: usize,
}

/// The JSON `gait shoot --json` prints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShootReport {
    /// Always true in a printed report: a failure is an error.
    pub converged: bool,
    /// Initial rates solving the swing, deg/s.
    pub initial_rates_deg_s: [f64; 3],
    /// Angles at heel strike, deg.
    pub final_angles_deg: [f64; 3],
    /// Rates just before the knee locks, deg/s.
    pub final_rates_deg_s: [f64; 3],
    /// Right-hand-side evaluations (shooting and creeping; the dense swing is the final shot).
    pub rhs_evaluations: usize,
    /// Newton iterations of the final solve.
    pub newton_iterations: usize,
    /// The Newton log of the final solve.
    pub iterations: Vec<ShotRow>,
    /// Creeping steps (empty when Newton alone converged).
    pub creeping: Vec<CreepRow>,
    /// The energy ledger.
    pub ledger: Ledger,
    /// Vertical velocity of the released stance foot after heel strike, m/s.
    pub released_foot_vertical_velocity_m_s: f64,
    /// Floating-base velocities after heel strike: hip (m/s), angles (deg/s).
    pub after_heel_strike: [f64; 5],
    /// Warnings about the input (e.g. a toe below the ground at toe-off).
    pub warnings: Vec<String>,
    /// The model solved.
    pub model: ModelRecord,
    /// What produced this report.
    pub provenance: Provenance,
}

/// Solves the single swing a run file states.
pub fn run(loaded: &Loaded) -> Result<ShootReport, GaitError> {
    let r = &loaded.run;
    let missing = |f: &str| GaitError::field(f, "required by `gait shoot`");
    let start = deg_vec(r.toe_off_deg.ok_or_else(|| missing("toe_off_deg"))?);
    let target = deg_vec(r.heel_strike_deg.ok_or_else(|| missing("heel_strike_deg"))?);
    let duration = r.swing_time_s.ok_or_else(|| missing("swing_time_s"))?;
    let walker = r.walker()?;
    let settings = r.shooting_settings()?;
    let boundary = Boundary {
        start,
        target,
        duration,
    };
    let guess = r
        .initial_rates_guess_deg_s
        .map(deg_vec)
        .unwrap_or_else(|| boundary.straight_guess());
    let mut warnings = Vec::new();
    let toe = walker.landmarks(&start).toe;
    if toe.y < -1e-9 {
        warnings.push(format!(
            "the swing toe is {:.4} m below the ground at toe-off (foot length {:.4} m)",
            -toe.y, walker.body.foot_length
        ));
    }
    let sole = walker.landmarks(&target).sole;
    if sole.y.abs() > 1e-6 {
        warnings.push(format!(
            "the swing sole is {:.4} m above the ground at heel strike",
            sole.y
        ));
    }
    let step: Step = solve_step(
        &walker,
        &boundary,
        r.heel_strike,
        &guess,
        &settings,
        &CreepSettings::default(),
    )?;
    if r.heel_strike == gait_model::impact::HeelStrike::ThesisEuclidean && step.ledger.heel_strike < 0.0 {
        warnings.push(format!(
            "the thesis-euclidean projection created {:.4} J at heel strike",
            -step.ledger.heel_strike
        ));
    }
    let heel_strike = *step
        .heel_strike()
        .ok_or_else(|| GaitError::field("timing.closure", "a single swing ends with a section-5 heel strike"))?;
    if heel_strike.released_foot_vertical_velocity < 0.0 && r.heel_strike == gait_model::impact::HeelStrike::Transfer {
        warnings.push(format!(
            "the released foot moves down at {:.4} m/s after heel strike: the transfer model's assumption fails",
            -heel_strike.released_foot_vertical_velocity
        ));
    }
    let a = heel_strike.after;
    Ok(ShootReport {
        converged: true,
        initial_rates_deg_s: deg(&step.shot.initial_rates),
        final_angles_deg: deg(&step.shot.end.q),
        final_rates_deg_s: deg(&step.shot.end.v),
        rhs_evaluations: step.shot.rhs_evaluations,
        newton_iterations: step.shot.newton_iterations(),
        iterations: rows(&step.shot),
        creeping: step
            .creep
            .iter()
            .map(|c| CreepRow {
                swing_time_s: c.duration,
                initial_rates_deg_s: deg(&c.initial_rates),
                newton_iterations: c.newton_iterations,
            })
            .collect(),
        ledger: step.ledger,
        released_foot_vertical_velocity_m_s: heel_strike.released_foot_vertical_velocity,
        after_heel_strike: [a[0], a[1], a[2] * DEG, a[3] * DEG, a[4] * DEG],
        warnings,
        model: ModelRecord::of(r)?,
        provenance: Provenance::new("shoot", loaded),
    })
}

/// The Newton log of a shot as Table 1 rows.
pub fn rows(shot: &Shot<3>) -> Vec<ShotRow> {
    shot.log
        .iter()
        .enumerate()
        .map(|(i, it)| ShotRow {
            shot: i,
            initial_rates_deg_s: deg(&it.initial_rates),
            final_angles_deg: deg(&it.final_angles),
            residual_rad: it.residual,
            damping: it.damping,
        })
        .collect()
}

/// Thesis Table 1: one line per shot.
pub fn table1(rows: &[ShotRow]) -> String {
    let f3 = |a: &[f64; 3]| format!("{:>9.3} {:>9.3} {:>9.3}", a[0], a[1], a[2]);
    let mut s =
        String::from("shot   initial rates (deg/s)            final angles (deg)              residual (rad)  step\n");
    s += "       theta'    phi'      sigma'      theta     phi       sigma\n";
    for r in rows {
        s += &format!(
            "{:>4}   {}   {}   {:>12.3e}  {:.3}\n",
            r.shot,
            f3(&r.initial_rates_deg_s),
            f3(&r.final_angles_deg),
            r.residual_rad,
            r.damping
        );
    }
    s
}

/// The report as text tables (thesis Tables 1, 2 and 3).
pub fn render(rep: &ShootReport) -> String {
    let mut s = String::new();
    let f3 = |a: &[f64; 3]| format!("{:>9.3} {:>9.3} {:>9.3}", a[0], a[1], a[2]);
    for w in &rep.warnings {
        s += &format!("warning: {w}\n");
    }
    s += "Table 1: shooting iterations\n";
    s += &table1(&rep.iterations);
    if !rep.creeping.is_empty() {
        s += "\nTable 2: creeping in swing time\n";
        s += "T (s)    initial rates (deg/s)            Newton iterations\n";
        for c in &rep.creeping {
            s += &format!(
                "{:<7.4}  {}   {}\n",
                c.swing_time_s,
                f3(&c.initial_rates_deg_s),
                c.newton_iterations
            );
        }
    }
    let l = &rep.ledger;
    s += "\nTable 3: energy ledger (J)\n";
    let rows = [
        ("whole-body energy at toe-off", l.initial_energy),
        ("  of which kinetic", l.initial_kinetic),
        ("swing-leg kinetic energy at toe-off", l.swing_leg_initial_kinetic),
        ("swing launch (swing leg relative to hip)", l.swing_launch),
        ("whole-body energy before knee lock", l.final_energy),
        ("friction loss", l.friction),
        ("knee-lock loss", l.knee_lock),
        ("heel-strike loss", l.heel_strike),
        ("total loss", l.total_loss),
        ("muscle (anti-gravity) work", l.muscle_work),
        ("ledger closure |dE_k - friction|", l.closure),
    ];
    for (name, v) in rows {
        s += &format!("{name:<44} {v:>12.6}\n");
    }
    s += &format!(
        "\nconverged: initial rates {} deg/s, {} Newton iterations, {} right-hand-side evaluations\n",
        f3(&rep.initial_rates_deg_s),
        rep.newton_iterations,
        rep.rhs_evaluations
    );
    s
}
