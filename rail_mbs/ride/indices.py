"""Ride quality of car-body acceleration: Sperling index, W_b/W_d-weighted RMS, EN 12299 N_MV.

One set of functions serves both kinds of input, in the style of :mod:`scipy.signal` (arrays
in, numbers or arrays out, no plotting):

* a **one-sided acceleration PSD** ``G(f)`` in (m/s²)²/Hz on a frequency grid in Hz (the linear
  model's pseudo-excitation output, or a Welch estimate), functions ``*_from_psd``;
* a **time history** ``a`` of acceleration in m/s² sampled at ``fs_hz`` (the Exudyn model, a
  measurement), functions ``*_from_time_history``.

The parts: :mod:`rail_mbs.ride.weighting` (B, W_b, W_d, F), :mod:`rail_mbs.ride.sperling`
(RMS, frequency-line and GB/T 5599 routes), :mod:`rail_mbs.ride.en12299` (W_b RMS, N_MV),
:mod:`rail_mbs.ride.spectral` (band RMS, Welch) and :mod:`rail_mbs.ride.inputs` (input checks).
This module gathers their public names and computes every index at once
(:func:`ride_indices`).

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

from ..errors import InputError
from .en12299 import (EN12299_VALUE_S, EN12299_WINDOW_S, ComfortIndex,
                      comfort_index_from_weighted, nmv_from_time_history, nmv_grade,
                      nmv_z_from_psd, nmv_z_from_time_history, wb_rms_from_psd,
                      wb_rms_from_time_history)
from .inputs import after_run_in, as_signal
from .sperling import (GBT5599_PREFACTOR, cubic_line_sum, gbt5599_line_sum, line_sums,
                       psd_line_amplitudes, sperling_cubic_from_psd,
                       sperling_cubic_from_time_history, sperling_from_psd, sperling_from_sigma,
                       sperling_from_time_history, sperling_gbt5599_from_lines,
                       sperling_gbt5599_from_psd, sperling_gbt5599_from_time_history,
                       line_weighted_variance, sperling_grade, weighted_variance_from_psd)
from .spectral import (band_rms_from_psd, band_rms_from_time_history, rms_after_run_in,
                       welch_psd)
from .weighting import (SPERLING_LINE_PREFACTOR_SI, SPERLING_PREFACTOR, WB_PARAMETERS,
                        WD_PARAMETERS, WEIGHTINGS, gbt5599_correction, sperling_weighting,
                        sperling_weighting_tf, wb_weighting, wb_weighting_tf, wd_weighting,
                        weighted_signal, weighting_frequency_response, weighting_sections)

__all__ = [
    "RIDE_KINDS",
    "RIDE_KIND_FIELDS",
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


@dataclass(frozen=True)
class RideIndices:
    """Ride indices of one acceleration signal.

    Attributes
    ----------
    sperling : float
        W_z by the RMS route (the default: it does not depend on a resolution).
    sperling_lines : float
        W_z by the frequency-line method (Garg–Dukkipati weighting) with ``window_s`` windows
        (mean over windows for a time history). In JSON also under its former name
        ``sperling_cubic`` (deprecated).
    sperling_lines_std : float or None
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
    sperling_lines: float
    sperling_lines_std: float | None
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
        """Plain dict of the fields (JSON-ready), with the frequency-line values also under
        their former keys ``sperling_cubic``/``sperling_cubic_std`` (deprecated; kept for one
        release); ``missing`` only when an index is missing."""
        out = asdict(self)
        out["sperling_cubic"] = out["sperling_lines"]
        out["sperling_cubic_std"] = out["sperling_lines_std"]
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
        return _psd_indices(f_hz, psd, window_s, f_min, f_max, tuple(lines))
    if acceleration is None or fs_hz is None:
        raise InputError("a time history needs both acceleration= and fs_hz=")
    return _time_history_indices(acceleration, fs_hz, window_s, discard_s, f_min, f_max,
                                 missing_ok)


def _psd_indices(f_hz, psd, window_s, f_min, f_max, harmonic=()) -> RideIndices:
    """:func:`ride_indices` of a PSD (the frequency lines' amplitudes from its bins) and any
    harmonic lines beside it."""
    bins = psd_line_amplitudes(f_hz, psd, window_s, f_min, f_max, harmonic)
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
        sperling_lines=float(cubic_line_sum(*bins)),
        sperling_lines_std=None,
        wb_rms=wb,
        nmv_z=nmv_z_from_psd(f_hz, psd) if not harmonic else 6.0 * wb,
        source="psd",
        window_s=float(window_s),
        sperling_gbt5599=float(gbt5599_line_sum(*bins)),
        nmv_note="stationary estimate 6 sigma_Wb from a PSD (no 5 s statistics)",
        f_band_hz=(float(f_min), float(f_max)),
    )


def _time_history_indices(acceleration, fs_hz, window_s, discard_s, f_min, f_max,
                          missing_ok) -> RideIndices:
    """:func:`ride_indices` of a time history; with ``missing_ok`` an index the record is too
    short for is NaN and its reason kept in ``missing``."""
    x, fs = as_signal(acceleration, fs_hz)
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
    # missing: JSON names (the frequency-line route also under its former name)
    cubic, gbt = index(("sperling_cubic", "sperling_cubic_std", "sperling_lines",
                        "sperling_lines_std", "sperling_gbt5599", "sperling_gbt5599_std"),
                       lambda: line_sums(x, fs, window_s, discard_s, f_min, f_max), nan_lines)
    wb = weighted_signal(x, fs, "wb")  # filtered once for W_b RMS and N_MV
    comfort = index(("nmv_z", "nmv_z_values"), lambda: comfort_index_from_weighted(
        after_run_in(wb, fs, discard_s, need_s=EN12299_WINDOW_S,
                     what=f"one {EN12299_WINDOW_S:g} s RMS window"), fs), None)
    return RideIndices(
        sperling=index(("sperling",), lambda: sperling_from_time_history(
            x, fs, discard_s=discard_s), math.nan),
        sperling_lines=float(np.mean(cubic)),
        sperling_lines_std=float(np.std(cubic)),
        wb_rms=index(("wb_rms",), lambda: rms_after_run_in(wb, fs, discard_s), math.nan),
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


#: The ride indices a PSD route reports per point, by their metric and JSON names
#: (``sperling_cubic``: the frequency-line route, field ``sperling_lines`` of
#: :class:`RideIndices`; :data:`RIDE_KIND_FIELDS`).
RIDE_KINDS = ("sperling", "sperling_cubic", "sperling_gbt5599", "wb_rms", "nmv_z")
#: The :class:`RideIndices` field of each of :data:`RIDE_KINDS`.
RIDE_KIND_FIELDS = {kind: {"sperling_cubic": "sperling_lines"}.get(kind, kind)
                    for kind in RIDE_KINDS}


def point_ride_indices(result, window_s: float, points) -> dict:
    """``{kind: {point: value}}`` of the ride indices (:data:`RIDE_KINDS`) of a PSD result
    (anything with ``f_hz`` and ``result[point]``) at ``points``."""
    out = {kind: {} for kind in RIDE_KINDS}
    line_pairs = getattr(result, "line_pairs", None)
    for point in points:
        indices = ride_indices(f_hz=result.f_hz, psd=result[point], window_s=window_s,
                               lines=line_pairs(point) if line_pairs else ())
        for kind in RIDE_KINDS:
            out[kind][point] = float(getattr(indices, RIDE_KIND_FIELDS[kind]))
    return out
