"""Wheelsets as bodies on Hertzian wheel-rail contacts (``wheelsets = true``).

Closed forms for the contact (Zhai's coefficient, the static wheel load of the statically
determinate vehicle, δ₀ = (W/C_H)^{2/3}, the tangent 3/2 C_H δ₀^{1/2} in the linearised Exudyn
model, the ~180 Hz wheelset mode), and the Exudyn model against an independent ``solve_ivp`` of
the same equations over a cosine dip, with and without contact loss.
"""

import json
import math

import numpy as np
import pytest

from rail_mbs.errors import InputError, VehicleFileError
from rail_mbs.mbs.build import build_exudyn_vehicle
from rail_mbs.mbs.ode_reference import solve_ivp_reference
from rail_mbs.mbs.simulation import load_simulation, simulate
from rail_mbs.scenario import (DEFAULT_TIME_STEP_S, WHEELSET_TIME_STEP_S, Scenario,
                               load_scenario, scenario_from_mapping)
from rail_mbs.vehicle.definition import GRAVITY, Vehicle, hertz_coefficient


def _static_wheel_load(vehicle):
    """One wheel's static load, N: a symmetric vehicle puts an eighth of its sprung weight on
    each wheel, plus half its wheelset's own weight."""
    sprung = vehicle.car_body.mass + 2 * vehicle.bogie.mass + vehicle.absorber.mass
    return (sprung / 8 + vehicle.wheelset.mass / 2) * GRAVITY


def static_data(wheelsets):
    """Name, static wheel load, deflection and contact stiffness of each wheelset in a list."""
    keys = ("name", "static_wheel_load_n", "static_deflection_m", "contact_stiffness_n_per_m")
    return [{k: w[k] for k in keys} for w in wheelsets]


def test_hertz_coefficient_is_zhais_worn_tread_constant():
    g = 4.57e-8 * 0.43 ** -0.149          # m/N^(2/3): delta = G F^(2/3)
    assert hertz_coefficient(0.43) == pytest.approx(g ** -1.5, rel=1e-12)
    assert hertz_coefficient(0.43) == pytest.approx(8.5e10, rel=0.01)
    force = 7.0e4
    delta = g * force ** (2 / 3)
    assert hertz_coefficient(0.43) * delta ** 1.5 == pytest.approx(force, rel=1e-12)
    assert Vehicle.load().wheelset.hertz_coefficient == hertz_coefficient(0.43)


def test_static_contact_deflection_stiffness_and_wheelset_mode(vehicle):
    c_h = vehicle.wheelset.hertz_coefficient
    load = _static_wheel_load(vehicle)
    delta0 = (load / c_h) ** (2 / 3)
    k_contact = 1.5 * c_h * math.sqrt(delta0)            # one wheel, N/m
    with build_exudyn_vehicle(vehicle, "linear", wheelsets=True, with_sensors=False) as model:
        model.solve_static()
        assert [w.name for w in model.wheelsets] == ["w1", "w2", "w3", "w4"]
        for ws in model.wheelsets:
            assert ws.static_wheel_load_n == pytest.approx(load, rel=1e-7)
            assert ws.static_deflection_m == pytest.approx(delta0, rel=1e-7)
            assert ws.contact_stiffness_n_per_m == pytest.approx(k_contact, rel=1e-7)
        # the linearised model at equilibrium: both contacts and the primary element on the
        # wheelset's coordinate
        _, K, _ = model.mbs.ComputeLinearizedSystem(projectIntoConstraintNullspace=False)
        K = np.asarray(K)
        k_primary = 2 * vehicle.primary.stiffness
        for ws in model.wheelsets:
            i = model.mbs.GetNodeODE2Index(ws.node)
            assert K[i, i] == pytest.approx(2 * k_contact + k_primary, rel=1e-4)
        # the wheelset bouncing on its contacts against its (much heavier, slower) bogie
        f = np.abs(model.complex_eigenvalues().imag) / (2 * math.pi)
        f_closed = math.sqrt((2 * k_contact + k_primary) / vehicle.wheelset.mass) / (2 * math.pi)
        assert 170.0 < f_closed < 190.0
        high = f[f > 100.0]                 # four wheelsets, each a conjugate pair
        assert high.size == 8 and np.allclose(high, f_closed, rtol=0.01)


