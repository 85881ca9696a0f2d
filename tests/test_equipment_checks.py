"""Per-unit checks and design: the unit's own tuning against the mode it targets, its mount
design and hardware table, and the predicted travel against the working range and stops."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from rail_mbs.absorber.tuning import tune_unit, tune_vehicle_absorber
from rail_mbs.isolator.design import design_hslds_mounts, write_frozen_mount
from rail_mbs.linear.equipment import predicted_travel, unit_psd, unit_summary
from rail_mbs.linear.model import LinearModel
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import Vehicle
from rail_mbs.vehicle.elements import BeamBending

THREE, FLEX = "crh-trailer-3-equipment", "crh-trailer-flexible-3-equipment"


def test_a_centre_unit_tunes_as_the_absorber(vehicle):
    """Against the car body bounce the effective mass at the centre is the car body's (the
    bogies take 0.1 % of the mode's energy), so the tuning is today's to that order."""
    unit = tune_unit(vehicle, "absorber")
    assert unit.target_mode == "car body bounce"
    assert unit.effective_mass_kg == pytest.approx(vehicle.car_body.mass, rel=2e-3)
    assert unit.stiffness_per_support_n_per_m == pytest.approx(
        tune_vehicle_absorber(vehicle).stiffness_per_side_n_per_m, rel=1e-3)
    assert set(unit.overrides) == {"absorber.stiffness_per_support",
                                   "absorber.damping_per_support"}


def test_effective_mass_is_the_mode_at_the_supports():
    """Pitch at x: J_b / x^2 for the rigid body; first bending: m_b / phi_1^2 at the supports
    (the mean of the two), from the beam's own shapes."""
    v = Vehicle.load(THREE).without_unit("transformer").without_unit("converter_rear")
    pitch = tune_unit(v, "converter_front", mode="car body pitch")
    x = v.unit("converter_front").position
    assert pitch.effective_mass_kg == pytest.approx(v.car_body.pitch_inertia / x ** 2, rel=0.01)
    flex = Vehicle.load(FLEX).without_unit("transformer").without_unit("converter_front")
    unit = flex.unit("converter_rear")
    bending = tune_unit(flex, "converter_rear")
    assert bending.target_mode == "car body first bending"
    cb = flex.car_body
    beam = BeamBending(cb.length, cb.mass, cb.bending_stiffness, cb.bending_damping_ratio, 1)
    phi = float(np.mean(beam.shapes(unit.support_positions_m)[0]))
    assert bending.effective_mass_kg == pytest.approx(cb.mass / phi ** 2, rel=0.03)
    mu = unit.mass / bending.effective_mass_kg
    f = bending.target_frequency_hz / math.sqrt(1 + mu)
    assert bending.stiffness_per_support_n_per_m == pytest.approx(
        unit.mass * (2 * math.pi * f) ** 2 / 2, rel=1e-9)


def test_tune_unit_command(run_cli):
    status, out, err = run_cli("absorber", "tune", "--model", FLEX, "--unit", "converter_front",
                               "--json")
    assert status == 0, err
    doc = json.loads(out)
    assert doc["target_mode"]["name"] == "car body first bending"
    assert set(doc["overrides"]) == {"equipment.converter_front.stiffness_per_support",
                                     "equipment.converter_front.damping_per_support"}
    status, _, err = run_cli("absorber", "tune", "--model", FLEX, "--unit", "converter_frnt")
    assert status == 2 and "did you mean 'converter_front'" in err
    status, _, err = run_cli("absorber", "tune", "--unit", "converter_front")
    assert status == 2 and "--model is required" in err


