"""The output sensors of the Exudyn vehicle (names -> what; units m/s², rad/s², m, rad, N):
car-body points and coordinates (rigid or modal), each equipment unit's body, bogies, the
force of every primary and secondary element, wheelset heights and the equipment supports
(channel names: :mod:`rail_mbs.mbs.equipment`)."""

from __future__ import annotations

from ..vehicle.definition import GRAVITY
from ..vehicle.elements import dof_slices, point_gradient
from ..vehicle.outputs import POINT_SIDES
from .model import ExudynVehicle, Sensor

__all__ = ["add_sensors"]


def add_sensors(model: ExudynVehicle, ii, exu) -> None:
    mbs = model.mbs
    acc = exu.OutputVariableType.Acceleration
    car_body = next((b for b in model.body_list if b.name == "car_body"), None)
    if car_body is not None and car_body.bending is not None:
        _add_modal_body_sensors(model, ii, exu, car_body)
    elif "car_body" in model.objects:
        lb = model.vehicle.car_body.bogie_half_spacing if model.vehicle is not None else None
        car = model.objects["car_body"]
        for name, side in POINT_SIDES.items():
            if lb is None and side != 0.0:
                continue
            s = mbs.AddSensor(ii.SensorBody(bodyNumber=car,
                                            localPosition=[side * (lb or 0.0), 0.0, 0.0],
                                            storeInternal=True, outputVariableType=acc))
            model.sensors[f"car_body_acc_{name}"] = Sensor(s, 2)
        s = mbs.AddSensor(ii.SensorNode(nodeNumber=model.nodes["car_body"], storeInternal=True,
                                        outputVariableType=exu.OutputVariableType.Coordinates_tt))
        model.sensors["car_body_acc_bounce"] = Sensor(s, 2)
        model.sensors["car_body_acc_pitch"] = Sensor(s, 3, sign=-1.0)
    # each unit's bounce and pitch from the equilibrium and its accelerations; a plain body
    # list (no vehicle) has them for a body named "absorber"
    units = [u.name for u in model.vehicle.equipment] if model.vehicle is not None \
        else [name for name in ("absorber",) if name in model.nodes]
    for unit in units:
        node = model.nodes[unit]
        s = mbs.AddSensor(ii.SensorNode(nodeNumber=node, storeInternal=True,
                                        outputVariableType=exu.OutputVariableType.Coordinates))
        model.sensors[f"{unit}_z"] = Sensor(s, 2, static_of=(unit, 1))
        model.sensors[f"{unit}_theta"] = Sensor(s, 3, sign=-1.0, static_of=(unit, 2))
        s = mbs.AddSensor(ii.SensorNode(nodeNumber=node, storeInternal=True,
                                        outputVariableType=exu.OutputVariableType.Coordinates_tt))
        model.sensors[f"{unit}_acc_z"] = Sensor(s, 2)
        model.sensors[f"{unit}_acc_theta"] = Sensor(s, 3, sign=-1.0)
    # bogie bounce and pitch (from the equilibrium), for the history and the plots
    for body, position in (("bogie_1", "leading"), ("bogie_2", "trailing")):
        if body in model.nodes:
            s = mbs.AddSensor(ii.SensorNode(nodeNumber=model.nodes[body], storeInternal=True,
                                            outputVariableType=exu.OutputVariableType.Coordinates))
            model.sensors[f"bogie_{position}_z"] = Sensor(s, 2, static_of=(body, 1))
            model.sensors[f"bogie_{position}_theta"] = Sensor(s, 3, sign=-1.0,
                                                               static_of=(body, 2))
    # the force of every primary and secondary element (absorber supports: below)
    for element in model.element_list:
        if element.stage != "absorber":
            s = mbs.AddSensor(ii.SensorObject(objectNumber=model.connectors[element.name],
                                              storeInternal=True,
                                              outputVariableType=exu.OutputVariableType.Force))
            model.element_force_sensors[element.name] = s
    # wheelset heights from equilibrium (the wheel-rail forces follow from them and the rail:
    # rail_mbs.mbs.integrate, no sensor re-evaluating the contact law every step)
    for ws in model.wheelsets:
        s = mbs.AddSensor(ii.SensorNode(nodeNumber=ws.node, storeInternal=True,
                                        outputVariableType=exu.OutputVariableType.Coordinates))
        model.sensors[f"wheelset_z_w{ws.wheel + 1}"] = Sensor(
            s, 1, static_of=(f"wheelset_{ws.wheel + 1}", 0))
    for ws in model.wheelsets:   # a lumped track: the rail's height and the force into it
        if ws.track_node is None:
            continue
        s = mbs.AddSensor(ii.SensorNode(nodeNumber=ws.track_node, storeInternal=True,
                                        outputVariableType=exu.OutputVariableType.Coordinates))
        model.sensors[f"rail_z_w{ws.wheel + 1}"] = Sensor(
            s, 1, static_of=(f"track_{ws.wheel + 1}", 0))
        # spring + damper force 2 K_t y_t + 2 C_t ẏ_t (y_t < 0 pressed): one wheel's share of
        # it, downward, beyond the track mass's own weight (at rest: the static wheel load)
        s = mbs.AddSensor(ii.SensorObject(objectNumber=ws.track_connector, storeInternal=True,
                                          outputVariableType=exu.OutputVariableType.Force))
        model.sensors[f"track_force_w{ws.wheel + 1}"] = Sensor(
            s, 2, sign=-0.5, subtract=ws.track.mass * GRAVITY)
    for support in model.supports:   # <unit>_<side>_..., the short form's isolator_<side>_...
        for what, var in (("deflection", exu.OutputVariableType.Displacement),
                          ("force", exu.OutputVariableType.Force)):
            s = mbs.AddSensor(ii.SensorObject(objectNumber=support.connector, storeInternal=True,
                                              outputVariableType=var))
            model.sensors[f"{support.channel}_{what}"] = Sensor(s, 2)


def _add_modal_body_sensors(model: ExudynVehicle, ii, exu, body) -> None:
    """Car-body outputs of a flexible body from its modal accelerations: bounce z'', pitch
    θ'' (rigid coordinates) and the floor points z'' − x θ'' + Σ φ_k(x) q_k''."""
    mbs = model.mbs
    s = mbs.AddSensor(ii.SensorNode(nodeNumber=model.nodes[body.name], storeInternal=True,
                                    outputVariableType=exu.OutputVariableType.Coordinates_tt))
    lb = model.vehicle.car_body.bogie_half_spacing if model.vehicle is not None else None
    iz, ith, iq = dof_slices(model.body_list)[body.name]
    for name, side in POINT_SIDES.items():   # same signals, same order as for the rigid body
        if lb is None and side != 0.0:
            continue
        row = point_gradient(model.body_list, body.name, side * (lb or 0.0))
        model.sensors[f"car_body_acc_{name}"] = Sensor(s, 1, weights=tuple(
            float(w) for w in row[[iz, ith] + iq]))
    model.sensors["car_body_acc_bounce"] = Sensor(s, 1)
    model.sensors["car_body_acc_pitch"] = Sensor(s, 2)
