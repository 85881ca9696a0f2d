"""The Sperling index W_z: the RMS route (PSD or time history), the frequency-line route with the
Garg–Dukkipati weighting, and GB/T 5599-2019 Annex E on the same lines; the passenger-car
grade. Conventions: :mod:`rail_mbs.ride.indices`.
"""

from __future__ import annotations

import math

import numpy as np

from ..checks import non_negative as _non_negative, positive as _positive
from ..errors import InputError
from .inputs import after_run_in, as_psd, as_signal
from .spectral import linear_integral, rms_after_run_in
from .weighting import (SPERLING_LINE_PREFACTOR_SI, SPERLING_PREFACTOR, gbt5599_correction,
                        sperling_weighting, weighted_signal, weighting_squared)

__all__ = ["GBT5599_PREFACTOR", "SPERLING_GRADE_LIMITS", "sperling_from_sigma", "sperling_grade",
           "weighted_variance_from_psd", "line_weighted_variance", "sperling_from_psd",
           "line_frequencies", "cubic_line_sum",
           "gbt5599_line_sum", "psd_line_amplitudes", "window_line_amplitudes",
           "sperling_gbt5599_from_lines", "sperling_gbt5599_from_psd",
           "sperling_gbt5599_from_time_history", "sperling_cubic_from_psd",
           "sperling_from_time_history", "sperling_cubic_from_time_history", "line_sums"]

#: GB/T 5599-2019 Annex E: W = 3.57 (Σ A_i³ F(f_i)/f_i)^0.1 (3.57 = 0.896 · 100^0.3).
GBT5599_PREFACTOR = 3.57
#: Upper limits of the passenger-car grades of the Sperling index (GB/T 5599-2019); above the
#: last, "not acceptable". A grade holds below its limit ("acceptable": up to and including).
SPERLING_GRADE_LIMITS = ((2.5, "excellent"), (2.75, "good"), (3.0, "acceptable"))


def sperling_from_sigma(sigma_w):
    """Sperling index from the B-weighted RMS acceleration.

    Parameters
    ----------
    sigma_w : array_like
        RMS of the B-weighted acceleration in m/s² (B with prefactor 0.588).

    Returns
    -------
    ndarray or float
        ``W_z = (2·10⁴ σ_w²)^0.15 = 4.42 σ_w^0.3`` (the 2·10⁴ converts m/s² to cm/s² and the
        RMS of a sinusoid to its amplitude).
    """
    s = np.asarray(sigma_w, dtype=float)
    out = (2.0e4 * s * s) ** 0.15
    return out if out.ndim else float(out)


def sperling_grade(w_z):
    """Passenger-car grade of a Sperling index.

    Returns ``"excellent"`` for W < 2.5, ``"good"`` for 2.5 ≤ W < 2.75, ``"acceptable"``
    for 2.75 ≤ W ≤ 3.0 and ``"not acceptable"`` above 3.0 (GB/T 5599-2019).
    """
    w = float(w_z)
    if not math.isfinite(w) or w < 0:
        raise InputError(f"a Sperling index is finite and non-negative, got {w_z!r}")
    for limit, grade in SPERLING_GRADE_LIMITS:
        if w < limit or (grade == "acceptable" and w == limit):
            return grade
    return "not acceptable"


def weighted_variance_from_psd(f_hz, psd, weighting="sperling"):
    """Variance of the weighted signal, ``∫ G(f) |W(f)|² df`` by the trapezoid rule.

    Parameters
    ----------
    f_hz : array_like
        Frequency grid in Hz, strictly increasing.
    psd : array_like
        One-sided PSD G(f) on that grid, in (unit)²/Hz — (m/s²)²/Hz for acceleration.
    weighting : {"sperling", "wb", "wd", None}, optional
        Frequency weighting (default Sperling B(f), prefactor 0.588); ``None`` gives the
        plain variance over the grid.

    Returns
    -------
    float
        Weighted variance in (unit)² — (m/s²)².
    """
    f, g = as_psd(f_hz, psd)
    return float(np.trapezoid(g * weighting_squared(f, weighting), f))


