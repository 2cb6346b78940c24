//! `gait shoot`: one swing solved by shooting, printed in the form of the thesis's Tables 1-3;
//! under the periodic closure the whole step (swing, heel strike onto double support, double
//! support with its push-off) for the given toe-off, heel strike and swing time.

use crate::error::GaitError;
use crate::provenance::{ModelRecord, Provenance};
use crate::runfile::{deg_vec, Loaded};
use gait_model::double_support::duty_factor;
use gait_model::double_support::PushOffSolve;
use gait_model::energy::{Ledger, PeriodicLedger, PositiveWork};
use gait_model::shooting::{solve, Boundary, CreepSettings, ShootingSettings, Shot};
use gait_model::step::{complete_periodic_step, complete_step, Step};
use gait_model::walker::{Walker, STANCE, SWING_LINKS};
use gait_optim::gait::DoubleSupport;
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

/// A swing sampled at evenly spaced times, toe-off to the knee lock: what the JSON reports
/// print as lists (and Python returns as numpy arrays).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SwingSamples {
    /// Time from toe-off, s.
    pub time_s: Vec<f64>,
    /// `[theta, phi, sigma]` at each time, deg from the downward vertical, positive forward.
    pub angles_deg: Vec<[f64; 3]>,
    /// Their rates, deg/s.
    pub rates_deg_s: Vec<[f64; 3]>,
}

impl SwingSamples {
    /// `n + 1` samples of `trajectory`, from its start to its end.
    pub fn of(trajectory: &gait_model::shooting::Trajectory<SWING_LINKS>, n: usize) -> SwingSamples {
        let end = trajectory.duration();
        let mut out = SwingSamples {
            time_s: Vec::new(),
            angles_deg: Vec::new(),
            rates_deg_s: Vec::new(),
        };
        for k in 0..=n {
            let t = end * k as f64 / n as f64;
            if let Some((q, v, _)) = trajectory.at(t) {
                out.time_s.push(t);
                out.angles_deg.push(deg(&q));
                out.rates_deg_s.push(deg(&v));
            }
        }
        out
    }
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
    /// The solved swing, 101 samples from toe-off to the knee lock.
    pub trajectory: SwingSamples,
    /// Vertical velocity of the released stance foot after heel strike, m/s (not for the
    /// periodic step, whose old stance foot stays down).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub released_foot_vertical_velocity_m_s: Option<f64>,
    /// Floating-base velocities after heel strike: hip (m/s), angles (deg/s) (not for the
    /// periodic step).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub after_heel_strike: Option<[f64; 5]>,
    /// The periodic step's double support (`timing.closure = "periodic"` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub double_support: Option<DoubleSupportReport>,
    /// Warnings about the input (e.g. a toe below the ground at toe-off).
    pub warnings: Vec<String>,
    /// The model solved.
    pub model: ModelRecord,
    /// What produced this report.
    pub provenance: Provenance,
}

/// Double support of a periodic step as `gait shoot` reports it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DoubleSupportReport {
    /// Step length `S` (from the heel-strike angle), m.
    pub step_length_m: f64,
    /// `T_ds`, s.
    pub duration_s: f64,
    /// The swing time plus `T_ds`: the step's period, s.
    pub step_period_s: f64,
    /// `S / (T + T_ds)`, m/s: the speed this step walks at.
    pub speed_m_s: f64,
    /// The share of the stride a foot is on the ground, `(T + 2 T_ds) / (2 (T + T_ds))`.
    pub duty_factor: f64,
    /// `tau`, N m.
    #[serde(rename = "push_off_force_N_m")]
    pub push_off_force: f64,
    /// `s'` after heel strike and at toe-off, deg/s.
    pub stance_rates_deg_s: [f64; 2],
    /// The energies of the whole step and their balance.
    pub energy: PeriodicLedger,
    /// The motion, heel strike to toe-off: time (s), stance angle, rear thigh and shank angles
    /// (deg), stance rate (deg/s), vertical reactions on the front sole and rear toe (N).
    pub samples: Vec<[f64; 7]>,
}

/// The whole periodic step of `boundary` (the swing of a step whose length follows from the
/// heel-strike angle), after checking the angles have the section-6 geometry to 0.01 deg; the
/// swing then runs between the exact section-6 angles.
fn periodic_step(
    walker: &Walker,
    settings: &ShootingSettings,
    boundary: &Boundary<SWING_LINKS>,
    guess: &Vector3<f64>,
) -> Result<Step, GaitError> {
    let l = walker.body.leg_length();
    let step_m = 2.0 * l * (-boundary.target[STANCE]).sin();
    let expected = walker.heel_strike_angles(step_m)?;
    let tolerance = 0.01 / DEG;
    if (expected - boundary.target).amax() > tolerance {
        return Err(GaitError::field(
            "heel_strike_deg",
            format!(
                "the periodic step lands on a straight leg: expected {:?} deg for this stance angle",
                deg(&expected)
            ),
        ));
    }
    let toe_off = walker.toe_off_angles(boundary.start[STANCE], step_m)?;
    if (toe_off - boundary.start).amax() > tolerance {
        return Err(GaitError::field(
            "toe_off_deg",
            format!(
                "the periodic step leaves with the rear toe on the ground one step ({step_m:.4} m) behind: expected {:?} deg for this stance angle",
                deg(&toe_off)
            ),
        ));
    }
    let exact = Boundary {
        start: toe_off,
        target: expected,
        duration: boundary.duration,
    };
    let (shot, creep) = solve(&walker.swing, &exact, guess, settings, &CreepSettings::default())?;
    let how = PushOffSolve::adaptive(0.0, &settings.integrator);
    Ok(complete_periodic_step(
        walker,
        shot,
        creep,
        (step_m, 0.0),
        &how,
        PositiveWork::Integrated,
    )?)
}

