"""Per-unit outputs of the linear engine, the shipped multi-unit cars, and the commands and
sweeps on them. Independent routes: Newton on the unit (force into the body = m a), the travel
from the car-body floor point and the unit's own motion, a sweep case against its direct run."""

import json
import re

import numpy as np
import pytest

from rail_mbs.errors import InputError
from rail_mbs.linear.equipment import unit_output_names, unit_psd, unit_summary
from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import default_frequency_grid, output_acceleration_response, pem_psd
from rail_mbs.ride.indices import point_ride_indices
from rail_mbs.sweep.definition import sweep_from_dict
from rail_mbs.sweep.linear_engine import evaluate_case
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import Vehicle

THREE = ("crh-trailer-3-equipment", "crh-trailer-flexible-3-equipment")


@pytest.fixture(scope="module")
def spectrum():
    return load_spectrum("german-high")


@pytest.mark.parametrize("name", THREE)
def test_shipped_three_unit_cars(name):
    v = Vehicle.load(name)
    assert [u.name for u in v.equipment] == ["transformer", "converter_front", "converter_rear"]
    paper = Vehicle.load("crh-trailer").absorber
    t, front, rear = v.equipment
    assert (t.mass, t.pitch_inertia, t.position, t.half_support_span, t.stiffness_per_support,
            t.damping_per_support) == (paper.mass, paper.pitch_inertia, 0.0,
                                       paper.half_support_span, paper.stiffness_per_support,
                                       paper.damping_per_support)
    for unit, x in ((front, 5.5), (rear, -5.5)):
        assert (unit.mass, unit.pitch_inertia, unit.position, unit.half_support_span) == \
            (2400.0, 1000.0, x, 0.9)
        omega = np.sqrt(2 * unit.stiffness_per_support / unit.mass)
        assert omega / (2 * np.pi) == pytest.approx(8.0, rel=1e-4)
        assert 2 * unit.damping_per_support / (2 * unit.mass * omega) == pytest.approx(0.1,
                                                                                       rel=1e-4)
    assert v.warnings == []
    assert (v.car_body.bending_modes > 0) == ("flexible" in name)


@pytest.mark.parametrize("name", THREE + ("crh-trailer",))
def test_force_into_the_body_is_mass_times_acceleration(name, spectrum):
    v = Vehicle.load(name)
    psd = unit_psd(LinearModel.from_vehicle(v), spectrum, 350.0)
    for unit in v.equipment:
        expected = unit.mass ** 2 * psd[f"{unit.name}_acc_z"]
        np.testing.assert_allclose(psd[f"{unit.name}_body_force"], expected, rtol=1e-7,
                                   atol=1e-9 * expected.max())   # round-off near notches


@pytest.mark.parametrize("name", THREE)
def test_travel_is_floor_point_minus_unit_point(name, spectrum):
    """The support travel PSD against the car body floor acceleration at the support (the
    PEM output route, with the bending) minus the unit point's acceleration."""
    v = Vehicle.load(name)
    f = default_frequency_grid()[::7]
    omega = 2 * np.pi * f
    s_z = spectrum.temporal_psd(f, 350 / 3.6)
    for unit in v.equipment[1:]:
        x_front, x_rear = unit.support_positions_m
        model = LinearModel.from_vehicle(v, points=(x_front, x_rear))
        floor = output_acceleration_response(model, f, 350 / 3.6)[:, -2:]
        plain = LinearModel.from_vehicle(v)
        iz, ith = (plain.dofs.index(d) for d in unit.dof_names)
        H = plain.receptance(f, method="solve")
        phasors = np.exp(-1j * omega[:, None] * (np.asarray(v.wheel_lags_m) / (350 / 3.6)))
        Z = np.einsum("fnw,fw->fn", H, phasors)
        acc_unit = -omega[:, None] ** 2 * (Z[:, [iz, iz]] - np.array(
            [+unit.half_support_span, -unit.half_support_span]) * Z[:, [ith, ith]])
        travel = (floor - acc_unit) / (-omega[:, None] ** 2)
        psd = unit_psd(plain, spectrum, 350.0, f)
        for i, side in enumerate(("front", "rear")):
            np.testing.assert_allclose(psd[f"{unit.name}_{side}_travel"],
                                       np.abs(travel[:, i]) ** 2 * s_z, rtol=1e-6)


def test_short_form_unit_outputs_and_no_units(vehicle, spectrum):
    assert unit_output_names(vehicle)[:3] == ("absorber_acc_z", "absorber_acc_theta",
                                              "absorber_front_travel")
    summary = unit_summary(vehicle, unit_psd(LinearModel.from_vehicle(vehicle), spectrum, 350.0))
    # the absorber's relative motion at 350 km/h: about 11 mm RMS (the vehicle file says so)
    assert 0.010 < summary["absorber"]["travel_rms_m"]["front"] < 0.013
    bare = unit_psd(LinearModel.from_vehicle(vehicle.without_absorber()), spectrum, 350.0)
    assert bare.psd == {}


