"""A run folder read back (docs/theory.md §7): :func:`load_simulation` returns the
:class:`~rail_mbs.mbs.result.SimulationResult` that :meth:`SimulationResult.save` wrote,
array for array and field for field (the every-step channels of a run stored at a lower
output rate too)."""

from __future__ import annotations

import json
import zipfile
import zlib
from dataclasses import fields
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..scenario import Scenario
from ..vehicle.definition import Vehicle
from .result import HISTORY_FORMAT, STEP_PREFIX, SimulationResult
from .signals import current_channel_name

__all__ = ["load_simulation"]


def load_simulation(directory) -> SimulationResult:
    """The :class:`SimulationResult` of a run folder written by ``rail-mbs simulate``.

    Reads ``DIR/history.npz`` (channels, units and the result's description in the file)
    and returns the result :func:`simulate` returned, array for array and field for field.

    Raises
    ------
    InputError
        No such folder, no ``history.npz`` in it, or a file not written by
        :meth:`SimulationResult.save` (one line naming the file and what is missing).
    """
    directory = Path(directory)
    path = directory / "history.npz"
    if not directory.is_dir():
        raise InputError(f"{directory}: no such run folder (give a folder written by "
                         "rail-mbs simulate)")
    if not path.is_file():
        raise InputError(f"{path}: missing; a run folder of rail-mbs simulate holds "
                         "history.npz, summary.json and psd.csv")
    try:   # a truncated, empty or foreign file: what it is, not numpy's advice on pickles
        with open(path, "rb") as handle:   # closed here also when numpy gives up on it
            data = np.load(handle, allow_pickle=False)
            arrays = {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error, AttributeError):
        # (a file that is not a zip loads as one array: it has no .files)
        size = path.stat().st_size
        raise InputError(f"{path}: not a history file of rail-mbs simulate ({size} bytes: "
                         "empty, truncated or another kind of file); re-run rail-mbs simulate "
                         "into this folder") from None
    for key in ("channels", "result_json", "time_s"):
        if key not in arrays:
            raise InputError(f"{path}: no '{key}' entry; written by an older rail-mbs "
                             "(re-run rail-mbs simulate to get a loadable folder)")
    try:
        meta = json.loads(str(arrays["result_json"]))
    except ValueError as exc:
        raise InputError(f"{path}: result_json is not JSON ({exc})") from None
    if meta.pop("format", None) != HISTORY_FORMAT:
        raise InputError(f"{path}: history format is not {HISTORY_FORMAT} (written by another "
                         "rail-mbs version)")
    names = [str(n) for n in arrays["channels"]]
    missing = [n for n in names if n not in arrays]
    if missing:
        raise InputError(f"{path}: channels listed but absent: {', '.join(missing)}")
    scenario = _scenario_from_json(meta.pop("scenario"), path)
    if meta.get("vehicle") is not None:
        meta["vehicle"] = Vehicle.from_dict(meta["vehicle"], origin=f"{path} (vehicle)")
    known = {f.name for f in fields(SimulationResult)}
    unknown = sorted(set(meta) - known)
    if unknown:
        raise InputError(f"{path}: result fields this version does not know: "
                         f"{', '.join(unknown)}")
    step_names = [str(n) for n in arrays.get("step_channels", ())]
    missing = [n for n in step_names if STEP_PREFIX + n not in arrays]
    if missing:
        raise InputError(f"{path}: step channels listed but absent: {', '.join(missing)}")
    return SimulationResult(time_s=arrays["time_s"],
                            signals={current_channel_name(n): arrays[n] for n in names
                                     if n != "time_s"},
                            step_signals={current_channel_name(n): arrays[STEP_PREFIX + n]
                                          for n in step_names},
                            scenario=scenario, **meta)


def _scenario_from_json(data: dict, origin) -> Scenario:
    defaults = Scenario()
    values = {}
    for key, value in data.items():
        if isinstance(getattr(defaults, key, None), tuple) and isinstance(value, list):
            value = tuple(tuple(v) if isinstance(v, list) else v for v in value)
        values[key] = value
    try:
        return Scenario(**values)
    except TypeError as exc:
        raise InputError(f"{origin}: scenario does not match this version ({exc})") from None
