"""Loaders for the folders the command line writes: each returns the result object (or the
table) the command computed, so a saved run can be looked at, plotted and compared later.

==============================  =====================================  =========================
folder written by               files                                  loader
==============================  =====================================  =========================
``rail-mbs simulate``           history.npz, summary.json, psd.csv     :func:`load_simulation`
``rail-mbs compare``            comparison.json, comparison_psd.npz    :func:`load_comparison`
``rail-mbs psd``                psd.csv (psd_variant_N.csv,            :func:`load_psd`,
                                psd_comparison.csv)                    :func:`load_psd_variants`
``rail-mbs ride --out``,        ride.csv                               :func:`load_ride_table`
``rail-mbs plot``
``rail-mbs reproduce``          results.json, report.md                :func:`load_report`
``rail-mbs sweep``              sweep.json, results.csv, cases/        :meth:`SweepResult.load`,
                                                                       :func:`load_sweep_table`
==============================  =====================================  =========================

:func:`load_folder` picks the loader from the files present. Every loader raises
:class:`rail_mbs.errors.InputError` (one line naming the file) for a missing or unreadable
folder.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from .errors import InputError
from .io import save_npz
from .mbs.analysis import PemComparison
from .mbs.simulation import load_simulation
from .ride.psd import PSDResult, read_psd_csv
from .sweep.run import SWEEP_FILE, SweepResult

__all__ = ["load_simulation", "load_comparison", "save_comparison_psds", "load_psd",
           "load_psd_variants", "load_ride_table", "load_report", "load_sweep_table",
           "load_folder", "COMPARISON_PSD_FILE"]

#: The two PSDs of ``rail-mbs compare`` and the run's summary, beside comparison.json.
COMPARISON_PSD_FILE = "comparison_psd.npz"


def _file(directory, name: str) -> Path:
    directory = Path(directory)
    if not directory.is_dir():
        raise InputError(f"{directory}: no such folder")
    path = directory / name
    if not path.is_file():
        raise InputError(f"{path}: missing (not a folder written by this rail-mbs command)")
    return path


def _psd_arrays(prefix: str, psd: PSDResult) -> dict:
    return {f"{prefix}_f_hz": psd.f_hz, **{f"{prefix}_{k}": v for k, v in psd.psd.items()}}


def _psd_from_arrays(arrays: dict, prefix: str, meta: dict) -> PSDResult:
    names = meta["outputs"]
    return PSDResult(arrays[f"{prefix}_f_hz"], {n: arrays[f"{prefix}_{n}"] for n in names},
                     speed_kmh=meta["speed_kmh"], spectrum=meta["spectrum"],
                     label=meta["label"], meta=meta["meta"])


def save_comparison_psds(comparison: PemComparison, directory) -> Path:
    """Write ``comparison_psd.npz``: both PSDs, their descriptions and the run's summary, so
    :func:`load_comparison` returns the comparison exactly."""
    description = {
        "summary": comparison.summary, "bands": [list(b) for b in comparison.bands],
        "ratios": comparison.ratios,
        **{side: {"outputs": list(psd.psd), "speed_kmh": psd.speed_kmh,
                  "spectrum": psd.spectrum, "label": psd.label, "meta": psd.meta}
           for side, psd in (("welch", comparison.welch), ("pem", comparison.pem))}}
    return save_npz(Path(directory) / COMPARISON_PSD_FILE, compressed=True,
                    **_psd_arrays("welch", comparison.welch),
                    **_psd_arrays("pem", comparison.pem),
                    description_json=np.array(json.dumps(description)))


def load_comparison(directory) -> PemComparison:
    """The :class:`~rail_mbs.mbs.analysis.PemComparison` of a ``rail-mbs compare`` folder."""
    path = _file(directory, COMPARISON_PSD_FILE)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
        description = json.loads(str(arrays["description_json"]))
    except (OSError, ValueError, KeyError) as exc:
        raise InputError(f"{path}: not a comparison written by rail-mbs compare ({exc})") \
            from None
    return PemComparison(welch=_psd_from_arrays(arrays, "welch", description["welch"]),
                         pem=_psd_from_arrays(arrays, "pem", description["pem"]),
                         ratios=description["ratios"], summary=description["summary"],
                         bands=tuple(tuple(b) for b in description["bands"]))


def load_psd(directory) -> PSDResult:
    """The PSDs of a ``rail-mbs psd`` folder (``psd.csv`` and ``psd.json``; the first
    vehicle): :meth:`PSDResult.load`."""
    _file(directory, "psd.csv")
    return PSDResult.load(directory)


def load_psd_variants(directory) -> dict:
    """``{label: PSDResult}`` of every vehicle of a ``rail-mbs psd`` folder, in order (one
    entry, labelled by nothing, for a single-vehicle run)."""
    directory = Path(directory)
    if not (directory / "psd_comparison.csv").is_file():
        return {"": load_psd(directory)}
    out = {}
    for row in load_ride_table(directory, "psd_comparison.csv"):
        psd = read_psd_csv(_file(directory, row["file"]))
        psd.label = row["variant"]
        out[row["variant"]] = psd
    return out


def load_ride_table(directory, name: str = "ride.csv") -> list[dict]:
    """Rows of a table the CLI wrote (``ride.csv`` of ``ride --out`` or ``plot``), numbers as
    floats."""
    path = _file(directory, name)
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    for row in rows:
        for key, value in row.items():
            try:
                row[key] = float(value)
            except (TypeError, ValueError):
                pass
    return rows


def load_report(directory) -> dict:
    """``results.json`` of a ``rail-mbs reproduce`` folder (every number of the report)."""
    path = _file(directory, "results.json")
    try:
        return json.loads(path.read_text())
    except ValueError as exc:
        raise InputError(f"{path}: not JSON ({exc})") from None


def load_sweep_table(directory) -> list[dict]:
    """Rows of ``results.csv`` of a ``rail-mbs sweep`` folder (one per finished case)."""
    return load_ride_table(directory, "results.csv")


def load_folder(directory):
    """What a CLI folder holds, as the class that wrote it, by its files: a SimulationResult
    (simulate), a PemComparison (compare), the results dict (reproduce), a SweepResult (sweep;
    the rows of results.csv for a folder without sweep.json), rows (ride, plot) or a
    PSDResult (psd), in that order of precedence."""
    directory = Path(directory)
    if not directory.is_dir():
        raise InputError(f"{directory}: no such folder")
    for name, loader in (("history.npz", load_simulation),
                         (COMPARISON_PSD_FILE, load_comparison),
                         ("results.json", load_report), (SWEEP_FILE, SweepResult.load),
                         ("results.csv", load_sweep_table),
                         ("ride.csv", load_ride_table), ("psd.csv", load_psd)):
        if (directory / name).is_file():
            return loader(directory)
    raise InputError(f"{directory}: holds no result file of rail-mbs (history.npz, "
                     f"{COMPARISON_PSD_FILE}, results.json, results.csv, ride.csv, psd.csv)")


