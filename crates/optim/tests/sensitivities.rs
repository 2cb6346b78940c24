//! Exact design sensitivities against Richardson-extrapolated central differences of whole
//! evaluations, at many pseudo-random designs, bodies, closures, heel-strike models and costs.

use gait_model::body::Body;
use gait_model::impact::HeelStrike;
use gait_model::integrate::{IntegratorSettings, Method};
use gait_model::shooting::ShootingSettings;
use gait_model::walker::{SwingParameters, Walker};
use gait_optim::cost::{CostModel, CostTerm};
use gait_optim::gait::{
    Evaluation, FixedFraction, GaitProblem, GaitState, Gradients, HipTravel, MochonMcmahon, Periodic, PushOff,
    SamplePoint, Timing, DEFAULT_SAMPLES, DOUBLE_SUPPORT_SCALARS, PATH_CONSTRAINTS,
};
use gait_optim::sqp::{ConstrainedProblem, Derivatives};
use nalgebra::{DMatrix, DVector};

/// SplitMix64: a fixed, portable sequence of cases.
struct Cases(u64);

impl Cases {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / u64::MAX as f64
    }
    fn within(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[((self.next() * items.len() as f64) as usize).min(items.len() - 1)]
    }
    /// Anti-gravity factors and friction coefficients within the fits' ranges.
    fn parameters(&mut self) -> SwingParameters {
        SwingParameters {
            anti_gravity: [0.0, self.within(0.0, 0.4), self.within(0.3, 0.8)],
            hip_friction: self.within(0.0, 0.2),
            knee_friction: self.within(0.0, 0.2),
            gravity: 9.81,
            hip_spring: 0.0,
        }
    }
}

/// Shooting and integration to `tolerance` (1e-14 here, the tightest the settings allow), so
/// that the differences' noise (the solves' own error over the step) stays well below the
/// tolerance checked.
fn tight_to(tolerance: f64) -> ShootingSettings {
    ShootingSettings {
        tolerance,
        integrator: IntegratorSettings {
            method: Method::Adaptive { tolerance },
            ..Default::default()
        },
        ..Default::default()
    }
}

/// `(cost, constraints)` at `x` in `state`, the swing warm-started from `rates` (the base
/// point's branch).
fn values(
    p: &GaitProblem,
    state: &mut GaitState,
    x: &DVector<f64>,
    rates: nalgebra::Vector3<f64>,
) -> Option<DVector<f64>> {
    state.warm_start(rates);
    let e = p.evaluate_gait(state, x).ok()?;
    let mut v = vec![e.cost_per_m];
    v.extend(e.path.iter());
    Some(DVector::from_vec(v))
}

/// Central differences in `x_j` with steps `h` and `h/2`, Richardson-extrapolated, evaluated in
/// `state`.
fn richardson(
    p: &GaitProblem,
    state: &mut GaitState,
    x: &DVector<f64>,
    j: usize,
    h: f64,
    rates: nalgebra::Vector3<f64>,
) -> Option<DVector<f64>> {
    let mut d = |h: f64| {
        let mut xp = x.clone();
        let mut xm = x.clone();
        xp[j] += h;
        xm[j] -= h;
        Some((values(p, state, &xp, rates)? - values(p, state, &xm, rates)?) / (2.0 * h))
    };
    let (coarse, fine) = (d(h)?, d(0.5 * h)?);
    Some((4.0 * fine - coarse) / 3.0)
}

