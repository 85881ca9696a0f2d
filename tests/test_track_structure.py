"""The track under the wheelsets: track files, the lumped track in the Exudyn model and in the
solve_ivp reference, against the P2 formula, the closed-form P2 mode and the rigid limit."""

from __future__ import annotations

import json
import math
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

from rail_mbs.errors import InputError
from rail_mbs.linear.modal import P1_MODE_NAME, P2_MODE_NAME
from rail_mbs.mbs.analysis import exudyn_modes
from rail_mbs.mbs.build import build_exudyn_vehicle
from rail_mbs.mbs.ode_reference import solve_ivp_reference
from rail_mbs.mbs.run_folder import load_simulation
from rail_mbs.mbs.simulation import simulate
from rail_mbs.mbs.track_forces import lowpass
from rail_mbs.scenario import Scenario
from rail_mbs.track.structure import (available_track_structures, load_track_structure,
                                      p2_formula)
from rail_mbs.vehicle.definition import GRAVITY

ZHAI = dict(rail_youngs_modulus=2.059e11, rail_second_moment=3.217e-5,
            rail_mass_per_length=60.64, sleeper_spacing=0.6, pad_stiffness=6.5e7,
            pad_damping=7.5e4, sleeper_mass=125.5, ballast_mass=531.4,
            ballast_stiffness=1.3775e8, ballast_damping=5.88e4, subgrade_stiffness=7.75e7,
            subgrade_damping=3.115e4)


def _dip_scenario(speed_kmh, track="p2-reference", depth=0.004, half_length=6.0, at=20.0,
                  extra_s=0.15, **keys):
    """Level track with one long dipped joint; long enough for wheelset 1 to pass its bottom.
    Stored at every step (4 kHz), as the solve_ivp reference samples."""
    keys.setdefault("output_rate_hz", 4000.0)
    duration = (at + 2 * half_length) / (speed_kmh / 3.6) + extra_s
    return Scenario(speed_kmh=speed_kmh, spectrum="none", duration_s=duration, wheelsets=True,
                    track_structure=track, **keys,
                    events=(f"dipped-joint:depth={depth},half_length={half_length},at={at}",))


# ------------------------------------------------------------------------------ files
def test_shipped_track_files_load_with_their_values():
    assert available_track_structures()[0] == "rigid"
    ref = load_track_structure("p2-reference")
    assert (ref.kind, ref.mass, ref.stiffness, ref.damping) == ("lumped", 245.0, 150e6, 55.4e3)
    assert len(ref.sha256) == 64 and ref.source
    assert load_track_structure("rigid").is_rigid


def test_a_bad_track_file_names_every_problem(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[meta]\nname = "bad"\n[structure]\nkind = "lumpd"\nmass = 245e3\n'
                    'damping = "x"\nstifness = 1\n[extra]\n')
    with pytest.raises(InputError) as info:
        load_track_structure(path)
    text = str(info.value)
    for needle in ("unknown section [extra]", "meta.source is missing",
                   "structure.kind = 'lumpd'", "structure.mass = 245000.0: outside the plausible",
                   "structure.stiffness is missing", "structure.damping = 'x': must be a number",
                   "unknown key structure.stifness (did you mean 'stiffness'?)"):
        assert needle in text, needle
    with pytest.raises(InputError, match="unknown track structure.*'p2-reference'"):
        load_track_structure("p2-referenc")


