"""The dynamic vibration absorber: fixed-point theory (theory), its figures (plots) and the
absorber of a vehicle tuned in physical units (tuning).

Every public name of these modules is importable from here; a module is imported on first use
of one of its names (importing the package costs nothing).
"""

from __future__ import annotations

from ..lazy import lazy_exports

#: Public name -> the module of this package that defines it.
_HOME = {
    # plots
    "plot_fig2": "plots",
    # theory
    "amplification_squared": "theory",
    "amplification": "theory",
    "fixed_points": "theory",
    "optimal_frequency_ratio": "theory",
    "fixed_point_damping_ratios": "theory",
    "optimal_damping_ratio_closed_form": "theory",
    "optimal_damping_ratio": "theory",
    "fixed_point_height": "theory",
    "peak_amplification": "theory",
    "AbsorberTuning": "theory",
    "tune": "theory",
    "H2_RESPONSES": "theory",
    "H2Tuning": "theory",
    "h2_variance": "theory",
    "h2_optimum": "theory",
    "h2_optimum_closed_form": "theory",
    "AbsorberSuspension": "theory",
    "absorber_suspension": "theory",
    "support_half_span_for_pitch": "theory",
    # tuning
    "PhysicalTuning": "tuning",
    "tune_vehicle_absorber": "tuning",
    "main_system_frequencies": "tuning",
    "retune_absorber": "tuning",
    "zeta_own": "tuning",
    "UnitTuning": "tuning",
    "tune_unit": "tuning",
    "car_body_modes": "tuning",
}

__all__ = sorted(_HOME)

__getattr__, __dir__ = lazy_exports(__name__, _HOME)