/// The family of row `i` of `(cost, constraints)` of `p` with `constraints` constraints, and
/// its class: 0 the cost, 1 a sample of a swing path constraint, 2 a sample of a double-support
/// constraint (periodic only), 3 a scalar constraint. A row's error is measured against the
/// largest derivative of its family: the cost; each sampled constraint's samples; each scalar.
fn row_family(p: &GaitProblem, constraints: usize) -> impl Fn(usize) -> (usize, std::ops::Range<usize>) {
    let samples = DEFAULT_SAMPLES;
    let swing_end = 1 + PATH_CONSTRAINTS.len() * samples;
    // Periodic rows: double_support, toe_reach and the three end rates, then double support's
    // sampled constraints, then its scalars (and the split push-off's rear-ankle constraint).
    let ds = gait_optim::gait::DOUBLE_SUPPORT_CONSTRAINTS.len();
    let scalars = DOUBLE_SUPPORT_SCALARS.len() + usize::from(p.timing.closure().pre_emptive_impulse().is_some());
    let ds_start = swing_end + 5;
    let m = match p.timing {
        Timing::Periodic(_) => (constraints - PATH_CONSTRAINTS.len() * samples - 5 - scalars) / ds,
        _ => 0,
    };
    move |i| {
        if i == 0 {
            (0, 0..1)
        } else if i < swing_end {
            let c = (i - 1) / samples;
            (1, 1 + c * samples..1 + (c + 1) * samples)
        } else if i >= ds_start && i < ds_start + ds * m {
            let c = (i - ds_start) / m;
            (2, ds_start + c * m..ds_start + (c + 1) * m)
        } else if m > 0 && i == ds_start + ds * m {
            // The slowest stance rate: a scalar, but read off double support's dense output.
            (2, i..i + 1)
        } else if m > 0 && (i == ds_start + ds * m + 2 || i == ds_start + ds * m + 3) {
            // The heel strike's two ground impulses, one family: one of them is often near zero.
            (3, ds_start + ds * m + 2..ds_start + ds * m + 4)
        } else {
            (3, i..i + 1)
        }
    }
}

/// For each of the swing's samples, whether its clearance is at a kink: the clearance is the
/// lower of sole and toe heights, not smooth where they cross (within 5 mm here).
fn clearance_kinks(p: &GaitProblem, e: &Evaluation) -> Vec<bool> {
    let samples = DEFAULT_SAMPLES;
    (0..samples)
        .map(|k| {
            let t = (k as f64 + 0.5) * e.gait.swing_time / samples as f64;
            let (q, _, _) = e.step.shot.trajectory.at(t).unwrap();
            let lm = p.walker.landmarks(&q);
            (lm.sole.y - lm.toe.y).abs() < 5e-3
        })
        .collect()
}

/// The fixed mesh's largest step, s: RK4 steps shortened evenly to end on the swing.
const FIXED_STEP_S: f64 = 0.001;

