"""Equipment units as vibration sources in the Exudyn model (docs/theory.md §10).

A unit's own force F sin(2 pi f t) (``excitation_amplitude``, ``excitation_frequency``) is a
load on its body's centre, in z, compiled as a symbolic user function of the solver's time (0
in the static solve, so the equilibrium is unchanged). Its bounce acceleration is recorded
(``<unit>_acc_z``) so that a run can state the force the mounts put into the car body,
``F sin(2 pi f t) - m a(t)`` (Newton on the unit), and its amplitude at f
(:func:`harmonic_amplitude`).
"""

from __future__ import annotations

import math

import numpy as np

from .model import ExudynVehicle, Sensor, exudyn_module
from .user_functions import compiled_user_function

__all__ = ["add_unit_sources", "add_source_sensors", "source_acceleration_channel",
           "harmonic_amplitude", "transmitted_force_amplitudes"]


def source_acceleration_channel(unit) -> str:
    """The channel of a unit's bounce acceleration: ``<unit>_acc_z``."""
    return f"{unit.name}_acc_z"


def add_unit_sources(model: ExudynVehicle, ii) -> None:
    """The harmonic force of each source unit on its (rigid) body."""
    if model.vehicle is None:
        return
    esym = exudyn_module().symbolic
    for unit in model.vehicle.equipment:
        if not unit.is_source:
            continue
        marker = model.mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=model.nodes[unit.name]))
        load = model.mbs.AddLoad(ii.LoadForceVector(markerNumber=marker,
                                                    loadVector=[0.0, 0.0, 0.0]))
        function = _harmonic_load(esym, float(unit.excitation_amplitude),
                                  2 * math.pi * unit.excitation_frequency)
        model.mbs.SetLoadParameter(load, "loadVectorUserFunction", compiled_user_function(
            model, function, "loadVectorUserFunction", load))


def _harmonic_load(esym, amplitude: float, omega: float):
    """The load user function ``[0, F sin(w t), 0]`` (its own closure per unit: the
    signature must be exactly (mbs, t, loadVector))."""

    def unit_excitation(mbs, t, loadVector):
        return [0.0, amplitude * esym.sin(omega * t), 0.0]

    return unit_excitation


def add_source_sensors(model: ExudynVehicle, ii, exu) -> None:
    """The bounce acceleration of each source unit (``<unit>_acc_z``), unless recorded."""
    if model.vehicle is None:
        return
    for unit in model.vehicle.equipment:
        name = source_acceleration_channel(unit)
        if unit.is_source and name not in model.sensors:
            s = model.mbs.AddSensor(ii.SensorNode(
                nodeNumber=model.nodes[unit.name], storeInternal=True,
                outputVariableType=exu.OutputVariableType.Coordinates_tt))
            model.sensors[name] = Sensor(s, 2)


def harmonic_amplitude(time_s, signal, frequency_hz: float) -> float:
    """Amplitude of the f-component of a signal by least squares on sin, cos and a mean."""
    t = np.asarray(time_s, dtype=float)
    w = 2 * np.pi * frequency_hz
    basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    coefficients, *_ = np.linalg.lstsq(basis, np.asarray(signal, dtype=float), rcond=None)
    return float(math.hypot(coefficients[0], coefficients[1]))


def transmitted_force_amplitudes(vehicle, time_s, signals, start_s: float = 0.0) -> dict:
    """Per source unit the amplitude (N) at its frequency of ``F sin(2 pi f t) - m a(t)``, the
    force its mounts put into the car body, over the record from ``start_s``; None when the
    record lacks the unit's acceleration or any sample after ``start_s``."""
    t = np.asarray(time_s, dtype=float)
    keep = t >= start_s
    out = {}
    for unit in vehicle.equipment if vehicle is not None else ():
        if not unit.is_source:
            continue
        a = signals.get(source_acceleration_channel(unit))
        if a is None or keep.sum() < 3:
            out[unit.name] = None
            continue
        w = 2 * np.pi * unit.excitation_frequency
        force = unit.excitation_amplitude * np.sin(w * t[keep]) - unit.mass * np.asarray(a)[keep]
        out[unit.name] = harmonic_amplitude(t[keep], force, unit.excitation_frequency)
    return out
