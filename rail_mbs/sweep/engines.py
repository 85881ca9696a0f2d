"""Sweep engines: the case function each engine runs, and the registry of engines.

An engine is a module with ``evaluate_case(params) -> dict`` (nested metrics), ``METRICS`` (their
names once flattened) and ``CASE_KEYS`` (the keys it takes), one module per engine: ``linear``
(:mod:`rail_mbs.sweep.linear_engine`), ``exudyn`` (:mod:`rail_mbs.sweep.exudyn_engine`) and
``exudyn-pem`` (:mod:`rail_mbs.sweep.pem_engine`, an Exudyn run against the PEM PSD).
:func:`run_case` is what every worker runs: plain parameters in, flattened floats out, failures and interrupts as picklable
exceptions (:class:`CaseFailed`, :class:`CaseInterrupted`).
"""

from __future__ import annotations

import importlib

import numpy as np

from ..errors import InputError, RunError, Terminated

__all__ = [
    "ENGINES",
    "ENGINE_MODULES",
    "CaseFailed",
    "CaseInterrupted",
    "register_engine",
    "ignored_keys",
    "engine_names",
    "engine_module",
    "run_case",
    "one_line",
    "flatten_metrics",
]

#: Engines: the case function of each is ``evaluate_case`` of its module (``METRICS``: the
#: metric names it returns once flattened; ``CASE_KEYS``: the keys it takes).
#: ``exudyn-pem`` is the Exudyn run compared with the PEM PSD
#: (:func:`rail_mbs.mbs.analysis.compare_with_pem`): Welch/PEM band-RMS ratios and the Welch PSD
#: itself kept in the case record (the Monte Carlo study uses it).
ENGINES = ("linear", "exudyn", "exudyn-pem")
ENGINE_MODULES = {"linear": "rail_mbs.sweep.linear_engine",
                  "exudyn": "rail_mbs.sweep.exudyn_engine",
                  "exudyn-pem": "rail_mbs.sweep.pem_engine"}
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
    ENGINE_MODULES[name] = module
    _IGNORED[name] = tuple(ignored)


def ignored_keys(engine: str) -> tuple:
    """The keys engine ``engine`` accepts without effect (hashed and shown, not passed on)."""
    return tuple(_IGNORED.get(engine, ()))


def engine_names() -> tuple:
    return ENGINES + tuple(k for k in ENGINE_MODULES if k not in ENGINES)


def engine_module(engine: str, required: bool = True, module_name: str | None = None):
    """The module-like object of an engine (``evaluate_case``, ``METRICS``, ``CASE_KEYS``);
    ``module_name`` as sent by the parent (a worker does not see :func:`register_engine`)."""
    name = module_name or ENGINE_MODULES.get(engine)
    try:
        module = importlib.import_module(name)
    except ImportError as exc:
        if required:
            raise RunError(f"engine '{engine}': cannot import {name}: {one_line(exc)}") from None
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
        module_of_engine = engine_module(engine, module_name=module)
        passed = {k: v for k, v in params.items() if k not in _IGNORED.get(engine, ())}
        return flatten_metrics(module_of_engine.evaluate_case(passed))
    except KeyboardInterrupt as exc:  # any subclass: an interrupt, never a failed case
        raise CaseInterrupted(one_line(exc), isinstance(exc, Terminated)) from None
    except Exception as exc:  # noqa: BLE001 - every failure becomes the case's status
        raise CaseFailed(one_line(exc)) from None


def one_line(exc: BaseException) -> str:
    if isinstance(exc, CaseFailed):
        return str(exc)
    text = " ".join(str(exc).split())
    if len(text) > 400:
        text = text[:397] + "..."
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def flatten_metrics(result, prefix: str = "") -> dict:
    """Nested dicts of numbers -> ``{"a.b": float}``; 1-D numeric arrays are kept as lists of
    floats (stored in the case record, never a CSV column); strings and the rest dropped."""
    out = {}
    if isinstance(result, dict):
        for key, value in result.items():
            out.update(flatten_metrics(value, f"{prefix}{key}."))
        return out
    if isinstance(result, bool):
        return out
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
    if isinstance(result, (int, float)) and not isinstance(result, bool):
        out[prefix[:-1]] = float(result)
    return out
