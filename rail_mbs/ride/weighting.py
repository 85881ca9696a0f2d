"""Frequency weightings of ride quality: the Sperling weighting B(f) (Garg & Dukkipati), W_b
(EN 12299 / ISO 2631-4, vertical) and W_d (lateral, longitudinal), the GB/T 5599-2019
correction F(f); their frequency responses, their filter sections and the weighted signal.
Conventions: :mod:`rail_mbs.ride.indices`.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..lazy import scipy_signal
from .inputs import as_signal

__all__ = ["SPERLING_PREFACTOR", "SPERLING_LINE_PREFACTOR_SI", "WB_PARAMETERS", "WD_PARAMETERS",
           "WEIGHTINGS", "sperling_weighting", "sperling_weighting_tf", "wb_weighting_tf",
           "weighting_sections", "weighting_frequency_response", "wb_weighting", "wd_weighting",
           "gbt5599_correction", "weighting_squared", "weighted_signal"]

#: Prefactor of the Garg & Dukkipati weighting B(f) (acceleration in cm/s² convention).
SPERLING_PREFACTOR = 0.588
#: Prefactor of B_i in the frequency-line method with A_i in m/s² (= 100 × 0.588).
SPERLING_LINE_PREFACTOR_SI = 58.8
#: W_b parameters, EN 12299 / ISO 2631-4 (frequencies in Hz); upward step with unity gain at DC.
WB_PARAMETERS = {"f1": 0.4, "f2": 100.0, "f3": 16.0, "f4": 16.0, "Q4": 0.55,
                 "f5": 2.5, "Q5": 0.9, "f6": 4.0, "Q6": 0.95, "K": 0.4}
#: W_d parameters, EN 12299 / ISO 2631-1 (longitudinal and lateral; Hz): the band limit of
#: W_b, an a–v transition at 2 Hz, no upward step, K = 1.
WD_PARAMETERS = {"f1": 0.4, "f2": 100.0, "f3": 2.0, "f4": 2.0, "Q4": 0.63, "K": 1.0}
#: Names accepted by the ``weighting`` arguments (``None`` means unweighted).
WEIGHTINGS = ("sperling", "wb", "wd")
#: GB/T 5599-2019 Annex E: W = 3.57 (Σ A_i³ F(f_i)/f_i)^0.1 (3.57 = 0.896 · 100^0.3).

_TWO_PI = 2.0 * math.pi


def sperling_weighting(f_hz):
    """Sperling frequency weighting B(f), Garg & Dukkipati form with prefactor 0.588.

    Parameters
    ----------
    f_hz : array_like
        Frequency in Hz (≥ 0).

    Returns
    -------
    ndarray or float
        ``B(f) = 0.588 sqrt((1.911 f² + (0.25 f²)²) / ((1 − 0.277 f²)² + (1.563 f −
        0.0368 f³)²))``, dimensionless (it multiplies acceleration in cm/s²; for A in m/s²
        use ``100 B``). B(0) = 0, B → 0.588 · 6.79/f at high frequency, maximum ≈ 0.814 near
        5.2 Hz. (The transfer function of :func:`sperling_weighting_tf` uses 1.3824 =
        √1.911 to four decimals, so the two agree to about 1e-5.)

    References
    ----------
    Garg & Dukkipati (1984), ch. 11; Sperling & Betzhold (1956). See the module docstring.
    """
    f = np.asarray(f_hz, dtype=float)
    f2 = f * f
    num = 1.911 * f2 + (0.25 * f2) ** 2
    den = (1.0 - 0.277 * f2) ** 2 + (1.563 * f - 0.0368 * f2 * f) ** 2
    out = SPERLING_PREFACTOR * np.sqrt(num / den)
    return out if out.ndim else float(out)


def sperling_weighting_tf():
    """Sperling weighting B(s) as polynomial coefficients in s (rad/s), highest power first.

    With ``p = s/(2π)``: ``B(s) = 0.588 (1.3824 p + 0.25 p²) / (1 + 1.563 p + 0.277 p² +
    0.0368 p³)``, so that ``|B(i 2π f)| = sperling_weighting(f)`` (1.3824² = 1.911).

    Returns
    -------
    num, den : ndarray
        Coefficients in s, scipy.signal convention (e.g. ``scipy.signal.freqs(num, den,
        2*np.pi*f)``). Not normalised: ``den[-1] == 1``.
    """
    w = _TWO_PI
    num = SPERLING_PREFACTOR * np.array([0.25 / w**2, 1.3824 / w, 0.0])
    den = np.array([0.0368 / w**3, 0.277 / w**2, 1.563 / w, 1.0])
    return num, den


def _band_limit_and_transition(p):
    """High-pass, low-pass (2nd-order Butterworth) and a–v transition sections of W_b/W_d."""
    w1, w2, w3, w4 = (_TWO_PI * p[k] for k in ("f1", "f2", "f3", "f4"))
    r2 = math.sqrt(2.0)
    return [
        (np.array([1.0, 0.0, 0.0]), np.array([1.0, r2 * w1, w1**2])),          # high-pass
        (np.array([w2**2]), np.array([1.0, r2 * w2, w2**2])),                  # low-pass
        (np.array([1.0 / w3, 1.0]),                                            # a-v transition
         np.array([1.0 / w4**2, 1.0 / (p["Q4"] * w4), 1.0])),
    ]


def _wb_sections():
    """W_b as a list of (num, den) polynomial pairs in s; their product is W_b(s)."""
    p = WB_PARAMETERS
    w5, w6 = _TWO_PI * p["f5"], _TWO_PI * p["f6"]
    return _band_limit_and_transition(p) + [
        (np.array([1.0 / w5**2, 1.0 / (p["Q5"] * w5), 1.0]),                   # upward step
         np.array([1.0 / w6**2, 1.0 / (p["Q6"] * w6), 1.0])),
        (np.array([p["K"]]), np.array([1.0])),                                 # gain
    ]


def _wd_sections():
    """W_d (EN 12299 longitudinal/lateral) as (num, den) pairs in s: no upward step, K = 1."""
    return _band_limit_and_transition(WD_PARAMETERS) + [
        (np.array([WD_PARAMETERS["K"]]), np.array([1.0]))]


def wb_weighting_tf():
    """EN 12299 / ISO 2631-4 weighting W_b(s) as polynomial coefficients in s (rad/s).

    ``W_b(s) = K · s²/(s² + √2ω₁s + ω₁²) · ω₂²/(s² + √2ω₂s + ω₂²) · (1 + s/ω₃)/(1 + s/(Q₄ω₄)
    + s²/ω₄²) · (1 + s/(Q₅ω₅) + s²/ω₅²)/(1 + s/(Q₆ω₆) + s²/ω₆²)`` with the parameters of
    :data:`WB_PARAMETERS` (K = 0.4, upward step unity at DC — equal to ISO 8041's form with
    K = 1.024 and the step unity at high frequency).

    Returns
    -------
    num, den : ndarray
        Numerator (degree 5) and denominator (degree 8) in s, highest power first.

    References
    ----------
    EN 12299:2009 annex; ISO 2631-4:2001 table A.1; ISO 8041-1:2017.
    """
    num, den = np.array([1.0]), np.array([1.0])
    for n, d in _wb_sections():
        num, den = np.polymul(num, n), np.polymul(den, d)
    return num, den


def weighting_sections(weighting):
    """A weighting as a cascade of (num, den) polynomial pairs in s (rad/s).

    The product of the sections is the weighting; use them instead of the expanded
    polynomials of :func:`wb_weighting_tf` when building state-space models (the expanded
    degree-8 W_b polynomial is badly scaled).

    Parameters
    ----------
    weighting : {"sperling", "wb", "wd"}

    Returns
    -------
    list of (ndarray, ndarray)
        Sperling: one section, :func:`sperling_weighting_tf`. W_b: high-pass, low-pass,
        a–v transition, upward step (unity at DC) and the static gain ``([K], [1])``. W_d:
        high-pass, low-pass, a–v transition and ``([1], [1])``.
    """
    return [(np.array(n, dtype=float), np.array(d, dtype=float))
            for n, d in _sections(weighting)]


def _sections(weighting):
    if weighting == "sperling":
        return [sperling_weighting_tf()]
    if weighting == "wb":
        return _wb_sections()
    if weighting == "wd":
        return _wd_sections()
    raise InputError(f"unknown weighting {weighting!r}; expected one of "
                     f"{', '.join(repr(w) for w in WEIGHTINGS)} or None")


def weighting_frequency_response(f_hz, weighting):
    """Complex frequency response ``W(i 2π f)`` of a weighting (section by section).

    Parameters
    ----------
    f_hz : array_like
        Frequency in Hz.
    weighting : {"sperling", "wb", "wd", None}
        ``None`` returns ones.

    Returns
    -------
    ndarray of complex
    """
    f = np.asarray(f_hz, dtype=float)
    if weighting is None:
        return np.ones_like(f, dtype=complex)
    s = 1j * _TWO_PI * f
    out = np.ones_like(s)
    for n, d in _sections(weighting):
        out = out * np.polyval(n, s) / np.polyval(d, s)
    return out


def wb_weighting(f_hz):
    """Magnitude ``|W_b(i 2π f)|`` of the EN 12299 vertical weighting (dimensionless).

    Parameters
    ----------
    f_hz : array_like
        Frequency in Hz.

    Returns
    -------
    ndarray or float
        ≈ 0.39 at 1 Hz, ≈ 1.05 at 6–8 Hz, 0.8126 at 15.915 Hz; → 0.4 (f/0.4 Hz)² as f → 0.
    """
    out = np.abs(weighting_frequency_response(f_hz, "wb"))
    return out if out.ndim else float(out)


def wd_weighting(f_hz):
    """Magnitude ``|W_d(i 2π f)|`` of the EN 12299 longitudinal and lateral weighting.

    ``W_d(s) = s²/(s² + √2ω₁s + ω₁²) · ω₂²/(s² + √2ω₂s + ω₂²) · (1 + s/ω₃)/(1 + s/(Q₄ω₄) +
    s²/ω₄²)`` with f₁ = 0.4 Hz, f₂ = 100 Hz, f₃ = f₄ = 2 Hz, Q₄ = 0.63 (:data:`WD_PARAMETERS`).

    Parameters
    ----------
    f_hz : array_like
        Frequency in Hz.

    Returns
    -------
    ndarray or float
        ≈ 1 over 0.5–2 Hz, → 2 Hz/f above a few Hz (0.25 at 8 Hz), dimensionless.

    References
    ----------
    EN 12299:2009; ISO 2631-1:1997 table A.2.
    """
    out = np.abs(weighting_frequency_response(f_hz, "wd"))
    return out if out.ndim else float(out)


def gbt5599_correction(f_hz):
    """Vertical frequency correction F(f) of GB/T 5599-2019 Annex E (dimensionless).

    ``F(f) = 0.325 f²`` for f ≤ 5.9 Hz, ``400/f²`` for 5.9 < f ≤ 20 Hz, ``1`` above 20 Hz
    (f in Hz). The standard defines it from 0.5 Hz; below, the first branch is continued.
    """
    f = np.asarray(f_hz, dtype=float)
    with np.errstate(divide="ignore"):
        out = np.where(f <= 5.9, 0.325 * f * f, np.where(f <= 20.0, 400.0 / (f * f), 1.0))
    return out if out.ndim else float(out)


def weighting_squared(f, weighting):
    if weighting is None:
        return np.ones_like(f)
    if weighting == "sperling":
        return sperling_weighting(f) ** 2
    return np.abs(weighting_frequency_response(f, weighting)) ** 2


def _zpk(weighting):
    zeros, poles, gain = [], [], 1.0
    for n, d in _sections(weighting):
        n, d = np.trim_zeros(np.asarray(n, float), "f"), np.trim_zeros(np.asarray(d, float), "f")
        zeros.extend(np.roots(n))
        poles.extend(np.roots(d))
        gain *= n[0] / d[0]
    return np.asarray(zeros, complex), np.asarray(poles, complex), gain


def weighted_signal(a, fs_hz, weighting):
    """Filter a sampled signal by a continuous frequency weighting.

    Discretisation: the weighting ``W(s) = Σ_k r_k/(s − p_k)`` (strictly proper, simple
    poles) is integrated *exactly* for an input that is linear between samples (first-order,
    triangle hold; each modal term is a one-pole recursion ``x[n] = e^{p T} x[n−1] + g₁ u[n] +
    (g₀ − g₁) u[n−1]``). Linear interpolation of a sampled sinusoid attenuates it by
    ``sinc²(f/fs)``; a three-tap pre-filter ``(−1, 14, −1)/12`` (response
    ``1 + sin²(πf/fs)/3``) cancels that to fourth order, leaving a gain error of about
    ``−(8/45)(π f/fs)⁴`` (4e-5 at f/fs = 0.04, i.e. 40 Hz at 1 kHz) and a phase exact to
    the same order. Measured at fs = 1 kHz: |gain error| 7e-5 at 40 Hz, 1e-3 at 80 Hz; use
    fs ≥ 10× the highest frequency of interest. Bilinear (Tustin) filters err by
    ``(π f/fs)²/3`` in frequency instead (0.5 % at 40 Hz at 1 kHz).

    The filter starts from rest (zero state) at the first sample; discard a run-in of a few
    time constants (W_b's 0.4 Hz high-pass: about 3 s) before taking statistics. The
    pre-filter looks one sample ahead (non-causal by one sample; irrelevant for analysis).

    Parameters
    ----------
    a : array_like
        1-D signal (e.g. acceleration in m/s²), uniformly sampled.
    fs_hz : float
        Sampling frequency in Hz.
    weighting : {"sperling", "wb", "wd", None}
        Sperling B(s) (prefactor 0.588), EN 12299 W_b(s) (vertical) or W_d(s) (longitudinal,
        lateral), or ``None`` (a copy of ``a``).

    Returns
    -------
    ndarray
        Weighted signal, same length and unit as ``a``.
    """
    x, fs = as_signal(a, fs_hz)
    if weighting is None:
        return x.copy()
    zeros, poles, gain = _zpk(weighting)
    if zeros.size >= poles.size:
        raise InputError(f"weighting {weighting!r} is not strictly proper")  # pragma: no cover
    T = 1.0 / fs
    padded = np.concatenate((x[:1], x, x[-1:]))
    u = (14.0 * padded[1:-1] - padded[:-2] - padded[2:]) / 12.0
    y = np.zeros(x.size)
    for k, p in enumerate(poles):
        others = np.delete(poles, k)
        residue = gain * np.prod(p - zeros) / np.prod(p - others)
        pt = p * T
        if abs(pt) < 1e-4:  # series: avoids cancellation in expm1(pT) - pT
            g0 = T * (1.0 + pt / 2.0 + pt**2 / 6.0 + pt**3 / 24.0)
            g1 = T * (0.5 + pt / 6.0 + pt**2 / 24.0 + pt**3 / 120.0)
        else:
            em1 = np.expm1(pt)
            g0 = em1 / p
            g1 = (em1 - pt) / (p * pt)
        state = scipy_signal().lfilter([g1, g0 - g1], [1.0, -np.exp(pt)], u.astype(complex))
        y += (residue * state).real
    return y
