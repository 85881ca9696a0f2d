"""rail-mbs model check, modes --shapes, absorber tune --model: against hand formulas and
independent eigen-solutions."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import scipy.linalg

from rail_mbs.absorber.theory import tune
from rail_mbs.linear.model import LinearModel
from rail_mbs.studies.model_check import check_model
from rail_mbs.vehicle.definition import GRAVITY, Vehicle

g = GRAVITY


@pytest.fixture(scope="module")
def variant():
    # unequal numbers everywhere, so a wrong sum of masses or springs shows
    return Vehicle.load().with_overrides({"bogie.mass": 3100.0, "primary.stiffness_per_axle_box":
                                          1.05e6, "absorber.mass": 7200.0,
                                          "secondary.stiffness_per_side": 2.3e5})


def test_static_deflection_per_level_is_m_g_over_k(variant):
    v = variant
    check = check_model(v, exudyn=False)
    m_b, m_t, m_e = v.car_body.mass, v.bogie.mass, v.absorber.mass
    levels = {row["level"]: row for row in check.levels}
    expected = {   # weight carried by one unit / its stiffness
        "primary": ((m_b + m_e + 2 * m_t) * g / 8, v.primary.stiffness),
        "secondary": ((m_b + m_e) * g / 4, v.secondary.stiffness),
        "absorber": (m_e * g / 2, v.absorber.stiffness_per_side),
    }
    for level, (load, k) in expected.items():
        assert levels[level]["static_load_per_unit_n"] == pytest.approx(load, rel=1e-12)
        assert levels[level]["static_deflection_m"] == pytest.approx(load / k, rel=1e-12)
    assert levels["primary"]["units"] == 8 and levels["secondary"]["units"] == 4
    d_p = expected["primary"][0] / expected["primary"][1]
    d_s = expected["secondary"][0] / expected["secondary"][1]
    d_e = expected["absorber"][0] / expected["absorber"][1]
    assert check.sag["bogie_1"] == pytest.approx(d_p, rel=1e-12)
    assert check.sag["car_body"] == pytest.approx(d_p + d_s, rel=1e-12)
    assert check.sag["absorber"] == pytest.approx(d_p + d_s + d_e, rel=1e-12)
    assert check.masses["total_mass_kg"] == pytest.approx(m_b + 2 * m_t + m_e)


@pytest.mark.parametrize("model, isolator", [("crh-trailer", "linear"),
                                             ("crh-trailer", "hslds"),
                                             ("crh-trailer-flexible", "linear")])
def test_exudyn_statics_agree_with_the_linear_model(model, isolator):
    v = Vehicle.load(model).with_isolator(isolator)
    check = check_model(v)
    assert check.ok, check.errors
    assert check.exudyn["max_difference"] < 1e-9
    # the comparison covers every DOF (a flexible body's bending coordinates too) and the
    # bodies have really sagged: the car body by the two spring levels, ~0.62 m
    assert len(check.exudyn["exudyn_m_rad"]) == len(LinearModel.from_vehicle(v).dofs)
    assert check.sag["car_body"] > 0.5
    for support in check.exudyn["supports"]:
        assert support["static_deflection_m"] == pytest.approx(
            support["expected_deflection_m"], abs=1e-7)
    if isolator == "hslds":
        m = check.mounts
        assert m["load_per_mount_n"] == pytest.approx(v.absorber.mass * g / 4)
        assert m["tangent_stiffness_n_per_m"] == pytest.approx(m["target_stiffness_n_per_m"],
                                                               rel=1e-3)
        assert m["preload_force_n"] < m["load_per_mount_n"]
        # the whole point of the mount: a sag far below m g/(n k) of a linear one
        assert m["static_deflection_m"] < 0.1 * m["linear_static_deflection_m"]
        assert m["linear_static_deflection_m"] == pytest.approx(
            v.absorber.mass * g / 4 / (v.absorber.stiffness_per_side / 2), rel=1e-9)


def test_cli_model_check_warns_exit_0_and_errors_exit_2(run_cli, tmp_path):
    status, out, err = run_cli("model", "check", "--no-exudyn", "--json")
    assert status == 0, err
    doc = json.loads(out)
    assert doc["ok"] and doc["errors"] == []
    # the paper's absorber is tuned in bounce, not in pitch: said in plain words
    assert any("pitch frequency" in w and "off the optimum" in w for w in doc["warnings"])
    assert doc["tuning"]["bounce"]["absorber_frequency_hz"] == pytest.approx(
        math.sqrt(2 * 47e3 / 6000.0) / (2 * math.pi))
    text = Vehicle.load().to_dict()
    text["secondary"]["stiffness_per_side"] = 0.0
    path = tmp_path / "soft.toml"
    path.write_text(_toml(text))
    status, out, err = run_cli("model", "check", "--model", path)
    assert status == 2
    assert "no stiffness at the secondary level" in out
    assert len(err.strip().splitlines()) == 1 and "error:" in err
    status, _, err = run_cli("model", "check", "--model", "no-such-car")
    assert status == 2 and "unknown vehicle" in err


def _toml(data: dict) -> str:
    lines = []
    for section, table in data.items():
        lines.append(f"[{section}]")
        for key, value in table.items():
            lines.append(f"{key} = {json.dumps(value)}")
    return "\n".join(lines) + "\n"


def _undamped_mode(M, K, dof_index):
    """Frequency (Hz) of the undamped mode dominated by DOF ``dof_index`` (kinetic energy)."""
    w2, phi = scipy.linalg.eigh(K, M)
    energy = np.diag(M)[:, None] * phi ** 2
    j = int(np.argmax(energy[dof_index] / energy.sum(axis=0)))
    return math.sqrt(w2[j]) / (2 * math.pi)


def test_cli_absorber_tune_model_gives_physical_k_c_l(run_cli):
    status, out, err = run_cli("absorber", "tune", "--model", "crh-trailer", "--json")
    assert status == 0, err
    doc = json.loads(out)
    v = Vehicle.load()
    bare = LinearModel.from_vehicle(v.without_absorber())
    f_b = _undamped_mode(bare.M, bare.K, 0)
    f_p = _undamped_mode(bare.M, bare.K, 1)
    ab = v.absorber
    mu_m, mu_j = ab.mass / v.car_body.mass, ab.pitch_inertia / v.car_body.pitch_inertia
    f_opt = f_b / math.sqrt(1 + mu_m)
    assert doc["bounce"]["main_frequency_hz"] == pytest.approx(f_b, rel=1e-9)
    # k_a,opt = (2π f_opt)² m_e / n: per support (n = 2) and per mount (n = 4)
    assert doc["stiffness_per_side_n_per_m"] == pytest.approx(
        (2 * math.pi * f_opt) ** 2 * ab.mass / 2, rel=1e-9)
    assert doc["stiffness_per_mount_n_per_m"] == pytest.approx(
        (2 * math.pi * f_opt) ** 2 * ab.mass / ab.mounts, rel=1e-9)
    zeta = tune(mu_m).zeta_main
    assert doc["damping_per_side_n_s_per_m"] == pytest.approx(
        2 * zeta * ab.mass * 2 * math.pi * f_b / 2, rel=1e-9)
    # pitch tuned by the span: 2 k_e l_e² = J_e (2π f_p / √(1+μ_J))²
    k_theta = ab.pitch_inertia * (2 * math.pi * f_p / math.sqrt(1 + mu_j)) ** 2
    assert doc["half_support_span_m"] == pytest.approx(
        math.sqrt(k_theta / (2 * doc["stiffness_per_side_n_per_m"])), rel=1e-9)
    assert doc["overrides"]["absorber.half_support_span"] == doc["half_support_span_m"]
    status, _, err = run_cli("absorber", "tune")
    assert status == 2 and "--mass-ratio" in err and "--model" in err


def test_cli_modes_shapes_solve_the_eigenproblem(run_cli, tmp_path):
    data = Vehicle.load().to_dict()
    for section in ("primary", "secondary"):   # undamped: real shapes
        key = next(k for k in data[section] if k.startswith("damping"))
        data[section][key] = 0.0
    data["absorber"]["damping_per_side"] = 0.0
    path = tmp_path / "undamped.toml"
    path.write_text(_toml(data))
    status, out, err = run_cli("modes", "--model", path, "--shapes", "--json", "--out", tmp_path)
    assert status == 0, err
    assert (tmp_path / "modes.png").stat().st_size > 10_000
    model = LinearModel.from_vehicle(Vehicle.load(path))
    modes = json.loads(out)["modes"]
    assert len(modes) == 8
    for mode in modes:
        shape = mode["shape"]
        phi = np.array([shape["shape_real"][d] for d in model.dofs])
        assert shape["shape_real"][shape["reference_dof"]] == pytest.approx(1.0)
        assert sum(shape["energy_shares"].values()) == pytest.approx(1.0)
        w2 = (2 * math.pi * mode["natural_frequency_hz"]) ** 2
        residual = (model.K - w2 * model.M) @ phi
        assert np.linalg.norm(residual) < 1e-6 * np.linalg.norm(model.K @ phi)