/// RK4 on the fixed mesh of [`FIXED_STEP_S`], shooting to 1e-13 rad.
fn fixed_mesh() -> ShootingSettings {
    ShootingSettings {
        tolerance: 1e-13,
        integrator: IntegratorSettings {
            method: Method::Rk4 { step_s: FIXED_STEP_S },
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Whether `mesh` (a design's step counts) is the same at `x` moved by `+-h` and `+-h/2` along
/// `x_j` as at `x`: the differences are then those of one discrete map.
fn same_mesh_around<T: PartialEq>(x: &DVector<f64>, j: usize, h: f64, mesh: impl Fn(&DVector<f64>) -> T) -> bool {
    let base = mesh(x);
    [-h, -0.5 * h, 0.5 * h, h].iter().all(|&d| {
        let mut xd = x.clone();
        xd[j] += d;
        mesh(&xd) == base
    })
}

/// Column `j` of the exact derivatives as `(cost, constraints)`.
fn exact_column(d: &Derivatives, j: usize) -> DVector<f64> {
    let mut c = vec![d.gradient[j]];
    c.extend(d.jacobian.column(j).iter());
    DVector::from_vec(c)
}

/// Row `i` of `(cost, constraints)` of `p` by name.
fn row_name(p: &GaitProblem, i: usize) -> String {
    if i == 0 {
        "cost".to_string()
    } else {
        p.constraint_names(&GaitState::default())[i - 1].clone()
    }
}

#[test]
fn exact_gradients_match_richardson_differences_at_random_designs() {
    let mut cases = Cases(20261216);
    let closures = [
        Timing::MochonMcmahon(MochonMcmahon),
        Timing::HipTravel(HipTravel),
        Timing::FixedFraction(FixedFraction { swing_fraction: 0.75 }),
        Timing::FixedFraction(FixedFraction { swing_fraction: 0.85 }),
    ];
    let impacts = [
        HeelStrike::Transfer,
        HeelStrike::DoubleSupport,
        HeelStrike::ThesisEuclidean,
    ];
    let costs = [
        CostModel::thesis(),
        CostModel::new(
            vec![
                CostTerm::HeelStrike,
                CostTerm::SwingLaunch,
                CostTerm::AntiGravityWork,
                CostTerm::KuoSwing,
            ],
            Some(0.1),
        )
        .unwrap(),
    ];
    let (mut checked, mut entries, mut worst) = (0, 0usize, [0.0f64; 4]);
    for case in 0..40 {
        let body = Body::from_height_mass(cases.within(1.55, 1.95), cases.within(50.0, 100.0)).unwrap();
        let parameters = if cases.next() < 0.3 {
            SwingParameters::free()
        } else {
            cases.parameters()
        };
        let walker = Walker::new(body, parameters).unwrap();
        let l = walker.body.leg_length();
        let timing = cases.pick(&closures);
        let speed = cases.within(0.8, 1.8);
        let impact = cases.pick(&impacts);
        let cost = costs[cases.pick(&[0, 1])].clone();
        // The differences on a problem of their own, so that they leave the exact one untouched.
        let reference = GaitProblem::new(walker.clone(), speed, timing, impact, cost.clone(), tight_to(1e-14)).unwrap();
        let p = GaitProblem::new(walker, speed, timing, impact, cost, tight_to(1e-14))
            .unwrap()
            .with_gradients(Gradients::Exact);
        let s = cases.within(0.55, 0.95) * l;
        let x = match timing {
            Timing::MochonMcmahon(_) => DVector::from_vec(vec![s]),
            _ => DVector::from_vec(vec![s, cases.within(0.3, 0.95) * (s / (2.0 * l)).asin()]),
        };
        let (state, reference_state) = (&mut GaitState::default(), &mut GaitState::default());
        let Ok(e) = p.evaluate_gait(state, &x) else { continue };
        let rates = e.step.shot.initial_rates;
        let sv = e.step.shot.end.dq.singular_values();
        let condition = sv.max() / sv.min();
        let exact = p.design_derivatives(state, &x, &e).unwrap();
        let mut ex = DMatrix::zeros(1 + e.path.len(), x.len());
        for j in 0..x.len() {
            ex[(0, j)] = exact.gradient[j];
            ex.view_mut((1, j), (e.path.len(), 1))
                .copy_from(&exact.jacobian.column(j));
        }
        let n = e.path.len();
        let samples = DEFAULT_SAMPLES;
        let kink = clearance_kinks(&p, &e);
        let family = row_family(&p, n);
        for j in 0..x.len() {
            let h = 1e-4 * x[j].abs().max(0.1);
            let Some(fd) = richardson(&reference, reference_state, &x, j, h, rates) else {
                continue;
            };
            for i in 0..=n {
                if i >= 1 && i <= samples && kink[i - 1] {
                    continue;
                }
                let (class, rows) = family(i);
                let scale = rows.map(|r| fd[r].abs()).fold(0.0, f64::max).max(1e-9);
                let err = (ex[(i, j)] - fd[i]).abs() / scale;
                // The path samples come from the dense output between integrator steps, and the
                // margins' end scaling multiplies its error by up to 1 / (1 / 2n + END), about
                // 60: at tolerance 1e-12 they reach 6.5e-6, at 1e-14 1.05e-6. They are held to
                // 2e-6, the rest to 1e-6.
                worst[class] = worst[class].max(err);
                entries += 1;
                let bound = if class == 1 { 2e-6 } else { 1e-6 };
                assert!(
                    err <= bound,
                    "case {case} ({}, {:?}, x {x}), row {i} of {n}, d/dx{j}: exact {} vs differences {} (relative {err:.2e}; dq(T)/dv0 condition {condition:.1e})",
                    timing.closure().name(),
                    p.heel_strike,
                    ex[(i, j)],
                    fd[i]
                );
            }
        }
        checked += 1;
    }
    println!(
        "{checked} cases, {entries} derivatives; worst relative error: cost {:.2e}, path samples {:.2e}, scalar constraints {:.2e}",
        worst[0], worst[1], worst[3]
    );
    assert!(checked >= 25, "only {checked} of 40 cases evaluated");
}

#[test]
fn exact_gradients_hold_at_samples_the_refined_path_check_added() {
    // The refined path check adds samples between the even ones (uneven fractions of the swing
    // time); each sample's sensitivity carries its own fraction of the swing time's change.
    let walker = Walker::new(Body::wbds_young_adult().unwrap(), SwingParameters::thesis_improved()).unwrap();
    let l = walker.body.leg_length();
    let timing = Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 });
    let problem = || {
        GaitProblem::new(
            walker.clone(),
            1.2,
            timing,
            HeelStrike::Transfer,
            CostModel::thesis(),
            tight_to(1e-14),
        )
    };
    let (reference, p) = (problem().unwrap(), problem().unwrap().with_gradients(Gradients::Exact));
    let (state, reference_state) = (&mut GaitState::default(), &mut GaitState::default());
    for st in [&mut *state, &mut *reference_state] {
        assert!(st.add_samples_around(SamplePoint::Swing(0.37)) > 0);
        assert!(st.add_samples_around(SamplePoint::Swing(0.051)) > 0);
    }
    let count = state.sampling().swing_count();
    let x = DVector::from_vec(vec![0.7 * l, 0.6 * (0.35f64).asin()]);
    let e = p.evaluate_gait(state, &x).unwrap();
    assert_eq!(p.constraint_names(state).len(), e.path.len());
    let exact = p.design_derivatives(state, &x, &e).unwrap();
    let rates = e.step.shot.initial_rates;
    for j in 0..x.len() {
        let fd = richardson(&reference, reference_state, &x, j, 1e-4 * x[j].abs().max(0.1), rates).unwrap();
        let ex = exact_column(&exact, j);
        // Each path constraint's samples against the largest of them; the cost and the scalar
        // constraints each against itself.
        let blocks = (0..PATH_CONSTRAINTS.len()).map(|c| 1 + c * count..1 + (c + 1) * count);
        let scalars = (1 + PATH_CONSTRAINTS.len() * count..ex.len())
            .chain([0])
            .map(|i| i..i + 1);
        for rows in blocks.chain(scalars) {
            let scale = rows.clone().map(|r| fd[r].abs()).fold(0.0, f64::max).max(1e-9);
            for i in rows {
                let err = (ex[i] - fd[i]).abs() / scale;
                assert!(
                    err <= 2e-6,
                    "row {} d/dx{j}: exact {} vs differences {} ({err:.1e})",
                    row_name_in(&p, state, i),
                    ex[i],
                    fd[i]
                );
            }
        }
    }
}

/// Row `i` of `(cost, constraints)` of `p` sampled as in `state`, by name.
fn row_name_in(p: &GaitProblem, state: &GaitState, i: usize) -> String {
    if i == 0 {
        "cost".to_string()
    } else {
        p.constraint_names(state)[i - 1].clone()
    }
}

#[test]
fn exact_gradients_find_the_same_optimum_as_central_differences() {
    // The whole optimisation with either derivative: the same status, and the same optimum or a
    // lower feasible one. (`make optimal-gait` with `--set gradients=central-differences` makes
    // the same comparison over the canonical sweep; the README gives its result.)
    let walker = Walker::new(Body::wbds_young_adult().unwrap(), SwingParameters::thesis_improved()).unwrap();
    let closures = [
        Timing::MochonMcmahon(MochonMcmahon),
        Timing::HipTravel(HipTravel),
        Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 }),
        Timing::Periodic(Periodic::default()),
    ];
    for timing in closures {
        // Both legs are the same leg in the periodic closure.
        let walker = match timing {
            Timing::Periodic(_) => Walker::new(
                walker.body.clone().with_stance_leg_from_thigh_and_shank(),
                walker.parameters,
            )
            .unwrap(),
            _ => walker.clone(),
        };
        for speed in [0.9, 1.3, 1.7] {
            let run = |gradients| {
                let p = GaitProblem::new(
                    walker.clone(),
                    speed,
                    timing,
                    HeelStrike::Transfer,
                    CostModel::thesis(),
                    ShootingSettings::default(),
                )
                .unwrap()
                .with_gradients(gradients);
                gait_optim::optimum::optimize(
                    &p,
                    &mut GaitState::default(),
                    &gait_optim::optimum::OptimizeSettings::default(),
                    &[],
                )
            };
            let (exact, differences) = (run(Gradients::Exact), run(Gradients::CentralDifferences));
            let what = format!("{} at {speed} m/s", timing.closure().name());
            // The same kind of status; the least violation an infeasible one quotes may differ.
            assert_eq!(exact.status.kind(), differences.status.kind(), "{what}");
            if let (Some(a), Some(b)) = (
                exact.gait.as_ref().map(|g| g.cost_per_m),
                differences.gait.as_ref().map(|g| g.cost_per_m),
            ) {
                assert!(
                    (a - b) / b <= 1e-6,
                    "{what}: exact {a} J/m above central differences' {b}"
                );
                assert!(
                    exact.evaluations < differences.evaluations,
                    "{what}: {} vs {} evaluations",
                    exact.evaluations,
                    differences.evaluations
                );
            }
        }
    }
}

