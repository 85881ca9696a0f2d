import json
import math

import pytest

from rail_mbs.errors import VehicleFileError
from rail_mbs.vehicle.definition import Vehicle, available_models

BASE = """
[car_body]
mass = 39000.0
pitch_inertia = 1.744e6
bogie_half_spacing = 8.9
[bogie]
mass = 2624.0
pitch_inertia = 1047.0
half_wheelbase = 1.25
[primary]
stiffness_per_axle_box = 1280e3
damping_per_axle_box = 13e3
[secondary]
stiffness_per_side = 192e3
damping_per_side = 10e3
"""


def write(tmp_path, text, name="v.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_default_vehicle_is_the_paper_table_in_si(vehicle):
    assert "crh-trailer" in available_models()
    assert vehicle.car_body.mass == 39000.0
    assert vehicle.bogie.mass == 2624.0 and vehicle.bogie.pitch_inertia == 1047.0
    assert vehicle.primary.stiffness == 1.28e6 and vehicle.secondary.stiffness == 1.92e5
    assert vehicle.absorber.stiffness_per_side == 47e3 and vehicle.absorber.mounts == 4
    assert vehicle.wheel_positions_m == pytest.approx((10.15, 7.65, -7.65, -10.15))
    assert vehicle.wheel_lags_m == pytest.approx((0.0, 2.5, 17.8, 20.3))


def test_absorber_section_is_optional(tmp_path):
    v = Vehicle.load(write(tmp_path, BASE))
    assert not v.has_absorber and v.name == "v"


def test_misspelt_key_names_file_key_and_suggestion(tmp_path):
    path = write(tmp_path, BASE.replace("stiffness_per_side", "stifness_per_side"))
    with pytest.raises(VehicleFileError) as err:
        Vehicle.load(path)
    text = str(err.value)
    assert str(path) in text and "secondary.stifness_per_side" in text
    assert "did you mean 'stiffness_per_side'" in text
    assert "secondary.stiffness_per_side is missing" in text  # all problems are collected


@pytest.mark.parametrize("key, value, rule", [
    ("mass = 39000.0", "mass = -1.0", "car_body.mass = -1.0: must be positive"),
    ("damping_per_side = 10e3", "damping_per_side = -5.0", "must not be negative"),
    ("half_wheelbase = 1.25", "half_wheelbase = nan", "must be finite"),
    ("mass = 2624.0", 'mass = "2.6 t"', "must be a number in kg"),
])
def test_bad_values_are_rejected_with_the_rule(tmp_path, key, value, rule):
    path = write(tmp_path, BASE.replace(key, value, 1))
    with pytest.raises(VehicleFileError, match=rule):
        Vehicle.load(path)


def test_bad_toml_and_unknown_name(tmp_path):
    with pytest.raises(VehicleFileError, match="not valid TOML"):
        Vehicle.load(write(tmp_path, "[car_body\nmass=1"))
    with pytest.raises(VehicleFileError, match="did you mean 'crh-trailer'"):
        Vehicle.load("crh-trailor")


def test_overrides_are_validated_and_round_trip(vehicle):
    stiffer = vehicle.with_overrides({"absorber.stiffness_per_side": 60e3})
    assert stiffer.absorber.stiffness_per_side == 60e3
    assert stiffer.car_body == vehicle.car_body
    with pytest.raises(VehicleFileError, match="did you mean 'stiffness_per_side'"):
        vehicle.with_overrides({"absorber.stifness_per_side": 1.0})
    with pytest.raises(VehicleFileError, match="must be positive"):
        vehicle.with_overrides({"car_body.mass": 0.0})
    assert Vehicle.from_dict(vehicle.to_dict()).absorber == vehicle.absorber


def test_without_absorber_keeps_car_body_mass(vehicle):
    bare = vehicle.without_absorber()
    assert bare.absorber is None and bare.car_body.mass == vehicle.car_body.mass


def test_cli_bad_vehicle_file_is_one_line_exit_2(tmp_path, run_cli):
    path = write(tmp_path, BASE.replace("mass = 39000.0", "mass = -39000.0"))
    status, out, err = run_cli("modes", "--model", path)
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "car_body.mass" in err
    assert "Traceback" not in err


def test_cli_modes_json_contract(run_cli):
    status, out, _ = run_cli("modes", "--json")
    assert status == 0
    modes = json.loads(out)["modes"]
    assert len(modes) == 8
    assert set(modes[0]) == {"name", "frequency_hz", "natural_frequency_hz", "damping_ratio"}
    freqs = [m["frequency_hz"] for m in modes]
    assert freqs == sorted(freqs)
    # docs/theory.md §1 names: eight distinct names, each one or two "+"-joined mode names of docs/theory.md §1
    spec_names = {"car body bounce", "car body pitch", "bogie bounce (anti-phase)",
                  "bogie bounce (in-phase)", "leading bogie pitch", "trailing bogie pitch",
                  "absorber bounce", "absorber pitch"}
    names = [m["name"] for m in modes]
    assert len(set(names)) == 8
    assert all(set(n.split(" + ")) <= spec_names for n in names)
    assert {"leading bogie pitch", "trailing bogie pitch"} <= set(names)
    for m in modes:  # damped frequency = natural frequency * sqrt(1 - zeta^2)
        assert m["frequency_hz"] == pytest.approx(
            m["natural_frequency_hz"] * math.sqrt(1 - m["damping_ratio"] ** 2), rel=1e-9)
