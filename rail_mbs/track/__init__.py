"""Track: irregularity spectra, synthesised and measured profiles, wheel inputs, events, the
track check and the track structures under the wheels.

Every public name of these modules is importable from here; a module is imported on first use
of one of its names (importing the package costs nothing).
"""

from __future__ import annotations

from ..lazy import lazy_exports

#: Public name -> the module of this package that defines it.
_HOME = {
    # check
    "estimate_spatial_psd": "check",
    "band_ratios": "check",
    "rms_check": "check",
    "OctaveBandRatios": "check",
    "RmsCheck": "check",
    "octave_band_edges": "check",
    "plot_check": "check",
    "plot_fig4": "check",
    "MIN_RELIABLE_LINES": "check",
    # events
    "TrackEvent": "events",
    "EVENT_KINDS": "events",
    "DEFAULT_STEP_LENGTH_M": "events",
    "parse_event": "events",
    "event_from_dict": "events",
    "events_from_list": "events",
    "evaluate_events": "events",
    "check_events_met": "events",
    "PLAUSIBLE_EVENT_SIZE_M": "events",
    "event_warnings": "events",
    # profile
    "TrackProfile": "profile",
    "synthesize_profile": "profile",
    "load_profile_csv": "profile",
    "level_profile": "profile",
    "parse_columns": "profile",
    "WheelInputs": "profile",
    "MIN_PROFILE_POINTS": "profile",
    "CSV_COLUMNS": "profile",
    "Z_UNITS": "profile",
    "X_UNITS": "profile",
    "MAX_GAP_FACTOR": "profile",
    # spectra
    "Spectrum": "spectra",
    "load_spectrum": "spectra",
    "available_spectra": "spectra",
    "KINDS": "spectra",
    "DIRECTIONS": "spectra",
    # structure
    "TrackStructure": "structure",
    "load_track_structure": "structure",
    "available_track_structures": "structure",
    "lumped_from_discrete_support": "structure",
    "RIGID": "structure",
    "TRACK_KINDS": "structure",
    "PLAUSIBLE_TRACK_RANGES": "structure",
    "DERIVATION_KEYS": "structure",
    "p2_formula": "structure",
}

__all__ = sorted(_HOME)

__getattr__, __dir__ = lazy_exports(__name__, _HOME)
