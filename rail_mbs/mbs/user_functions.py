"""The compiled user functions of the Exudyn vehicle (docs/theory.md §7): the wheelsets'
Hertz contact on the rail, the wheel-input load of a wheel end and the HSLDS supports' force
law. Each is written with Exudyn's symbolic functions and compiled once per item
(:func:`compiled_user_function`); the model keeps the compiled expression, which must outlive
the run. The HSLDS law may instead run as a Python callback (``user_function="python"``)."""

from __future__ import annotations

from .model import ExudynVehicle, exudyn_module, wheel_input_index, wheel_input_vector

__all__ = ["compiled_user_function", "attach_contact_law", "attach_wheel_force",
           "attach_force_law"]


def compiled_user_function(model: ExudynVehicle, function, parameter: str, item: int):
    """``function`` compiled into an Exudyn symbolic user function for ``parameter`` of item
    ``item``; the model keeps it (the expression tree must outlive the run)."""
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    compiled = CreateSymbolicUserFunction(model.mbs, function, parameter, item)
    model.symbolic_functions.append(compiled)
    return compiled


def attach_contact_law(model: ExudynVehicle, connector: int, coefficient: float,
                        variable: str) -> None:
    """Spring force ``−C max(z_r − u, 0)^{3/2}`` in y (compiled): the Hertz contact of a
    wheelset (C = both wheels' coefficient) on the rail at height z_r (the wheel input
    ``variable``, :func:`~rail_mbs.mbs.model.wheel_input_vector`), u = the wheelset's height
    from where the contact just touches. The connector's force on its upper marker (the
    wheelset) is minus the returned value: up."""
    esym = exudyn_module().symbolic
    coefficient = float(coefficient)
    inputs, entry = wheel_input_vector(), wheel_input_index(variable)

    def wheel_rail_contact_force(mbs, t, itemNumber, displacement, velocity, stiffness,
                                 damping, offset):
        compression = esym.max(inputs[entry] - displacement[1], esym.Real(0.0))
        return [0.0, -coefficient * compression * esym.sqrt(compression), 0.0]

    model.mbs.SetObjectParameter(connector, "springForceUserFunction", compiled_user_function(
        model, wheel_rail_contact_force, "springForceUserFunction", connector))


def attach_wheel_force(model: ExudynVehicle, load: int, variable: str) -> None:
    """Load vector ``[0, f, 0]`` with f the wheel input ``variable`` (N,
    :func:`~rail_mbs.mbs.model.wheel_input_vector`), compiled."""
    inputs, entry = wheel_input_vector(), wheel_input_index(variable)

    def wheel_input_force(mbs, t, loadVector):
        return [0.0, inputs[entry], 0.0]

    model.mbs.SetLoadParameter(load, "loadVectorUserFunction", compiled_user_function(
        model, wheel_input_force, "loadVectorUserFunction", load))


def attach_force_law(model: ExudynVehicle, connector: int, mount, count: int,
                      damping: float) -> None:
    """Spring force ``count (F(u) + F_stop,damping(u, u̇)) + c u̇`` in y on a
    CartesianSpringDamper (u = displacement[1]): the mount's full-travel law (rubber, stack,
    stops) and the support's damper c in parallel."""
    count = float(count)
    damping = float(damping)
    stop_damping = getattr(mount, "stop_damping_force", None)
    stops = getattr(mount, "stops", None)
    if stops is None or not stops.damped:
        stop_damping = None

    def hslds_support_force(mbs, t, itemNumber, displacement, velocity, stiffness, damping_,
                            offset):
        u, v = displacement[1], velocity[1]
        force = count * mount.force_law(u) + damping * v
        if stop_damping is not None:
            force = force + count * stop_damping(u, v)
        return [0.0, force, 0.0]

    if model.user_function == "symbolic":
        function = compiled_user_function(model, hslds_support_force, "springForceUserFunction",
                             connector)
    else:
        function = hslds_support_force
        model.python_functions.append(function)
    model.mbs.SetObjectParameter(connector, "springForceUserFunction", function)