def test_ballasted_track_reproduces_the_wheel_point_static_stiffness_of_its_recipe(tmp_path):
    track = load_track_structure("ballasted-high-speed")
    # the recipe by hand: seat layers in series, Winkler foundation, K = 2 k_w / beta
    k_seat = 1.0 / (1 / ZHAI["pad_stiffness"] + 1 / ZHAI["ballast_stiffness"]
                    + 1 / ZHAI["subgrade_stiffness"])
    k_w = k_seat / ZHAI["sleeper_spacing"]
    beta = (k_w / (4 * ZHAI["rail_youngs_modulus"] * ZHAI["rail_second_moment"])) ** 0.25
    assert track.stiffness == pytest.approx(2 * k_w / beta, rel=1e-5)
    # independent route: a finite-element rail (Hermite beams) on discrete seat springs, a
    # unit load over a seat: the wheel-point stiffness is the continuous one to a few per cent
    ei, seat, h = ZHAI["rail_youngs_modulus"] * ZHAI["rail_second_moment"], 0.6, 0.1
    n_el = 600   # 60 m of rail
    n = 2 * (n_el + 1)
    K = np.zeros((n, n))
    ke = ei / h ** 3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                                 [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    for e in range(n_el):
        K[2 * e:2 * e + 4, 2 * e:2 * e + 4] += ke
    for node in range(0, n_el + 1, round(seat / h)):
        K[2 * node, 2 * node] += k_seat
    load = np.zeros(n)
    load[2 * (n_el // 2)] = 1.0
    w = np.linalg.solve(K, load)[2 * (n_el // 2)]
    assert 1.0 / w == pytest.approx(track.stiffness, rel=0.05)
    # a file whose lumped values are not its derivation's is refused
    bad = tmp_path / "b.toml"
    bad.write_text(Path(track.path).read_text().replace("81.3023e6", "90e6"))
    with pytest.raises(InputError, match="structure.stiffness = 90000000.0 is not the"):
        load_track_structure(bad)


def test_a_track_structure_needs_wheelsets():
    with pytest.raises(InputError, match="track_structure = 'p2-reference'.*wheelsets"):
        Scenario(track_structure="p2-reference")
    with pytest.raises(InputError, match="unknown track structure"):
        Scenario(wheelsets=True, track_structure="p2")


# ------------------------------------------------------------------------------ physics
@pytest.mark.parametrize("speed_kmh", [100.0, 150.0, 200.0])
def test_p2_forces_over_a_long_dip_follow_the_p2_formula(vehicle, speed_kmh):
    """Ramps of >= 5 P2 periods (the formula's lasting ramp), no contact loss: the low-passed
    track force's dynamic part within 15 % of the formula's, the contact force's within 15 %
    of the formula's times M_u/(M_u+M_t) (the track mass's own inertia takes the rest)."""
    track = load_track_structure("p2-reference")
    m_u = 0.5 * vehicle.wheelset.mass
    assert 6.0 / (speed_kmh / 3.6) >= 5.0 / track.natural_frequency_hz(m_u)
    s = simulate(vehicle, _dip_scenario(speed_kmh), isolator="linear").summary()
    assert s["contact_loss_fraction"] == 0.0
    p0 = max(w["static_wheel_load_n"] for w in s["wheelset_contacts"])
    formula = p2_formula(2 * 0.004 / 6.0, speed_kmh / 3.6, m_u, track, p0)
    assert s["p2_formula_n"] == pytest.approx(formula)
    dynamic = formula - p0
    assert s["track_force_max_n"] - p0 == pytest.approx(dynamic, rel=0.15)
    assert s["p2_force_max_n"] - p0 == pytest.approx(dynamic * m_u / (m_u + track.mass),
                                                     rel=0.15)


def test_static_equilibrium_includes_the_track_deflection(vehicle):
    track = load_track_structure("ballasted-high-speed")
    with build_exudyn_vehicle(vehicle, "linear", wheelsets=True,
                              track_structure=track) as model:
        model.solve_static()
        for ws in model.wheelsets:   # the track spring carries the wheel load and M_t g
            assert ws.static_track_deflection_m == pytest.approx(
                (ws.static_wheel_load_n + track.mass * GRAVITY) / track.stiffness, rel=1e-6)
            assert ws.static_deflection_m == pytest.approx(
                (ws.static_wheel_load_n / ws.contact_coefficient) ** (2 / 3), rel=1e-6)


def test_exudyn_and_solve_ivp_agree_on_the_lumped_track(vehicle):
    sc = _dip_scenario(200.0, depth=0.004, half_length=5.0, at=5.0, extra_s=0.05)
    a = simulate(vehicle, sc, isolator="linear")
    b = solve_ivp_reference(vehicle, sc, isolator="linear")
    for name in ("wheel_rail_force_w1", "track_force_w1", "wheel_rail_force_w2",
                 "track_force_w2"):
        fa, fb = lowpass(a.signals[name], a.fs_hz), lowpass(b.signals[name], b.fs_hz)
        # the last 20 ms are the zero-phase filter's end transient (it reflects the record
        # about its last sample, whose P1 ringing phase differs between the two solvers)
        n = min(fa.size, fb.size) - int(0.02 * a.fs_hz)
        assert np.max(np.abs(fa[:n] - fb[:n])) <= 0.02 * np.max(np.abs(fb[:n])), name
    for result in (a, b):   # the low-passed channels of the history are the same filter's
        np.testing.assert_array_equal(result.signals["track_force_lowpass_w1"],
                                      lowpass(result.signals["track_force_w1"], result.fs_hz))
    np.testing.assert_allclose(a.signals["rail_z_w1"][-1], b.signals["rail_z_w1"][-1],
                               atol=0.02 * np.max(np.abs(b.signals["rail_z_w1"])))


def test_the_p2_mode_is_the_closed_form_two_mass_system(vehicle):
    """Per wheelset: m_w on the linearised contacts k_H in series with the track mass 2 M_t on
    2 K_t, 2 C_t, the primary 2 k_p, 2 c_p to the (heavy, nearly still) bogie."""
    track = load_track_structure("p2-reference")
    modes = exudyn_modes(vehicle, "linear", wheelsets=True, track_structure=track)
    p2 = [m for m in modes if m.name == P2_MODE_NAME]
    p1 = [m for m in modes if m.name == P1_MODE_NAME]
    assert len(p2) == 4 and len(p1) == 4
    ws = vehicle.wheelset
    with build_exudyn_vehicle(vehicle, "linear", wheelsets=True, track_structure=track) as m:
        m.solve_static()
        k_h = 2 * m.wheelsets[0].contact_stiffness_n_per_m   # both wheels
    k_p, c_p = 2 * vehicle.primary.stiffness, 2 * vehicle.primary.damping
    M = np.diag([ws.mass, 2 * track.mass])
    K = np.array([[k_h + k_p, -k_h], [-k_h, k_h + 2 * track.stiffness]])
    C = np.diag([c_p, 2 * track.damping])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    f = np.sort(lam.imag[lam.imag > 0]) / (2 * math.pi)
    for mode in p2:
        assert mode.frequency_hz == pytest.approx(f[0], rel=0.01)
    for mode in p1:
        assert mode.frequency_hz == pytest.approx(f[1], rel=0.01)
    assert 50.0 < f[0] < 58.0   # about 54 Hz with the contact in series


def test_a_very_stiff_lumped_track_tends_to_the_rigid_track(vehicle, tmp_path):
    stiff = tmp_path / "stiff.toml"
    stiff.write_text('[meta]\nname = "stiff"\nsource = "a test"\n[structure]\nkind = "lumped"\n'
                     'mass = 1.0\nstiffness = 1e12\ndamping = 2e4\n')
    # a dip the wheels follow without losing contact (an impact would be chaotic)
    sc = _dip_scenario(200.0, track=str(stiff), depth=0.001, half_length=2.0, at=5.0)
    rigid = simulate(vehicle, _dip_scenario(200.0, track="rigid", depth=0.001, half_length=2.0,
                                            at=5.0), isolator="linear")
    assert rigid.summary()["contact_loss_fraction"] == 0.0
    lumped = simulate(vehicle, sc, isolator="linear")
    for name in ("wheel_rail_force_w1", "car_body_acc_leading", "wheelset_z_w1"):
        a = lowpass(rigid.signals[name], rigid.fs_hz)
        b = lowpass(lumped.signals[name], lumped.fs_hz)
        assert np.max(np.abs(a - b)) <= 0.01 * np.max(np.abs(a)), name


def test_the_rigid_track_is_the_model_without_track_bodies(vehicle):
    sc = _dip_scenario(200.0, track="rigid", depth=0.002, half_length=1.0, at=5.0,
                       extra_s=0.0)   # the run meets the joint
    explicit = simulate(vehicle, sc, isolator="linear")
    default = simulate(vehicle, Scenario(**{f.name: getattr(sc, f.name) for f in fields(sc)
                                            if f.name != "track_structure"}), isolator="linear")
    assert "rail_z_w1" not in explicit.signals and "track_force_w1" not in explicit.signals
    for name, values in explicit.signals.items():
        np.testing.assert_array_equal(values, default.signals[name])
    s = explicit.summary()
    assert s["track_structure"]["kind"] == "rigid" and s["track_force_max_n"] is None
    assert s["p2_formula_n"] is None and s["p2_force_max_n"] is not None


# ------------------------------------------------------------------------------ CLI
@pytest.mark.slow
def test_cli_contract_run_on_the_p2_reference_track(run_cli, tmp_path):
    out = tmp_path / "p2"
    status, _, err = run_cli("simulate", "--wheelsets", "--track-structure", "p2-reference",
                             "--spectrum", "none", "--event",
                             "dipped-joint:depth=0.005,half_length=5,at=20", "--speed", "200",
                             "--duration", "2", "--out", out, "--quiet")
    assert status == 0, err
    s = json.loads((out / "summary.json").read_text())
    for key in ("p2_force_max_n", "track_force_max_n", "p2_formula_n", "wheel_rail_force_max_n"):
        assert s[key] > s["wheelset_contacts"][0]["static_wheel_load_n"], key
    assert s["track_structure"]["name"] == "p2-reference"
    assert s["track_structure"]["sha256"] == load_track_structure("p2-reference").sha256
    assert s["force_lowpass"]["cutoff_hz"] >= 2 * 54.0 and s["force_lowpass"]["order"] == 4
    loaded = load_simulation(out)
    assert loaded.summary()["track_force_max_n"] == s["track_force_max_n"]
    status, _, err = run_cli("simulate", "--track-structure", "p2-reference", "--speed", "200",
                             "--duration", "1", "--out", tmp_path / "x", "--quiet")
    assert status == 2 and "track_structure" in err and len(err.strip().splitlines()) == 1


def test_cli_modes_lists_the_p2_mode(run_cli):
    status, out, err = run_cli("modes", "--engine", "exudyn", "--wheelsets", "--track-structure",
                               "p2-reference", "--json")
    assert status == 0, err
    names = [m["name"] for m in json.loads(out)["modes"]]
    assert names.count(P2_MODE_NAME) == 4
    status, _, err = run_cli("modes", "--track-structure", "p2-reference")
    assert status == 2 and "--wheelsets" in err


def test_old_history_channel_names_still_load(vehicle, tmp_path):
    sc = Scenario(speed_kmh=200.0, spectrum="none", duration_s=0.05, wheelsets=True)
    result = simulate(vehicle, sc, isolator="linear")
    result.save(tmp_path / "new")
    arrays = dict(np.load(tmp_path / "new" / "history.npz"))
    old = {"wheel_1_z": "track_input_z_w1", "wheelset_1_z": "wheelset_z_w1",
           "wheel_rail_w1_force": "wheel_rail_force_w1"}
    for before, now in old.items():
        arrays[before] = arrays.pop(now)
    arrays["channels"] = np.array([{v: k for k, v in old.items()}.get(str(c), str(c))
                                   for c in arrays["channels"]])
    (tmp_path / "old").mkdir()
    np.savez(tmp_path / "old" / "history.npz", **arrays)
    loaded = load_simulation(tmp_path / "old")
    for now in old.values():
        np.testing.assert_array_equal(loaded.signals[now], result.signals[now])


def test_a_sweep_over_track_structures_needs_wheelsets_before_it_runs():
    from rail_mbs.sweep.definition import sweep_from_dict

    data = {"engine": "exudyn", "metrics": ["p2_force_max_n", "track_force_max_n"],
            "base": {"speed_kmh": 200.0, "duration": 0.2, "spectrum": "none"},
            "grid": {"track_structure": ["rigid", "p2-reference"]}}
    with pytest.raises(InputError, match="case 2 .*track_structure = 'p2-reference'.*wheelsets"):
        sweep_from_dict(data, origin="t.toml")
    data["base"]["wheelsets"] = True
    assert len(sweep_from_dict(data, origin="t.toml").expand()) == 2
    data["grid"]["track_structure"] = ["p2-referenc"]
    with pytest.raises(InputError, match="unknown track structure"):
        sweep_from_dict(data, origin="t.toml")


def test_a_sweep_reads_a_track_file_beside_it_and_keys_its_cases_by_its_content(tmp_path):
    from rail_mbs.sweep.definition import load_sweep

    track = tmp_path / "tracks" / "soft.toml"
    track.parent.mkdir()
    text = Path(load_track_structure("p2-reference").path).read_text()
    track.write_text(text)
    sweep_file = tmp_path / "s.toml"
    sweep_file.write_text('engine = "exudyn"\nmetrics = ["p2_force_max_n"]\n[base]\n'
                          'speed_kmh = 200.0\nduration = 0.2\nspectrum = "none"\nwheelsets = true\n'
                          '[grid]\ntrack_structure = ["rigid", "tracks/soft.toml"]\n')
    cases = load_sweep(sweep_file).expand()
    assert cases[1].params["track_structure"] == str(track.resolve())
    assert cases[1].columns["track_structure"] == "tracks/soft.toml"
    track.write_text(text.replace("stiffness = 150e6", "stiffness = 100e6"))
    again = load_sweep(sweep_file).expand()
    assert again[1].key != cases[1].key and again[0].key == cases[0].key
