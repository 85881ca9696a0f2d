"""Band RMS of a PSD or a time history, the Welch PSD estimate, and the exact integral of a
piecewise-linear PSD they use.
"""

from __future__ import annotations

import math

import numpy as np

from ..checks import non_negative as _non_negative, positive as _positive
from ..errors import InputError
from ..lazy import scipy_signal
from .inputs import after_run_in, as_psd, as_signal

__all__ = ["linear_integral", "band_rms_from_psd", "band_rms_from_time_history", "welch_psd",
           "rms_after_run_in"]


def linear_integral(f, g, lo, hi):
    """Exact integral of the piecewise-linear interpolant of g(f) over [lo, hi] (arrays).

    The interpolant is zero outside [f[0], f[-1]] (no extrapolation).
    """
    h = np.diff(f)
    cum = np.concatenate(([0.0], np.cumsum(0.5 * h * (g[:-1] + g[1:]))))

    def primitive(x):
        x = np.clip(np.asarray(x, dtype=float), f[0], f[-1])
        j = np.clip(np.searchsorted(f, x, side="right") - 1, 0, f.size - 2)
        t = x - f[j]
        return cum[j] + g[j] * t + 0.5 * (g[j + 1] - g[j]) * t * t / h[j]

    return primitive(hi) - primitive(lo)


def band_rms_from_psd(f_hz, psd, f_lo, f_hi, lines=()):
    """RMS in the band [f_lo, f_hi] Hz of a one-sided PSD (linear interpolant integrated).

    Returns the square root of ``∫_{f_lo}^{f_hi} G df`` in the unit of the signal (m/s² for
    an acceleration PSD), plus ``A²/2`` of each harmonic line (f, A) of ``lines`` in the band.
    The PSD is taken as zero outside its grid.
    """
    f, g = as_psd(f_hz, psd)
    lo, hi = _non_negative("f_lo", f_lo), _positive("f_hi", f_hi)
    if hi <= lo:
        raise InputError(f"band must have f_hi > f_lo, got [{f_lo}, {f_hi}] Hz")
    variance = float(linear_integral(f, g, lo, hi))
    for f_line, amplitude in lines:
        if lo <= f_line <= hi:
            variance += 0.5 * float(amplitude) ** 2
    return math.sqrt(max(variance, 0.0))


def band_rms_from_time_history(a, fs_hz, f_lo, f_hi, discard_s=0.0):
    """RMS of a signal in the band [f_lo, f_hi] Hz, from the periodogram of the record.

    The record after the run-in is transformed as a whole (rectangular window); the
    power of the FFT lines with f_lo ≤ f_k ≤ f_hi is summed (Parseval), so the unweighted
    band over 0 … fs/2 gives the mean square of the record.

    Returns
    -------
    float
        Band RMS in the unit of ``a``.
    """
    x, fs = as_signal(a, fs_hz)
    lo, hi = _non_negative("f_lo", f_lo), _positive("f_hi", f_hi)
    if hi <= lo:
        raise InputError(f"band must have f_hi > f_lo, got [{f_lo}, {f_hi}] Hz")
    rest = after_run_in(x, fs, discard_s)
    n = rest.size
    spectrum = np.fft.rfft(rest)
    power = np.abs(spectrum) ** 2 / n**2
    power[1:(n + 1) // 2] *= 2.0  # one-sided; DC and (even n) Nyquist counted once
    f = np.fft.rfftfreq(n, 1.0 / fs)
    inside = (f >= lo - 1e-12 * fs) & (f <= hi + 1e-12 * fs)
    return math.sqrt(float(np.sum(power[inside])))


def welch_psd(a, fs_hz, segment_s=20.0, discard_s=0.0):
    """One-sided PSD of a time history by Welch's method [6].

    :func:`scipy.signal.welch` with a Hann window of ``round(segment_s fs)`` samples, 50 %
    overlap, constant detrending per segment, density scaling.

    Parameters
    ----------
    a : array_like
        Signal, e.g. acceleration in m/s².
    fs_hz : float
        Sampling frequency in Hz.
    segment_s : float, optional
        Segment length in s (default 20 s; resolution 1/segment_s Hz).
    discard_s : float, optional
        Run-in to discard in s before the estimate.

    Returns
    -------
    f : ndarray
        Frequencies in Hz, 0 … fs/2.
    psd : ndarray
        One-sided PSD in (unit of a)²/Hz — (m/s²)²/Hz for acceleration.

    Raises
    ------
    InputError
        If the record after the run-in is shorter than one segment (the message gives both).
    """
    x, fs = as_signal(a, fs_hz)
    segment_s = _positive("segment_s", segment_s)
    rest = after_run_in(x, fs, discard_s, need_s=segment_s,
                        what=f"a Welch PSD with {segment_s:g} s segments")
    nperseg = int(round(segment_s * fs))
    f, p = scipy_signal().welch(rest, fs=fs, window="hann", nperseg=nperseg,
                              noverlap=nperseg // 2, detrend="constant",
                              scaling="density", return_onesided=True)
    return f, p


#: Shortest record after the run-in a weighted RMS (Sperling RMS route, W_b) is taken from,
#: s: one period of 1 Hz, where the weightings are near their plateau; from a few samples the
#: number means nothing (3 samples gave W_z 0.017).
MIN_RMS_RECORD_S = 1.0


def rms_after_run_in(weighted, fs, discard_s):
    """RMS of an already weighted signal after the run-in (at least :data:`MIN_RMS_RECORD_S`)."""
    w = after_run_in(weighted, fs, discard_s, need_s=MIN_RMS_RECORD_S,
                     what=f"a weighted RMS ({MIN_RMS_RECORD_S:g} s, one period of 1 Hz)")
    return math.sqrt(float(np.mean(w * w)))