/// A random periodic case with `settings`: the problem for the differences, the same problem
/// with exact gradients, and a design `(S, theta_i)`, under the split push-off with the
/// pre-emptive impulse `impulse` (design units) as its third variable if one is given.
fn periodic_case(
    cases: &mut Cases,
    settings: ShootingSettings,
    impulse: Option<f64>,
) -> (GaitProblem, GaitProblem, DVector<f64>) {
    let push_off = match impulse {
        Some(_) => PushOff::Split,
        None => PushOff::AfterHeelStrike,
    };
    let costs = [
        CostModel::new(vec![CostTerm::PushOff, CostTerm::ToeOffLaunch], None).unwrap(),
        CostModel::new(
            vec![CostTerm::HeelStrike, CostTerm::Friction, CostTerm::AntiGravityWork],
            None,
        )
        .unwrap(),
    ];
    let body = Body::from_height_mass(cases.within(1.6, 1.9), cases.within(55.0, 95.0))
        .unwrap()
        .with_stance_leg_from_thigh_and_shank();
    let walker = Walker::new(body, cases.parameters()).unwrap();
    let l = walker.body.leg_length();
    let speed = cases.within(0.9, 1.6);
    let cost = costs[cases.pick(&[0, 1])].clone();
    let new = || {
        GaitProblem::new(
            walker.clone(),
            speed,
            Timing::Periodic(Periodic { push_off }),
            HeelStrike::Transfer,
            cost.clone(),
            settings,
        )
        .unwrap()
    };
    let s = cases.within(0.6, 0.9) * l;
    let mut x = vec![s, cases.within(0.3, 0.9) * (s / (2.0 * l)).asin()];
    if let Some(impulse) = impulse {
        x.push(impulse);
    }
    let x = DVector::from_vec(x);
    (new(), new().with_gradients(Gradients::Exact), x)
}