def _cosine_run(vehicle, length_m):
    # stored at every step (4 kHz), as the reference: compared sample by sample
    scenario = Scenario(speed_kmh=300.0, duration_s=0.8, spectrum="none", fade_in_m=0.0,
                        wheelsets=True, events=(f"cosine:depth=0.002,length={length_m},at=10",),
                        output_rate_hz=4000.0)
    exudyn = simulate(vehicle, scenario, isolator="linear")
    reference = solve_ivp_reference(vehicle, scenario, isolator="linear", rtol=1e-8, atol=1e-11)
    return exudyn, reference


@pytest.mark.slow
def test_cosine_dip_with_wheelsets_equals_solve_ivp(vehicle):
    # 2 mm over 3 m at 300 km/h: the wheel force swings 18-132 kN, the wheels stay on the rail
    exudyn, reference = _cosine_run(vehicle, 3.0)
    assert exudyn.scenario.dt_s == WHEELSET_TIME_STEP_S
    for name in ("car_body_acc_centre", "car_body_acc_leading", "car_body_acc_trailing",
                 "wheel_rail_force_w1", "wheel_rail_force_w4", "wheelset_z_w1"):
        a, b = exudyn.signals[name], reference.signals[name]
        assert np.max(np.abs(a)) == pytest.approx(np.max(np.abs(b)), rel=0.01), name
    for name in ("car_body_acc_centre", "car_body_acc_leading", "wheelset_z_w1"):
        a, b = exudyn.signals[name], reference.signals[name]   # sample by sample
        assert np.max(np.abs(a - b)) < 0.02 * np.max(np.abs(b)), name
    force = exudyn.signals["wheel_rail_force_w1"]
    assert force.min() > 0.0
    summary = exudyn.summary()
    assert summary["contact_loss_fraction"] == 0.0
    assert summary["wheel_rail_force_max_n"] == pytest.approx(
        max(np.max(exudyn.signals[f"wheel_rail_force_w{i}"]) for i in range(1, 5)))
    assert summary["wheel_rail_force_max_n"] > 1.5 * _static_wheel_load(vehicle)


@pytest.mark.slow
def test_short_dip_lifts_the_wheels_off_as_in_solve_ivp(vehicle):
    # 2 mm over 1.6 m: the rail drops at up to (d/2)(2 pi V/L)^2 ~ 110 m/s^2, faster than the
    # static wheel load can pull the wheelset down (~75 m/s^2): the wheels lift off
    exudyn, reference = _cosine_run(vehicle, 1.6)
    a, b = exudyn.signals["wheel_rail_force_w1"], reference.signals["wheel_rail_force_w1"]
    assert a.min() == 0.0 and b.min() == 0.0
    first_a = exudyn.time_s[np.argmax(a <= 0.0)]
    first_b = reference.time_s[np.argmax(b <= 0.0)]
    assert first_a == pytest.approx(first_b, abs=5e-4)   # lift-off within two steps
    for name in ("car_body_acc_leading", "wheelset_z_w1"):
        x, y = exudyn.signals[name], reference.signals[name]
        assert np.max(np.abs(x)) == pytest.approx(np.max(np.abs(y)), rel=0.03), name
    wheel_rail = exudyn.wheel_rail()
    lost = np.mean(np.any([exudyn.signals[f"wheel_rail_force_w{i}"] <= 0 for i in range(1, 5)],
                          axis=0)[int(round(exudyn.transient_start_s() * exudyn.fs_hz)):])
    assert wheel_rail["contact_loss_fraction"] == pytest.approx(lost) and lost > 0.0
    assert [w["contact_loss_fraction"] > 0 for w in wheel_rail["wheelsets"]] == [True] * 4
    assert wheel_rail["contact_loss_time_s"] == pytest.approx(lost * (
        exudyn.time_s.size - round(exudyn.transient_start_s() * exudyn.fs_hz)) / exudyn.fs_hz)
    # the solve_ivp result carries the same static data and metrics
    independent = reference.wheel_rail()
    for got, want in zip(reference.wheelset_contacts, exudyn.wheelset_contacts):
        assert got["static_wheel_load_n"] == pytest.approx(want["static_wheel_load_n"], rel=1e-9)
        assert got["static_deflection_m"] == pytest.approx(want["static_deflection_m"], rel=1e-6)
    assert independent["contact_loss_fraction"] == pytest.approx(
        wheel_rail["contact_loss_fraction"], rel=0.2)


