"""The linear vehicle model: matrices (model), damped modes (modal), mode shapes
(mode_shapes), the pseudo-excitation PSD (pem) and the covariance route (covariance).

Every public name of these modules is importable from here; a module is imported on first use
of one of its names (importing the package costs nothing).
"""

from __future__ import annotations

from ..lazy import lazy_exports

#: Public name -> the module of this package that defines it.
_HOME = {
    # covariance
    "CovarianceResult": "covariance",
    "pade_delay": "covariance",
    "track_shaping_filter": "covariance",
    "weighted_variance": "covariance",
    "sperling_covariance": "covariance",
    "harmonic_line_variances": "covariance",
    # equipment
    "UNIT_QUANTITIES": "equipment",
    "unit_output_names": "equipment",
    "unit_psd": "equipment",
    "unit_psd_speeds": "equipment",
    "unit_receptance": "equipment",
    "unit_summary": "equipment",
    "support_stiffness": "model",
    "predicted_travel": "equipment",
    "DEFAULT_CHECK_SPEED_KMH": "equipment",
    # modal
    "Mode": "modal",
    "Relaxation": "modal",
    "modal_analysis": "modal",
    "modes_to_json": "modal",
    "format_mode_table": "modal",
    "linear_modes": "modal",
    "linear_relaxations": "modal",
    "relaxations": "modal",
    "dof_category": "modal",
    # mode_shapes
    "normalised_shape": "mode_shapes",
    "shape_to_json": "mode_shapes",
    "plot_mode_shapes": "mode_shapes",
    # model
    "LinearModel": "model",
    "SeriesBranch": "model",
    "HarmonicSource": "model",
    "FRF": "model",
    "state_matrix": "model",
    "check_floor_points": "model",
    # pem
    "default_frequency_grid": "pem",
    "wheel_time_lags": "pem",
    "pem_psd": "pem",
    "pem_psd_speeds": "pem",
    "output_receptance": "pem",
    "output_acceleration_response": "pem",
    "harmonic_lines": "pem",
}

__all__ = sorted(_HOME)

__getattr__, __dir__ = lazy_exports(__name__, _HOME)
