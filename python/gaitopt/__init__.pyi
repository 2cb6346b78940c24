"""Type stubs of gaitopt (see the module's docstrings for units)."""

import os
from typing import Any, Dict, List, Optional, Union

__version__: str

RunFile = Union[str, os.PathLike[str], Dict[str, Any]]

def shoot(run: RunFile, variant: Optional[str] = None, overrides: Optional[Dict[str, Any]] = None) -> Dict[str, Any]:
    """One swing by shooting; ``trajectory`` holds numpy arrays (s, deg, deg/s)."""

def optimize(run: RunFile, speed: Optional[float] = None, variant: Optional[str] = None, overrides: Optional[Dict[str, Any]] = None) -> Dict[str, Any]:
    """The energy-optimal gait at ``speed`` m/s (step length m, cadence steps/min, cost J/m)."""

def sweep(run: RunFile, out: Optional[Union[str, os.PathLike[str]]] = None, threads: Optional[int] = None) -> Dict[str, Any]:
    """Every (variant, speed) point; the summary the CLI writes, the same for any ``threads``."""

def fit(run: RunFile, swing: Optional[Union[str, os.PathLike[str]]] = None, out: Optional[Union[str, os.PathLike[str]]] = None) -> Dict[str, Any]:
    """k, b, c fitted to a measured swing; values (dimensionless, N m s/rad) and RMS residual (deg)."""

def data_sets() -> List[Dict[str, Any]]:
    """The shipped observed data (speed m/s, step length m, cadence steps/min, swing time s)."""

def to_jsonable(value: Any) -> Any:
    """numpy arrays back to lists."""

def points_frame(summary: Dict[str, Any]) -> Any:
    """A sweep's points as a pandas DataFrame."""
