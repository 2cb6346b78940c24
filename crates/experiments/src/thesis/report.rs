//! `REPORT.md`: the thesis's results under this model, beside the thesis's own tables.

use super::published::{SwingLegEnergy, CITATION};
use super::{Published, Shape, ThesisResults};
use crate::shoot;

/// The report's text.
pub fn render(r: &ThesisResults, table1: &str, free: &shoot::ShootReport, lowest: f64, blow: &str) -> String {
    let mut s = String::from("# The thesis's results under this model\n\n");
    s += "Rebuilt by `make thesis` from `experiments/thesis/free.json` and `improved.json` (the thesis's example swing: toe-off (10, -9.4, -55) deg, heel strike (-22.02, 22.02, 22.02) deg; Dempster/Winter body of 1.75 m and 70 kg; shooting tolerance 1e-10 rad). Every number and verdict below is computed by `crates/experiments/src/thesis.rs`; a test checks the verdicts against the computed values.\n\n";
    s += "**About the thesis's own numbers.** The thesis's Tables 1-3 are in `data/thesis/` (transcribed, with the citation) and are set beside this model's below. Our numbers differ from the thesis's for three stated reasons: the body (Dempster/Winter scaling of 1.75 m, 70 kg; the thesis's own segment data are not given), the impacts (the floating-base plastic projection of MODEL.md section 5, which includes the ground's impulse and never creates energy, where the thesis uses momentum conservation and a Euclidean projection), and the exact mass matrix with inertias (MODEL.md section 2).\n\n";
    s += "## Claims\n\n| claim | holds here | evidence |\n|---|---|---|\n";
    for c in &r.claims {
        s += &format!(
            "| {} | **{}** | {} |\n",
            c.claim,
            if c.holds { "yes" } else { "no" },
            c.evidence
        );
    }
    s += &published(r);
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
    drawn_only(&s, &r.figures)
}

/// `text` with every image link to a figure not in `figures` (one with nothing to draw for this
/// model) replaced by a line saying so.
fn drawn_only(text: &str, figures: &[String]) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find("![") {
        let link = rest[start..]
            .find("](")
            .and_then(|m| rest[start + m..].find(')').map(|e| (start + m, start + m + e)));
        let Some((mid, end)) = link else { break };
        let (alt, file) = (&rest[start + 2..mid], &rest[mid + 2..end]);
        out += &rest[..start];
        if figures.iter().any(|f| f == file) {
            out += &rest[start..=end];
        } else {
            out += &format!("*{alt}: nothing to draw for this model.*");
        }
        rest = &rest[end + 1..];
    }
    out + rest
}

/// `a, b, c` to two decimals.
fn triple(v: [f64; 3]) -> String {
    format!("{:.2}, {:.2}, {:.2}", v[0], v[1], v[2])
}

/// The section setting the thesis's Tables 1-3 beside this model's.
fn published(r: &ThesisResults) -> String {
    let p: &Published = &r.published;
    let mut s = format!("\n## The thesis's Tables 1-3 beside this model's\n\nThe thesis's numbers: {CITATION}. Ours: the same swing (toe-off (10, -9.4, -55) deg, heel strike (-22.02, 22.02, 22.02) deg), the free model unless stated.\n\n");
    s += "### Table 1: the shooting iterations at 0.40 s, from the thesis's own first guess\n\n| shot | thesis: initial rates (deg/s) | thesis: final angles (deg) | ours: initial rates (deg/s) | ours: final angles (deg) |\n|---|---|---|---|---|\n";
    for i in 0..p.table1_thesis.len().max(p.table1.len()) {
        let cells = |t: Option<&super::published::Shot>| {
            t.map_or(("-".to_string(), "-".to_string()), |t| {
                (triple(t.initial_rates_deg_s), triple(t.final_angles_deg))
            })
        };
        let (a, b) = cells(p.table1_thesis.get(i));
        let (c, d) = cells(p.table1.get(i));
        s += &format!("| {} | {a} | {b} | {c} | {d} |\n", i + 1);
    }
    match &p.table1_failure {
        Some(why) => s += &format!("\nFrom that guess this model's Newton iteration fails: {why}.\n"),
        None => s += &format!(
            "\nBoth converge from the same guess, in {} shots (the thesis, to its tolerance of 1e-5) and {} (ours, to the run file's), but to different swings: the boundary problem has several solutions, and with this body the nearest one swings the shank back far less at toe-off ({:.0} against the thesis's {:.0} deg/s).\n",
            p.table1_thesis.len(),
            p.table1.len(),
            p.table1.last().map_or(f64::NAN, |t| t.initial_rates_deg_s[2]),
            p.table1_thesis.last().map_or(f64::NAN, |t| t.initial_rates_deg_s[2]),
        ),
    }
    s += "\n### Table 2: the converged initial rates while creeping from 0.25 to 0.40 s\n\n| T (s) | thesis (deg/s) | ours (deg/s) |\n|---|---|---|\n";
    for t in &p.table2_thesis {
        let ours = p
            .table2
            .iter()
            .find(|o| (o.swing_time_s - t.swing_time_s).abs() < 1e-9)
            .map_or("-".to_string(), |o| triple(o.initial_rates_deg_s));
        s += &format!(
            "| {:.2} | {} | {ours} |\n",
            t.swing_time_s,
            triple(t.initial_rates_deg_s)
        );
    }
    s += &table2_note(p);
    s += "\n### Table 3: the swing leg's energy (J), in the thesis's terms\n\nInitial: the swing leg's kinetic energy relative to the hip at toe-off, the energy supplied to launch the swing. Knee lock and heel strike: the swing leg's kinetic energy relative to the hip lost in each impact (ours with the thesis's own `thesis-euclidean` heel strike, and with MODEL.md's `transfer`). Remained: initial less the three losses, the thesis's definition.\n\n| model | friction | knee lock | heel strike | remained | initial |\n|---|---|---|---|---|---|\n";
    let row = |label: &str, e: &SwingLegEnergy| {
        format!(
            "| {label} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |\n",
            e.friction_loss_j, e.knee_lock_loss_j, e.heel_strike_loss_j, e.remained_energy_j, e.initial_energy_j
        )
    };
    for (name, thesis) in &p.table3_thesis {
        s += &row(&format!("{name}: thesis"), thesis);
        for (label, ours) in [
            ("ours, thesis-euclidean", &p.table3),
            ("ours, transfer", &p.table3_transfer),
        ] {
            if let Some((_, e)) = ours.iter().find(|(n, _)| n == name) {
                s += &row(&format!("{name}: {label}"), e);
            }
        }
    }
    s += &table3_note(p);
    s
}

