//! How an optimisation at one speed ended: a typed status, as Clarabel's `SolverStatus` and
//! argmin's `TerminationReason` are, written to files as the label its [`Display`](fmt::Display) gives.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// How the optimisation at one speed ended. Only [`OptimumStatus::Optimal`] is an optimum; the
/// two `max-iterations` kinds report a feasible gait that is not a KKT point; the rest report no
/// gait. In files it is the label [`Display`](fmt::Display) prints (`optimal`, `infeasible: ...`), which
/// [`FromStr`] reads back exactly.
#[derive(Clone, Debug, PartialEq)]
pub enum OptimumStatus {
    /// A KKT point at a feasible gait: `optimal`.
    Optimal,
    /// A feasible gait when the iteration budget ran out: `max-iterations`.
    MaxIterations,
    /// A feasible gait, the best found, on the edge of the toe-off geometry's reach, where the
    /// toe-off angles' derivative is unbounded and no KKT point exists in `(S, theta_i)`.
    OnReachEdge {
        /// The `toe_reach` margin there, m (printed to two significant digits).
        toe_reach_m: f64,
    },
    /// No design meets every constraint: `infeasible: {reason}` (the evidence grid beside it).
    Infeasible {
        /// What was violated and what was tried.
        reason: String,
    },
    /// Infeasible because a foot would have to pull on the ground (this model's walk-to-run
    /// transition): `no walking gait: {reason}`.
    NoWalkingGait {
        /// Which foot, and its reaction.
        reason: String,
    },
    /// The wall-clock limit passed: `failed: time limit of {seconds} s exceeded`.
    TimeLimit {
        /// The limit, s.
        seconds: f64,
    },
    /// A numerical failure or a search that did not reach a feasible design known to exist:
    /// `failed: {reason}`.
    Failed {
        /// What failed.
        reason: String,
    },
}

const REACH_EDGE_HEAD: &str = "max-iterations: on the edge of the toe-off reach (toe_reach = ";
const REACH_EDGE_TAIL: &str = " m), where the toe-off angles' derivative is unbounded and no KKT point exists in (S, theta_i); the gait is feasible, the best found";

impl OptimumStatus {
    /// The label's kind: `optimal`, `max-iterations`, `infeasible`, `no walking gait` or
    /// `failed` (what a report counts by).
    pub fn kind(&self) -> &'static str {
        match self {
            OptimumStatus::Optimal => "optimal",
            OptimumStatus::MaxIterations | OptimumStatus::OnReachEdge { .. } => "max-iterations",
            OptimumStatus::Infeasible { .. } => "infeasible",
            OptimumStatus::NoWalkingGait { .. } => "no walking gait",
            OptimumStatus::TimeLimit { .. } | OptimumStatus::Failed { .. } => "failed",
        }
    }

    /// Whether the optimisation ended at a feasible gait (optimal or not).
    pub fn has_gait(&self) -> bool {
        matches!(
            self,
            OptimumStatus::Optimal | OptimumStatus::MaxIterations | OptimumStatus::OnReachEdge { .. }
        )
    }

    /// A failure with `reason`.
    pub fn failed(reason: impl Into<String>) -> Self {
        OptimumStatus::Failed { reason: reason.into() }
    }
}

impl fmt::Display for OptimumStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OptimumStatus::Optimal => f.write_str("optimal"),
            OptimumStatus::MaxIterations => f.write_str("max-iterations"),
            OptimumStatus::OnReachEdge { toe_reach_m } => {
                write!(f, "{REACH_EDGE_HEAD}{toe_reach_m:.1e}{REACH_EDGE_TAIL}")
            }
            OptimumStatus::Infeasible { reason } => write!(f, "infeasible: {reason}"),
            OptimumStatus::NoWalkingGait { reason } => write!(f, "no walking gait: {reason}"),
            OptimumStatus::TimeLimit { seconds } => write!(f, "failed: time limit of {seconds} s exceeded"),
            OptimumStatus::Failed { reason } => write!(f, "failed: {reason}"),
        }
    }
}

/// A label that is no [`OptimumStatus`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{0}` is not a status (optimal, max-iterations, infeasible: ..., no walking gait: ..., failed: ...)")]
pub struct UnknownStatus(pub String);

impl FromStr for OptimumStatus {
    type Err = UnknownStatus;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let reach = s
            .strip_prefix(REACH_EDGE_HEAD)
            .and_then(|r| r.strip_suffix(REACH_EDGE_TAIL))
            .and_then(|v| v.parse().ok());
        let time_limit = s
            .strip_prefix("failed: time limit of ")
            .and_then(|r| r.strip_suffix(" s exceeded"))
            .and_then(|v| v.parse().ok());
        let reason = |head: &str| s.strip_prefix(head).map(String::from);
        Ok(match s {
            "optimal" => OptimumStatus::Optimal,
            "max-iterations" => OptimumStatus::MaxIterations,
            _ if reach.is_some() => OptimumStatus::OnReachEdge {
                toe_reach_m: reach.unwrap_or_default(),
            },
            _ if time_limit.is_some() => OptimumStatus::TimeLimit {
                seconds: time_limit.unwrap_or_default(),
            },
            _ => {
                if let Some(reason) = reason("infeasible: ") {
                    OptimumStatus::Infeasible { reason }
                } else if let Some(reason) = reason("no walking gait: ") {
                    OptimumStatus::NoWalkingGait { reason }
                } else if let Some(reason) = reason("failed: ") {
                    OptimumStatus::Failed { reason }
                } else {
                    return Err(UnknownStatus(s.to_string()));
                }
            }
        })
    }
}

impl Serialize for OptimumStatus {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for OptimumStatus {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let s = String::deserialize(deserializer)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_status_reads_back_from_its_label() {
        let all = [
            OptimumStatus::Optimal,
            OptimumStatus::MaxIterations,
            OptimumStatus::OnReachEdge { toe_reach_m: 3.2e-6 },
            OptimumStatus::Infeasible {
                reason: "ground_clearance violated".into(),
            },
            OptimumStatus::NoWalkingGait {
                reason: "the new stance foot would leave the ground in double support".into(),
            },
            OptimumStatus::TimeLimit { seconds: 0.25 },
            OptimumStatus::failed("failed: nested"),
        ];
        for s in all {
            let label = s.to_string();
            assert_eq!(label.parse::<OptimumStatus>().unwrap(), s, "{label}");
            let json = serde_json::to_string(&s).unwrap();
            assert_eq!(json, format!("{label:?}"));
            assert_eq!(serde_json::from_str::<OptimumStatus>(&json).unwrap(), s);
        }
        // Kinds, as the reports count them.
        assert_eq!(OptimumStatus::TimeLimit { seconds: 1.0 }.kind(), "failed");
        assert_eq!(
            OptimumStatus::OnReachEdge { toe_reach_m: 1e-5 }.kind(),
            "max-iterations"
        );
        assert!("optimal, mostly".parse::<OptimumStatus>().is_err());
    }
}
