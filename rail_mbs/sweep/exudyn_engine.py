"""The Exudyn study case: one time-domain run of the nonlinear model and its metrics.

The case function of the sweep engine ``"exudyn"`` (the linear engine's is
:func:`rail_mbs.sweep.linear_engine.evaluate_case`): the vehicle of the case
(:func:`rail_mbs.sweep.cases.case_vehicle`), the scenario read through the one scenario
table (:func:`rail_mbs.scenario.scenario_from_mapping`), :func:`rail_mbs.mbs.simulation.simulate`,
and the ride indices, band RMS and isolator motion of the record, with the transient metrics
(peak accelerations, isolator travel and stop contact).
"""

from __future__ import annotations

import math

from ..isolator.design import design_hslds_mounts, mount_tolerance_metrics, with_seat_adjusted
from ..mbs.equipment import equipment_motion
from ..mbs.simulation import WHEEL_RAIL_METRICS, simulate
from ..mbs.track_forces import TRACK_FORCE_METRICS
from ..ride.psd import band_rms
from ..scenario import key_names, scenario_from_mapping
from ..vehicle.outputs import BANDS_HZ, OUTPUTS, POINTS
from .cases import case_vehicle

__all__ = ["METRICS", "UNIT_METRICS", "CASE_KEYS", "evaluate_case", "unit_metrics"]

#: The mount's static numbers (:func:`rail_mbs.isolator.design.mount_tolerance_metrics`).
_MOUNT_STATIC_KEYS = ("static_deflection_m", "equilibrium_offset_m", "tangent_stiffness_n_per_m",
                      "tangent_error", "working_range_margin_m", "bump_stop_clearance_m",
                      "rebound_stop_clearance_m")
METRICS = tuple(f"{kind}.{point}" for kind in ("sperling", "sperling_cubic", "sperling_gbt5599",
                                               "wb_rms", "nmv_z", "rms_acceleration")
                for point in POINTS) + tuple(
    f"band_rms.{o}_{band}" for o in OUTPUTS for band in ("0.3_3", "3_20")) + (
    "isolator.amplitude_m", "isolator.working_range_used") + tuple(
    f"isolator.{key}" for key in ("travel_max_m", "stop_contact_fraction", "stop_force_max_n",
                                  *_MOUNT_STATIC_KEYS)) + tuple(
    f"peak_acceleration.{point}" for point in POINTS) + WHEEL_RAIL_METRICS + TRACK_FORCE_METRICS
#: Per equipment unit, ``equipment.<unit>.<quantity>`` (SI; after the run-in, the transient
#: ones from :meth:`rail_mbs.mbs.result.SimulationResult.transient_start_s`): the linear
#: engine's quantities (RMS of the unit's bounce and pitch acceleration, of each support's
#: relative travel and force, of the force into the car body), then the largest values of the
#: record (bounce acceleration, each support's travel, the force into the car body).
UNIT_METRICS = ("acc_rms", "acc_theta_rms", "travel_rms_front", "travel_rms_rear",
                "support_force_rms_front", "support_force_rms_rear", "body_force_rms",
                "acc_peak", "travel_max_front", "travel_max_rear", "body_force_amplitude")
#: Case keys: the scenario table's, the frequency-line window, the re-tuned absorber ratios and
#: the HSLDS seat adjustment.
CASE_KEYS = set(key_names(include_aliases=False)) | {"window_s", "mass_ratio", "inertia_ratio",
                                                     "seat_adjust"}


