"""Heavy optional modules, imported on first use.

``scipy.signal`` and ``scipy.optimize`` each cost more to import than the whole
frequency-domain analysis; only the time-history routes, the optimum searches and the mount
design need them, so the commands that never do those do not pay for them.
"""

from __future__ import annotations

__all__ = ["scipy_signal", "scipy_optimize"]


def scipy_signal():
    """:mod:`scipy.signal` (imported on first call)."""
    import scipy.signal

    return scipy.signal


def scipy_optimize():
    """:mod:`scipy.optimize` (imported on first call)."""
    import scipy.optimize

    return scipy.optimize
