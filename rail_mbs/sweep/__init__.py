"""Parameter sweeps: the definition (definition, cases), one module per engine
(linear_engine, exudyn_engine, pem_engine; the registry in engines), executors (serial, pool,
Dask), the run loop (run) and the figures (plots).

Every public name of these modules is importable from here; a module is imported on first use
of one of its names (importing the package costs nothing).
"""

from __future__ import annotations

from ..lazy import lazy_exports

#: Public name -> the module of this package that defines it.
_HOME = {
    # cases
    "case_vehicle": "cases",
    # definition
    "SCENARIO_KEYS": "definition",
    "Case": "definition",
    "Sweep": "definition",
    "load_sweep": "definition",
    "sweep_from_dict": "definition",
    "engine_keys": "definition",
    "canonical": "definition",
    "format_value": "definition",
    "engine_metrics": "definition",
    "case_key": "definition",
    # engines
    "ENGINES": "engines",
    "ENGINE_MODULES": "engines",
    "CaseFailed": "engines",
    "CaseInterrupted": "engines",
    "register_engine": "engines",
    "ignored_keys": "engines",
    "engine_names": "engines",
    "engine_module": "engines",
    "run_case": "engines",
    "one_line": "engines",
    "flatten_metrics": "engines",
    # executors
    "SerialExecutor": "executors",
    "ExecutorInfo": "executors",
    "available_cpus": "executors",
    "open_executor": "executors",
    "stop_executor": "executors",
    # exudyn_engine
    "METRICS": "exudyn_engine",
    "CASE_KEYS": "exudyn_engine",
    "evaluate_case": "exudyn_engine",
    "UNIT_METRICS": "exudyn_engine",   # the linear engine's: rail_mbs.sweep.linear_engine
    "unit_metrics": "exudyn_engine",
    # pem_engine
    "PEM_METRICS": "pem_engine",
    "WELCH_KEEP_MAX_HZ": "pem_engine",
    "evaluate_pem_comparison_case": "pem_engine",
    # plots
    "plot_sweep": "plots",
    "axis_label": "plots",
    "check_x_key": "plots",
    # run
    "SweepResult": "run",
    "SWEEP_FILE": "run",
    "sweep_document": "run",
    "SweepInterrupted": "run",
    "run_sweep": "run",
}

__all__ = sorted(_HOME)

__getattr__, __dir__ = lazy_exports(__name__, _HOME)
