"""What the studies on the sweep machinery share: the band metrics they read, how a study runs its
sweep (into ``out_dir/<sweep file name>``), the vehicle file a sweep case loads, and the
parabola through a grid minimum.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..sweep.run import SweepResult, run_sweep
from ..vehicle.definition import Vehicle
from ..vehicle.outputs import POINTS

__all__ = ["BOUNCE_BAND", "PITCH_BAND", "SPERLING_METRICS", "run_study_sweep",
           "sweep_model_file", "parabolic_minimum"]

#: Sweep metrics of the car-body bounce and pitch acceleration RMS in the rigid-body band.
BOUNCE_BAND = "band_rms.bounce_0.3_3"
PITCH_BAND = "band_rms.pitch_0.3_3"
#: The Sperling index (RMS route) at each car-body point, as sweep metrics.
SPERLING_METRICS = tuple(f"sperling.{p}" for p in POINTS)


def run_study_sweep(sweep, out_dir, executor, progress, workers=None, fresh=False,
                    plot: bool = True) -> SweepResult:
    """Run ``sweep`` into ``out_dir/<name>``, the name of its sweep file without ``.toml``."""
    name = sweep.origin.removesuffix(".toml")
    target = None if out_dir is None else f"{out_dir}/{name}"
    return run_sweep(sweep, target, executor=executor, workers=workers, progress=progress,
                     fresh=fresh, label=name, plot=plot)


def sweep_model_file(model) -> str:
    """A vehicle name or path for the sweep cases; a :class:`Vehicle` must be its own file's
    (sweep cases load the vehicle in the worker, by name or path)."""
    if not isinstance(model, Vehicle):
        return model
    path = Path(model.path) if model.path else None
    if path is None or not path.is_file() or Vehicle.load(path).digest != model.digest:
        raise InputError(f"vehicle '{model.name}': a sweep needs a vehicle file; this one was "
                         "changed after loading (write it to a TOML file first)")
    return str(path)


def parabolic_minimum(x, y) -> tuple[float, float]:
    """(refined, grid) minimum of y over x, the refined one by a parabola in log x through the
    grid minimum and its neighbours (the grid value at an end of the grid)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(y)
    if not ok.any():
        return math.nan, math.nan
    i = int(np.nanargmin(np.where(ok, y, np.nan)))
    grid = float(x[i])
    if i == 0 or i == len(x) - 1 or not (ok[i - 1] and ok[i + 1]):
        return grid, grid
    u = np.log(x[i - 1:i + 2])
    a, b, _ = np.polyfit(u, y[i - 1:i + 2], 2)
    if a <= 0:
        return grid, grid
    return float(np.exp(np.clip(-b / (2 * a), u[0], u[2]))), grid
