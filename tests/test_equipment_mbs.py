"""The equipment list in the Exudyn model: several units anywhere on the rigid or flexible body.

Independent routes: the statics against the closed form, Exudyn's modes against the linear
model's, a run against solve_ivp of the same equations, the Welch PSD of long runs against PEM,
the short form against today's channels.
"""

import math

import numpy as np
import pytest

from rail_mbs.isolator.design import design_hslds_mounts
from rail_mbs.linear.modal import modal_analysis
from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import pem_psd
from rail_mbs.mbs.analysis import compare_modes, exudyn_modes
from rail_mbs.mbs.build import build_exudyn_vehicle
from rail_mbs.mbs.ode_reference import solve_ivp_reference
from rail_mbs.mbs.simulation import simulate
from rail_mbs.ride.psd import band_rms
from rail_mbs.scenario import Scenario
from rail_mbs.sweep.engines import flatten_metrics, run_case
from rail_mbs.sweep.exudyn_engine import UNIT_METRICS, evaluate_case
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import GRAVITY, Vehicle

THREE = "crh-trailer-3-equipment"
THREE_FLEXIBLE = "crh-trailer-flexible-3-equipment"
POINTS = ("centre", "leading", "trailing")


def hslds_ready(name=THREE) -> Vehicle:
    """The three-unit car with converter mounts an HSLDS design exists for (5 Hz, 5 mm range;
    the shipped 8 Hz mounts with a 3 mm range have none)."""
    overrides = {}
    for unit in ("converter_front", "converter_rear"):
        overrides[f"equipment.{unit}.stiffness_per_support"] = 2400.0 * (2 * math.pi * 5) ** 2 / 2
        overrides[f"equipment.{unit}.working_range"] = 0.005
    return Vehicle.load(name).with_overrides(overrides)


def off_centre_hslds_unit() -> Vehicle:
    """The crh-trailer car with its one unit moved to x = 4 m, on HSLDS mounts."""
    data = Vehicle.load("crh-trailer").to_dict()
    ab = data.pop("absorber")
    data["equipment"] = [{"name": "tank", "mass": ab["mass"], "pitch_inertia": ab["pitch_inertia"],
                          "position": 4.0, "half_support_span": ab["half_support_span"],
                          "stiffness_per_support": ab["stiffness_per_side"],
                          "damping_per_support": ab["damping_per_side"], "isolator": "hslds",
                          "mounts": ab["mounts"], "working_range": ab["working_range"]}]
    return Vehicle.from_dict(data, origin="test.toml")


# ------------------------------------------------------------------------------ statics
@pytest.mark.parametrize("name", [THREE, THREE_FLEXIBLE])
def test_static_sag_of_each_unit_is_the_closed_form(name):
    vehicle = Vehicle.load(name)
    lin = LinearModel.from_vehicle(vehicle)
    with build_exudyn_vehicle(vehicle, "linear", with_sensors=False) as model:
        q = model.solve_static()
        T = model.dof_transform()
        supports = model.supports
    # every support compressed by its share m_i g/2 of its unit over k_i
    assert [s.name for s in supports] == [n for u in vehicle.equipment for n in u.support_names]
    for s in supports:
        unit = vehicle.unit(s.unit)
        assert s.static_load_n == pytest.approx(unit.mass * GRAVITY / 2, rel=1e-12)
        assert s.static_deflection_m == pytest.approx(
            unit.mass * GRAVITY / (2 * unit.stiffness_per_support), rel=1e-6)
    # the whole sag, every unit's bounce and pitch included: K^-1 F_g of the linear model
    gravity = np.zeros(lin.n_dof)
    for i, dof in enumerate(lin.dofs):
        if dof.startswith("z_"):
            gravity[i] = -GRAVITY * lin.M[i, i]
    want = np.linalg.solve(lin.K, gravity)
    got = np.linalg.lstsq(T, q, rcond=None)[0]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6 * np.max(np.abs(want)))


def test_hslds_units_settle_at_their_own_designs():
    vehicle = hslds_ready()
    with build_exudyn_vehicle(vehicle, "hslds", with_sensors=False) as model:
        model.solve_static()
        supports, designs = model.supports, model.designs
    assert sorted(designs) == sorted(u.name for u in vehicle.equipment)
    for s in supports:
        unit = vehicle.unit(s.unit)
        design = design_hslds_mounts(vehicle, unit.name)
        assert design is designs[unit.name]
        assert s.kind == "hslds" and s.mounts == unit.mounts // 2
        u_eq = design.isolator.static_equilibrium(unit.mass * GRAVITY / unit.mounts)
        assert s.static_deflection_m == pytest.approx(u_eq, abs=1e-8)
        assert s.tangent_stiffness_n_per_m == pytest.approx(unit.stiffness_per_support,
                                                            rel=1e-6)
    # the converters' designs differ from the transformer's: each unit its own load
    assert designs["converter_front"].static_load_n != designs["transformer"].static_load_n