#[test]
fn periodic_exact_gradients_match_richardson_differences_at_random_designs() {
    // The periodic closure: the swing time is the root of the period's residual and double
    // support is solved for its push-off force, so the exact derivatives go through both
    // implicit functions. The differences are of whole evaluations (both root solves included),
    // central with steps h and h/2 Richardson-extrapolated, h = 1e-3 (design units, at least
    // 1e-4): large enough that the root solves' residuals do not show.
    let (mut cases, mut impulses) = (Cases(20261217), Cases(26));
    let (mut checked, mut entries, mut worst) = (0, 0usize, [0.0f64; 4]);
    for case in 0..16 {
        // The differences go through two root solves and double support's dense output: at
        // tolerance 1e-12 their errors reach 4e-5 of a derivative, and as the tolerance is
        // tightened the exact side moves least (the differences are the noisy side).
        // Every other case under the split push-off, with the impulse a third design variable
        // drawn apart, so that every case's step is the same under either push-off.
        let impulse = (case % 2 == 1).then(|| impulses.within(0.02, 0.2));
        let (reference, p, x) = periodic_case(&mut cases, tight_to(1e-14), impulse);
        let (state, reference_state) = (&mut GaitState::default(), &mut GaitState::default());
        let Ok(e) = p.evaluate_gait(state, &x) else { continue };
        let rates = e.step.shot.initial_rates;
        let exact = p.design_derivatives(state, &x, &e).unwrap();
        let n = e.path.len();
        let family = row_family(&p, n);
        for j in 0..x.len() {
            // Along the pre-emptive impulse the landing rate, and with it double support's
            // adaptive steps, move most: the interpolant's error jumps by up to 1e-6 body
            // weights where a step is gained or lost, which a step of 1e-4 (the others') turns
            // into slope errors of 4e-4. Its unit `M sqrt(g L)` is large, so 2e-3 is still a
            // small step; a much longer one crosses the kink of the slowest stance rate (a
            // minimum over samples).
            let h = if p.timing.closure().pre_emptive_impulse() == Some(j) {
                2e-3
            } else {
                1e-3 * x[j].abs().max(0.1)
            };
            let Some(fd) = richardson(&reference, reference_state, &x, j, h, rates) else {
                continue;
            };
            for i in 0..=n {
                let (class, rows) = family(i);
                let scale = rows.map(|r| fd[r].abs()).fold(0.0, f64::max).max(1e-9);
                let exact_ij = if i == 0 {
                    exact.gradient[j]
                } else {
                    exact.jacobian[(i - 1, j)]
                };
                let err = (exact_ij - fd[i]).abs() / scale;
                worst[class] = worst[class].max(err);
                entries += 1;
                // Double support's samples come from its cubic Hermite dense output, less
                // accurate than the swing's quintic one: held to 1e-5, the rest to 1e-6. Along
                // the impulse the differences themselves carry the step jumps above (their
                // spread over steps 1e-2 to 1e-5 reaches 7e-4 at mid-phase samples), so here
                // they are held to 1e-3 only; the fixed-mesh test below, free of those jumps,
                // holds the same exact derivatives to 1e-6.
                // Under the split push-off every difference goes through a double support whose
                // landing the impulse has moved: the rest is held to 5e-5 and 1e-5.
                let split = p.timing.closure().pre_emptive_impulse();
                let bound = match (class, split, split == Some(j)) {
                    (2, _, true) => 1e-3,
                    (2, Some(_), false) => 5e-5,
                    (2, None, _) => 1e-5,
                    (_, Some(_), _) => 1e-5,
                    _ => 1e-6,
                };
                assert!(
                    err <= bound,
                    "case {case} (x {x}), row {i} of {n}, d/dx{j}: exact {exact_ij} vs differences {} (relative {err:.2e})",
                    fd[i]
                );
            }
        }
        checked += 1;
    }
    println!(
        "{checked} periodic cases, {entries} derivatives; worst relative error: cost {:.2e}, swing samples {:.2e}, double-support samples {:.2e}, scalars {:.2e}",
        worst[0], worst[1], worst[2], worst[3]
    );
    assert!(checked >= 10, "only {checked} of 16 cases evaluated");
}

