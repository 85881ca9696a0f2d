"""Wheel and track forces of a run on a lumped track: low-passed and against the P2 formula
(docs/theory.md §11).

The contact force carries the P1 ringing of the wheel on its contact against the track mass
(some 400 Hz) on top of the P2 response (the unsprung and track masses on the track spring,
some 50-60 Hz), so forces are compared low-passed: a zero-phase Butterworth filter (order
:data:`LOWPASS_ORDER`, applied forward and backward, so the magnitude falls as order 2
:data:`LOWPASS_ORDER` and the phase is zero), cut-off :data:`LOWPASS_CUTOFF_HZ`, at least twice
f_P2. Peaks are taken at the full step rate of the run.
"""

from __future__ import annotations

import math

import numpy as np

from ..track.structure import TrackStructure, p2_formula
from ..units import kmh

__all__ = ["LOWPASS_CUTOFF_HZ", "LOWPASS_ORDER", "TRACK_FORCE_METRICS", "lowpass",
           "lowpassed_force_signals", "track_force_metrics", "p2_formula_of_events"]

#: Cut-off of the low-pass filter on wheel and track forces, Hz (≥ 2 f_P2 ≈ 110 Hz).
LOWPASS_CUTOFF_HZ = 150.0
#: Order of the Butterworth low-pass (applied forward and backward: zero phase).
LOWPASS_ORDER = 4
#: The metrics of a run with wheelsets on a track structure (null where they do not apply).
TRACK_FORCE_METRICS = ("p2_force_max_n", "track_force_max_n", "p2_formula_n")


def lowpass(signal, fs_hz: float, cutoff_hz: float = LOWPASS_CUTOFF_HZ,
            order: int = LOWPASS_ORDER) -> np.ndarray:
    """Zero-phase Butterworth low-pass of ``signal`` sampled at ``fs_hz`` (``sosfiltfilt``);
    the signal is returned unchanged when the cut-off is at or above Nyquist or it is too
    short to filter (fewer than ~4 filter lengths of samples)."""
    from scipy.signal import butter, sosfiltfilt

    x = np.asarray(signal, dtype=float)
    if cutoff_hz >= 0.5 * fs_hz or x.size < 8 * (order + 1):
        return x.copy()
    sos = butter(order, cutoff_hz, btype="low", fs=fs_hz, output="sos")
    return sosfiltfilt(sos, x)


def lowpassed_force_signals(signals: dict, fs_hz: float,
                            cutoff_hz: float = LOWPASS_CUTOFF_HZ) -> dict:
    """``wheel_rail_force_lowpass_w{i}`` and ``track_force_lowpass_w{i}`` (N): the wheel-rail
    and track forces of ``signals`` low-passed (:func:`lowpass`) at the full step rate."""
    out = {}
    for kind in ("wheel_rail_force", "track_force"):
        for i in range(1, 5):
            if f"{kind}_w{i}" in signals:
                out[f"{kind}_lowpass_w{i}"] = lowpass(signals[f"{kind}_w{i}"], fs_hz, cutoff_hz)
    return out


def p2_formula_of_events(events, speed_kmh: float, unsprung_mass_kg: float,
                         track: TrackStructure, static_wheel_load_n: float) -> float | None:
    """The largest P2 formula force (N per wheel) over the run's dipped joints, 2α = 2 d/L
    (depth d, half-length L); None without a dipped joint or on the rigid track."""
    if track.is_rigid:
        return None
    angles = [2.0 * e["depth"] / e["half_length"] for e in events
              if e.get("kind") == "dipped-joint"]
    if not angles:
        return None
    return p2_formula(max(angles), kmh(speed_kmh), unsprung_mass_kg, track, static_wheel_load_n)


def track_force_metrics(signals: dict, fs_hz: float, start: int, wheelset_contacts: list,
                        track: TrackStructure | None, events, speed_kmh: float,
                        cutoff_hz: float = LOWPASS_CUTOFF_HZ) -> dict:
    """``p2_force_max_n`` (peak of the low-passed contact force of any wheel),
    ``track_force_max_n`` (peak of the low-passed force into the track, lumped tracks),
    ``p2_formula_n`` (the P2 formula for the run's dipped joints on a lumped track, with the
    largest static wheel load as P0) and the filter used, from sample ``start`` on."""
    out = {key: None for key in TRACK_FORCE_METRICS}
    out["lowpass"] = {"kind": "Butterworth, zero-phase (forward-backward)",
                      "order": LOWPASS_ORDER, "cutoff_hz": float(cutoff_hz)}
    contact_peaks, track_peaks = [], []
    for ws in wheelset_contacts:
        name = ws["name"]
        f = signals.get(f"wheel_rail_force_{name}")
        if f is not None and f.size > start:
            contact_peaks.append(float(np.max(lowpass(f, fs_hz, cutoff_hz)[start:])))
        g = signals.get(f"track_force_{name}")
        if g is not None and g.size > start:
            track_peaks.append(float(np.max(lowpass(g, fs_hz, cutoff_hz)[start:])))
    if contact_peaks:
        out["p2_force_max_n"] = max(contact_peaks)
    if track_peaks:
        out["track_force_max_n"] = max(track_peaks)
    if track is not None and wheelset_contacts:
        p0 = max(ws["static_wheel_load_n"] for ws in wheelset_contacts)
        m_u = 0.5 * wheelset_contacts[0]["mass_kg"]
        formula = p2_formula_of_events(events, speed_kmh, m_u, track, p0)
        out["p2_formula_n"] = None if formula is None or not math.isfinite(formula) \
            else float(formula)
    return out