def test_time_step_follows_the_model_unless_given(tmp_path):
    assert Scenario().dt_s == DEFAULT_TIME_STEP_S
    assert Scenario(wheelsets=True).dt_s == WHEELSET_TIME_STEP_S
    assert Scenario(wheelsets=True, dt_s=1e-4).dt_s == 1e-4
    assert Scenario(wheelsets=True).time_step_warning is None
    assert "180 Hz" in Scenario(wheelsets=True, dt_s=1e-3).time_step_warning
    assert Scenario(dt_s=1e-3).time_step_warning is None
    # a file without dt and --wheelsets over it: the wheelset step, not the file's default
    path = tmp_path / "run.toml"
    path.write_text("speed = 300.0\nduration = 2.0\n")
    scenario, _, _ = load_scenario(path, {"wheelsets": True})
    assert scenario.wheelsets and scenario.dt_s == WHEELSET_TIME_STEP_S
    path.write_text("speed = 300.0\ndt = 0.0005\nwheelsets = true\n")
    assert load_scenario(path)[0].dt_s == 5e-4
    with pytest.raises(Exception, match="wheelsets = 'yes': must be true or false"):
        scenario_from_mapping({"wheelsets": "yes"}, "f.toml")
    with pytest.raises(InputError, match=r"dt = 0.002 s with wheelsets: at most 0.001 s"):
        Scenario(wheelsets=True, dt_s=2e-3)
    assert Scenario(dt_s=2e-3).dt_s == 2e-3                  # without wheelsets: as before


def test_wheelset_vehicle_keys_are_validated():
    data = Vehicle.load().to_dict()
    assert "wheelset" not in data                       # defaults: left out, digest unchanged
    data["wheelset"] = {"mass": 1900.0, "wheel_radius": 0.43}
    assert Vehicle.from_dict(data).digest == Vehicle.load().digest
    data["wheelset"] = {"mass": 1400.0, "contact_coefficient": 1.0e11}
    light = Vehicle.from_dict(data)
    assert light.wheelset.mass == 1400.0 and light.wheelset.hertz_coefficient == 1.0e11
    assert light.digest != Vehicle.load().digest
    assert Vehicle.load().with_overrides({"wheelset.mass": 2100.0}).wheelset.mass == 2100.0
    data["wheelset"] = {"mass": -5.0, "radius": 0.4}
    with pytest.raises(VehicleFileError) as exc:
        Vehicle.from_dict(data, origin="v.toml")
    text = str(exc.value)
    assert "v.toml: wheelset.mass = -5.0: must be positive" in text
    assert "unknown key wheelset.radius" in text and "wheel_radius" in text


