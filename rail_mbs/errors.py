"""Project exceptions.

Input problems subclass :class:`InputError` (a ``ValueError``); the CLI prints them as one line
and exits with status 2. A run that fails after it started (solver divergence, snap-through found
during a run) raises :class:`RunError` (a ``RuntimeError``); the CLI exits with status 1.
Ctrl-C during a run raises :class:`RunInterrupted` (a ``KeyboardInterrupt``, never a
failure); the CLI exits with status 130.
"""

from __future__ import annotations

import difflib

__all__ = [
    "InputError",
    "VehicleFileError",
    "SpectrumError",
    "ProfileError",
    "IsolatorDesignError",
    "SnapThroughError",
    "RunError",
    "SimulationDivergedError",
    "RunInterrupted",
    "Terminated",
    "closest",
]


class InputError(ValueError):
    """Bad input: a file, key or argument breaks a rule. CLI exit status 2."""


class VehicleFileError(InputError):
    """A vehicle definition file is malformed or breaks a rule."""


class SpectrumError(InputError):
    """Unknown or malformed track spectrum definition."""


class ProfileError(InputError):
    """A measured or synthesised track profile is unusable."""


class IsolatorDesignError(InputError):
    """No isolator design meets the requirements."""


class SnapThroughError(InputError):
    """An isolator would snap through (negative tangent stiffness or several equilibria)."""


class RunError(RuntimeError):
    """A run started but failed. CLI exit status 1."""


class Terminated(KeyboardInterrupt):
    """SIGTERM (what ``timeout``, Slurm and ``docker stop`` send), raised in the main thread so
    that it is handled as Ctrl-C: finished work kept and written. CLI exit status 143."""


class SimulationDivergedError(RunError):
    """The time integration diverged or the solver failed; carries the time reached."""

    def __init__(self, message: str, time_s: float | None = None):
        super().__init__(message)
        self.time_s = time_s


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT) stopped a time integration: an interrupt, not a failure of the run.

    Exudyn swallows a ``KeyboardInterrupt`` raised inside a user function, so the run loop
    notices the interrupt itself, stops the solver and raises this. ``time_s`` is the simulated
    time reached (s); ``partial_result``, when set, holds the history computed so far.
    """

    def __init__(self, time_s: float | None = None, message: str | None = None):
        if message is None:
            message = "interrupted" if time_s is None else f"interrupted at t = {time_s:.4g} s"
        super().__init__(message)
        self.time_s = time_s
        self.partial_result = None


def closest(word: str, candidates) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest candidate, or ``""``."""
    match = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return f" (did you mean '{match[0]}'?)" if match else ""
