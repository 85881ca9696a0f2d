"""Equipment units as vibration sources in the Exudyn model (docs/theory.md §10).

A unit's own force F sin(2 pi f t) (``excitation_amplitude``, ``excitation_frequency``) is a
load on its body's centre, in z, compiled as a symbolic user function of the solver's time (0
in the static solve, so the equilibrium is unchanged). Its bounce acceleration is recorded
(``<unit>_acc_z``) so that a run can state the force the mounts put into the car body,
``F sin(2 pi f t) - m a(t)`` (Newton on the unit), and its amplitude at f
(:func:`harmonic_amplitude`).

A three-element mount's series branch (k2 in series with c2, in parallel with the support's k
and c) gets an internal coordinate: a massless node between the spring and the damper
(:func:`add_series_branch`), run with the solver's initial accelerations off.
"""

from __future__ import annotations

import math

import numpy as np

from .model import ExudynVehicle, Sensor, exudyn_module
from .user_functions import compiled_user_function

__all__ = ["add_unit_sources", "add_source_sensors", "source_acceleration_channel",
           "harmonic_amplitude", "transmitted_force_amplitudes", "add_series_branch"]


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


def add_series_branch(model: ExudynVehicle, ii, element, lower_marker: int, upper_marker: int,
                      upper_ref, lower_ref, upper_start_m: float) -> None:
    """A three-element support's series branch: a massless node between a spring k2 (to the
    upper end) and a damper c2 (to the lower end), its x held; it starts where the spring is
    unloaded (at the upper end's start height ``upper_start_m``, m). Needs the solver's
    initial accelerations off (:attr:`ExudynVehicle.series_nodes`)."""
    mbs = model.mbs
    node = mbs.AddNode(ii.NodePoint2D(referenceCoordinates=list(upper_ref),
                                      initialCoordinates=[0.0, float(upper_start_m)]))
    ground = mbs.AddNode(ii.NodePointGround())
    mbs.AddObject(ii.CoordinateConstraint(markerNumbers=[
        mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0)),
        mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))]))
    middle = mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=node))
    mbs.AddObject(ii.CartesianSpringDamper(
        markerNumbers=[middle, upper_marker], stiffness=[0.0, element.series_stiffness, 0.0],
        damping=[0.0, 0.0, 0.0], offset=[0.0, 0.0, 0.0]))
    mbs.AddObject(ii.CartesianSpringDamper(
        markerNumbers=[lower_marker, middle], stiffness=[0.0, 0.0, 0.0],
        damping=[0.0, element.series_damping, 0.0],
        offset=[upper_ref[0] - lower_ref[0], upper_ref[1] - lower_ref[1], 0.0]))
    model.series_nodes.append(node)