# ------------------------------------------------------------------------------ modes
@pytest.mark.parametrize("name", [THREE, THREE_FLEXIBLE])
def test_exudyn_modes_of_three_units_equal_linear_modes(name):
    vehicle = Vehicle.load(name)
    lin = LinearModel.from_vehicle(vehicle)
    linear = sorted(modal_analysis(lin.M, lin.C, lin.K, lin.dofs), key=lambda m: m.frequency_hz)
    exudyn = exudyn_modes(vehicle, "linear")
    assert len(exudyn) == len(linear)
    for a, b in zip(linear, exudyn):
        assert b.frequency_hz == pytest.approx(a.frequency_hz, rel=1e-5)
        assert b.damping_ratio == pytest.approx(a.damping_ratio, rel=1e-4)

    def names(modes):
        """The names as a multiset: modes of one frequency (the two bogies' pitch) may swap,
        and the parts of a coupled mode's name may come in another order."""
        return sorted(" + ".join(sorted(m.name.split(" + "))) for m in modes)

    assert names(exudyn) == names(linear)
    names = " ".join(m.name for m in exudyn)
    for unit in vehicle.equipment:
        assert f"{unit.name} bounce" in names and f"{unit.name} pitch" in names
    rows = compare_modes(vehicle, "linear")
    assert max(abs(r["frequency_difference_percent"]) for r in rows) < 1e-3


# ------------------------------------------------------------------------------ runs
def test_off_centre_hslds_unit_equals_solve_ivp_sample_by_sample():
    """An HSLDS unit at x = 4 m (its supports at 2 and 6 m): Exudyn (compiled force law,
    generalized-alpha) against RK45 on the small-angle ODEs, driven hard (x4) so that the
    force law's nonlinearity matters: far closer to each other than to linear mounts."""
    vehicle = off_centre_hslds_unit()
    scenario = Scenario(speed_kmh=350.0, duration_s=2.0, seed=1, fade_in_m=20.0, scale=4.0)
    exudyn = simulate(vehicle, scenario)
    reference = solve_ivp_reference(vehicle, scenario, isolator=None)
    linear = simulate(vehicle, scenario, isolator="linear")
    assert exudyn.isolator == reference.isolator == "hslds"
    assert reference.time_s.size == exudyn.time_s.size
    names = ("car_body_acc_centre", "car_body_acc_pitch", "car_body_acc_leading",
             "car_body_acc_trailing", "tank_front_deflection", "tank_rear_deflection")
    for name in names:
        want = reference.signals[name]
        scale = np.std(want)
        error = np.sqrt(np.mean((exudyn.signals[name] - want) ** 2)) / scale
        assert error < (5e-3 if name.startswith("car_body") else 1e-3), (name, error)
        if name.endswith("deflection"):   # the mounts' law matters here
            assert np.sqrt(np.mean((linear.signals[name] - want) ** 2)) / scale > 4 * error
    # front and rear support move differently: the unit pitches (it is off the centre)
    front, rear = (exudyn.signals[f"tank_{s}_deflection"] for s in ("front", "rear"))
    assert np.std(front - rear) > 0.05 * np.std(front)


def test_outputs_per_unit_and_the_short_form_names():
    vehicle = hslds_ready()
    result = simulate(vehicle, Scenario(speed_kmh=300.0, duration_s=6.0, seed=2),
                      isolator="hslds")
    summary = result.summary()
    names = [n for u in vehicle.equipment for n in u.support_names]
    assert [s["name"] for s in summary["supports"]] == names
    assert [s["name"] for s in summary["isolators"]] == names
    assert sorted(summary["isolator_designs"]) == sorted(u.name for u in vehicle.equipment)
    for unit in vehicle.equipment:
        for channel in ("z", "theta", "acc_z", "acc_theta", "car_body_force"):
            assert f"{unit.name}_{channel}" in result.signals
        for side in ("front", "rear"):
            for what in ("deflection", "force", "mount_force", "stop_force"):
                assert f"{unit.name}_{side}_{what}" in result.signals
        # what the unit puts into the car body: its two supports, m_i g at rest
        total = result.signals[f"{unit.name}_car_body_force"]
        np.testing.assert_array_equal(total, result.signals[f"{unit.name}_front_force"]
                                      + result.signals[f"{unit.name}_rear_force"])
        assert np.mean(total) == pytest.approx(unit.mass * GRAVITY, rel=1e-2)
        assert summary["units"][f"{unit.name}_front_deflection"] == "m"
    motion = {m["name"]: m for m in summary["equipment"]}
    assert list(motion) == [u.name for u in vehicle.equipment]
    for item in motion.values():
        assert item["acceleration_rms_m_s2"] > 0 and item["body_force_rms_n"] > 0
        assert set(item["travel_max_m"]) == {"front", "rear"}
    assert not any(name.startswith("isolator_") for name in result.signals)
    # the short form keeps today's names
    short = simulate(Vehicle.load("crh-trailer"), Scenario(speed_kmh=300.0, duration_s=3.0))
    for name in ("absorber_z", "absorber_acc_z", "isolator_front_deflection",
                 "isolator_rear_force", "isolator_front_mount_force"):
        assert name in short.signals
    assert [s["name"] for s in short.summary()["supports"]] == ["absorber front",
                                                                 "absorber rear"]