/// Compares the exact gradients of `p` at `x` (its evaluation `e`) with Richardson differences
/// of `reference`, along every design direction whose difference points keep the step counts
/// `mesh` gives (one discrete map), each row held to 1e-6 of its family's largest derivative
/// (clearance kinks aside); `label` names the case in a failure. Returns the derivatives
/// compared and the worst relative error.
fn compare_on_fixed_mesh<T: PartialEq>(
    reference: &GaitProblem,
    p: &GaitProblem,
    state: &mut GaitState,
    x: &DVector<f64>,
    e: &Evaluation,
    mesh: &dyn Fn(&DVector<f64>) -> T,
    label: &str,
) -> (usize, f64) {
    let rates = e.step.shot.initial_rates;
    let exact = p.design_derivatives(state, x, e).unwrap();
    let kink = clearance_kinks(p, e);
    let family = row_family(p, e.path.len());
    let samples = DEFAULT_SAMPLES;
    let reference_state = &mut GaitState::default();
    let (mut entries, mut worst) = (0, 0.0f64);
    for j in 0..x.len() {
        // The impulse's unit `M sqrt(g L)` is large: its differences need a longer step to stay
        // above the root solves' noise.
        let h = if p.timing.closure().pre_emptive_impulse() == Some(j) {
            4e-4
        } else {
            1e-4
        } * x[j].abs().max(0.1);
        if !same_mesh_around(x, j, h, mesh) {
            continue;
        }
        let Some(fd) = richardson(reference, reference_state, x, j, h, rates) else {
            continue;
        };
        let ex = exact_column(&exact, j);
        for i in 0..fd.len() {
            if i >= 1 && i <= samples && kink[i - 1] {
                continue;
            }
            let scale = family(i).1.map(|r| fd[r].abs()).fold(0.0, f64::max).max(1e-9);
            let err = (ex[i] - fd[i]).abs() / scale;
            worst = worst.max(err);
            entries += 1;
            assert!(
                err <= 1e-6,
                "{label}, row {i} ({}), d/dx{j}: exact {} vs differences {} (relative {err:.2e})",
                row_name(p, i),
                ex[i],
                fd[i]
            );
        }
    }
    (entries, worst)
}