def line_weighted_variance(lines, weighting="sperling") -> float:
    """Variance of the weighted signal of deterministic harmonic lines, ``Σ A_i²/2 |W(f_i)|²``.

    ``lines``: pairs (f_i in Hz, amplitude A_i) of sinusoids (m/s² for acceleration) at
    distinct sources, incoherent with each other and with the random part, so that their
    variances add; weighting as :func:`weighted_variance_from_psd`. 0 for no lines.
    """
    total = 0.0
    for f, amplitude in lines:
        total += 0.5 * float(amplitude) ** 2 * float(
            weighting_squared(np.array([float(f)]), weighting)[0])
    return total


def sperling_from_psd(f_hz, psd):
    """Sperling index W_z of a one-sided acceleration PSD (RMS / spectral route).

    Parameters
    ----------
    f_hz : array_like
        Frequency grid in Hz.
    psd : array_like
        One-sided acceleration PSD in (m/s²)²/Hz.

    Returns
    -------
    float
        ``(2·10⁴ ∫ G B² df)^0.15``. Independent of the grid's resolution once it resolves the
        peaks; a sinusoid of amplitude A at f gives (100 A B(f))^0.3.
    """
    return sperling_from_sigma(math.sqrt(weighted_variance_from_psd(f_hz, psd, "sperling")))


def line_frequencies(window_s, f_min, f_max, f_limit=None):
    df = 1.0 / window_s
    i_lo = math.ceil(f_min / df - 1e-9)
    i_hi = math.floor(f_max / df + 1e-9)
    if f_limit is not None:
        i_hi = min(i_hi, f_limit)
    i = np.arange(max(i_lo, 1), i_hi + 1)
    if i.size == 0:
        raise InputError(f"no frequency line i/{window_s:g} s lies in [{f_min:g}, {f_max:g}] Hz")
    return i


def cubic_line_sum(f_lines, amplitude):
    b_si = (SPERLING_LINE_PREFACTOR_SI / SPERLING_PREFACTOR) * sperling_weighting(f_lines)
    return np.sum((amplitude * b_si) ** 3, axis=-1) ** 0.1


def gbt5599_line_sum(f_lines, amplitude):
    return GBT5599_PREFACTOR * np.sum(amplitude**3 * gbt5599_correction(f_lines) / f_lines,
                                      axis=-1) ** 0.1


def psd_line_amplitudes(f_hz, psd, window_s, f_min, f_max, lines=()):
    """Lines ``f_i = i/T_w`` in [f_min, f_max] and ``A_i = sqrt(2 ∫ G df)`` over their bins;
    a harmonic line (f, A) of ``lines`` adds A² to the bin it falls in (its amplitude there)."""
    f, g = as_psd(f_hz, psd)
    window_s = _positive("window_s", window_s)
    i = line_frequencies(window_s, _non_negative("f_min", f_min), _positive("f_max", f_max))
    df = 1.0 / window_s
    f_lines = i * df
    a2 = 2.0 * linear_integral(f, g, f_lines - 0.5 * df, f_lines + 0.5 * df)
    for f_line, amplitude in lines:
        k = int(np.floor(float(f_line) / df + 0.5)) - int(i[0])
        if 0 <= k < a2.size:
            a2[k] += float(amplitude) ** 2
    return f_lines, np.sqrt(np.maximum(a2, 0.0))