def test_isolator_option_overrides_every_unit_and_no_absorber_removes_all():
    vehicle = Vehicle.load(THREE)
    assert {u.isolator for u in vehicle.equipment} == {"linear"}
    with build_exudyn_vehicle(hslds_ready(), "hslds", with_sensors=False) as model:
        assert model.isolator == "hslds" and {s.kind for s in model.supports} == {"hslds"}
    mixed = hslds_ready().with_overrides({"equipment.transformer.isolator": "hslds"})
    with build_exudyn_vehicle(mixed, with_sensors=False) as model:
        assert model.isolator == "mixed"
        assert {s.unit: s.kind for s in model.supports} == {
            "transformer": "hslds", "converter_front": "linear", "converter_rear": "linear"}
    with build_exudyn_vehicle(vehicle.without_absorber(), with_sensors=False) as model:
        assert model.isolator == "none" and model.supports == []
        assert [b.name for b in model.body_list] == ["car_body", "bogie_1", "bogie_2"]


def test_sweep_case_takes_unit_overrides_and_reports_per_unit_metrics():
    out = flatten_metrics(evaluate_case({"model": THREE, "speed_kmh": 300.0, "duration": 6.0,
                                         "equipment.converter_front.position": 4.0}))
    for unit in ("transformer", "converter_front", "converter_rear"):
        for quantity in UNIT_METRICS:
            assert out[f"equipment.{unit}.{quantity}"] > 0, (unit, quantity)
    moved = flatten_metrics(evaluate_case({"model": THREE, "speed_kmh": 300.0,
                                           "duration": 6.0}))
    assert moved["equipment.converter_front.acc_rms"] != out["equipment.converter_front.acc_rms"]
    # the exudyn-pem engine takes the same key: the same run, the same Welch band RMS
    pem = run_case("exudyn-pem", {"model": THREE, "speed_kmh": 300.0, "duration": 6.0,
                                  "equipment.converter_front.position": 4.0})
    assert pem["band_rms.centre_0.3_3"] == out["band_rms.centre_0.3_3"] \
        != moved["band_rms.centre_0.3_3"]


@pytest.mark.slow
@pytest.mark.parametrize("name", [THREE, THREE_FLEXIBLE])
def test_three_units_welch_matches_pem_within_ten_percent(name):
    """Band RMS 0.3-3 and 5-15 Hz of the car body at the three points, linear mounts: a 600 s
    record (after a 10 s run-in) at 300 km/h. Its statistical scatter: the car body's rigid
    modes give the 0.3-3 Hz band an effective bandwidth of ~0.3 Hz, so the RMS of one record
    scatters by ~1/(2 sqrt(0.3 Hz x 590 s)) = 4 % (5-15 Hz: below 1 %); 10 % is > 2.5 sigma."""
    vehicle = Vehicle.load(name)
    result = simulate(vehicle, Scenario(speed_kmh=300.0, duration_s=600.0, seed=11))
    welch = result.welch()
    pem = pem_psd(LinearModel.from_vehicle(vehicle), load_spectrum("german-high"), 300.0)
    for point in POINTS:
        for lo, hi in ((0.3, 3.0), (5.0, 15.0)):
            got = band_rms(welch.f_hz, welch.psd[point], lo, hi)
            want = band_rms(pem.f_hz, pem.psd[point], lo, hi)
            assert got == pytest.approx(want, rel=0.10), (point, lo, hi, got / want)


def test_a_sweep_file_may_ask_for_unit_metrics_and_vary_unit_keys():
    from rail_mbs.errors import InputError
    from rail_mbs.sweep.definition import sweep_from_dict

    sweep = sweep_from_dict({"engine": "exudyn", "model": THREE,
                             "metrics": ["sperling.centre",
                                         "equipment.converter_front.travel_max_front"],
                             "grid": {"speed_kmh": [300.0],
                                      "equipment.converter_front.position": [3.0, 5.5]}})
    assert "equipment.converter_front.travel_max_front" in sweep.metrics
    with pytest.raises(InputError, match="a unit metric is equipment"):
        sweep_from_dict({"engine": "exudyn", "model": THREE,
                         "metrics": ["equipment.converter_front.travel"],
                         "grid": {"speed_kmh": [300.0]}})
