"""Sweep engines: the case function each engine runs, and the registry of engines.

An engine is a module with ``evaluate_case(params) -> dict`` (nested metrics), ``METRICS`` (their
names once flattened) and ``CASE_KEYS`` (the keys it takes): ``linear``
(:mod:`rail_mbs.studies.linear`), ``exudyn`` (:mod:`rail_mbs.studies.exudyn`) and
``exudyn-pem`` here (an Exudyn run against the PEM PSD). :func:`run_case` is what every worker
runs: plain parameters in, flattened floats out, failures and interrupts as picklable
exceptions (:class:`CaseFailed`, :class:`CaseInterrupted`).
"""

from __future__ import annotations

from ..errors import InputError, RunError, Terminated
from ..mbs.analysis import compare_with_pem
from ..scenario import Scenario, key_names, scenario_from_mapping
from ..studies.linear import case_vehicle
from ..vehicle.outputs import BANDS_HZ, OUTPUTS, POINTS, band_suffix

__all__ = [
    "ENGINES",
    "PEM_METRICS",
    "WELCH_KEEP_MAX_HZ",
    "CaseFailed",
    "CaseInterrupted",
    "register_engine",
    "ignored_keys",
    "run_case",
    "evaluate_pem_comparison_case",
]

#: Engines: the case function of each is ``evaluate_case`` of its module (``METRICS``: the
#: metric names it returns once flattened; ``CASE_KEYS``: the keys it takes).
#: ``exudyn-pem`` is the Exudyn run compared with the PEM PSD
#: (:func:`rail_mbs.mbs.analysis.compare_with_pem`): Welch/PEM band-RMS ratios and the Welch PSD
#: itself kept in the case record (the Monte Carlo study uses it).
ENGINES = ("linear", "exudyn", "exudyn-pem")
_ENGINE_MODULES = {"linear": "rail_mbs.studies.linear", "exudyn": "rail_mbs.studies.exudyn"}
# Per engine: keys accepted but without effect there (hashed and shown, not passed on).
_IGNORED = {"linear": ("seed", "duration", "dt"), "exudyn": (), "exudyn-pem": ()}


class CaseFailed(RuntimeError):
    """A case raised; carries the one-line ``Type: message`` (always picklable)."""


class CaseInterrupted(RuntimeError):
    """A ``KeyboardInterrupt`` (or a subclass, e.g. SIGTERM's :class:`Terminated`) raised
    inside a case, carried as a plain picklable exception: it crosses a process or network
    boundary intact and does not end a Dask worker (which a ``KeyboardInterrupt`` would). The
    sweep raises it again as an interrupt (:meth:`as_interrupt`): it stops, and the case is not
    recorded."""

    def __init__(self, message: str, terminated: bool = False):
        super().__init__(message, terminated)

    def __str__(self) -> str:
        return self.args[0]

    def as_interrupt(self) -> KeyboardInterrupt:
        return (Terminated if self.args[1] else KeyboardInterrupt)(self.args[0])


# ------------------------------------------------------------------------------ the case function
def register_engine(name: str, module: str, ignored=()) -> None:
    """Add an engine of your own: ``module`` is the name of a module importable in every worker
    (local or Dask) that defines ``evaluate_case(params) -> dict`` of metrics, ``METRICS`` (the
    flattened names) and ``CASE_KEYS`` (the keys it takes; ``model`` if it builds a vehicle).
    ``ignored``: keys accepted but without effect. A sweep file then names it as ``engine``."""
    if name in ENGINES:
        raise InputError(f"engine '{name}' is built in")
    _ENGINE_MODULES[name] = module
    _IGNORED[name] = tuple(ignored)


def ignored_keys(engine: str) -> tuple:
    """The keys engine ``engine`` accepts without effect (hashed and shown, not passed on)."""
    return tuple(_IGNORED.get(engine, ()))


def _engine_names() -> tuple:
    return ENGINES + tuple(k for k in _ENGINE_MODULES if k not in ENGINES)


def _engine_module(engine: str, required: bool = True, module_name: str | None = None):
    """The module-like object of an engine (``evaluate_case``, ``METRICS``, ``CASE_KEYS``);
    ``module_name`` as sent by the parent (a worker does not see :func:`register_engine`)."""
    import importlib

    if engine == "exudyn-pem":
        return _PemComparisonEngine
    name = module_name or _ENGINE_MODULES.get(engine)
    try:
        module = importlib.import_module(name)
    except ImportError as exc:
        if required:
            raise RunError(f"engine '{engine}': cannot import {name}: {_one_line(exc)}") from None
        module = None
    if module is not None and hasattr(module, "evaluate_case"):
        return module
    if required:
        raise RunError(f"engine '{engine}': {name}.evaluate_case is not available")
    return None


