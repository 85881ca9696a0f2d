"""The cost of a time step: the wheel-input path and the stored output rate.

The wheel inputs reach the compiled user functions through one symbolic 4-vector set once per
step. The test here drives the same model through an independent route — the four inputs as
four separate Exudyn symbolic variables, set by four calls per step and read by user functions
compiled for that route — and asks for the same history channel by channel.
"""

from __future__ import annotations

import numpy as np
import pytest

from rail_mbs.mbs import integrate
from rail_mbs.mbs.build import build_exudyn_vehicle
from rail_mbs.mbs.simulation import Scenario, track_inputs
from rail_mbs.mbs.user_functions import compiled_user_function

VARIABLES = tuple(f"test_wheel_input_{i + 1}" for i in range(4))


def _variables_route(model):
    """Re-attach the model's wheel loads or contacts so that they read four symbolic
    variables; returns the pre-step factory that sets them (four ``Set`` calls per step)."""
    import exudyn

    esym = exudyn.symbolic
    for name in VARIABLES:
        esym.variables.Set(name, 0.0)

    def load_law(name):
        def force(mbs, t, loadVector):
            return [0.0, esym.variables.Get(name), 0.0]
        return force

    def contact_law(name, coefficient):
        def contact(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
            compression = esym.max(esym.variables.Get(name) - displacement[1], esym.Real(0.0))
            return [0.0, -coefficient * compression * esym.sqrt(compression), 0.0]
        return contact

    for i, (load, _, _) in enumerate(model.wheel_loads):
        model.mbs.SetLoadParameter(load, "loadVectorUserFunction", compiled_user_function(
            model, load_law(VARIABLES[i]), "loadVectorUserFunction", load))
    for ws in model.wheelsets:
        law = contact_law(VARIABLES[ws.wheel], 2.0 * ws.contact_coefficient)
        model.mbs.SetObjectParameter(ws.connector, "springForceUserFunction",
                                     compiled_user_function(model, law,
                                                            "springForceUserFunction",
                                                            ws.connector))

    def factory(inputs, forces, dt, n_steps, k, c, monitor, interrupt):
        rows = np.asarray(forces).tolist()
        set_variable = esym.variables.Set

        def pre_step(mbs, t):
            row = rows[int(t / dt + 0.5)]
            for name, value in zip(VARIABLES, row):
                set_variable(name, value)
            return True
        return pre_step
    return factory


def _run(vehicle, scenario, monkeypatch=None, route=False):
    model = build_exudyn_vehicle(vehicle, None, wheelsets=scenario.wheelsets)
    try:
        if route:
            monkeypatch.setattr(integrate, "wheel_input_pre_step_function",
                                _variables_route(model))
        model.solve_static()
        record = integrate.integrate_model(model, track_inputs(vehicle, scenario),
                                           scenario.duration_s, scenario.dt_s)
    finally:
        model.close()
        if route:
            monkeypatch.undo()
    assert not record.failure
    return record


def _assert_same_channels(a, b, tolerance=1e-9):
    assert a.time_s.size == b.time_s.size and set(a.signals) == set(b.signals)
    for name, values in a.signals.items():
        rms = float(np.sqrt(np.mean(values ** 2)))
        assert rms > 0 or np.all(b.signals[name] == 0), name
        assert np.max(np.abs(values - b.signals[name])) <= tolerance * max(rms, 1e-300), name


@pytest.mark.slow
@pytest.mark.parametrize("wheelsets, duration_s", [(False, 60.0), (True, 10.0)])
def test_wheel_input_vector_gives_the_history_of_four_variables(vehicle, monkeypatch,
                                                                wheelsets, duration_s):
    """Every channel within 1e-9 of its RMS (the two routes agree bit for bit here): 60 s at
    1 ms without wheelsets, 10 s at 0.25 ms with wheelsets on their contacts."""
    scenario = Scenario(duration_s=duration_s, wheelsets=wheelsets, speed_kmh=300.0)
    new = _run(vehicle, scenario)
    old = _run(vehicle, scenario, monkeypatch, route=True)
    _assert_same_channels(new, old)


def test_wheel_inputs_are_zero_outside_a_run(vehicle):
    """The static solve and a closed model see no track input: the vector is zeroed."""
    from rail_mbs.mbs.model import wheel_input_vector

    scenario = Scenario(duration_s=0.2)
    _run(vehicle, scenario)
    values = wheel_input_vector().Evaluate()
    assert list(values) == [0.0, 0.0, 0.0, 0.0]
