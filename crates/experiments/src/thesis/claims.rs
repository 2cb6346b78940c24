//! The thesis's claims, each decided by this model's numbers.

use super::{shape, Claim, Shape};
use gait_model::energy::Ledger;
use gait_model::step::Step;

/// The verdicts: the shank's kick, k's flattening, the shank's k, the dominant loss, the 9 J of
/// Table 3 and the Euclidean projection (`heel`: the heel-strike models' rows).
pub fn claims(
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