def test_unit_mount_table_round_trips(run_cli, tmp_path):
    """isolator design --unit --toml writes [hslds_mounts.<unit>]; the vehicle file with it
    appended builds the same mount from its hardware."""
    status, out, err = run_cli("isolator", "design", "--model", THREE, "--unit", "transformer",
                               "--toml")
    assert status == 0, err
    assert "[hslds_mounts.transformer]" in out
    text = Path(Vehicle.load(THREE).path).read_text()
    path = tmp_path / "v.toml"
    path.write_text(text.replace('isolator = "linear"', 'isolator = "hslds"', 1) + "\n" + out)
    v = Vehicle.load(path)
    assert v.unit("transformer").isolator == "hslds" and v.mount_hardware("transformer")
    frozen = design_hslds_mounts(v, "transformer")
    designed = design_hslds_mounts(Vehicle.load(THREE), "transformer")
    assert frozen.tangent_stiffness_n_per_m == pytest.approx(
        designed.tangent_stiffness_n_per_m, rel=1e-9)
    status, out, err = run_cli("isolator", "design", "--model", "crh-trailer", "--unit",
                               "absorber", "--toml")
    assert status == 0 and "[hslds_mount]\n" in out    # the short form's own section


def test_working_range_from_the_predicted_travel(run_cli):
    status, out, err = run_cli("isolator", "design", "--model", THREE, "--unit", "transformer",
                               "--working-range", "auto", "--json")
    assert status == 0, err
    v = Vehicle.load(THREE)
    rms = unit_summary(v, unit_psd(LinearModel.from_vehicle(v), load_spectrum("german-high"),
                                   350.0))["transformer"]["travel_rms_m"]
    assert json.loads(out)["requested_working_range_m"] == pytest.approx(
        3 * max(rms.values()), rel=1e-12)
    status, _, err = run_cli("isolator", "design", "--mass", 6000, "--mounts", 4,
                             "--frequency", 0.6, "--working-range", "auto")
    assert status == 2 and "needs --unit" in err


def test_model_check_predicts_each_support_travel(run_cli):
    status, out, err = run_cli("model", "check", "--model", THREE, "--no-exudyn", "--json",
                               "--speed", 300)
    assert status == 0, err
    doc = json.loads(out)
    v = Vehicle.load(THREE)
    expected = predicted_travel(v, load_spectrum("german-high"), 300.0)
    units = {u["name"]: u for u in doc["units"]}
    assert list(units) == ["transformer", "converter_front", "converter_rear"]
    for name, u in units.items():
        assert u["travel"]["predicted_m"] == pytest.approx(expected[name]["predicted_m"],
                                                           rel=1e-12)
        assert u["travel"]["predicted_m"] == pytest.approx(
            3 * max(expected[name]["rms_m"].values()), rel=1e-12)
        assert [s["static_load_n"] for s in u["supports"]] == pytest.approx(
            [v.unit(name).mass * 9.81 / 2] * 2, rel=1e-9)
    # the transformer's 3 sigma (33 mm at 300 km/h) exceeds its 30 mm working range
    assert any("unit 'transformer'" in w and "exceeds its working range" in w
               for w in doc["warnings"])
    assert not any("unit 'converter_front'" in w for w in doc["warnings"])


def test_model_check_designs_each_hslds_unit(run_cli, tmp_path):
    text = Path(Vehicle.load(THREE).path).read_text().replace('isolator = "linear"',
                                                             'isolator = "hslds"', 1)
    path = tmp_path / "v.toml"
    path.write_text(text)
    status, out, err = run_cli("model", "check", "--model", path, "--no-exudyn", "--json")
    assert status == 0, err
    transformer = json.loads(out)["units"][0]
    mount = transformer["mount"]
    design = design_hslds_mounts(Vehicle.load(path), "transformer")
    assert mount["kind"] == "hslds"
    assert mount["static_deflection_m"] == pytest.approx(design.static_deflection_m)
    stops = transformer["travel"]["stops"]
    assert stops["bump_clearance_m"] == pytest.approx(design.bump_stop_clearance_m)


def test_a_list_vehicle_freezes_its_largest_units_mount(tmp_path):
    """write_frozen_mount on an [[equipment]] list writes [hslds_mounts.<largest>]; the
    hslds_mount.<key> overrides of the tolerance items then set that unit's hardware."""
    path = write_frozen_mount(Vehicle.load(THREE), tmp_path / "frozen.toml")
    assert "[hslds_mounts.transformer]" in path.read_text()
    frozen = Vehicle.load(path)
    assert frozen.mount_hardware("transformer") is not None
    changed = frozen.with_overrides({"hslds_mount.youngs_modulus": 2.0e11})
    assert changed.mount_hardware("transformer").youngs_modulus == 2.0e11
