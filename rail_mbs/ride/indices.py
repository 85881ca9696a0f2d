"""Ride quality of car-body acceleration: Sperling index, W_b/W_d-weighted RMS, EN 12299 N_MV.

One set of functions serves both kinds of input, in the style of :mod:`scipy.signal` (arrays
in, numbers or arrays out, no plotting):

* a **one-sided acceleration PSD** ``G(f)`` in (m/s²)²/Hz on a frequency grid in Hz (the linear
  model's pseudo-excitation output, or a Welch estimate), functions ``*_from_psd``;
* a **time history** ``a`` of acceleration in m/s² sampled at ``fs_hz`` (the Exudyn model, a
  measurement), functions ``*_from_time_history``.

Conventions
-----------
Sperling weighting, Garg & Dukkipati form (f in Hz)::

    B(f) = 0.588 sqrt((1.911 f² + (0.25 f²)²) / ((1 - 0.277 f²)² + (1.563 f - 0.0368 f³)²))

RMS ("covariance", "spectral") route: ``σ_w² = ∫ G B² df`` and ``W_z = (2·10⁴ σ_w²)^0.15 =
4.42 σ_w^0.3`` with σ_w in m/s². A pure sinusoid of amplitude A (m/s²) at f gives
``σ_w = A B(f)/√2`` and so ``W_z = (100 A B(f))^0.3`` — the classic single-frequency Sperling
value ``(a B)^0.3`` with a in cm/s².

Frequency-line ("cubic") route with the Garg–Dukkipati weighting: ``W_z = [Σ_i (A_i B_i)³]^0.1``
over lines ``f_i`` in 0.5–40 Hz, A_i the line amplitude in m/s² and ``B_i = 100 B(f_i)`` (SI
prefactor 58.8 = 100 × 0.588). A sinusoid on a line gives the same classic value as the RMS
route. Lines are those of T_w-second windows (GB/T 5599-2019 uses 5 s).

GB/T 5599-2019 Annex E, the standard's own frequency-line form (``*_gbt5599_*``): per line
``W_i = 3.57 [(A_i³/f_i) F(f_i)]^0.1`` and ``W = (Σ W_i^10)^0.1 = 3.57 (Σ A_i³ F(f_i)/f_i)^0.1``
with A_i in m/s² and the vertical correction ``F(f) = 0.325 f²`` (0.5–5.9 Hz), ``400/f²``
(5.9–20 Hz), ``1`` (above 20 Hz). Same lines and amplitudes as the cubic route; at equal A_i it
gives up to 2.6 % more than the Garg–Dukkipati lines in 1–10 Hz and 16 % more at 30 Hz.

EN 12299 comfort index: ``N_MV = 6 √(a_XP95² + a_YP95² + a_ZP95²)``, a_P95 the 95th percentile
of the 5-s RMS values of the weighted acceleration (W_d longitudinal and lateral, W_b
vertical), one value per 5 minutes (sixty 5-s windows). W_d: band limit as W_b, a–v transition
at f₃ = f₄ = 2 Hz with Q₄ = 0.63, no upward step, K = 1.

W_b (EN 12299 / ISO 2631-4, vertical): the product of a band limit (2nd-order Butterworth
high-pass at 0.4 Hz and low-pass at 100 Hz), an a–v transition and an upward step, times
``K = 0.4``. Written here with the upward step of unity gain at DC (2.56 at high frequency);
ISO 8041 writes it with unity gain at high frequency and ``K = 1.024 = 0.4 × 2.56``. The two
are the same weighting: ``|W_b(15.915 Hz)| = 0.8126`` (ISO 8041's value at 100 rad/s).

References
----------
.. [1] E. Sperling and C. Betzhold, "Beitrag zur Beurteilung des Fahrkomforts in
   Schienenfahrzeugen", Glasers Annalen 80 (1956) 314–320.
.. [2] V. K. Garg and R. V. Dukkipati, *Dynamics of Railway Vehicle Systems*, Academic Press,
   1984, ch. 11 (ride index, weighting factor B(f)).
.. [3] EN 12299:2009, *Railway applications — Ride comfort for passengers — Measurement and
   evaluation* (W_b, N_MV).
.. [4] ISO 2631-4:2001 and ISO 8041-1:2017 (W_b parameters and reference values).
.. [5] GB/T 5599-2019, *Specification for dynamic performance assessment and testing
   verification of rolling stock*, Annex E (frequency-line Sperling index, 5 s windows).
.. [6] P. D. Welch, "The use of fast Fourier transform for the estimation of power spectra",
   IEEE Trans. Audio Electroacoust. 15 (1967) 70–73.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..checks import non_negative as _non_negative, positive as _positive
from ..errors import InputError
from ..lazy import scipy_signal

__all__ = [
    "RIDE_KINDS",
    "point_ride_indices",
    "SPERLING_PREFACTOR",
    "SPERLING_LINE_PREFACTOR_SI",
    "WB_PARAMETERS",
    "WEIGHTINGS",
    "sperling_weighting",
    "sperling_weighting_tf",
    "WD_PARAMETERS",
    "GBT5599_PREFACTOR",
    "EN12299_WINDOW_S",
    "EN12299_VALUE_S",
    "wb_weighting",
    "wb_weighting_tf",
    "wd_weighting",
    "gbt5599_correction",
    "weighting_frequency_response",
    "weighting_sections",
    "sperling_from_sigma",
    "weighted_variance_from_psd",
    "sperling_from_psd",
    "sperling_cubic_from_psd",
    "sperling_gbt5599_from_lines",
    "sperling_gbt5599_from_psd",
    "sperling_gbt5599_from_time_history",
    "wb_rms_from_psd",
    "nmv_z_from_psd",
    "band_rms_from_psd",
    "line_weighted_variance",
    "weighted_signal",
    "sperling_from_time_history",
    "sperling_cubic_from_time_history",
    "wb_rms_from_time_history",
    "nmv_z_from_time_history",
    "nmv_from_time_history",
    "comfort_index_from_weighted",
    "ComfortIndex",
    "band_rms_from_time_history",
    "welch_psd",
    "RideIndices",
    "ride_indices",
    "sperling_grade",
    "nmv_grade",
]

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
GBT5599_PREFACTOR = 3.57
#: EN 12299: RMS windows of 5 s, one N_MV per 5 minutes (sixty windows).
EN12299_WINDOW_S = 5.0
EN12299_VALUE_S = 300.0

_TWO_PI = 2.0 * math.pi


# ------------------------------------------------------------------------------------------
# Weightings
# ------------------------------------------------------------------------------------------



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


def _weighting_squared(f, weighting):
    if weighting is None:
        return np.ones_like(f)
    if weighting == "sperling":
        return sperling_weighting(f) ** 2
    return np.abs(weighting_frequency_response(f, weighting)) ** 2


# ------------------------------------------------------------------------------------------
# Input checks
# ------------------------------------------------------------------------------------------

def _as_psd(f_hz, psd):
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


def _as_signal(a, fs_hz):
    x = np.asarray(a, dtype=float)
    if x.ndim != 1:
        raise InputError(f"acceleration must be a 1-D array, got shape {x.shape}")
    if x.size < 2:
        raise InputError(f"acceleration needs at least 2 samples, got {x.size}")
    if not np.all(np.isfinite(x)):
        raise InputError("acceleration contains non-finite values")
    return x, _positive("fs_hz", fs_hz)


def _after_run_in(x, fs, discard_s, need_s=0.0, what="the analysis"):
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


# ------------------------------------------------------------------------------------------
# Sperling from sigma, grading
# ------------------------------------------------------------------------------------------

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
    if w < 2.5:
        return "excellent"
    if w < 2.75:
        return "good"
    if w <= 3.0:
        return "acceptable"
    return "not acceptable"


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


# ------------------------------------------------------------------------------------------
# PSD route
# ------------------------------------------------------------------------------------------

def _linear_integral(f, g, lo, hi):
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
    f, g = _as_psd(f_hz, psd)
    return float(np.trapezoid(g * _weighting_squared(f, weighting), f))


def line_weighted_variance(lines, weighting="sperling") -> float:
    """Variance of the weighted signal of deterministic harmonic lines, ``Σ A_i²/2 |W(f_i)|²``.

    ``lines``: pairs (f_i in Hz, amplitude A_i) of sinusoids (m/s² for acceleration) at
    distinct sources, incoherent with each other and with the random part, so that their
    variances add; weighting as :func:`weighted_variance_from_psd`. 0 for no lines.
    """
    total = 0.0
    for f, amplitude in lines:
        total += 0.5 * float(amplitude) ** 2 * float(
            _weighting_squared(np.array([float(f)]), weighting)[0])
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


def _line_frequencies(window_s, f_min, f_max, f_limit=None):
    df = 1.0 / window_s
    i_lo = math.ceil(f_min / df - 1e-9)
    i_hi = math.floor(f_max / df + 1e-9)
    if f_limit is not None:
        i_hi = min(i_hi, f_limit)
    i = np.arange(max(i_lo, 1), i_hi + 1)
    if i.size == 0:
        raise InputError(f"no frequency line i/{window_s:g} s lies in [{f_min:g}, {f_max:g}] Hz")
    return i


def _cubic_sum(f_lines, amplitude):
    b_si = (SPERLING_LINE_PREFACTOR_SI / SPERLING_PREFACTOR) * sperling_weighting(f_lines)
    return np.sum((amplitude * b_si) ** 3, axis=-1) ** 0.1


def _gbt5599_sum(f_lines, amplitude):
    return GBT5599_PREFACTOR * np.sum(amplitude**3 * gbt5599_correction(f_lines) / f_lines,
                                      axis=-1) ** 0.1


def _psd_line_amplitudes(f_hz, psd, window_s, f_min, f_max, lines=()):
    """Lines ``f_i = i/T_w`` in [f_min, f_max] and ``A_i = sqrt(2 ∫ G df)`` over their bins;
    a harmonic line (f, A) of ``lines`` adds A² to the bin it falls in (its amplitude there)."""
    f, g = _as_psd(f_hz, psd)
    window_s = _positive("window_s", window_s)
    i = _line_frequencies(window_s, _non_negative("f_min", f_min), _positive("f_max", f_max))
    df = 1.0 / window_s
    f_lines = i * df
    a2 = 2.0 * _linear_integral(f, g, f_lines - 0.5 * df, f_lines + 0.5 * df)
    for f_line, amplitude in lines:
        k = int(np.floor(float(f_line) / df + 0.5)) - int(i[0])
        if 0 <= k < a2.size:
            a2[k] += float(amplitude) ** 2
    return f_lines, np.sqrt(np.maximum(a2, 0.0))


def _window_line_amplitudes(a, fs_hz, window_s, discard_s, f_min, f_max):
    """Lines of consecutive T_w windows after the run-in and their FFT amplitudes in m/s².

    Returns ``(f_lines, amplitude)`` with ``amplitude`` of shape (windows, lines).
    """
    x, fs = _as_signal(a, fs_hz)
    window_s = _positive("window_s", window_s)
    rest = _after_run_in(x, fs, discard_s, need_s=window_s, what=f"one {window_s:g} s window")
    n = int(round(window_s * fs))
    windows = rest[: (rest.size // n) * n].reshape(-1, n)
    window_true = n / fs
    k = _line_frequencies(window_true, _non_negative("f_min", f_min), _positive("f_max", f_max),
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
    out = _gbt5599_sum(f, amp)
    return out if np.ndim(out) else float(out)


def sperling_gbt5599_from_psd(f_hz, psd, window_s=5.0, f_min=0.5, f_max=40.0):
    """Sperling index of GB/T 5599-2019 Annex E from a one-sided acceleration PSD.

    Lines and amplitudes as :func:`sperling_cubic_from_psd` (``f_i = i/T_w`` in [f_min,
    f_max], ``A_i² = 2 ∫ G df`` over the line's bin of width 1/T_w), summed by
    :func:`sperling_gbt5599_from_lines`. Parameters as :func:`sperling_cubic_from_psd`
    (T_w default 5 s, lines 0.5–40 Hz); returns a float.
    """
    return float(_gbt5599_sum(*_psd_line_amplitudes(f_hz, psd, window_s, f_min, f_max)))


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
    w = _gbt5599_sum(*_window_line_amplitudes(a, fs_hz, window_s, discard_s, f_min, f_max))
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
    return float(_cubic_sum(*_psd_line_amplitudes(f_hz, psd, window_s, f_min, f_max)))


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


def band_rms_from_psd(f_hz, psd, f_lo, f_hi, lines=()):
    """RMS in the band [f_lo, f_hi] Hz of a one-sided PSD (linear interpolant integrated).

    Returns the square root of ``∫_{f_lo}^{f_hi} G df`` in the unit of the signal (m/s² for
    an acceleration PSD), plus ``A²/2`` of each harmonic line (f, A) of ``lines`` in the band.
    The PSD is taken as zero outside its grid.
    """
    f, g = _as_psd(f_hz, psd)
    lo, hi = _non_negative("f_lo", f_lo), _positive("f_hi", f_hi)
    if hi <= lo:
        raise InputError(f"band must have f_hi > f_lo, got [{f_lo}, {f_hi}] Hz")
    variance = float(_linear_integral(f, g, lo, hi))
    for f_line, amplitude in lines:
        if lo <= f_line <= hi:
            variance += 0.5 * float(amplitude) ** 2
    return math.sqrt(max(variance, 0.0))


# ------------------------------------------------------------------------------------------
# Time-history route
# ------------------------------------------------------------------------------------------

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
    x, fs = _as_signal(a, fs_hz)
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
    x, fs = _as_signal(a, fs_hz)
    return sperling_from_sigma(_rms_after_run_in(weighted_signal(x, fs, "sperling"), fs,
                                                 discard_s))


def _rms_after_run_in(weighted, fs, discard_s):
    """RMS of an already weighted signal after the run-in."""
    w = _after_run_in(weighted, fs, discard_s)
    return math.sqrt(float(np.mean(w * w)))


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
    z, fs = _as_signal(vertical_wb, fs_hz)
    window_s = _positive("window_s", window_s)
    value_s = _positive("value_s", value_s)
    per_value = max(1, int(round(value_s / window_s)))
    if (lateral_wd is None) != (longitudinal_wd is None):
        raise InputError("the full N_MV needs both the lateral and the longitudinal "
                         "acceleration (or neither, for the vertical part alone)")
    _after_run_in(z, fs, 0.0, need_s=window_s, what=f"one {window_s:g} s RMS window")
    a_z, windows, note = _p95_values(z, fs, window_s, per_value)
    a_y = a_x = full = None
    if lateral_wd is not None:
        y, _ = _as_signal(lateral_wd, fs)
        x, _ = _as_signal(longitudinal_wd, fs)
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
    z, fs = _as_signal(vertical, fs_hz)
    window_s = _positive("window_s", window_s)

    def weighted(signal, weighting):
        return None if signal is None else _after_run_in(
            weighted_signal(signal, fs, weighting), fs, discard_s, need_s=window_s,
            what=f"one {window_s:g} s RMS window")

    return comfort_index_from_weighted(weighted(z, "wb"), fs, weighted(lateral, "wd"),
                                       weighted(longitudinal, "wd"), window_s=window_s)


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
    w = _cubic_sum(*_window_line_amplitudes(a, fs_hz, window_s, discard_s, f_min, f_max))
    return float(np.mean(w)), float(np.std(w))


def wb_rms_from_time_history(a, fs_hz, discard_s=0.0):
    """RMS (m/s²) of the W_b-weighted acceleration after the run-in (filter: see
    :func:`weighted_signal`; discard ≳ 3 s for the 0.4 Hz high-pass to settle)."""
    x, fs = _as_signal(a, fs_hz)
    return _rms_after_run_in(weighted_signal(x, fs, "wb"), fs, discard_s)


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
    x, fs = _as_signal(a, fs_hz)
    lo, hi = _non_negative("f_lo", f_lo), _positive("f_hi", f_hi)
    if hi <= lo:
        raise InputError(f"band must have f_hi > f_lo, got [{f_lo}, {f_hi}] Hz")
    rest = _after_run_in(x, fs, discard_s)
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
    x, fs = _as_signal(a, fs_hz)
    segment_s = _positive("segment_s", segment_s)
    rest = _after_run_in(x, fs, discard_s, need_s=segment_s,
                         what=f"a Welch PSD with {segment_s:g} s segments")
    nperseg = int(round(segment_s * fs))
    f, p = scipy_signal().welch(rest, fs=fs, window="hann", nperseg=nperseg,
                              noverlap=nperseg // 2, detrend="constant",
                              scaling="density", return_onesided=True)
    return f, p


# ------------------------------------------------------------------------------------------
# All indices at once
# ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class RideIndices:
    """Ride indices of one acceleration signal.

    Attributes
    ----------
    sperling : float
        W_z by the RMS route (the default: it does not depend on a resolution).
    sperling_cubic : float
        W_z by the frequency-line method with ``window_s`` windows (mean over windows for a
        time history).
    sperling_cubic_std : float or None
        Spread (ddof = 0) of the per-window values; ``None`` for a PSD.
    wb_rms : float
        W_b-weighted RMS in m/s².
    nmv_z : float
        ``6 a_ZP95`` (time history: the largest of the 5-minute values) or the stationary
        estimate ``6 σ_Wb`` (PSD).
    source : str
        ``"psd"`` or ``"time history"``.
    window_s : float
        Window of the frequency-line methods, s (N_MV uses EN 12299's 5 s).
    sperling_gbt5599 : float
        W_z of GB/T 5599-2019 Annex E on the same lines (mean over windows for a time
        history).
    sperling_gbt5599_std : float or None
        Spread (ddof = 0) of its per-window values; ``None`` for a PSD.
    nmv_z_values : tuple of float or None
        ``6 a_ZP95`` per 5 minutes of record (time history); ``None`` for a PSD.
    nmv_note : str
        How N_MV was taken when not from full 5-minute blocks (short record, PSD estimate).
    f_band_hz : tuple of float
        Band of the frequency lines, Hz.
    missing : dict of str -> str
        Indices the record is too short for (their value is NaN) and why; empty when every
        index was computed (only with ``ride_indices(..., missing_ok=True)``).
    """

    sperling: float
    sperling_cubic: float
    sperling_cubic_std: float | None
    wb_rms: float
    nmv_z: float
    source: str
    window_s: float
    sperling_gbt5599: float = math.nan
    sperling_gbt5599_std: float | None = None
    nmv_z_values: tuple | None = None
    nmv_note: str = ""
    f_band_hz: tuple = (0.5, 40.0)
    missing: dict = field(default_factory=dict)

    @property
    def sperling_grade(self) -> str:
        """Grade of :attr:`sperling` (see :func:`sperling_grade`)."""
        return sperling_grade(self.sperling)

    @property
    def nmv_grade(self) -> str:
        """EN 12299 scale of :attr:`nmv_z` (see :func:`nmv_grade`)."""
        return nmv_grade(self.nmv_z)

    def to_dict(self) -> dict:
        """Plain dict of the fields (JSON-ready); ``missing`` only when an index is missing."""
        out = asdict(self)
        if not out["missing"]:
            del out["missing"]
        return out


def ride_indices(*, psd=None, f_hz=None, acceleration=None, fs_hz=None, window_s=5.0,
                 discard_s=0.0, f_min=0.5, f_max=40.0, missing_ok: bool = False,
                 lines=()) -> RideIndices:
    """All ride indices from either a PSD or a time history.

    Parameters
    ----------
    psd, f_hz : array_like, optional
        One-sided acceleration PSD in (m/s²)²/Hz on the grid ``f_hz`` (Hz).
    acceleration, fs_hz : array_like and float, optional
        Acceleration time history in m/s² sampled at ``fs_hz``.
    window_s : float, optional
        Window of the frequency-line Sperling methods (Garg–Dukkipati and GB/T 5599-2019
        Annex E), s; default 5. (N_MV always uses the 5-s RMS windows of EN 12299.)
    discard_s : float, optional
        Run-in discarded from a time history, s (ignored for a PSD).
    f_min, f_max : float, optional
        Band of the frequency lines in Hz (default 0.5–40 Hz).
    missing_ok : bool, optional
        For a time history too short for an index (the frequency-line Sperling indices and
        N_MV need one window after the run-in): that index is NaN and the reason is in
        ``RideIndices.missing``, instead of an error.
    lines : sequence of (f in Hz, amplitude in m/s²), optional
        Deterministic harmonic lines beside a PSD (an equipment unit's own excitation): each
        adds ``A²/2`` times the squared weighting at f to the RMS routes' variance (B² for
        Sperling, W_b² for W_b RMS and N_MV) and its amplitude to the frequency line it falls
        in.

    Returns
    -------
    RideIndices
    """
    have_psd = psd is not None or f_hz is not None
    have_th = acceleration is not None or fs_hz is not None
    if have_psd == have_th:
        raise InputError("give either psd= and f_hz= or acceleration= and fs_hz=, not both "
                         "or neither")
    if have_psd:
        if psd is None or f_hz is None:
            raise InputError("a PSD needs both psd= and f_hz=")
        harmonic = tuple(lines)
        bins = _psd_line_amplitudes(f_hz, psd, window_s, f_min, f_max, harmonic)
        if harmonic:
            sigma_b = math.sqrt(weighted_variance_from_psd(f_hz, psd, "sperling")
                                + line_weighted_variance(harmonic, "sperling"))
            sigma_wb = math.sqrt(weighted_variance_from_psd(f_hz, psd, "wb")
                                 + line_weighted_variance(harmonic, "wb"))
            sperling, wb = sperling_from_sigma(sigma_b), sigma_wb
        else:   # the random part alone, as it always was
            sperling, wb = sperling_from_psd(f_hz, psd), wb_rms_from_psd(f_hz, psd)
        return RideIndices(
            sperling=sperling,
            sperling_cubic=float(_cubic_sum(*bins)),
            sperling_cubic_std=None,
            wb_rms=wb,
            nmv_z=nmv_z_from_psd(f_hz, psd) if not harmonic else 6.0 * wb,
            source="psd",
            window_s=float(window_s),
            sperling_gbt5599=float(_gbt5599_sum(*bins)),
            nmv_note="stationary estimate 6 sigma_Wb from a PSD (no 5 s statistics)",
            f_band_hz=(float(f_min), float(f_max)),
        )
    if acceleration is None or fs_hz is None:
        raise InputError("a time history needs both acceleration= and fs_hz=")
    x, fs = _as_signal(acceleration, fs_hz)
    missing = {}

    def index(names, compute, empty):
        """compute(), or with missing_ok on a too-short record ``empty`` and the reason."""
        try:
            return compute()
        except InputError as exc:
            if not missing_ok or not str(exc).startswith("record too short"):
                raise
            missing.update(dict.fromkeys(names, str(exc)))
            return empty

    nan_lines = (np.array([math.nan]), np.array([math.nan]))
    cubic, gbt = index(("sperling_cubic", "sperling_cubic_std", "sperling_gbt5599",
                        "sperling_gbt5599_std"), lambda: _line_sums(
        x, fs, window_s, discard_s, f_min, f_max), nan_lines)
    wb = weighted_signal(x, fs, "wb")  # filtered once for W_b RMS and N_MV
    comfort = index(("nmv_z", "nmv_z_values"), lambda: comfort_index_from_weighted(
        _after_run_in(wb, fs, discard_s, need_s=EN12299_WINDOW_S,
                      what=f"one {EN12299_WINDOW_S:g} s RMS window"), fs), None)
    return RideIndices(
        sperling=index(("sperling",), lambda: sperling_from_time_history(
            x, fs, discard_s=discard_s), math.nan),
        sperling_cubic=float(np.mean(cubic)),
        sperling_cubic_std=float(np.std(cubic)),
        wb_rms=index(("wb_rms",), lambda: _rms_after_run_in(wb, fs, discard_s), math.nan),
        nmv_z=max(comfort.nmv_z) if comfort is not None else math.nan,
        source="time history",
        window_s=float(window_s),
        sperling_gbt5599=float(np.mean(gbt)),
        sperling_gbt5599_std=float(np.std(gbt)),
        nmv_z_values=comfort.nmv_z if comfort is not None else None,
        nmv_note=comfort.note if comfort is not None else "",
        f_band_hz=(float(f_min), float(f_max)),
        missing=missing,
    )


def _line_sums(x, fs, window_s, discard_s, f_min, f_max):
    """Per-window Garg-Dukkipati and GB/T 5599 sums of a time history's frequency lines."""
    lines_f, lines_a = _window_line_amplitudes(x, fs, window_s, discard_s, f_min, f_max)
    return _cubic_sum(lines_f, lines_a), _gbt5599_sum(lines_f, lines_a)


#: The ride indices a PSD route reports per point (fields of :class:`RideIndices`).
RIDE_KINDS = ("sperling", "sperling_cubic", "sperling_gbt5599", "wb_rms", "nmv_z")


def point_ride_indices(result, window_s: float, points) -> dict:
    """``{kind: {point: value}}`` of the ride indices (:data:`RIDE_KINDS`) of a PSD result
    (anything with ``f_hz`` and ``result[point]``) at ``points``."""
    out = {kind: {} for kind in RIDE_KINDS}
    line_pairs = getattr(result, "line_pairs", None)
    for point in points:
        indices = ride_indices(f_hz=result.f_hz, psd=result[point], window_s=window_s,
                               lines=line_pairs(point) if line_pairs else ())
        for kind in RIDE_KINDS:
            out[kind][point] = float(getattr(indices, kind))
    return out
