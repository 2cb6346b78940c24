"""Type stubs of gaitopt (see the module's docstrings for units).

The results are the JSON the ``gait`` command line writes, as dicts: the TypedDicts below name
their main keys (``total=False``: a key is absent where the result has no value for it, e.g. no
``trajectory`` without a gait); every other key the CLI writes is there too.
"""

import os
from typing import Any, Dict, List, Optional, Tuple, TypedDict, Union

import numpy as np

__version__: str

RunFile = Union[str, os.PathLike[str], Dict[str, Any]]
Path = Union[str, os.PathLike[str]]

class Provenance(TypedDict, total=False):
    """What produced a result."""

    tool: str
    command: str
    run_file: str
    run: Dict[str, Any]
    overrides: List[str]
    variant: str
    git: Dict[str, Any]  # {"commit": str, "dirty": bool}

class Trajectory(TypedDict):
    """A swing from toe-off to heel strike."""

    time_s: np.ndarray  # s, shape (n,)
    angles_deg: np.ndarray  # [theta, phi, sigma], deg, shape (n, 3)
    rates_deg_s: np.ndarray  # deg/s, shape (n, 3)

class Stride(TypedDict):
    """One stride from the right heel strike to the next."""

    period_s: float
    step_length_m: float
    double_support: str  # "dynamic" or "kinematic"
    samples: List[Dict[str, Any]]  # time_s, pct_gait_cycle, hip_m, right, left

class ShootResult(TypedDict, total=False):
    converged: bool
    initial_rates_deg_s: List[float]
    final_angles_deg: List[float]
    ledger: Dict[str, float]  # J
    trajectory: Trajectory
    warnings: List[str]
    provenance: Provenance

class OptimizeResult(TypedDict, total=False):
    status: str
    speed_m_s: float
    step_length_m: float
    cadence_steps_min: float
    swing_time_s: float
    double_support_s: float
    cost_J_per_m: float
    cost_of_transport: float
    active_constraints: List[str]
    margins: List[Dict[str, Any]]
    trajectory: Trajectory
    stride: Stride
    model: Dict[str, Any]
    provenance: Provenance

class VariantSummary(TypedDict, total=False):
    name: str
    label: str
    model: Dict[str, Any]
    optimal_points: int
    other_points: List[Dict[str, Any]]
    against: Dict[str, Dict[str, Optional[float]]]
    against_at_common_speeds: Dict[str, Dict[str, Optional[float]]]
    grid: Dict[str, Any]

class SweepSummary(TypedDict, total=False):
    speeds_m_s: List[float]
    common_speeds_m_s: List[float]
    data_sets: List[Dict[str, Any]]
    variants: List[VariantSummary]
    points: List[Dict[str, Any]]
    figures: List[str]
    warnings: List[str]
    provenance: Provenance

class FitResult(TypedDict, total=False):
    parameters: Dict[str, Dict[str, float]]
    residual_rms_deg: float
    free_pendulum_rms_deg: float
    provenance: Provenance

class Calibration(TypedDict, total=False):
    term: str
    coefficient: float
    at_bound: bool
    indistinguishable: List[float]
    term_needed: bool
    cadence_rel_rmse: float
    compared: int
    observations: int
    data: str
    citation: str
    trials: List[Dict[str, Any]]
    cross_validation: Any
    provenance: Provenance

def shoot(run: RunFile, variant: Optional[str] = None, overrides: Optional[Dict[str, Any]] = None) -> ShootResult:
    """One swing by shooting; ``trajectory`` holds numpy arrays (s, deg, deg/s)."""

def optimize(run: RunFile, speed: Optional[float] = None, variant: Optional[str] = None, overrides: Optional[Dict[str, Any]] = None) -> OptimizeResult:
    """The energy-optimal gait at ``speed`` m/s (step length m, cadence steps/min, cost J/m)."""

def sweep(run: RunFile, out: Optional[Path] = None, threads: Optional[int] = None) -> SweepSummary:
    """Every (variant, speed) point; the summary the CLI writes, the same for any ``threads``."""

def fit(run: RunFile, swing: Optional[Path] = None, out: Optional[Path] = None) -> FitResult:
    """k, b, c fitted to a measured swing; values (dimensionless, N m s/rad) and RMS residual (deg)."""

def calibrate(run: RunFile, out: Optional[Path] = None) -> Calibration:
    """The open cost coefficient calibrated on observed cadence (``gait calibrate``)."""

def example(name: str = "optimal-gait.json") -> str:
    """The installed copy of an example run file (``experiments/NAME``), its links intact."""

def data_sets() -> List[Dict[str, Any]]:
    """The shipped observed data (speed m/s, step length m, cadence steps/min, swing time s)."""

def to_jsonable(value: Any) -> Any:
    """numpy arrays back to lists."""

def to_mot(result: OptimizeResult, path: Path) -> Tuple[str, str]:
    """The stride as an OpenSim ``.mot`` at ``path`` and a CSV over % gait cycle beside it."""

def points_frame(summary: SweepSummary) -> Any:
    """A sweep's points as a pandas DataFrame: every ``points.csv`` column, grid fields too."""

def trajectory_frame(result: Union[ShootResult, OptimizeResult]) -> Any:
    """The swing as a pandas DataFrame (time s, angles deg, rates deg/s, knee flexion deg)."""

def stride_frame(result: OptimizeResult) -> Any:
    """The stride over % of the gait cycle as a pandas DataFrame (the ``--mot`` CSV's columns)."""
