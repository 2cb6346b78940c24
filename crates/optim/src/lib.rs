//! # gait-optim: the energy-optimal gait at a given speed
//!
//! Given a walker, a speed, a timing closure, a heel-strike model and a cost model (a sum of
//! named terms: heel strike, knee lock, friction, swing launch, the anti-gravity muscles'
//! positive work, Kuo's swing-leg cost), find the step length and stance
//! angle at toe-off that minimise the energy lost per metre under the gait constraints
//! (MODEL.md sections 6 and 7), and report the active constraints and the KKT residual.
//!
//! - [`gait`]: design variables to boundary conditions and swing time, the step's evaluation,
//!   constraints sampled along the dense swing, and their exact design sensitivities.
//! - [`cost`]: the cost-model library, each term with its citation.
//! - [`sqp`]: a trust-region Sl1QP method behind the [`sqp::ConstrainedProblem`] trait, run by
//!   argmin's executor, and a screening multistart; [`qp`]: its QP subproblem on clarabel.
//! - [`optimum`]: the whole optimisation and its report; [`evidence`]: the design-space grid
//!   behind a speed without a feasible gait, and the restoration from its feasible design.
//! - [`fit`]: identification of k, b and c from a measured swing (bounded Levenberg-Marquardt).
//!
//! The solver knows nothing of gaits: it is tested on textbook problems.
//!
//! ```
//! use gait_model::{body::Body, impact::HeelStrike, shooting::ShootingSettings};
//! use gait_model::walker::{SwingParameters, Walker};
//! use gait_optim::{cost::CostModel, gait::{FixedFraction, GaitProblem, GaitState, Timing}};
//! use gait_optim::optimum::{optimize, OptimizeSettings};
//!
//! let walker = Walker::new(Body::wbds_young_adult()?, SwingParameters::thesis_improved())?;
//! let problem = GaitProblem::new(walker, 1.3, Timing::FixedFraction(FixedFraction { swing_fraction: 0.8 }),
//!     HeelStrike::Transfer, CostModel::thesis(), ShootingSettings::default())?;
//! let best = optimize(&problem, &mut GaitState::default(), &OptimizeSettings::default(), &[]);
//! assert_eq!(best.status.to_string(), "optimal");
//! let cadence = best.gait.as_ref().unwrap().cadence;
//! assert!(cadence > 60.0 && cadence < 200.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod cost;
pub mod error;
pub mod evidence;
pub mod fit;
pub mod gait;
pub mod optimum;
mod polish;
pub mod qp;
pub mod sqp;
pub mod status;