@pytest.mark.slow
def test_cli_simulate_with_wheelsets_reports_the_wheel_rail_forces(run_cli, tmp_path):
    out = tmp_path / "run"
    status, _, err = run_cli("simulate", "--speed", "300", "--duration", "0.5", "--spectrum",
                             "none", "--wheelsets", "--dt", "0.0005", "--event",
                             "cosine:depth=0.002,length=3,at=5", "--out", out, "--quiet")
    assert status == 0, err
    assert err.startswith("warning: dt = 0.0005 s with wheelsets")   # said before the run
    summary = json.loads((out / "summary.json").read_text())
    assert summary["wheelsets_modelled"] is True and summary["time_step_s"] == 5e-4
    assert [w["name"] for w in summary["wheelset_contacts"]] == ["w1", "w2", "w3", "w4"]
    assert summary["contact_loss_fraction"] == 0.0 and summary["warnings"]
    history = np.load(out / "history.npz")
    assert "wheel_rail_force_w1" in history.files and "wheelset_z_w4" in history.files
    # stored at the 1 kHz output rate; the force metrics come from the channels at every step
    assert summary["output_rate_hz"] == 1000.0 and np.diff(history["time_s"])[0] == 1e-3
    steps = history["step_rate:wheel_rail_force_w1"].size
    window = np.arange(steps) * 5e-4 >= summary["transient_start_s"] - 1e-12
    forces = np.array([history[f"step_rate:wheel_rail_force_w{i}"][window]
                       for i in range(1, 5)])
    assert np.array_equal(history["wheel_rail_force_w1"],
                          history["step_rate:wheel_rail_force_w1"][::2])
    assert summary["wheel_rail_force_max_n"] == forces.max()
    assert summary["wheel_rail_force_min_n"] == forces.min() > 0.0
    static = summary["wheelset_contacts"][0]["static_wheel_load_n"]
    assert summary["dynamic_load_factor_max"] == pytest.approx(forces.max() / static)
    loaded = load_simulation(out)                     # the run folder reads back whole
    assert loaded.scenario.wheelsets
    assert static_data(loaded.wheelset_contacts) == static_data(summary["wheelset_contacts"])
    assert loaded.wheel_rail()["wheel_rail_force_max_n"] == summary["wheel_rail_force_max_n"]
    # without wheelsets the keys are there, null: nothing was modelled
    status, _, err = run_cli("simulate", "--speed", "300", "--duration", "0.5", "--spectrum",
                             "none", "--out", tmp_path / "plain", "--quiet")
    plain = json.loads((tmp_path / "plain" / "summary.json").read_text())
    assert status == 0 and plain["wheel_rail_force_max_n"] is None
    assert plain["contact_loss_fraction"] is None and plain["wheelset_contacts"] == []
    assert plain["wheelsets_modelled"] is False
    # short event runs overlay too: what the record is too short for is NaN and named
    status, _, err = run_cli("plot", out, tmp_path / "plain", "--out", tmp_path / "plots")
    assert status == 0, err
    assert "not computed: sperling_cubic" in err and "record too short" in err
    rows = (tmp_path / "plots" / "ride.csv").read_text().splitlines()
    assert len(rows) == 7 and "wheelsets" in rows[1] and rows[1].split(",")[-1] == "nan"


def test_exudyn_sweep_case_runs_wheelsets_and_reports_the_wheel_rail_metrics(vehicle):
    from rail_mbs.sweep.exudyn_engine import evaluate_case

    params = {"speed_kmh": 300.0, "duration": 6.5, "spectrum": "none", "wheelsets": True,
              "isolator": "linear", "fade_in": 0.0,
              "events": ["cosine:depth=0.002,length=3,at=5"]}
    out = evaluate_case(params)
    scenario, _, _ = scenario_from_mapping({k: v for k, v in params.items()
                                            if k != "isolator"})
    direct = simulate(vehicle, scenario, isolator="linear").wheel_rail()
    assert out["wheel_rail_force_max_n"] == direct["wheel_rail_force_max_n"]
    assert out["contact_loss_fraction"] == 0.0


def test_shipped_wheelset_scenario_loads():
    from pathlib import Path

    path = Path(__file__).parent.parent / "scripts" / "scenarios" / "wheelsets_dipped_joint.toml"
    scenario, _, _ = load_scenario(path)
    assert scenario.wheelsets and scenario.dt_s == WHEELSET_TIME_STEP_S
    assert [e.kind for e in scenario.events] == ["dipped-joint", "cosine"]


