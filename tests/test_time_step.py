"""The cost of a time step: the wheel-input path and the stored output rate.

The wheel inputs reach the compiled user functions through one symbolic 4-vector set once per
step. The test here drives the same model through an independent route — the four inputs as
four separate Exudyn symbolic variables, set by four calls per step and read by user functions
compiled for that route — and asks for the same history channel by channel.

An output rate below the step rate stores every n-th step; the stored samples must be the
every-step run's samples at those steps, bit for bit, and the force metrics those of the
every-step run (they are computed from every step, not from the stored samples).
"""

from __future__ import annotations

import numpy as np
import pytest

from rail_mbs.errors import InputError
from rail_mbs.mbs import integrate
from rail_mbs.mbs.build import build_exudyn_vehicle
from rail_mbs.mbs.run_folder import load_simulation
from rail_mbs.mbs.simulation import Scenario, simulate, track_inputs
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

    def factory(inputs, forces, dt, n_steps, k, c, monitor, interrupt, recorder=None):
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


def test_output_stride_is_the_most_steps_whose_rate_is_still_the_output_rate():
    assert Scenario().output_stride == 1                           # 1 ms at 1 kHz
    assert Scenario(wheelsets=True).output_stride == 4             # 0.25 ms at 1 kHz
    assert Scenario(dt_s=2e-3).output_stride == 1                  # a step slower than 1 kHz
    stride = Scenario(dt_s=2.5e-4, output_rate_hz=300.0).output_stride
    assert stride == 13 and 1.0 / (stride * 2.5e-4) >= 300.0 > 1.0 / ((stride + 1) * 2.5e-4)
    assert Scenario(dt_s=2.5e-4, output_rate_hz=4000.0).output_interval_s == 2.5e-4
    with pytest.raises(InputError, match=r"output_rate = 0.*must be positive"):
        Scenario(output_rate_hz=0.0)
    assert "output_rate" not in Scenario().to_keys()      # the default is not written out
    assert Scenario(output_rate_hz=500.0).to_keys()["output_rate"] == 500.0


@pytest.fixture(scope="module")
def every_step_and_1khz():
    """One run over a dipped joint with wheelsets on HSLDS mounts striking their stops (x4
    track), 0.25 ms: stored at every step (4 kHz) and at 1 kHz."""
    from rail_mbs.track.events import parse_event

    scenario = dict(duration_s=2.0, wheelsets=True, speed_kmh=300.0, scale=4.0,
                    fade_in_m=20.0, events=(parse_event(
                        "dipped-joint:depth=0.002,half_length=3,at=40"),))
    full = simulate(scenario=Scenario(output_rate_hz=4000.0, **scenario), isolator="hslds")
    stored = simulate(scenario=Scenario(**scenario), isolator="hslds")
    return full, stored


@pytest.mark.slow
def test_output_rate_stores_the_every_step_samples_bit_for_bit(every_step_and_1khz):
    full, stored = every_step_and_1khz
    assert full.fs_hz == 4000.0 and stored.fs_hz == 1000.0 and not full.step_signals
    assert stored.steps == full.steps == 8000 and stored.time_s.size == 2001
    assert np.array_equal(stored.time_s, full.time_s[::4])
    assert set(stored.signals) == set(full.signals)
    for name, values in stored.signals.items():
        assert np.array_equal(values, full.signals[name][::4]), name
    # the force metrics' channels at every step are the every-step run's own
    assert {"wheel_rail_force_w1", "isolator_front_deflection",
            "isolator_rear_stop_force"} <= set(stored.step_signals)
    for name, values in stored.step_signals.items():
        assert np.array_equal(values, full.signals[name]), name


@pytest.mark.slow
def test_force_metrics_come_from_every_step_at_a_lower_output_rate(every_step_and_1khz,
                                                                   tmp_path):
    full, stored = every_step_and_1khz
    assert stored.wheel_rail() == full.wheel_rail()
    for a, b in zip(stored.isolator_motion(), full.isolator_motion()):
        assert a["stop_force_max_n"] == b["stop_force_max_n"] > 0.0     # the stops are struck
        assert a["stop_contact_fraction"] == b["stop_contact_fraction"] > 0.0
    # the stored samples alone would miss the peak: the metric is not theirs
    start = int(round(stored.transient_start_s() * stored.fs_hz))
    sampled = max(stored.signals[f"wheel_rail_force_w{i}"][start:].max() for i in range(1, 5))
    assert sampled < stored.wheel_rail()["wheel_rail_force_max_n"]
    stored.save(tmp_path)                             # and the run folder keeps them
    loaded = load_simulation(tmp_path)
    assert loaded.fs_hz == 1000.0 and loaded.wheel_rail() == stored.wheel_rail()
    for name, values in stored.step_signals.items():
        assert np.array_equal(loaded.step_signals[name], values)


def test_longitudinal_springs_hold_every_body_at_x_0_and_add_no_mode(vehicle):
    """The rigid bodies' longitudinal coordinates sit on stiff springs instead of constraints
    (cheaper steps): no force acts along x, so x stays exactly 0 through a run, and the
    springs' eigenvalue pairs are not among the model's modes (two per DOF, as before)."""
    model = build_exudyn_vehicle(vehicle, None)
    try:
        model.solve_static()
        n_dof = sum(2 + body.n_bending for body in model.body_list)
        assert model.complex_eigenvalues().size == 2 * n_dof
        record = integrate.integrate_model(model, track_inputs(vehicle, Scenario(duration_s=1.0)),
                                           1.0, 1e-3)
        assert not record.failure
        q = model.mbs.systemData.GetODE2Coordinates()
        for body in model.body_list:
            if body.bending is None:
                assert q[model.mbs.GetNodeODE2Index(model.nodes[body.name])] == 0.0
    finally:
        model.close()