def evaluate_case(params: dict) -> dict:
    """One Exudyn case for :mod:`rail_mbs.sweep.run` (engine ``"exudyn"``).

    ``params``: ``model`` (name or path), ``absorber`` (bool, default True), ``isolator``
    (default the file's), ``spectrum`` (default german-high), ``speed_kmh`` (required),
    ``seed``, ``duration`` (s), ``dt`` (s), ``scale``, ``window_s`` (frequency-line Sperling),
    ``mass_ratio``/``inertia_ratio`` (re-tuned absorber), ``user_function``, and any vehicle
    parameter by dotted key, applied last; ``seat_adjust`` (bool, default False) re-sets an
    ``[hslds_mount]``'s seat for the case's load
    (:func:`rail_mbs.isolator.design.with_seat_adjusted`). Returns nested metrics
    (:data:`METRICS` once flattened; the static ``isolator.*`` numbers of
    :func:`rail_mbs.isolator.design.mount_tolerance_metrics` are NaN without HSLDS mounts;
    ``isolator.*`` of the motion is the largest over every support of every unit), and for a
    vehicle with equipment ``{"equipment": {unit: {quantity: value}}}`` (:data:`UNIT_METRICS`);
    no timings, so results are identical whatever runs them.
    """

    vehicle = case_vehicle(params, CASE_KEYS, "exudyn")
    if params.get("seat_adjust", False):
        vehicle = with_seat_adjusted(vehicle)
    scenario, choices, _ = scenario_from_mapping(params, "exudyn case",
                                                 extra_keys=CASE_KEYS - set(key_names()))
    result = simulate(vehicle, scenario, isolator=choices.isolator,
                      user_function=choices.user_function)
    window = float(params.get("window_s", 5.0))
    ride = result.ride(window_s=window, missing_ok=True)   # short event runs: NaN, not a failure
    psd = result.welch()
    rms = result.std()
    out = {
        "sperling": {p: float(ride[p].sperling) for p in POINTS},
        "sperling_cubic": {p: float(ride[p].sperling_lines) for p in POINTS},
        "sperling_gbt5599": {p: float(ride[p].sperling_gbt5599) for p in POINTS},
        "wb_rms": {p: float(ride[p].wb_rms) for p in POINTS},
        "nmv_z": {p: float(ride[p].nmv_z) for p in POINTS},
        "rms_acceleration": {p: rms[p] for p in POINTS},
        "band_rms": {f"{o}_{lo:g}_{hi:g}": band_rms(psd.f_hz, psd[o], lo, hi)
                     for o in OUTPUTS for lo, hi in BANDS_HZ},
    }
    motion = result.isolator_motion()
    out["isolator"] = {
        "amplitude_m": max((m["amplitude_m"] for m in motion), default=math.nan),
        "working_range_used": max((m.get("working_range_used", math.nan) for m in motion),
                                  default=math.nan),
    }
    for key in ("travel_max_m", "stop_contact_fraction", "stop_force_max_n"):
        out["isolator"][key] = max((m.get(key, math.nan) for m in motion), default=math.nan)
    static = mount_tolerance_metrics(design_hslds_mounts(vehicle)) \
        if result.isolator == "hslds" else {}
    for key in _MOUNT_STATIC_KEYS:
        out["isolator"][key] = static.get(key, math.nan)
    if vehicle.equipment:
        out["equipment"] = unit_metrics(result)
    out["peak_acceleration"] = result.peak_acceleration()     # transient (events)
    wheel_rail = result.wheel_rail() or {}   # NaN when the wheelsets followed the rail
    for key in WHEEL_RAIL_METRICS:
        out[key] = float(wheel_rail.get(key, math.nan))
    forces = result.track_forces()   # low-passed peaks and the P2 formula (NaN: not modelled)
    for key in TRACK_FORCE_METRICS:
        out[key] = math.nan if forces[key] is None else float(forces[key])
    return out


def unit_metrics(result) -> dict:
    """:data:`UNIT_METRICS` of every unit of a run
    (:func:`rail_mbs.mbs.equipment.equipment_motion`)."""
    out = {}
    for m in equipment_motion(result):
        travel, force, peak = m["travel_rms_m"], m["support_force_rms_n"], m["travel_max_m"]
        out[m["name"]] = {
            "acc_rms": m["acceleration_rms_m_s2"],
            "acc_theta_rms": m["pitch_acceleration_rms_rad_s2"],
            "travel_rms_front": travel.get("front", math.nan),
            "travel_rms_rear": travel.get("rear", math.nan),
            "support_force_rms_front": force.get("front", math.nan),
            "support_force_rms_rear": force.get("rear", math.nan),
            "body_force_rms": m["body_force_rms_n"],
            "acc_peak": m["acceleration_peak_m_s2"],
            "travel_max_front": peak.get("front", math.nan),
            "travel_max_rear": peak.get("rear", math.nan),
            "body_force_amplitude": m["body_force_amplitude_n"]}
    return out
