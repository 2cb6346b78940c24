"""gaitopt: energy-optimal walking gaits of the ballistic swing model, from Python.

Every function takes a run file as a path or as a dict with the fields of the project's
``docs/RUNFILE.md`` (angles in degrees, rates in deg/s, SI units elsewhere), and returns the JSON
the ``gait`` command line writes for it, as Python objects: trajectories (time, angles, rates)
and the double-support samples become numpy arrays. A bad run file raises ``ValueError`` whose
message names the field's whole path, as the command line's does. Long calls release the GIL and
stop on Ctrl-C (``KeyboardInterrupt``); a sweep keeps the points it finished, so calling it again
with the same ``out`` resumes.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Optional, Union

import numpy as np

from . import _gaitopt

__version__: str = _gaitopt.__version__

RunFile = Union[str, "os.PathLike[str]", Dict[str, Any]]

__all__ = [
    "shoot",
    "optimize",
    "sweep",
    "fit",
    "calibrate",
    "example",
    "data_sets",
    "to_jsonable",
    "to_mot",
    "points_frame",
    "trajectory_frame",
    "stride_frame",
    "__version__",
]


def example(name: str = "optimal-gait.json") -> str:
    """The path of one of the example run files (the repository's ``experiments/*.json``), with
    the calibrations, the fit and the data they link to, as installed with the package:
    ``gaitopt.optimize(gaitopt.example(), speed=1.3, variant=...)`` works from any folder. The
    installed files are read-only copies; copy one to edit it."""
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "share", "experiments")
    path = os.path.join(here, name)
    if not os.path.isfile(path):
        available = sorted(f for f in os.listdir(here) if f.endswith(".json")) if os.path.isdir(here) else []
        raise ValueError(f"example: no run file `{name}` in the package (it has {', '.join(available) or 'none'})")
    return path


def _run_arg(run: RunFile) -> "tuple[str, bool]":
    """The run file as the extension takes it: a path, or JSON text (``True``)."""
    if isinstance(run, dict):
        return json.dumps(run), True
    if isinstance(run, (str, os.PathLike)):
        return os.fspath(run), False
    raise TypeError(f"run: a run-file path or a dict, not {type(run).__name__}")


def _with_arrays(report: Dict[str, Any]) -> Dict[str, Any]:
    """Turns the report's lists of samples into numpy arrays, in place."""
    trajectory = report.get("trajectory")
    if isinstance(trajectory, dict):
        for key in ("time_s", "angles_deg", "rates_deg_s"):
            trajectory[key] = np.asarray(trajectory[key], dtype=float)
    support = report.get("double_support")
    if isinstance(support, dict) and "samples" in support:
        support["samples"] = np.asarray(support["samples"], dtype=float)
    return report


def _assignments(overrides: Optional[Dict[str, Any]]) -> List[str]:
    """``{"knee_friction": 0.05, "timing.closure": "hip-travel"}`` as ``--set`` assignments."""
    return [f"{field}={json.dumps(value)}" for field, value in (overrides or {}).items()]


def shoot(run: RunFile, variant: Optional[str] = None, overrides: Optional[Dict[str, Any]] = None) -> Dict[str, Any]:
    """Solves one swing by shooting (``gait shoot --json``).

    The run file gives ``toe_off_deg`` and ``heel_strike_deg`` ([theta, phi, sigma], deg from the
    downward vertical, positive forward) and ``swing_time_s``. A run file with variants needs
    ``variant``, the name of the one to solve; ``overrides`` maps field paths to values
    (``{"knee_friction": 0.05}``) and edits that model, as ``--set`` does. Returns the report:
    initial rates (deg/s), the Newton and creeping logs, the energy ledger (J), and
    ``trajectory`` with ``time_s`` (s, shape (n,)), ``angles_deg`` (deg, (n, 3)) and
    ``rates_deg_s`` (deg/s, (n, 3)).
    """
    text, is_text = _run_arg(run)
    return _with_arrays(json.loads(_gaitopt.shoot_json(text, is_text, variant, _assignments(overrides))))


def optimize(
    run: RunFile,
    speed: Optional[float] = None,
    variant: Optional[str] = None,
    overrides: Optional[Dict[str, Any]] = None,
) -> Dict[str, Any]:
    """The energy-optimal gait at ``speed`` m/s, or the run file's ``speed_m_s``
    (``gait optimize --json``), of the run file's variant ``variant`` (required when it has
    variants; the error lists them), with ``overrides`` (field path to value) applied to it.

    Returns the optimum: ``status``, ``step_length_m`` (m), ``cadence_steps_min`` (steps/min),
    ``swing_time_s`` (s), ``cost_J_per_m`` (J/m) and its terms, the active constraints and every
    margin, and ``trajectory`` (as in :func:`shoot`) when a gait was found; ``provenance`` names
    the variant solved.
    """
    text, is_text = _run_arg(run)
    return _with_arrays(
        json.loads(_gaitopt.optimize_json(text, is_text, speed, variant, _assignments(overrides)))
    )


def sweep(run: RunFile, out: Optional[Union[str, "os.PathLike[str]"]] = None, threads: Optional[int] = None) -> Dict[str, Any]:
    """Optimises every (variant, speed) point of the run file (``gait sweep``).

    ``out`` is the folder for ``summary.json``, ``points.csv``, ``REPORT.md``, the figures and the
    resumable point files (a temporary folder, removed afterwards, if ``None``). ``threads`` is the
    number of worker threads (all cores if ``None``); the result is the same whatever it is.
    Returns the summary: every point, each variant's errors against the observed data, and the
    provenance.
    """
    text, is_text = _run_arg(run)
    folder = None if out is None else os.fspath(out)
    return json.loads(_gaitopt.sweep_json(text, is_text, folder, threads))


def fit(run: RunFile, swing: Optional[Union[str, "os.PathLike[str]"]] = None, out: Optional[Union[str, "os.PathLike[str]"]] = None) -> Dict[str, Any]:
    """Identifies the swing's muscle and friction parameters from a measured swing (``gait fit``).

    The run file's ``fit`` block names the parameters (``anti_gravity[0..2]`` dimensionless,
    ``hip_friction`` and ``knee_friction`` in N m s/rad) with their bounds, and the measured
    swing (a CSV of ``pct_swing``, ``thigh_deg``, ``shank_deg``); ``swing`` overrides that file.
    ``fit.json`` and ``fit.svg`` go into ``out`` (a temporary folder, removed afterwards, if
    ``None``). Returns the report: each parameter's value and uncertainty, the RMS residual (deg)
    against the free pendulum's.
    """
    text, is_text = _run_arg(run)
    measured = None if swing is None else os.fspath(swing)
    folder = None if out is None else os.fspath(out)
    return json.loads(_gaitopt.fit_json(text, is_text, measured, folder))


def calibrate(run: RunFile, out: Optional[Union[str, "os.PathLike[str]"]] = None) -> Dict[str, Any]:
    """Calibrates the cost coefficient that the run file's cost leaves open (``kuo_swing``'s or
    ``hip_spring``'s) on observed cadence, as ``gait calibrate`` does: the ``calibrate`` block
    gives the coefficient range, the scan and the data set (a shipped one or one of the run's
    ``data_sets``). Its files (``kuo.json`` or ``hip_spring.json`` and the figure) go into ``out``
    (a temporary folder, removed afterwards, if ``None``). Returns the calibration:
    ``coefficient`` (dimensionless), ``cadence_rel_rmse``, every trial, the cross-validation."""
    text, is_text = _run_arg(run)
    folder = None if out is None else os.fspath(out)
    return json.loads(_gaitopt.calibrate_json(text, is_text, folder))


def to_mot(result: Dict[str, Any], path: Union[str, "os.PathLike[str]"]) -> "tuple[str, str]":
    """Writes the stride of an :func:`optimize` result as ``gait optimize --mot`` does: ``path``
    as an OpenSim Storage file (``time``, ``pelvis_tx``, ``pelvis_ty`` in m, ``hip_flexion_r/l``
    and ``knee_angle_r/l`` in deg, OpenSim's signs: the knee negative in flexion) and, beside it
    with the extension ``.csv``, the same over % of the gait cycle (knee flexion positive).
    Returns the two paths. Raises ``ValueError`` naming ``--mot`` where the result has no gait."""
    mot = os.fspath(path)
    _gaitopt.to_mot_json(json.dumps(to_jsonable(result)), mot)
    return mot, os.path.splitext(mot)[0] + ".csv"


def trajectory_frame(result: Dict[str, Any]):
    """The swing of a :func:`shoot` or :func:`optimize` result as a pandas DataFrame, one row per
    sample from toe-off to heel strike: ``time_s`` (s), ``theta_deg``, ``phi_deg``,
    ``sigma_deg`` (the stance leg, the swing thigh and shank, deg from the downward vertical,
    positive forward), their rates ``*_rate_deg_s`` (deg/s) and ``knee_flexion_deg``
    (``phi - sigma``). Needs pandas."""
    import pandas as pd

    t = result.get("trajectory")
    if not isinstance(t, dict):
        raise ValueError(f"result: no trajectory (status {result.get('status', 'unknown')})")
    angles = np.asarray(t["angles_deg"], dtype=float).reshape(-1, 3)
    rates = np.asarray(t["rates_deg_s"], dtype=float).reshape(-1, 3)
    frame = {"time_s": np.asarray(t["time_s"], dtype=float)}
    for i, name in enumerate(("theta", "phi", "sigma")):
        frame[f"{name}_deg"] = angles[:, i]
    for i, name in enumerate(("theta", "phi", "sigma")):
        frame[f"{name}_rate_deg_s"] = rates[:, i]
    frame["knee_flexion_deg"] = angles[:, 1] - angles[:, 2]
    return pd.DataFrame(frame)


def stride_frame(result: Dict[str, Any]):
    """The stride of an :func:`optimize` result over the gait cycle as a pandas DataFrame, the
    columns of the ``--mot`` CSV: ``pct_gait_cycle``, ``time_s``, ``pelvis_tx_m``,
    ``pelvis_ty_m`` (the hip, m), ``hip_flexion_r_deg``, ``knee_flexion_r_deg``,
    ``hip_flexion_l_deg``, ``knee_flexion_l_deg`` (deg, flexion positive), ``right_foot`` and
    ``left_foot`` (``stance`` or ``swing``). Needs pandas."""
    import pandas as pd

    stride = result.get("stride")
    if not isinstance(stride, dict):
        raise ValueError(f"result: no stride (status {result.get('status', 'unknown')})")
    rows = []
    for p in stride["samples"]:
        row = {"pct_gait_cycle": p["pct_gait_cycle"], "time_s": p["time_s"], "pelvis_tx_m": p["hip_m"][0], "pelvis_ty_m": p["hip_m"][1]}
        for side in ("right", "left"):
            leg = p[side]
            s = side[0]
            row[f"hip_flexion_{s}_deg"] = leg["thigh_deg"]
            row[f"knee_flexion_{s}_deg"] = leg["thigh_deg"] - leg["shank_deg"]
        for side in ("right", "left"):
            row[f"{side}_foot"] = "stance" if p[side]["on_ground"] else "swing"
        rows.append(row)
    return pd.DataFrame(rows)


def data_sets() -> List[Dict[str, Any]]:
    """The observed data shipped with gaitopt: a list of ``{name, label, citation, observations}``, each
    observation with ``speed_m_s`` (m/s), ``step_length_m`` (m), ``cadence_steps_min``
    (steps/min), ``swing_time_s`` (s, or ``None``) and ``subject`` (or ``None``)."""
    return json.loads(_gaitopt.data_sets_json())


def to_jsonable(value: Any) -> Any:
    """``value`` with every numpy array turned back into lists: the form the CLI prints."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {k: to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list):
        return [to_jsonable(v) for v in value]
    return value


def points_frame(summary: Dict[str, Any]):
    """A sweep's points as a pandas DataFrame, one row per (variant, speed), with every column of
    its ``points.csv``: ``variant``, then one column per grid field (``knee_friction``,
    ``anti_gravity[2]``, ...) where the run has a grid, ``speed_m_s``, ``status``,
    ``step_length_m``, ``cadence_steps_min``, ``swing_time_s``, ``double_support_s``,
    ``swing_hip_speed_ratio``, ``cost_J_per_m``, ``cost_of_transport``, ``kkt_residual``,
    ``evaluations``, the periodic step's ``duty_factor``, ``push_off_force_N_m``,
    ``push_off_J``, ``toe_off_launch_J``, ``balance_residual_J`` (empty for the other closures),
    and ``active_constraints``. Needs pandas."""
    import io

    import pandas as pd

    return pd.read_csv(io.StringIO(_gaitopt.points_csv(json.dumps(to_jsonable(summary)))))