def test_psd_and_ride_commands_on_three_units(run_cli, tmp_path):
    status, out, err = run_cli("psd", "--model", THREE[1], "--speed", 350, "--out", tmp_path)
    assert status == 0, err
    assert (tmp_path / "psd.csv").read_text().splitlines()[0] == \
        "frequency_hz,bounce,pitch,centre,leading,trailing"
    header = (tmp_path / "psd_units.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "frequency_hz" and "converter_rear_body_force" in header
    assert "converter_front" in out and "travel front/rear (mm)" in out
    status, out, err = run_cli("ride", "--model", THREE[0], "--speeds", "300,350", "--json")
    assert status == 0, err
    doc = json.loads(out)
    assert doc["speeds_kmh"] == [300.0, 350.0] and set(doc["sperling"]) >= {"centre"}
    travel = doc["equipment"]["converter_front"]["travel_rms_m"]["front"]
    assert len(travel) == 2 and 0 < travel[0] < travel[1] < 1e-3
    status, out, err = run_cli("modes", "--model", THREE[0], "--json")
    assert status == 0, err
    names = [m["name"] for m in json.loads(out)["modes"]]
    assert set(json.loads(out)["modes"][0]) >= {"name", "frequency_hz", "damping_ratio"}
    assert any("converter_front" in n for n in names)


def test_model_check_counts_every_unit(run_cli):
    status, out, err = run_cli("model", "check", "--model", THREE[0], "--json")
    assert status == 0, err
    doc = json.loads(out)
    rows = {row["level"]: row for row in doc["levels"]}
    assert set(rows) == {"primary", "secondary", "transformer", "converter_front",
                         "converter_rear"}
    for row in rows.values():
        assert row["static_deflection_m"] == pytest.approx(row["hand_static_deflection_m"],
                                                           rel=1e-9)
    assert rows["converter_front"]["static_load_per_unit_n"] == pytest.approx(2400 * 9.81 / 2)
    for s in doc["exudyn_static"]["supports"]:
        assert s["static_deflection_m"] == pytest.approx(s["expected_deflection_m"], abs=1e-9)


def test_a_sweep_moves_a_unit_and_reports_its_metrics(spectrum):
    sweep = sweep_from_dict({
        "engine": "linear", "model": THREE[1],
        "metrics": ["sperling.centre", "equipment.converter_front.travel_rms_front"],
        "base": {"speed_kmh": 350.0},
        "grid": {"equipment": {"converter_front": {"position": [2.0, 7.0]}}}})
    cases = sweep.expand()
    assert [c.params["equipment.converter_front.position"] for c in cases] == [2.0, 7.0]
    for case in cases:
        metrics = evaluate_case({"model": THREE[1], **case.params})
        moved = Vehicle.load(THREE[1]).with_overrides(
            {"equipment.converter_front.position": case.params[
                "equipment.converter_front.position"]})
        psd = pem_psd(LinearModel.from_vehicle(moved), spectrum, 350.0)
        direct = point_ride_indices(psd, 5.0, ("centre",))   # with the unit's own line
        assert metrics["sperling"]["centre"] == pytest.approx(direct["sperling"]["centre"],
                                                              rel=1e-12)
        units = unit_summary(moved, unit_psd(LinearModel.from_vehicle(moved), spectrum, 350.0))
        assert metrics["equipment"]["converter_front"]["travel_rms_front"] == pytest.approx(
            units["converter_front"]["travel_rms_m"]["front"], rel=1e-12)


@pytest.mark.parametrize("change, needle", [
    ({"metrics": ["equipment.converter_frnt.acc_rms"]},
     "no equipment unit 'converter_frnt' (did you mean 'converter_front'?)"),
    ({"metrics": ["equipment.converter_front.acc"]}, "a unit metric is equipment.<unit>."),
    ({"grid": {"equipment.converter_front.possition": [1.0]}}, "did you mean 'position'"),
    ({"grid": {"equipment.converter_middle.position": [1.0]}},
     "no equipment unit 'converter_middle'"),
])
def test_sweep_unit_keys_and_metrics_are_checked(change, needle):
    data = {"engine": "linear", "model": THREE[0], "metrics": ["sperling.centre"],
            "base": {"speed_kmh": 350.0}, "grid": {"speed_kmh": [300.0]}}
    data.update(change)
    with pytest.raises(InputError, match=re.escape(needle)):
        sweep_from_dict(data)


def test_newton_holds_for_a_three_element_mount(spectrum):
    """The series branch's force is in the support force: the force into the body is still
    m a of the unit (it would not be without the branch's complex stiffness)."""
    data = Vehicle.load(THREE[0]).to_dict()
    data["equipment"][1].update(isolator="three-element", series_stiffness_per_support=2e6,
                                series_damping_per_support=3e4)
    v = Vehicle.from_dict(data)
    psd = unit_psd(LinearModel.from_vehicle(v), spectrum, 350.0)
    expected = 2400.0 ** 2 * psd["converter_front_acc_z"]
    np.testing.assert_allclose(psd["converter_front_body_force"], expected, rtol=1e-7,
                               atol=1e-9 * expected.max())
