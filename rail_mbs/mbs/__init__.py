"""The nonlinear Exudyn multibody model: assembly (model, build, equipment, user_functions,
statics, sensors, track_forces), runs (simulation, integrate, result), modes and the PEM comparison (analysis), the
solve_ivp reference (ode_reference) and the figures (plots).

Every public name of these modules is importable from here; a module is imported on first use
of one of its names (importing the package costs nothing).
"""

from __future__ import annotations

from ..lazy import lazy_exports

#: Public name -> the module of this package that defines it.
_HOME = {
    # analysis
    "ExudynLinearization": "analysis",
    "exudyn_linearization": "analysis",
    "exudyn_modes": "analysis",
    "compare_modes": "analysis",
    "format_mode_comparison": "analysis",
    "PemComparison": "analysis",
    "compare_with_pem": "analysis",
    "band_ratios": "analysis",
    "pooled_comparison": "analysis",
    "check_pem_reference": "analysis",
    "shortest_comparison_duration_s": "analysis",
    "COMPARISON_CYCLES": "analysis",
    # build
    "build_exudyn_vehicle": "build",
    "build_exudyn_system": "build",
    # equipment
    "unit_isolator_kinds": "equipment",
    "unit_mounts": "equipment",
    "model_isolator_kind": "equipment",
    "support_channel": "equipment",
    "secant_stiffness": "equipment",
    "channel_of_support": "equipment",
    "equipment_motion": "equipment",
    "MIXED_ISOLATORS": "equipment",
    # integrate
    "integrate_model": "integrate",
    "tabulate_wheel_inputs": "integrate",
    "RunRecord": "integrate",
    "RunMonitor": "integrate",
    "StepRecorder": "integrate",
    "InterruptWatch": "integrate",
    "wheel_input_pre_step_function": "integrate",
    "INPUT_ROWS_PER_CHUNK": "integrate",
    "read_sensors": "integrate",
    "derived_channels": "integrate",
    "first_bad_sample": "integrate",
    "held_rows": "integrate",
    "wheel_rail_force": "integrate",
    "stop_force_signals": "integrate",
    "ABSURD_ACCELERATION_M_S2": "integrate",
    "ABSURD_WHEELSET_ACCELERATION_M_S2": "integrate",
    "ABSURD_DISPLACEMENT_M": "integrate",
    "MAX_STORED_SAMPLES": "integrate",
    "CHECK_INTERVAL_S": "integrate",
    "PROGRESS_MIN_STEPS": "integrate",
    # model
    "ExudynVehicle": "model",
    "IsolatorSupport": "model",
    "WheelsetContact": "model",
    "Sensor": "model",
    "exudyn_module": "model",
    "quiet_console": "model",
    "solver_settings": "model",
    "zero_wheel_forces": "model",
    "longitudinal_stiffness": "model",
    "LONGITUDINAL_FREQUENCY_HZ": "model",
    "wheel_input_vector": "model",
    "wheel_input_index": "model",
    "WHEEL_INPUT_VECTOR": "model",
    "USER_FUNCTION_KINDS": "model",
    "NEWTON_ABSOLUTE_TOLERANCE": "model",
    "WHEELSET_NEWTON_ABSOLUTE_TOLERANCE": "model",
    "TRACK_NEWTON_ABSOLUTE_TOLERANCE": "model",
    "STATIC_NEWTON_ABSOLUTE_TOLERANCE": "model",
    "STATIC_POSITION_TOLERANCE_M": "model",
    "WHEEL_FORCE_VARIABLES": "model",
    "RAIL_HEIGHT_VARIABLES": "model",
    # ode_reference
    "solve_ivp_reference": "ode_reference",
    # outcome
    "track_spectrum": "outcome",
    "track_label": "outcome",
    "run_warnings": "outcome",
    "settling_note": "outcome",
    # plots
    "plot_pem_comparison": "plots",
    "plot_time_history": "plots",
    "plot_simulation": "plots",
    "plot_runs": "plots",
    "plot_channels": "plots",
    "distinct_labels": "plots",
    # result
    "SimulationResult": "result",
    "DEFAULT_DISCARD_S": "result",
    "DEFAULT_SEGMENT_S": "result",
    "SETTLING_FRACTION": "result",
    "WHEEL_RAIL_METRICS": "result",
    "PSD_CSV_MAX_HZ": "result",
    "HISTORY_FORMAT": "result",
    "STEP_PREFIX": "result",
    # run_folder
    "load_simulation": "run_folder",
    # sensors
    "add_sensors": "sensors",
    # signals
    "OUTPUT_SIGNALS": "signals",
    "SIGNAL_UNITS": "signals",
    "HISTORY_CHANNEL_UNITS": "signals",
    "RENAMED_CHANNELS": "signals",
    "current_channel_name": "signals",
    "signal_unit": "signals",
    "UNIT_CHANNEL_SUFFIXES": "signals",
    # simulation
    "simulate": "simulation",
    "track_inputs": "simulation",
    "NO_SPECTRUM": "simulation",
    # sources
    "add_unit_sources": "sources",
    "add_source_sensors": "sources",
    "source_acceleration_channel": "sources",
    "harmonic_amplitude": "sources",
    "transmitted_force_amplitudes": "sources",
    "add_series_branch": "sources",
    # statics
    "small_angle_equilibrium": "statics",
    "static_contact_deflections": "statics",
    "static_wheel_loads": "statics",
    "static_track_deflections": "statics",
    # track_forces
    "LOWPASS_CUTOFF_HZ": "track_forces",
    "LOWPASS_ORDER": "track_forces",
    "TRACK_FORCE_METRICS": "track_forces",
    "lowpass": "track_forces",
    "lowpassed_force_signals": "track_forces",
    "track_force_metrics": "track_forces",
    "p2_formula_of_events": "track_forces",
    # user_functions
    "compiled_user_function": "user_functions",
    "attach_contact_law": "user_functions",
    "attach_wheel_force": "user_functions",
    "attach_force_law": "user_functions",
}

__all__ = sorted(_HOME)

__getattr__, __dir__ = lazy_exports(__name__, _HOME)
