"""Heavy optional modules, and the modules behind a package's names, imported on first use.

``scipy.signal`` and ``scipy.optimize`` each cost more to import than the whole
frequency-domain analysis; only the time-history routes, the optimum searches and the mount
design need them, so the commands that never do those do not pay for them.
"""

from __future__ import annotations

import importlib
import sys

__all__ = ["scipy_signal", "scipy_optimize", "lazy_exports"]


def scipy_signal():
    """:mod:`scipy.signal` (imported on first call)."""
    import scipy.signal

    return scipy.signal


def scipy_optimize():
    """:mod:`scipy.optimize` (imported on first call)."""
    import scipy.optimize

    return scipy.optimize


def lazy_exports(package: str, home: dict):
    """``(__getattr__, __dir__)`` for a package that exports the public names of its modules
    without importing them: ``home`` maps each name to its module (relative to ``package``, or
    a full ``rail_mbs.`` name), imported on first use of one of its names."""
    def getattr_(name: str):
        module = home.get(name)
        if module is None:
            raise AttributeError(f"module '{package}' has no attribute '{name}'")
        full = module if module.startswith("rail_mbs.") else f"{package}.{module}"
        return getattr(importlib.import_module(full), name)

    def dir_():
        return sorted(set(vars(sys.modules[package])) | set(home))

    return getattr_, dir_