fn double_support_report(walker: &Walker, step: &Step) -> Result<Option<DoubleSupportReport>, GaitError> {
    let Some(end) = step.periodic() else { return Ok(None) };
    let phase = &end.phase;
    let t = step.shot.boundary.duration;
    let period = t + phase.duration;
    let span = phase.path.landing_angle - phase.path.toe_off_angle;
    let n = 40;
    let mut samples = Vec::new();
    for k in 0..=n {
        let s = phase.sample(walker, span * k as f64 / n as f64)?;
        samples.push([
            s.time,
            s.angle * DEG,
            s.path.q[1] * DEG,
            s.path.q[2] * DEG,
            s.rate * DEG,
            s.front_reaction,
            s.rear_reaction,
        ]);
    }
    Ok(Some(DoubleSupportReport {
        step_length_m: phase.path.step_length,
        duration_s: phase.duration,
        step_period_s: period,
        speed_m_s: phase.path.step_length / period,
        duty_factor: duty_factor(t, phase.duration),
        push_off_force: phase.push_off_force,
        stance_rates_deg_s: [phase.landing.rate * DEG, phase.end_rate * DEG],
        energy: end.ledger,
        samples,
    }))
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
    if r.timing.closure().pre_emptive_impulse().is_some() {
        return Err(GaitError::field(
            "timing.push_off",
            "`gait shoot` solves a given swing without a pre-emptive impulse: the split push-off's impulse is chosen by `gait optimize` and `gait sweep`",
        ));
    }
    if r.swing_actuation != gait_optim::gait::SwingActuation::Passive {
        return Err(GaitError::field(
            "swing_actuation",
            "`gait shoot` solves a given swing: give its stiffness as hip_spring_N_m_per_rad (`gait optimize` and `gait sweep` choose it under \"hip-spring\")",
        ));
    }
    let step = if r.timing.closure().double_support() == DoubleSupport::Dynamic {
        periodic_step(&walker, &settings, &boundary, &guess)?
    } else {
        let (shot, creep) = solve(&walker.swing, &boundary, &guess, &settings, &CreepSettings::default())?;
        complete_step(&walker, shot, creep, r.heel_strike, PositiveWork::Integrated)?
    };
    if r.heel_strike == gait_model::impact::HeelStrike::ThesisEuclidean && step.ledger.heel_strike < 0.0 {
        warnings.push(format!(
            "the thesis-euclidean projection created {:.4} J at heel strike",
            -step.ledger.heel_strike
        ));
    }
    let heel_strike = step.heel_strike().copied();
    if let Some(h) = heel_strike.filter(|h| {
        h.released_foot_vertical_velocity < 0.0 && r.heel_strike == gait_model::impact::HeelStrike::Transfer
    }) {
        warnings.push(format!(
            "the released foot moves down at {:.4} m/s after heel strike: the transfer model's assumption fails",
            -h.released_foot_vertical_velocity
        ));
    }
    let double_support = double_support_report(&walker, &step)?;
    Ok(ShootReport {
        converged: true,
        trajectory: SwingSamples::of(&step.shot.trajectory, 100),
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
        released_foot_vertical_velocity_m_s: heel_strike.map(|h| h.released_foot_vertical_velocity),
        after_heel_strike: heel_strike.map(|h| {
            let a = h.after;
            [a[0], a[1], a[2] * DEG, a[3] * DEG, a[4] * DEG]
        }),
        double_support,
        warnings,
        model: ModelRecord::of(r)?,
        provenance: Provenance::new("shoot", loaded),
    })
}

/// The Newton log of a shot as Table 1 rows.
pub fn rows(shot: &Shot<SWING_LINKS>) -> Vec<ShotRow> {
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
    if let Some(d) = &rep.double_support {
        let e = &d.energy;
        s += &format!(
            "\nDouble support (periodic step): S {:.4} m, T_ds {:.4} s, period {:.4} s, speed {:.4} m/s, duty factor {:.3}\n",
            d.step_length_m, d.duration_s, d.step_period_s, d.speed_m_s, d.duty_factor
        );
        s += &format!(
            "  push-off force {:.3} N m, stance rate {:.3} -> {:.3} deg/s\n",
            d.push_off_force, d.stance_rates_deg_s[0], d.stance_rates_deg_s[1]
        );
        for (name, v) in [
            ("push-off work W_push", e.push_off),
            ("toe-off launch work W_launch", e.toe_off_launch),
            ("anti-gravity work over the step W_k", e.anti_gravity_step),
            ("friction in double support", e.friction_double_support),
            ("supplied W_push + W_launch + W_k", e.supplied),
            ("dissipated (impacts + friction)", e.dissipated),
            ("balance residual", e.balance_residual),
        ] {
            s += &format!("{name:<44} {v:>12.6}\n");
        }
    }
    s += &format!(
        "\nconverged: initial rates {} deg/s, {} Newton iterations, {} right-hand-side evaluations\n",
        f3(&rep.initial_rates_deg_s),
        rep.newton_iterations,
        rep.rhs_evaluations
    );
    s
}