/// On a fixed mesh (RK4, `n = ceil(T / 1 ms)` steps shortened evenly) an evaluation is a smooth
/// map of the design, with no adaptive step selection to add noise to the differences: there the
/// exact gradients are held to 1e-6 everywhere, path samples at the swing's ends included (the
/// adaptive test's floor there is its mesh, not the derivatives). The swing time's direction
/// stretches the mesh, whose effect differs from the continuous `q'(t) c dT` by the derivative of
/// RK4's own error, hence the fine step.
#[test]
fn on_a_fixed_mesh_the_exact_gradients_are_the_derivatives_of_the_discrete_map() {
    let mut cases = Cases(20261217);
    let closures = [
        Timing::MochonMcmahon(MochonMcmahon),
        Timing::HipTravel(HipTravel),
        Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 }),
    ];
    let impacts = [
        HeelStrike::Transfer,
        HeelStrike::DoubleSupport,
        HeelStrike::ThesisEuclidean,
    ];
    let settings = fixed_mesh();
    let (mut checked, mut entries, mut worst) = (0, 0usize, 0.0f64);
    for case in 0..24 {
        let body = Body::from_height_mass(cases.within(1.55, 1.95), cases.within(50.0, 100.0)).unwrap();
        let walker = Walker::new(body, cases.parameters()).unwrap();
        let l = walker.body.leg_length();
        let timing = cases.pick(&closures);
        let speed = cases.within(0.8, 1.6);
        let impact = cases.pick(&impacts);
        let cost = CostModel::thesis();
        let reference = GaitProblem::new(walker.clone(), speed, timing, impact, cost.clone(), settings).unwrap();
        let p = GaitProblem::new(walker, speed, timing, impact, cost, settings)
            .unwrap()
            .with_gradients(Gradients::Exact);
        let s = cases.within(0.6, 0.9) * l;
        let x = match timing {
            Timing::MochonMcmahon(_) => DVector::from_vec(vec![s]),
            _ => DVector::from_vec(vec![s, cases.within(0.4, 0.9) * (s / (2.0 * l)).asin()]),
        };
        let state = &mut GaitState::default();
        let Ok(e) = p.evaluate_gait(state, &x) else { continue };
        let steps = |x: &DVector<f64>| {
            p.gait(&GaitState::default(), x)
                .map(|g| (g.swing_time / FIXED_STEP_S).ceil())
                .ok()
        };
        let label = format!("case {case} ({}, {impact:?}, x {x})", timing.closure().name());
        let (compared, case_worst) = compare_on_fixed_mesh(&reference, &p, state, &x, &e, &steps, &label);
        entries += compared;
        worst = worst.max(case_worst);
        checked += 1;
    }
    println!("{checked} fixed-mesh cases, {entries} derivatives; worst relative error {worst:.2e}");
    assert!(
        checked >= 15 && entries >= 1000,
        "only {checked} of 24 cases, {entries} derivatives"
    );
}

/// The periodic closure on a fixed mesh (RK4, 1 ms, swing and double support), every other case
/// under the split push-off: its swing time a root, double support solved for its push-off
/// force, and every derivative held to 1e-6 of its
/// family's largest, double support's samples included (the adaptive periodic test's floor,
/// 2.6e-6 there, is its meshes').
#[test]
fn periodic_on_a_fixed_mesh_the_exact_gradients_are_the_derivatives_of_the_discrete_map() {
    let (mut cases, mut impulses) = (Cases(20261218), Cases(26));
    let settings = fixed_mesh();
    let (mut checked, mut entries, mut worst) = (0, 0usize, 0.0f64);
    for case in 0..12 {
        let impulse = (case % 2 == 1).then(|| impulses.within(0.02, 0.2));
        let (reference, p, x) = periodic_case(&mut cases, settings, impulse);
        let state = &mut GaitState::default();
        let Ok(e) = p.evaluate_gait(state, &x) else { continue };
        let rates = e.step.shot.initial_rates;
        // The meshes' step counts: the swing's and double support's.
        let meshes = |x: &DVector<f64>| {
            let mut s = GaitState::default();
            s.warm_start(rates);
            reference.evaluate_gait(&mut s, x).ok().map(|e| {
                let ds_steps = e.step.periodic().map_or(0, |p| p.phase.mesh().len());
                (e.step.shot.trajectory.knots().len(), ds_steps)
            })
        };
        let label = format!("case {case} (x {x})");
        let (compared, case_worst) = compare_on_fixed_mesh(&reference, &p, state, &x, &e, &meshes, &label);
        entries += compared;
        worst = worst.max(case_worst);
        checked += 1;
    }
    println!("{checked} periodic fixed-mesh cases, {entries} derivatives; worst relative error {worst:.2e}");
    assert!(
        checked >= 8 && entries >= 500,
        "only {checked} of 12 cases, {entries} derivatives"
    );
}