def test_sweep_cases_are_keyed_on_wheelsets_and_checked_at_load(tmp_path):
    from rail_mbs.sweep.run import sweep_from_dict

    sweep = sweep_from_dict({"engine": "exudyn", "metrics": ["wheel_rail_force_max_n"],
                             "base": {"speed_kmh": 300.0, "duration": 6.0},
                             "grid": {"wheelsets": [False, True],
                                      "wheelset.mass": [1900.0, 2100.0]}})
    keys = [case.key for case in sweep.expand()]
    assert len(set(keys)) == 4                        # each changes what is computed
    for grid, match in (({"wheelsets": [1]}, r"wheelsets = 1: must be true or false"),
                        ({"wheelsets": [True], "duration": [700.0]},
                         r"steps; at most 2500000")):
        with pytest.raises(InputError, match=match):
            sweep_from_dict({"engine": "exudyn", "metrics": ["wheel_rail_force_max_n"],
                             "base": {"speed_kmh": 300.0}, "grid": grid}, origin="s.toml")


def test_no_wheelsets_flag_overrides_the_scenario_file(run_cli, tmp_path):
    path = tmp_path / "run.toml"
    path.write_text('speed = 300.0\nduration = 0.3\nspectrum = "none"\nwheelsets = true\n')
    status, _, err = run_cli("simulate", "--scenario", path, "--no-wheelsets", "--quiet",
                             "--out", tmp_path / "o")
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert status == 0, err
    assert summary["wheelsets_modelled"] is False and summary["time_step_s"] == 1e-3


def test_sweep_events_are_lists_checked_at_load_and_shown_in_the_table():
    from rail_mbs.sweep.definition import format_value, sweep_from_dict

    data = {"engine": "exudyn", "metrics": ["wheel_rail_force_max_n"],
            "base": {"speed_kmh": 300.0, "duration": 2.0, "spectrum": "none",
                     "wheelsets": True},
            "grid": {"events": [["cosine:depth=0.001,length=3,at=5"],
                                ["cosine:depth=0.002,length=3,at=5",
                                 {"kind": "step", "height": 0.001, "at": 100.0}]]}}
    cases = sweep_from_dict(data).expand()
    assert len({c.key for c in cases}) == 2
    assert format_value(cases[1].columns["events"]) == \
        "cosine:depth=0.002,length=3,at=5; step:height=0.001,at=100.0"
    data["grid"]["events"][0] = ["cosine:depth=0.001,at=5"]        # no length
    with pytest.raises(InputError, match=r"s.toml: \[grid\] events\[0\].*length"):
        sweep_from_dict(data, origin="s.toml")
    data["grid"]["events"] = ["cosine:depth=0.001,length=3,at=5"]  # not a list of lists
    with pytest.raises(InputError, match=r"must be a list of events"):
        sweep_from_dict(data, origin="s.toml")


def test_wheel_rail_study_is_the_runs_it_names(vehicle):
    from rail_mbs.studies import wheel_rail_study

    study = wheel_rail_study(depths_m=(0.5e-3, 1.5e-3), duration_s=1.5, progress=False,
                             workers=1)
    assert study.static_wheel_load_n == pytest.approx(_static_wheel_load(vehicle), rel=1e-9)
    for i, depth in enumerate(study.depths_m):   # each row is the run of its joint
        scenario = Scenario(speed_kmh=300.0, duration_s=1.5, spectrum="none", fade_in_m=0.0,
                            wheelsets=True,
                            events=(f"dipped-joint:depth={depth:g},half_length=1,at=50",))
        direct = simulate(vehicle, scenario).wheel_rail()
        assert study.force_max_n[i] == direct["wheel_rail_force_max_n"]
        assert study.contact_loss_time_s[i] == direct["contact_loss_time_s"]
    assert study.contact_loss_time_s[0] == 0.0 < study.contact_loss_time_s[1]
    assert study.first_loss_depth_m == 1.5e-3
    doc = study.to_json()
    assert doc["wheel_rail_force_max_n"] == study.force_max_n
    rows = study.table_markdown().splitlines()[2:]
    assert [r.split("|")[1].strip() for r in rows] == ["0.5", "1.5"]
    assert float(rows[0].split("|")[3]) == pytest.approx(study.force_max_n[0] / 1e3, abs=0.05)
