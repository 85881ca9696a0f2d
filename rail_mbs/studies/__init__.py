"""The studies: one module per study, each a builder (the sweep or the runs), a result class
(``plot()``, ``to_json()``, ``table_markdown()``) and a runner ``f(parameters) -> result``.

=======================  ==================================================================
module                   study
=======================  ==================================================================
``linear``               ride vs speed (PEM), Fig. 5–8 figures, the linear modal table
``speed``                Fig. 7 on the sweep machinery (with / without absorber vs speed)
``ratio``                Fig. 8 in numbers (mass and inertia ratio sweeps)
``equipment_stiffness``  Fig. 16: bounce vs equipment stiffness per mount, the optimum
``monte_carlo``          Exudyn runs over track seeds against the PEM PSD
``absorber_optimum``     k_e, c_e, l_e minimising the worst Sperling index (scipy.optimize)
``bending_frequency``    Sperling index vs the car body's first bending frequency
``equipment_frequency``  equipment suspension frequency on the rigid and flexible body
``hslds_tolerance``      the HSLDS mount under manufacturing and load tolerances
``wheel_rail``           wheel-rail forces over a dipped joint
``p2_force``             P2 forces on a track structure against the P2 formula
``amplitude``            HSLDS against linear isolators at irregularity ×0.5 … ×4
``isolation``            a unit's own force into the car body: three mounts, one load
``mount_optimisation``   several units' mounts tuned together within sag and travel limits
``model_check``          a vehicle checked before a run
``common``               what the sweep-based studies share
=======================  ==================================================================

Every public name of these modules is importable from here (``from rail_mbs.studies import
speed_study``); a module is imported on first use of one of its names, so importing one study
does not import the others (nor scipy.optimize, Exudyn or matplotlib).
"""

from __future__ import annotations

from ..lazy import lazy_exports

#: Public name -> the module of this package that defines it.
_HOME = {
    # linear
    "RideTable": "linear",
    "ride_vs_speed": "linear",
    "ride_report": "linear",
    "equipment_vs_speed": "linear",
    "peak_reduction": "linear",
    "plot_fig5": "linear",
    "plot_fig6": "linear",
    "plot_fig7": "linear",
    "plot_fig8": "linear",
    "modal_table_markdown": "linear",
    "DEFAULT_SPEEDS_KMH": "linear",
    # common
    "BOUNCE_BAND": "common",
    "PITCH_BAND": "common",
    "SPERLING_METRICS": "common",
    "run_study_sweep": "common",
    "sweep_model_file": "common",
    "parabolic_minimum": "common",
    # speed
    "FIG7_SPEEDS_KMH": "speed",
    "speed_sweep": "speed",
    "SpeedStudy": "speed",
    "speed_study": "speed",
    # ratio
    "FIG8_MASS_RATIOS": "ratio",
    "FIG8_INERTIA_RATIOS": "ratio",
    "ratio_sweeps": "ratio",
    "RatioStudy": "ratio",
    "ratio_study": "ratio",
    # equipment_stiffness
    "FIG16_STIFFNESS_PER_MOUNT": "equipment_stiffness",
    "equipment_stiffness_sweep": "equipment_stiffness",
    "STIFFNESS_CRITERIA": "equipment_stiffness",
    "EquipmentStiffnessStudy": "equipment_stiffness",
    "equipment_stiffness_study": "equipment_stiffness",
    # monte_carlo
    "MONTE_CARLO_OUTPUTS": "monte_carlo",
    "monte_carlo_sweep": "monte_carlo",
    "MonteCarloStudy": "monte_carlo",
    "monte_carlo_study": "monte_carlo",
    # absorber_optimum
    "OPTIMISATION_SPEEDS_KMH": "absorber_optimum",
    "worst_sperling": "absorber_optimum",
    "AbsorberOptimum": "absorber_optimum",
    "optimise_absorber": "absorber_optimum",
    # bending_frequency
    "BENDING_FREQUENCIES_HZ": "bending_frequency",
    "first_bending_hz": "bending_frequency",
    "bending_frequency_sweep": "bending_frequency",
    "BendingFrequencyStudy": "bending_frequency",
    "bending_frequency_study": "bending_frequency",
    "placement_study": "placement",
    "layout_study": "layout",
    "LayoutStudy": "layout",
    "PlacementStudy": "placement",
    "placement_sweep": "placement",
    # equipment_frequency
    "EQUIPMENT_FREQUENCIES_HZ": "equipment_frequency",
    "RIGID_LIMIT": "equipment_frequency",
    "equipment_frequency_sweeps": "equipment_frequency",
    "EquipmentFrequencyStudy": "equipment_frequency",
    "equipment_frequency_study": "equipment_frequency",
    # hslds_tolerance
    "HSLDS_TOLERANCES": "hslds_tolerance",
    "SEAT_VARIANTS": "hslds_tolerance",
    "hslds_tolerance_sweep": "hslds_tolerance",
    "HSLDSToleranceStudy": "hslds_tolerance",
    "hslds_tolerance_study": "hslds_tolerance",
    # wheel_rail
    "WHEEL_RAIL_JOINT_DEPTHS_M": "wheel_rail",
    "WHEEL_RAIL_JOINT_AT_M": "wheel_rail",
    "wheel_rail_sweep": "wheel_rail",
    "WheelRailStudy": "wheel_rail",
    "wheel_rail_study": "wheel_rail",
    # p2_force
    "P2_TRACKS": "p2_force",
    "P2_SPEEDS_KMH": "p2_force",
    "P2_DIP_ANGLES_RAD": "p2_force",
    "P2_JOINT_AT_M": "p2_force",
    "P2_RAMP_TIME_S": "p2_force",
    "p2_half_length_m": "p2_force",
    "p2_sweep": "p2_force",
    "P2Study": "p2_force",
    "p2_study": "p2_force",
    # amplitude
    "amplitude_case": "amplitude",
    "amplitude_study": "amplitude",
    "AmplitudeStudy": "amplitude",
    "plot_amplitude_study": "amplitude",
    # model_check
    "ModelCheck": "model_check",
    "check_model": "model_check",
    "static_equilibrium": "model_check",
    "LEVEL_NAMES": "model_check",
    # isolation
    "IsolationStudy": "isolation",
    "isolation_study": "isolation",
    "isolation_designs": "isolation",
    "three_element_damping": "isolation",
    "ISOLATION_MODEL": "isolation",
    "ISOLATION_UNIT": "isolation",
    "SERIES_STIFFNESS_RATIO": "isolation",
    # mount_optimisation
    "MountLimits": "mount_optimisation",
    "MountDesign": "mount_optimisation",
    "MountOptimum": "mount_optimisation",
    "OptimisationFailed": "mount_optimisation",
    "worst_point_sperling": "mount_optimisation",
    "support_travel_3sigma": "mount_optimisation",
    "evaluate_design": "mount_optimisation",
    "optimise_mounts": "mount_optimisation",
    "apply_design": "mount_optimisation",
    "write_vehicle_file": "mount_optimisation",
    "PENALTY_PER_RANGE": "mount_optimisation",
    # layout
    "LAYOUT_MODEL": "layout",
    "LAYOUTS": "layout",
    "layout_overrides": "layout",
    "layout_sweep": "layout",
    # placement
    "PLACEMENT_MODEL": "placement",
    "PLACEMENT_UNIT": "placement",
    "placement_positions": "placement",
    "bending_nodes_m": "placement",
}

__all__ = sorted(_HOME)

__getattr__, __dir__ = lazy_exports(__name__, _HOME)
