"""The HSLDS isolator: disc springs (disc_spring), the isolator model (model), mount design
(design) and the figures (plots).

Every public name of these modules is importable from here; a module is imported on first use
of one of its names (importing the package costs nothing).
"""

from __future__ import annotations

from ..lazy import lazy_exports

#: Public name -> the module of this package that defines it.
_HOME = {
    # design
    "IsolatorDesign": "design",
    "design_isolator": "design",
    "design_hslds_mounts": "design",
    "target_stiffness": "design",
    "DIAMETERS_M": "design",
    "THICKNESSES_M": "design",
    "SERIES_ALPHAS": "design",
    "SINGLE_ALPHAS": "design",
    "STOP_MARGIN_M": "design",
    "STOP_STIFFNESS_FACTOR": "design",
    "STACK_CONSTRUCTION": "design",
    "mount_from_hardware": "design",
    "with_seat_adjusted": "design",
    "mount_tolerance_metrics": "design",
    "write_frozen_mount": "design",
    # disc_spring
    "DiscSpring": "disc_spring",
    "DiscStack": "disc_spring",
    "DiscGeometryWarning": "disc_spring",
    "SPRING_STEEL_YOUNGS_MODULUS_PA": "disc_spring",
    "SPRING_STEEL_POISSON_RATIO": "disc_spring",
    "SPRING_STEEL_SIGMA_OM_LIMIT_PA": "disc_spring",
    "QUASI_ZERO_ALPHA": "disc_spring",
    "diameter_ratio_factors": "disc_spring",
    # model
    "HSLDSIsolator": "model",
    "MountStops": "model",
    "softplus": "model",
    "logistic": "model",
    "MountCurve": "model",
    # plots
    "plot_fig9": "plots",
    "plot_fig12": "plots",
    "plot_fig13": "plots",
    "DEFAULT_ALPHAS": "plots",
    "ABSORBER_MASS_KG": "plots",
    "ABSORBER_MOUNTS": "plots",
}

__all__ = sorted(_HOME)

__getattr__, __dir__ = lazy_exports(__name__, _HOME)