def run_case(engine: str, params: dict, module: str | None = None) -> dict:
    """Run one case: ``params`` = the model (``"model"``) and the case parameters; ``module``:
    the engine's module name (for an engine added by :func:`register_engine`).

    Returns the flattened scalar metrics ``{"sperling.centre": 2.1, ...}`` (plain floats). A
    failure raises :class:`CaseFailed` with the one-line ``Type: message`` (picklable, so it
    crosses process and network boundaries intact); an interrupt inside the case raises
    :class:`CaseInterrupted`. Top-level and free of global state, so a process pool or a Dask
    worker can run it.
    """
    try:
        engine_module = _engine_module(engine, module_name=module)
        passed = {k: v for k, v in params.items() if k not in _IGNORED.get(engine, ())}
        return _flatten_metrics(engine_module.evaluate_case(passed))
    except KeyboardInterrupt as exc:  # any subclass: an interrupt, never a failed case
        raise CaseInterrupted(_one_line(exc), isinstance(exc, Terminated)) from None
    except Exception as exc:  # noqa: BLE001 - every failure becomes the case's status
        raise CaseFailed(_one_line(exc)) from None


# ------------------------------------------------------------------------------ exudyn engine
_BANDS = tuple((lo, hi, band_suffix(lo, hi)) for lo, hi in BANDS_HZ)
#: Highest frequency of the Welch PSD kept in a case record (``welch.f_hz``, ``welch.<output>``).
WELCH_KEEP_MAX_HZ = 30.0

PEM_METRICS = (
    tuple(f"ratio.{o}_{b}" for o in OUTPUTS for _, _, b in _BANDS)
    + tuple(f"band_rms.{o}_{b}" for o in OUTPUTS for _, _, b in _BANDS)
    + tuple(f"{kind}.{p}" for kind in ("sperling", "sperling_cubic", "wb_rms", "nmv_z")
            for p in POINTS))
_PEM_CASE_KEYS = tuple(k for k in key_names(include_aliases=False) if k != "model") + (
    "mass_ratio", "inertia_ratio")


def evaluate_pem_comparison_case(params: dict) -> dict:
    """One ``exudyn-pem`` case: an Exudyn run and its Welch PSD against the PEM PSD of the
    linear model (:func:`rail_mbs.mbs.analysis.compare_with_pem`, the Fig. 15 function).

    ``params``: ``model``, ``absorber``, ``isolator``, ``mass_ratio``/``inertia_ratio``,
    dotted vehicle keys (:func:`rail_mbs.studies.linear.case_vehicle`); ``speed_kmh`` (default
    350), ``spectrum``, ``seed``, ``duration`` (s), ``dt`` (s), ``scale``, ``user_function``
    (defaults of :class:`rail_mbs.scenario.Scenario`).

    Returns nested metrics (:data:`PEM_METRICS` once flattened): ``ratio`` = Welch band RMS /
    PEM band RMS per output and band (0.3–3, 3–20 Hz), the Welch ``band_rms``, the ride
    indices of the run, and the Welch PSD up to :data:`WELCH_KEEP_MAX_HZ` (arrays
    ``welch.f_hz``, ``welch.<output>``; kept in the case record, not CSV columns).
    """
    import numpy as np


    vehicle = case_vehicle({"speed_kmh": Scenario.speed_kmh, **params},
                           (*_PEM_CASE_KEYS, "model"), "exudyn-pem")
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


class _PemComparisonEngine:
    """The ``exudyn-pem`` engine as seen by :func:`run_case` (module-like)."""

    METRICS = PEM_METRICS
    CASE_KEYS = _PEM_CASE_KEYS
    evaluate_case = staticmethod(evaluate_pem_comparison_case)


def _one_line(exc: BaseException) -> str:
    if isinstance(exc, CaseFailed):
        return str(exc)
    text = " ".join(str(exc).split())
    if len(text) > 400:
        text = text[:397] + "..."
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _flatten_metrics(result, prefix: str = "") -> dict:
    """Nested dicts of numbers -> ``{"a.b": float}``; 1-D numeric arrays are kept as lists of
    floats (stored in the case record, never a CSV column); strings and the rest dropped."""
    out = {}
    if isinstance(result, dict):
        for key, value in result.items():
            out.update(_flatten_metrics(value, f"{prefix}{key}."))
        return out
    if isinstance(result, bool):
        return out
    try:
        import numpy as np

        if isinstance(result, (list, tuple)):
            result = np.asarray(result)
        if isinstance(result, np.ndarray):
            if result.ndim == 1 and result.dtype.kind in "fiu":
                out[prefix[:-1]] = [float(x) for x in result]
                return out
            if result.ndim != 0:
                return out
            result = result.item()
        elif isinstance(result, np.generic):
            result = result.item()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(result, (int, float)) and not isinstance(result, bool):
        out[prefix[:-1]] = float(result)
    return out