def window_line_amplitudes(a, fs_hz, window_s, discard_s, f_min, f_max):
    """Lines of consecutive T_w windows after the run-in and their FFT amplitudes in m/s².

    Returns ``(f_lines, amplitude)`` with ``amplitude`` of shape (windows, lines).
    """
    x, fs = as_signal(a, fs_hz)
    window_s = _positive("window_s", window_s)
    rest = after_run_in(x, fs, discard_s, need_s=window_s, what=f"one {window_s:g} s window")
    n = int(round(window_s * fs))
    windows = rest[: (rest.size // n) * n].reshape(-1, n)
    window_true = n / fs
    k = line_frequencies(window_true, _non_negative("f_min", f_min), _positive("f_max", f_max),
                         f_limit=(n - 1) // 2)
    return k / window_true, 2.0 * np.abs(np.fft.rfft(windows, axis=1)[:, k]) / n


def sperling_gbt5599_from_lines(f_hz, amplitude):
    """Sperling index of GB/T 5599-2019 Annex E from spectral lines.

    ``W = (Σ W_i^10)^0.1 = 3.57 (Σ A_i³ F(f_i)/f_i)^0.1``, per line ``W_i = 3.57 [(A_i³/f_i)
    F(f_i)]^0.1`` with F of :func:`gbt5599_correction`.

    Parameters
    ----------
    f_hz : array_like
        Line frequencies in Hz (> 0).
    amplitude : array_like
        Line amplitudes A_i in m/s² (same length; the last axis if 2-D, one row per window).

    Returns
    -------
    float or ndarray
        W, one per row of ``amplitude``.
    """
    f = np.asarray(f_hz, dtype=float)
    amp = np.asarray(amplitude, dtype=float)
    if f.ndim != 1 or amp.shape[-1:] != f.shape or np.any(f <= 0) or np.any(amp < 0):
        raise InputError(f"lines need positive frequencies and non-negative amplitudes of "
                         f"equal length, got shapes {f.shape} and {amp.shape}")
    out = gbt5599_line_sum(f, amp)
    return out if np.ndim(out) else float(out)


def sperling_gbt5599_from_psd(f_hz, psd, window_s=5.0, f_min=0.5, f_max=40.0):
    """Sperling index of GB/T 5599-2019 Annex E from a one-sided acceleration PSD.

    Lines and amplitudes as :func:`sperling_cubic_from_psd` (``f_i = i/T_w`` in [f_min,
    f_max], ``A_i² = 2 ∫ G df`` over the line's bin of width 1/T_w), summed by
    :func:`sperling_gbt5599_from_lines`. Parameters as :func:`sperling_cubic_from_psd`
    (T_w default 5 s, lines 0.5–40 Hz); returns a float.
    """
    return float(gbt5599_line_sum(*psd_line_amplitudes(f_hz, psd, window_s, f_min, f_max)))


def sperling_gbt5599_from_time_history(a, fs_hz, window_s=5.0, discard_s=0.0,
                                       f_min=0.5, f_max=40.0):
    """Sperling index of GB/T 5599-2019 Annex E from an acceleration time history.

    Windows and line amplitudes as :func:`sperling_cubic_from_time_history` (consecutive
    T_w windows after the run-in, rectangular FFT, ``A_k = 2|X_k|/n``); W per window by
    :func:`sperling_gbt5599_from_lines`.

    Returns
    -------
    mean, std : float
        Mean and (ddof = 0) standard deviation of the per-window indices.
    """
    w = gbt5599_line_sum(*window_line_amplitudes(a, fs_hz, window_s, discard_s, f_min, f_max))
    return float(np.mean(w)), float(np.std(w))


def sperling_cubic_from_psd(f_hz, psd, window_s=5.0, f_min=0.5, f_max=40.0):
    """Frequency-line ("cubic") Sperling index, Garg–Dukkipati weighting, from a one-sided PSD.

    The PSD stands in for the spectrum of a T_w-second window: lines ``f_i = i/T_w`` in
    [f_min, f_max], line amplitude ``A_i = sqrt(2 ∫ G df)`` over the line's bin
    ``[f_i − Δf/2, f_i + Δf/2]``, Δf = 1/T_w, integrating the piecewise-linear interpolant of
    G exactly (zero outside the grid), and ``W_z = [Σ (A_i · 58.8 b(f_i))³]^0.1`` with
    ``58.8 b(f) = 100 B(f)`` (A in m/s²).

    Parameters
    ----------
    f_hz, psd : array_like
        Frequency grid in Hz and one-sided acceleration PSD in (m/s²)²/Hz.
    window_s : float, optional
        Window length T_w in s (default 5 s, GB/T 5599-2019). The result depends on it.
    f_min, f_max : float, optional
        Band of the lines in Hz (default 0.5–40 Hz; lines on the limits are included).

    Returns
    -------
    float

    Notes
    -----
    A sinusoid on a line gives the classic value (100 A B(f))^0.3, as the RMS route. For a
    random signal the PSD route uses the RMS-equivalent amplitude of each line; the windowed
    FFT of one realisation (:func:`sperling_cubic_from_time_history`) has Rayleigh-distributed
    line amplitudes, ``E[A³] = (3√π/4) E[A²]^{3/2}``, so its mean is up to
    ``(3√π/4)^0.1 ≈ 1.029`` times this value.
    """
    return float(cubic_line_sum(*psd_line_amplitudes(f_hz, psd, window_s, f_min, f_max)))


def sperling_from_time_history(a, fs_hz, discard_s=0.0):
    """Sperling index W_z of an acceleration time history (RMS route).

    The whole record is filtered by B(s) (:func:`weighted_signal`); the RMS σ_w of the
    filtered signal after the run-in gives ``W_z = (2·10⁴ σ_w²)^0.15``.

    Parameters
    ----------
    a : array_like
        Vertical acceleration in m/s², uniformly sampled.
    fs_hz : float
        Sampling frequency in Hz.
    discard_s : float, optional
        Run-in to discard in s (default 0); include a second or two for the filter to settle.

    Returns
    -------
    float
    """
    x, fs = as_signal(a, fs_hz)
    return sperling_from_sigma(rms_after_run_in(weighted_signal(x, fs, "sperling"), fs,
                                                discard_s))


def sperling_cubic_from_time_history(a, fs_hz, window_s=5.0, discard_s=0.0,
                                     f_min=0.5, f_max=40.0):
    """Frequency-line ("cubic") Sperling index, Garg–Dukkipati weighting, from a time history.

    After the run-in the record is cut into consecutive windows of ``n = round(T_w fs)``
    samples (a partial last window is dropped); each window's FFT (rectangular window, no
    detrending) gives line amplitudes ``A_k = 2|X_k|/n`` in m/s² at ``f_k = k fs/n``; lines
    in [f_min, f_max] (below the Nyquist frequency) give ``W = [Σ (A_k · 58.8 b(f_k))³]^0.1``
    per window.

    Parameters
    ----------
    a : array_like
        Vertical acceleration in m/s².
    fs_hz : float
        Sampling frequency in Hz.
    window_s : float, optional
        Window length T_w in s (default 5 s, GB/T 5599-2019). State it with the result.
    discard_s : float, optional
        Run-in to discard in s.
    f_min, f_max : float, optional
        Band of the lines in Hz (default 0.5–40 Hz).

    Returns
    -------
    mean, std : float
        Mean and (population, ddof = 0) standard deviation of the per-window indices.
    """
    w = cubic_line_sum(*window_line_amplitudes(a, fs_hz, window_s, discard_s, f_min, f_max))
    return float(np.mean(w)), float(np.std(w))


def line_sums(x, fs, window_s, discard_s, f_min, f_max):
    """Per-window Garg-Dukkipati and GB/T 5599 sums of a time history's frequency lines."""
    lines_f, lines_a = window_line_amplitudes(x, fs, window_s, discard_s, f_min, f_max)
    return cubic_line_sum(lines_f, lines_a), gbt5599_line_sum(lines_f, lines_a)