/// What Table 2's two columns show, from their numbers.
fn table2_note(p: &Published) -> String {
    let pairs: Vec<([f64; 3], [f64; 3])> = p
        .table2_thesis
        .iter()
        .filter_map(|t| {
            let o = p
                .table2
                .iter()
                .find(|o| (o.swing_time_s - t.swing_time_s).abs() < 1e-9)?;
            Some((t.initial_rates_deg_s, o.initial_rates_deg_s))
        })
        .collect();
    let rel = |j: usize| {
        pairs
            .iter()
            .map(|(t, o)| ((o[j] - t[j]) / t[j]).abs())
            .fold(0.0, f64::max)
    };
    let flipped = pairs.iter().filter(|(t, o)| t[2] * o[2] < 0.0).count();
    let ratio = pairs.last().map_or(f64::NAN, |(t, o)| t[2] / o[2]);
    format!(
        "\nThe stance and thigh rates agree within {:.0} % and {:.0} %; the shank's differ in sign at {flipped} of the {} swing times and by a factor of {ratio:.1} at the longest. Each table follows one branch continuously in T; they are different branches of the same boundary problem, chosen by the body's segment data, which the thesis does not give.\n",
        100.0 * rel(0),
        100.0 * rel(1),
        pairs.len()
    )
}

/// What Table 3's rows show, from their numbers.
fn table3_note(p: &Published) -> String {
    let range = |rows: &[(String, SwingLegEnergy)], f: fn(&SwingLegEnergy) -> f64| {
        let v: Vec<f64> = rows.iter().map(|(_, e)| f(e)).collect();
        let (lo, hi) = (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        format!("{lo:.2}-{hi:.2} J")
    };
    let mut s = format!(
        "\nThe launch energies are of one size ({} here, {} in the thesis); the losses are not. Our 0.40 s swing is the other branch of Table 1: its shank still swings forward when the knee locks, and the knee lock takes {} of the swing leg's energy, against {} in the thesis, whose swing arrives almost locked.",
        range(&p.table3, |e| e.initial_energy_j),
        range(&p.table3_thesis, |e| e.initial_energy_j),
        range(&p.table3, |e| e.knee_lock_loss_j),
        range(&p.table3_thesis, |e| e.knee_lock_loss_j),
    );
    s += " The swing leg's energy relative to the hip is not conserved between the events (gravity and the stance leg's motion work on it over the swing), so initial less losses is not what remains";
    if p.table3.iter().any(|(_, e)| e.remained_energy_j < 0.0) {
        s += ": one of ours is negative";
    }
    s += ".";
    if p.table3_transfer.iter().any(|(_, e)| e.heel_strike_loss_j < 0.0) {
        s += " Under `transfer` the swing leg, now the stance leg, gains energy relative to the hip at heel strike (a negative loss): the ground takes the body's forward momentum, not the leg.";
    }
    s + " The whole body's ledger (below) is the physical one.\n"
}
