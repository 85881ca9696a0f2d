"""EN 12299 ride comfort: the W_b-weighted RMS, the comfort index N_MV (95th percentile of the
5-s RMS values, one value per 5 minutes) and its stationary PSD estimate, and the comfort
scale. Conventions: :mod:`rail_mbs.ride.indices`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..checks import positive as _positive
from ..errors import InputError
from .inputs import after_run_in, as_signal
from .spectral import rms_after_run_in
from .sperling import weighted_variance_from_psd
from .weighting import weighted_signal

__all__ = ["EN12299_WINDOW_S", "EN12299_VALUE_S", "nmv_grade", "wb_rms_from_psd",
           "nmv_z_from_psd", "ComfortIndex", "comfort_index_from_weighted", "nmv_from_time_history",
           "wb_rms_from_time_history", "nmv_z_from_time_history"]

#: EN 12299: RMS windows of 5 s, one N_MV per 5 minutes (sixty windows).
EN12299_WINDOW_S = 5.0
EN12299_VALUE_S = 300.0


def nmv_grade(n_mv):
    """EN 12299 comfort scale of N_MV: < 1 "very comfortable", 1–2 "comfortable", 2–4
    "medium", 4–5 "uncomfortable", ≥ 5 "very uncomfortable" (intervals closed below)."""
    n = float(n_mv)
    if not math.isfinite(n) or n < 0:
        raise InputError(f"a comfort index is finite and non-negative, got {n_mv!r}")
    for limit, label in ((1.0, "very comfortable"), (2.0, "comfortable"), (4.0, "medium"),
                         (5.0, "uncomfortable")):
        if n < limit:
            return label
    return "very uncomfortable"


def wb_rms_from_psd(f_hz, psd):
    """W_b-weighted RMS acceleration (m/s²) of a one-sided acceleration PSD ((m/s²)²/Hz)."""
    return math.sqrt(weighted_variance_from_psd(f_hz, psd, "wb"))


def nmv_z_from_psd(f_hz, psd):
    """Stationary estimate of the EN 12299 vertical comfort index, ``6 σ_Wb``.

    EN 12299 defines ``N_MV,z = 6 a_ZP95`` with a_ZP95 the 95th percentile of 5-s RMS
    values of the W_b-weighted acceleration. A PSD has no 5-s statistics: for a stationary
    Gaussian signal long windows make a_ZP95 → σ_Wb, so this returns ``6 σ_Wb`` — a
    stationary (lower-bound-like) estimate, to be labelled as such.

    Parameters
    ----------
    f_hz, psd : array_like
        Frequency grid in Hz and one-sided acceleration PSD in (m/s²)²/Hz.

    Returns
    -------
    float
        ``6 σ_Wb`` with σ_Wb in m/s² (the index is the number, per EN 12299).
    """
    return 6.0 * wb_rms_from_psd(f_hz, psd)


def _p95_values(weighted, fs, window_s, windows_per_value):
    """95th percentiles of the window RMS values, one per block of ``windows_per_value``.

    Returns ``(p95 per block, windows per block, note)``; ``weighted`` is already after the
    run-in and at least one window long.
    """
    n = int(round(window_s * fs))
    count = weighted.size // n
    rms = np.sqrt(np.mean(weighted[: count * n].reshape(-1, n) ** 2, axis=1))
    if count < windows_per_value:
        note = (f"record {weighted.size / fs:.4g} s (after the run-in) is shorter than "
                f"EN 12299's {windows_per_value * window_s:g} s: one value from {count} "
                f"windows of {window_s:g} s instead of {windows_per_value}")
        return np.percentile(rms, 95.0, keepdims=True), (count,), note
    blocks = count // windows_per_value
    left = count - blocks * windows_per_value
    note = "" if not left else (
        f"the last {left} windows ({left * window_s:g} s) do not fill "
        f"{windows_per_value * window_s:g} s and are not used")
    p95 = np.percentile(rms[: blocks * windows_per_value].reshape(blocks, -1), 95.0, axis=1)
    return p95, (windows_per_value,) * blocks, note


@dataclass(frozen=True)
class ComfortIndex:
    """EN 12299 mean comfort index N_MV of a time history, one value per 5 minutes.

    Attributes
    ----------
    nmv_z : tuple of float
        Vertical part ``6 a_ZP95`` per 5-minute block.
    nmv : tuple of float or None
        Full index ``6 √(a_XP95² + a_YP95² + a_ZP95²)`` per block; ``None`` unless the
        longitudinal and lateral signals were given.
    a_zp95, a_yp95, a_xp95 : tuple of float (or None)
        95th percentiles of the 5-s RMS values of the W_b (vertical) and W_d (lateral,
        longitudinal) weighted accelerations, m/s², per block.
    windows : tuple of int
        Number of RMS windows behind each value (60 for a full 5 minutes of 5 s windows).
    window_s : float
        RMS window, s.
    note : str
        Empty when every value has its full 5 minutes; otherwise what was done instead (a
        shorter record gives one value from the windows there are).
    """

    nmv_z: tuple
    nmv: tuple | None
    a_zp95: tuple
    a_yp95: tuple | None
    a_xp95: tuple | None
    windows: tuple
    window_s: float
    note: str

    def to_dict(self) -> dict:
        """Plain dict of the fields (JSON-ready)."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}


