"""Checks of the ride functions' inputs: a PSD on its frequency grid, a sampled signal, the record
after its run-in (one clear error naming the lengths when it is too short).
"""

from __future__ import annotations


import numpy as np

from ..checks import non_negative as _non_negative, positive as _positive
from ..errors import InputError

__all__ = ["as_psd", "as_signal", "after_run_in"]


def as_psd(f_hz, psd):
    f = np.asarray(f_hz, dtype=float)
    g = np.asarray(psd, dtype=float)
    if f.ndim != 1 or g.shape != f.shape:
        raise InputError(f"f_hz and psd must be 1-D arrays of equal length, got shapes "
                         f"{f.shape} and {g.shape}")
    if f.size < 2:
        raise InputError(f"a PSD needs at least 2 frequencies, got {f.size}")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(g))):
        raise InputError("f_hz and psd must be finite")
    if np.any(np.diff(f) <= 0) or f[0] < 0:
        raise InputError("f_hz must be non-negative and strictly increasing")
    if np.any(g < 0):
        raise InputError(f"a PSD is non-negative; smallest value {g.min():.6g}")
    return f, g


def as_signal(a, fs_hz):
    x = np.asarray(a, dtype=float)
    if x.ndim != 1:
        raise InputError(f"acceleration must be a 1-D array, got shape {x.shape}")
    if x.size < 2:
        raise InputError(f"acceleration needs at least 2 samples, got {x.size}")
    if not np.all(np.isfinite(x)):
        raise InputError("acceleration contains non-finite values")
    return x, _positive("fs_hz", fs_hz)


def after_run_in(x, fs, discard_s, need_s=0.0, what="the analysis"):
    """The record after the run-in; InputError naming the lengths if too short."""
    discard = _non_negative("discard_s", discard_s)
    start = int(round(discard * fs))
    rest = x[start:]
    need = max(int(round(need_s * fs)), 1)
    if rest.size < need:
        raise InputError(
            f"record too short for {what}: {x.size / fs:.6g} s ({x.size} samples) minus "
            f"run-in {discard:.6g} s leaves {rest.size / fs:.6g} s ({rest.size} samples), "
            f"need at least {max(need_s, 1.0 / fs):.6g} s ({need} samples)")
    return rest
