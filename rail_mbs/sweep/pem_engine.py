"""The ``exudyn-pem`` sweep engine: an Exudyn run and its Welch PSD against the PEM PSD of the
linear model (:func:`rail_mbs.mbs.analysis.compare_with_pem`): Welch/PEM band-RMS ratios and the
Welch PSD itself kept in the case record (the Monte Carlo study uses it)."""

from __future__ import annotations

import numpy as np

from ..mbs.analysis import compare_with_pem
from ..scenario import Scenario, key_names, scenario_from_mapping
from ..vehicle.outputs import BANDS_HZ, OUTPUTS, POINTS, band_suffix
from .cases import case_vehicle

__all__ = ["METRICS", "PEM_METRICS", "CASE_KEYS", "WELCH_KEEP_MAX_HZ", "evaluate_case",
           "evaluate_pem_comparison_case"]

_BANDS = tuple((lo, hi, band_suffix(lo, hi)) for lo, hi in BANDS_HZ)
#: Highest frequency of the Welch PSD kept in a case record (``welch.f_hz``, ``welch.<output>``).
WELCH_KEEP_MAX_HZ = 30.0

PEM_METRICS = (
    tuple(f"ratio.{o}_{b}" for o in OUTPUTS for _, _, b in _BANDS)
    + tuple(f"band_rms.{o}_{b}" for o in OUTPUTS for _, _, b in _BANDS)
    + tuple(f"{kind}.{p}" for kind in ("sperling", "sperling_cubic", "wb_rms", "nmv_z")
            for p in POINTS))
CASE_KEYS = tuple(k for k in key_names(include_aliases=False) if k != "model") + (
    "mass_ratio", "inertia_ratio")


def evaluate_pem_comparison_case(params: dict) -> dict:
    """One ``exudyn-pem`` case: an Exudyn run and its Welch PSD against the PEM PSD of the
    linear model (:func:`rail_mbs.mbs.analysis.compare_with_pem`, the Fig. 15 function).

    ``params``: ``model``, ``absorber``, ``isolator``, ``mass_ratio``/``inertia_ratio``,
    dotted vehicle keys (:func:`rail_mbs.sweep.cases.case_vehicle`); ``speed_kmh`` (default
    350), ``spectrum``, ``seed``, ``duration`` (s), ``dt`` (s), ``scale``, ``user_function``
    (defaults of :class:`rail_mbs.scenario.Scenario`).

    Returns nested metrics (:data:`PEM_METRICS` once flattened): ``ratio`` = Welch band RMS /
    PEM band RMS per output and band (0.3–3, 3–20 Hz), the Welch ``band_rms``, the ride
    indices of the run, and the Welch PSD up to :data:`WELCH_KEEP_MAX_HZ` (arrays
    ``welch.f_hz``, ``welch.<output>``; kept in the case record, not CSV columns).
    """
    vehicle = case_vehicle({"speed_kmh": Scenario.speed_kmh, **params},
                           (*CASE_KEYS, "model"), "exudyn-pem")
    scenario, choices, _ = scenario_from_mapping(params, "exudyn-pem case",
                                                 extra_keys=("mass_ratio", "inertia_ratio"))
    comparison = compare_with_pem(vehicle, scenario, isolator=choices.isolator,
                                  user_function=choices.user_function)
    welch, pem = comparison.welch, comparison.pem
    out = {"ratio": {}, "band_rms": {}}
    for o in OUTPUTS:
        for lo, hi, tag in _BANDS:
            ref = pem.band_rms(o, lo, hi)
            sim = welch.band_rms(o, lo, hi)
            out["ratio"][f"{o}_{tag}"] = sim / ref if ref > 0 else float("nan")
            out["band_rms"][f"{o}_{tag}"] = sim
    for kind in ("sperling", "sperling_cubic", "nmv_z"):
        out[kind] = dict(comparison.summary.get(kind, {}))
    out["wb_rms"] = dict(comparison.summary.get("wb_rms_m_s2", {}))
    keep = welch.f_hz <= WELCH_KEEP_MAX_HZ
    out["welch"] = {"f_hz": welch.f_hz[keep],
                    **{o: np.asarray(welch.psd[o])[keep] for o in OUTPUTS}}
    return out


#: The engine's names as :func:`rail_mbs.sweep.engines.run_case` reads them.
METRICS = PEM_METRICS
evaluate_case = evaluate_pem_comparison_case