def comfort_index_from_weighted(vertical_wb, fs_hz, lateral_wd=None, longitudinal_wd=None,
                                window_s=EN12299_WINDOW_S, value_s=EN12299_VALUE_S) -> ComfortIndex:
    """EN 12299 N_MV from accelerations that are already frequency-weighted.

    Each signal is cut into consecutive ``window_s`` windows (a partial last one is dropped)
    and the windows into blocks of ``value_s`` (EN 12299: sixty 5-s windows = 5 minutes);
    per block a_P95 is the 95th percentile (linear interpolation, :func:`numpy.percentile`)
    of the window RMS values. A remainder shorter than a block is not used (the note says
    so); a record shorter than one block gives one value from the windows it has.

    Parameters
    ----------
    vertical_wb : array_like
        W_b-weighted vertical acceleration in m/s².
    fs_hz : float
        Sampling frequency in Hz.
    lateral_wd, longitudinal_wd : array_like, optional
        W_d-weighted lateral and longitudinal accelerations in m/s², as long as the
        vertical one; give both for the full index.
    window_s : float, optional
        RMS window in s (default 5).
    value_s : float, optional
        Length of record behind one value in s (default 300 = sixty 5-s windows; the
        nearest whole number of windows, at least one).

    Returns
    -------
    ComfortIndex
    """
    z, fs = as_signal(vertical_wb, fs_hz)
    window_s = _positive("window_s", window_s)
    value_s = _positive("value_s", value_s)
    per_value = max(1, int(round(value_s / window_s)))
    if (lateral_wd is None) != (longitudinal_wd is None):
        raise InputError("the full N_MV needs both the lateral and the longitudinal "
                         "acceleration (or neither, for the vertical part alone)")
    after_run_in(z, fs, 0.0, need_s=window_s, what=f"one {window_s:g} s RMS window")
    a_z, windows, note = _p95_values(z, fs, window_s, per_value)
    a_y = a_x = full = None
    if lateral_wd is not None:
        y, _ = as_signal(lateral_wd, fs)
        x, _ = as_signal(longitudinal_wd, fs)
        if not y.size == x.size == z.size:
            raise InputError(f"lateral, longitudinal and vertical accelerations must have "
                             f"equal length, got {y.size}, {x.size} and {z.size} samples")
        a_y = _p95_values(y, fs, window_s, per_value)[0]
        a_x = _p95_values(x, fs, window_s, per_value)[0]
        full = tuple(map(float, 6.0 * np.sqrt(a_x**2 + a_y**2 + a_z**2)))
        a_y, a_x = tuple(map(float, a_y)), tuple(map(float, a_x))
    return ComfortIndex(nmv_z=tuple(map(float, 6.0 * a_z)), nmv=full,
                        a_zp95=tuple(map(float, a_z)), a_yp95=a_y, a_xp95=a_x,
                        windows=windows, window_s=float(window_s), note=note)


def nmv_from_time_history(vertical, fs_hz, lateral=None, longitudinal=None, discard_s=0.0,
                          window_s=EN12299_WINDOW_S) -> ComfortIndex:
    """EN 12299 mean comfort index N_MV of acceleration time histories, per 5 minutes.

    The vertical acceleration is weighted by W_b, the lateral and longitudinal ones (when
    given, both) by W_d (:func:`weighted_signal`); after the run-in, each 5 minutes of record
    give one value (:func:`comfort_index_from_weighted`):
    ``N_MV = 6 √(a_XP95² + a_YP95² + a_ZP95²)`` and its vertical part ``N_MV,z = 6 a_ZP95``.

    Parameters
    ----------
    vertical : array_like
        Vertical acceleration in m/s².
    fs_hz : float
        Sampling frequency in Hz.
    lateral, longitudinal : array_like, optional
        Lateral and longitudinal accelerations in m/s² at the same point, same sampling.
    discard_s : float, optional
        Run-in to discard in s (≳ 3 s for the 0.4 Hz high-pass to settle).
    window_s : float, optional
        RMS window in s (default 5).

    Returns
    -------
    ComfortIndex
    """
    z, fs = as_signal(vertical, fs_hz)
    window_s = _positive("window_s", window_s)

    def weighted(signal, weighting):
        return None if signal is None else after_run_in(
            weighted_signal(signal, fs, weighting), fs, discard_s, need_s=window_s,
            what=f"one {window_s:g} s RMS window")

    return comfort_index_from_weighted(weighted(z, "wb"), fs, weighted(lateral, "wd"),
                                       weighted(longitudinal, "wd"), window_s=window_s)


def wb_rms_from_time_history(a, fs_hz, discard_s=0.0):
    """RMS (m/s²) of the W_b-weighted acceleration after the run-in (filter: see
    :func:`weighted_signal`; discard ≳ 3 s for the 0.4 Hz high-pass to settle)."""
    x, fs = as_signal(a, fs_hz)
    return rms_after_run_in(weighted_signal(x, fs, "wb"), fs, discard_s)


def nmv_z_from_time_history(a, fs_hz, discard_s=0.0, window_s=5.0):
    """EN 12299 vertical comfort index ``N_MV,z = 6 a_ZP95`` from a time history.

    The W_b-weighted acceleration after the run-in is cut into consecutive ``window_s``
    windows (5 s per EN 12299; a partial last one is dropped); a_ZP95 is the 95th percentile
    (linear interpolation, :func:`numpy.percentile`) of their RMS values, one per 5 minutes
    of record (:func:`nmv_from_time_history`). A record shorter than 5 minutes gives one
    value from the windows it has; a longer one returns the largest of its 5-minute values.

    Parameters
    ----------
    a : array_like
        Vertical acceleration in m/s².
    fs_hz : float
        Sampling frequency in Hz.
    discard_s : float, optional
        Run-in to discard in s.
    window_s : float, optional
        RMS window in s (default 5).

    Returns
    -------
    float
        ``6 a_ZP95`` with a in m/s².
    """
    return max(nmv_from_time_history(a, fs_hz, discard_s=discard_s, window_s=window_s).nmv_z)
