"""Ride quality: weightings, the Sperling index, EN 12299 comfort, band RMS and Welch, every
index at once (indices), and the PSD result both engines return (psd).

Every public name of these modules is importable from here; a module is imported on first use
of one of its names (importing the package costs nothing).
"""

from __future__ import annotations

from ..lazy import lazy_exports

#: Public name -> the module of this package that defines it.
_HOME = {
    # en12299
    "EN12299_WINDOW_S": "en12299",
    "EN12299_VALUE_S": "en12299",
    "nmv_grade": "en12299",
    "wb_rms_from_psd": "en12299",
    "nmv_z_from_psd": "en12299",
    "ComfortIndex": "en12299",
    "comfort_index_from_weighted": "en12299",
    "nmv_from_time_history": "en12299",
    "wb_rms_from_time_history": "en12299",
    "nmv_z_from_time_history": "en12299",
    # indices
    "RIDE_KINDS": "indices",
    "RIDE_KIND_FIELDS": "indices",
    "point_ride_indices": "indices",
    "RideIndices": "indices",
    "ride_indices": "indices",
    # inputs
    "as_psd": "inputs",
    "as_signal": "inputs",
    "after_run_in": "inputs",
    # psd
    "PSDResult": "psd",
    "HarmonicLine": "psd",
    "CSV_HEADER": "psd",
    "LINES_CSV_HEADER": "psd",
    "PSD_FILE": "psd",
    "PSD_SIDECAR": "psd",
    "read_psd_csv": "psd",
    "band_rms": "psd",
    "energy_band_limits": "psd",
    # spectral
    "linear_integral": "spectral",
    "band_rms_from_psd": "spectral",
    "band_rms_from_time_history": "spectral",
    "welch_psd": "spectral",
    "rms_after_run_in": "spectral",
    # sperling
    "GBT5599_PREFACTOR": "sperling",
    "SPERLING_GRADE_LIMITS": "sperling",
    "sperling_from_sigma": "sperling",
    "sperling_grade": "sperling",
    "weighted_variance_from_psd": "sperling",
    "line_weighted_variance": "sperling",
    "sperling_from_psd": "sperling",
    "line_frequencies": "sperling",
    "cubic_line_sum": "sperling",
    "gbt5599_line_sum": "sperling",
    "psd_line_amplitudes": "sperling",
    "window_line_amplitudes": "sperling",
    "sperling_gbt5599_from_lines": "sperling",
    "sperling_gbt5599_from_psd": "sperling",
    "sperling_gbt5599_from_time_history": "sperling",
    "sperling_cubic_from_psd": "sperling",
    "sperling_from_time_history": "sperling",
    "sperling_cubic_from_time_history": "sperling",
    "line_sums": "sperling",
    # weighting
    "SPERLING_PREFACTOR": "weighting",
    "SPERLING_LINE_PREFACTOR_SI": "weighting",
    "WB_PARAMETERS": "weighting",
    "WD_PARAMETERS": "weighting",
    "WEIGHTINGS": "weighting",
    "sperling_weighting": "weighting",
    "sperling_weighting_tf": "weighting",
    "wb_weighting_tf": "weighting",
    "weighting_sections": "weighting",
    "weighting_frequency_response": "weighting",
    "wb_weighting": "weighting",
    "wd_weighting": "weighting",
    "gbt5599_correction": "weighting",
    "weighting_squared": "weighting",
    "weighted_signal": "weighting",
}

__all__ = sorted(_HOME)

__getattr__, __dir__ = lazy_exports(__name__, _HOME)
