"""The Exudyn multibody model: builder, statics, linearisation, runs, studies, CLI.

Headless; each test takes a few seconds at most (runs of 20–80 s simulated at 1 ms).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import scipy.signal

from rail_mbs.ride import indices as ride
from rail_mbs.vehicle.elements import Attachment, Body, SpringDamper
from rail_mbs.errors import SimulationDivergedError, SnapThroughError
from rail_mbs.mbs.build import build_exudyn_system, build_exudyn_vehicle
from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.modal import modal_analysis
from rail_mbs.ride.psd import CSV_HEADER
from rail_mbs.mbs.simulation import integrate_model, simulate
from rail_mbs.scenario import Scenario
from rail_mbs.vehicle.definition import GRAVITY, Vehicle

SUMMARY_KEYS = ("simulated_time_s", "wall_time_s", "time_step_s", "steps", "speed_kmh",
                "isolator", "rms_acceleration", "sperling")


class HarmonicInputs:
    """Stand-in for rail_mbs.track.profile.WheelInputs: z_w = Z sin(ωt) under every wheel."""

    def __init__(self, amplitude_m, frequency_hz, n_wheels):
        self.amplitude, self.omega, self.n = amplitude_m, 2 * math.pi * frequency_hz, n_wheels

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)[:, None] * np.ones(self.n)
        return (self.amplitude * np.sin(self.omega * t),
                self.amplitude * self.omega * np.cos(self.omega * t))

    def evaluate_scalar(self, t):
        z, zd = self.evaluate([t])
        return tuple(z[0]), tuple(zd[0])


class CubicMount:
    """Stand-in mount: F(u) = W + k (u − u0) − k3 (u − u0)³ (softening for k3 > 0)."""

    def __init__(self, load_n, k, u0=0.02, k3=0.0, wrong_equilibrium_m=0.0):
        self.load, self.k, self.u0, self.k3 = load_n, k, u0, k3
        self.wrong = wrong_equilibrium_m

    def force_law(self, u):
        d = u - self.u0
        return self.load + d * (self.k - self.k3 * d * d)

    def tangent_stiffness(self, u):
        d = u - self.u0
        return self.k - 3.0 * self.k3 * d * d

    def static_equilibrium(self, load_n):
        return self.u0 + self.wrong


# ------------------------------------------------------------------------------ single DOF
def test_single_dof_base_excitation_matches_closed_form_steady_state():
    """A body on two spring-dampers to driven wheel points (the vehicle's own construction)."""
    m, k, c = 1000.0, 1.0e5, 2.0e3       # per element; the body sees 2k, 2c in bounce
    a = 1.0
    body = [Body("car_body", m, 800.0, 0.0, 1.0)]
    elements = [SpringDamper(f"spring {i}", "primary", Attachment("car_body", x),
                             Attachment(wheel=i), k, c) for i, x in enumerate((a, -a))]
    f, Z = 1.5, 2e-3
    with build_exudyn_system(body, elements) as model:
        q = model.solve_static()
        # static sag under gravity: m g / (2k)
        assert q[model.coordinate_indices()[0]] == pytest.approx(-m * GRAVITY / (2 * k), rel=1e-9)
        run = integrate_model(model, HarmonicInputs(Z, f, 2), duration_s=10.0, dt_s=1e-3)
    assert not run.failure
    t, acc = run.time_s, run.signals["car_body_acc_centre"]
    keep = t >= 5.0                        # transient (decay time ~0.5 s) gone
    w = 2 * math.pi * f
    basis = np.column_stack([np.cos(w * t[keep]), np.sin(w * t[keep])])
    (p, s), *_ = np.linalg.lstsq(basis, acc[keep], rcond=None)
    measured = complex(s, p)               # acc ≈ Im(measured e^{iωt}) with z_w = Im(Z e^{iωt})
    H = (2 * k + 1j * w * 2 * c) / (2 * k - m * w ** 2 + 1j * w * 2 * c)
    expected = -w ** 2 * H * Z
    assert abs(measured) == pytest.approx(abs(expected), rel=2e-3)
    assert np.angle(measured / expected) == pytest.approx(0.0, abs=5e-3)
    # pitch is not excited by in-phase wheels
    assert np.max(np.abs(run.signals["car_body_acc_pitch"][keep])) < 1e-9 * abs(expected)


def test_vehicle_on_a_harmonic_track_matches_the_linear_frequency_response(vehicle):
    """Two track harmonics through the real wheel inputs (lags d_i/V) vs the closed form
    -w^2 c (K - w^2 M + i w C)^-1 (K_w + i w C_w) e^{-i w t_i}: lags, input route, signs."""
    from rail_mbs.linear.pem import kmh
    from rail_mbs.mbs.simulation import OUTPUT_SIGNALS
    from rail_mbs.track.profile import TrackProfile, WheelInputs

    speed = kmh(300.0)
    harmonics = ((1.1, 2e-3), (6.3, 2e-4))          # (Hz, m): car body and bogie range
    dx = 0.02
    x = np.arange(0.0, speed * 20.0 + 30.0, dx)
    z = sum(a * np.sin(2 * math.pi * f / speed * x) for f, a in harmonics)
    slope = sum(a * 2 * math.pi * f / speed * np.cos(2 * math.pi * f / speed * x)
                for f, a in harmonics)
    inputs = WheelInputs(TrackProfile(x, z, slope, dx), vehicle, speed)
    with build_exudyn_vehicle(vehicle, "linear") as model:
        model.solve_static()
        run = integrate_model(model, inputs, duration_s=20.0, dt_s=1e-3)
    assert not run.failure
    lin = LinearModel.from_vehicle(vehicle)
    lags = np.asarray(vehicle.wheel_lags_m) / speed
    t = run.time_s
    keep = t >= 10.0               # transients gone (slowest decay: absorber, zeta w ~ 0.6/s)
    basis = np.column_stack([g(2 * math.pi * f * t[keep]) for f, _ in harmonics
                             for g in (np.cos, np.sin)])
    expected = []
    for f, amplitude in harmonics:
        w = 2 * math.pi * f
        H = lin.receptance([f])[0] @ np.exp(-1j * w * lags)      # DOF response per metre
        expected.append(-w ** 2 * amplitude * (lin.output_rows() @ H))
    for i, output in enumerate(("bounce", "pitch", "centre", "leading", "trailing")):
        coef, *_ = np.linalg.lstsq(basis, run.signals[OUTPUT_SIGNALS[output]][keep], rcond=None)
        for j, (f, _) in enumerate(harmonics):
            ratio = complex(coef[2 * j + 1], coef[2 * j]) / expected[j][i]
            assert abs(ratio) == pytest.approx(1.0, abs=2e-3), (output, f)
            assert np.angle(ratio) == pytest.approx(0.0, abs=3e-3), (output, f)


# ------------------------------------------------------------------------------ linearisation
@pytest.mark.parametrize("absorber", [True, False])
def test_linearised_matrices_and_eigenvalues_equal_linear_model(vehicle, absorber):
    v = vehicle if absorber else vehicle.without_absorber()
    lin = LinearModel.from_vehicle(v)
    with build_exudyn_vehicle(v, "linear", with_sensors=False) as model:
        q = model.solve_static()
        idx = model.coordinate_indices()
        M, C, K = model.linearized_matrices()
        eig = model.complex_eigenvalues()
    # static sag under gravity (theta = -phi) = the linear model's K^-1 F_g
    sag = q[idx] * np.array([1.0, -1.0] * (len(idx) // 2))
    gravity = np.zeros(lin.n_dof)
    gravity[0::2] = -GRAVITY * np.diag(lin.M)[0::2]
    np.testing.assert_allclose(sag, np.linalg.solve(lin.K, gravity), rtol=0,
                               atol=1e-9 * np.max(np.abs(sag)))
    for got, want in ((M, lin.M), (C, lin.C), (K, lin.K)):
        assert np.max(np.abs(got - want)) <= 1e-3 * np.max(np.abs(want))
    # off-diagonal coupling signs (theta = -phi mapping): car body pitch vs leading bogie
    assert np.sign(K[1, 2]) == np.sign(lin.K[1, 2]) != 0
    want = np.linalg.eigvals(lin.state_space()[0])
    want = np.sort_complex(want[want.imag > 0])
    got = np.sort_complex(eig[eig.imag > 0])
    assert got.size == want.size
    assert np.max(np.abs(got - want) / np.abs(want)) < 1e-3


def test_exudyn_modes_named_like_linear_modes(vehicle):
    from rail_mbs.mbs.analysis import compare_modes, exudyn_modes

    lin = LinearModel.from_vehicle(vehicle)
    linear = modal_analysis(lin.M, lin.C, lin.K, lin.dofs)
    modes = exudyn_modes(vehicle, isolator="hslds")
    assert sorted(m.name for m in modes) == sorted(m.name for m in linear)
    rows = compare_modes(vehicle, "linear")
    assert len(rows) == len(linear)
    for row in rows:
        assert row["name"] == row["exudyn_name"]
        assert abs(row["frequency_difference_percent"]) < 0.1
        assert abs(row["damping_difference_percent"]) < 0.1


# ------------------------------------------------------------------------------ statics
def test_hslds_mounts_settle_at_the_isolator_modules_equilibrium(vehicle):
    ab = vehicle.absorber
    with build_exudyn_vehicle(vehicle, "hslds", with_sensors=False) as model:
        model.solve_static()
        supports = model.supports
        design = model.design
        M, C, K = model.linearized_matrices()
    # Exudyn's tangent of the compiled force law at the settled point: the linear model's K
    lin = LinearModel.from_vehicle(vehicle)
    for got, want in ((M, lin.M), (C, lin.C), (K, lin.K)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6 * np.max(np.abs(want)))
    load_per_mount = ab.mass * GRAVITY / ab.mounts
    u_eq = design.isolator.static_equilibrium(load_per_mount)
    assert len(supports) == 2
    for s in supports:
        assert s.kind == "hslds" and s.mounts == ab.mounts // 2
        assert s.static_deflection_m == pytest.approx(u_eq, abs=1e-8)
        # the support's tangent equals the vehicle file's k_e (so linear == HSLDS when small)
        assert s.tangent_stiffness_n_per_m == pytest.approx(ab.stiffness_per_side, rel=1e-6)
    # far less sag than the linear isolator of the same stiffness
    assert u_eq < 0.1 * load_per_mount * (ab.mounts // 2) / ab.stiffness_per_side


def test_negative_tangent_or_wrong_equilibrium_is_a_snap_through_error(vehicle):
    load = vehicle.absorber.mass * GRAVITY / vehicle.absorber.mounts
    with pytest.raises(SnapThroughError, match="not positive"):
        simulate(vehicle, Scenario(duration_s=1.0),
                 isolator_model=CubicMount(load, k=-23500.0))
    with pytest.raises(SnapThroughError, match="not at their static equilibrium"):
        simulate(vehicle, Scenario(duration_s=1.0),
                 isolator_model=CubicMount(load, k=23500.0, wrong_equilibrium_m=3e-3))


# ------------------------------------------------------------------------------ runs
def test_short_run_matches_pem_in_band_rms(vehicle):
    from rail_mbs.mbs.analysis import compare_with_pem

    comparison = compare_with_pem(vehicle, Scenario(speed_kmh=350.0, duration_s=80.0, seed=3),
                                  isolator="linear")
    for output in ("centre", "leading", "trailing"):
        for band, ratio in comparison.ratios[output].items():
            assert 0.75 <= ratio <= 1.25, (output, band, ratio)
    doc = comparison.to_json()
    assert doc["ratios"]["centre"]["0.3-3 Hz"] == comparison.ratios["centre"]["0.3-3 Hz"]


def test_hslds_run_matches_pem_and_stays_near_linear_isolators(vehicle):
    from rail_mbs.mbs.analysis import compare_with_pem

    scenario = Scenario(speed_kmh=350.0, duration_s=60.0, seed=5)
    hslds = simulate(vehicle, scenario, isolator="hslds")
    comparison = compare_with_pem(vehicle, result=hslds)
    assert 0.75 <= comparison.ratios["centre"]["0.3-3 Hz"] <= 1.25
    assert hslds.isolator == "hslds" and hslds.design is not None
    motion = hslds.isolator_motion()
    assert len(motion) == 2 and all(m["amplitude_m"] > 0 for m in motion)
    assert {"working_range_used", "left_loaded_branch"} <= set(motion[0])


@pytest.mark.slow
def test_hslds_run_equals_solve_ivp_of_the_same_equations(vehicle):
    """Exudyn (compiled full-travel force law, generalized-alpha) vs scipy RK45 on the
    small-angle ODEs (rail_mbs.mbs.ode_reference) at x4, where both mounts strike both stops:
    the same to integration error, far closer than the linear-isolator vehicle is."""
    from rail_mbs.isolator.design import design_hslds_mounts
    from rail_mbs.mbs.ode_reference import solve_ivp_reference

    scenario = Scenario(speed_kmh=350.0, duration_s=2.0, seed=1, fade_in_m=20.0, scale=4.0)
    exudyn = simulate(vehicle, scenario, isolator="hslds")
    reference = solve_ivp_reference(vehicle, scenario, isolator="hslds")
    linear = simulate(vehicle, scenario, isolator="linear")
    assert reference.time_s.size == exudyn.time_s.size
    stops = design_hslds_mounts(vehicle).isolator.stops
    for side in ("front", "rear"):     # the run tests the stop law: both stops are struck
        u = reference.signals[f"isolator_{side}_deflection"]
        assert u.min() < stops.rebound_deflection_m and u.max() > stops.bump_deflection_m
    for name in ("car_body_acc_centre", "car_body_acc_pitch", "car_body_acc_leading",
                 "car_body_acc_trailing", "isolator_front_deflection",
                 "isolator_rear_deflection"):
        want = reference.signals[name]
        scale = np.std(want)
        error = np.sqrt(np.mean((exudyn.signals[name] - want) ** 2)) / scale
        # stop strikes are short, stiff events: 1 ms steps resolve them to a few 1e-3
        assert error < (5e-3 if name.startswith("car_body") else 1e-3), (name, error)
        if name.startswith("car_body") and "pitch" not in name:   # the force law matters here
            assert np.sqrt(np.mean((linear.signals[name] - want) ** 2)) / scale > 4 * error


@pytest.mark.slow
def test_same_seed_identical_and_symbolic_equals_python_user_function(vehicle):
    scenario = Scenario(duration_s=20.0, seed=7)
    first = simulate(vehicle, scenario, isolator="hslds")
    again = simulate(vehicle, scenario, isolator="hslds")
    python = simulate(vehicle, scenario, isolator="hslds", user_function="python")
    other = simulate(vehicle, Scenario(duration_s=20.0, seed=8), isolator="hslds")
    for name, values in first.signals.items():
        np.testing.assert_array_equal(values, again.signals[name])
        np.testing.assert_allclose(values, python.signals[name], rtol=1e-9,
                                   atol=1e-12 * max(np.max(np.abs(values)), 1e-30))
    assert not np.array_equal(first.signals["car_body_acc_centre"],
                              other.signals["car_body_acc_centre"])
    assert first.steps == 20000 and first.time_s.size == 20001


def test_diverging_run_reports_time_and_keeps_partial_history(vehicle):
    load = vehicle.absorber.mass * GRAVITY / vehicle.absorber.mounts
    # stable at equilibrium, but the softening cubic turns negative 5 mm away: the absorber
    # is thrown out of its potential well by the track and runs away
    mount = CubicMount(load, k=23500.0, k3=23500.0 / (3 * 0.005 ** 2))
    with pytest.raises(SimulationDivergedError, match=r"diverged at t = [0-9.]+ s") as info:
        simulate(vehicle, Scenario(duration_s=30.0), isolator_model=mount)
    exc = info.value
    assert 0.5 < exc.time_s < 30.0
    partial = exc.partial_result
    assert not partial.completed and partial.failure
    assert 0 < partial.time_s[-1] <= exc.time_s
    assert np.all(np.isfinite(partial.signals["car_body_acc_centre"]))


def test_result_save_and_welch_outputs(vehicle, tmp_path):
    result = simulate(vehicle.without_absorber(), Scenario(duration_s=30.0))
    assert result.isolator == "none"
    result.save(tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in SUMMARY_KEYS:
        assert key in summary
    assert set(summary["sperling"]) == {"centre", "leading", "trailing"}
    with np.load(tmp_path / "history.npz") as history:
        assert "time_s" in history and "car_body_acc_leading" in history
        # GB/T 5599-2019 Annex E lines of the saved record give the summary's value
        gbt, _ = ride.sperling_gbt5599_from_time_history(
            history["car_body_acc_trailing"], result.fs_hz, discard_s=summary["discard_s"])
        assert summary["sperling_gbt5599"]["trailing"] == pytest.approx(gbt, rel=1e-12)
        assert "absorber_z" not in history
    header = (tmp_path / "psd.csv").read_text().splitlines()[0]
    assert header == ",".join(CSV_HEADER)
    psd = result.welch(discard_s=5.0, segment_s=10.0)
    assert psd.f_hz[1] == pytest.approx(0.1)
    f, ref = scipy.signal.welch(result.signals["car_body_acc_leading"][5000:], fs=1000.0,
                                window="hann", nperseg=10000)
    np.testing.assert_allclose(psd["leading"], ref, rtol=1e-10)
    # sign convention: pitch nose-down positive, point acceleration z'' - x theta'' (the body
    # sensors are exact rigid-body kinematics: they differ by O(phi^2) terms only)
    lb = vehicle.car_body.bogie_half_spacing
    s = result.signals
    np.testing.assert_allclose(
        s["car_body_acc_pitch"], (s["car_body_acc_trailing"] - s["car_body_acc_leading"]) / (2 * lb),
        rtol=0, atol=1e-5 * np.max(np.abs(s["car_body_acc_pitch"])))
    np.testing.assert_allclose(s["car_body_acc_bounce"], s["car_body_acc_centre"], atol=1e-12)


def test_sweep_engine_case(vehicle):
    from rail_mbs.mbs.simulation import WHEEL_RAIL_METRICS
    from rail_mbs.sweep.exudyn_engine import METRICS, UNIT_METRICS, evaluate_case
    from rail_mbs.sweep.engines import flatten_metrics

    out = flatten_metrics(evaluate_case({"speed_kmh": 300.0, "duration": 25.0,
                                          "isolator": "hslds", "seed": 1}))
    # the fixed metrics, and per unit (the short form's one unit, "absorber") its own
    assert set(METRICS) | {f"equipment.absorber.{q}" for q in UNIT_METRICS} == set(out)
    from rail_mbs.mbs.track_forces import TRACK_FORCE_METRICS

    wheel_rail = set(WHEEL_RAIL_METRICS) | set(TRACK_FORCE_METRICS)   # null: no wheelset bodies
    assert all(math.isfinite(v) for k, v in out.items() if k not in wheel_rail)
    assert all(math.isnan(out[k]) for k in wheel_rail)
    with pytest.raises(Exception, match="did you mean 'duration'"):
        evaluate_case({"speed_kmh": 300.0, "duraton": 25.0})


# ------------------------------------------------------------------------------ CLI
@pytest.mark.slow
def test_cli_simulate_writes_contract_files(run_cli, tmp_path):
    out = tmp_path / "run"
    status, stdout, err = run_cli("simulate", "--speed", 350, "--duration", 30, "--isolator",
                                  "hslds", "--seed", 2, "--out", out, "--quiet")
    assert status == 0, err
    assert stdout == "" and err == ""        # --quiet: no progress bar, no summary line
    summary = json.loads((out / "summary.json").read_text())
    for key in SUMMARY_KEYS:
        assert key in summary, key
    assert summary["isolator"] == "hslds" and summary["seed"] == 2
    assert summary["time_step_s"] == 1e-3 and summary["steps"] == 30000
    for point in ("centre", "leading", "trailing"):
        assert summary["rms_acceleration"][point] > 0
        assert 1.0 < summary["sperling"][point] < 4.0
    assert (out / "psd.csv").read_text().splitlines()[0] == ",".join(CSV_HEADER)
    assert (out / "history.npz").is_file()


@pytest.mark.slow
def test_cli_scenario_file_and_flag_override(run_cli, tmp_path):
    scenario = tmp_path / "s.toml"
    scenario.write_text('speed = 250.0\nduration = 25.0\nseed = 4\nabsorber = false\n'
                        'scale = 0.5\n')
    out = tmp_path / "run"
    status, _, err = run_cli("simulate", "--scenario", scenario, "--seed", 9, "--out", out,
                             "--quiet")
    assert status == 0, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["speed_kmh"] == 250.0 and summary["simulated_time_s"] == 25.0
    assert summary["seed"] == 9           # the flag wins over the file
    assert summary["scale"] == 0.5 and summary["isolator"] == "none"


def test_cli_diverging_run_exits_1_and_keeps_partial_results(run_cli, tmp_path):
    # a track 100x too rough throws the bodies metres off their equilibrium within 0.5 s
    status, _, err = run_cli("simulate", "--speed", 350, "--duration", 5, "--scale", 100,
                             "--out", tmp_path, "--quiet")
    assert status == 1 and len(err.strip().splitlines()) == 1
    assert "diverged at t = 0.5 s" in err and "partial results in" in err
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["completed"] is False and "static equilibrium" in summary["failure"]
    with np.load(tmp_path / "history.npz") as history:
        assert 0.4 < history["time_s"][-1] <= 0.5 + 1e-9
        assert np.all(np.isfinite(history["car_body_acc_centre"]))


def test_cli_modes_exudyn_engine_same_json_as_linear(run_cli):
    status, linear, err = run_cli("modes", "--json")
    assert status == 0, err
    status, exudyn, err = run_cli("modes", "--engine", "exudyn", "--isolator", "linear", "--json")
    assert status == 0, err
    linear, exudyn = json.loads(linear), json.loads(exudyn)
    assert set(linear) == set(exudyn)
    assert [set(m) for m in exudyn["modes"]] == [set(m) for m in linear["modes"]]
    by_name = {m["name"]: m for m in exudyn["modes"]}   # the two bogie pitch modes coincide
    assert len(by_name) == len(linear["modes"])
    for b in linear["modes"]:
        a = by_name[b["name"]]
        assert a["frequency_hz"] == pytest.approx(b["frequency_hz"], rel=1e-5)
        assert a["damping_ratio"] == pytest.approx(b["damping_ratio"], rel=1e-5)


def test_cli_bad_options_exit_2_with_one_line(run_cli, tmp_path):
    status, _, err = run_cli("simulate", "--speed", -3, "--out", tmp_path)
    assert status == 2 and len(err.strip().splitlines()) == 1
    status, _, err = run_cli("simulate", "--out", tmp_path)
    assert status == 2 and "speed" in err and len(err.strip().splitlines()) == 1
    bad = tmp_path / "bad.toml"
    bad.write_text("sped = 300\n")
    status, _, err = run_cli("simulate", "--scenario", bad, "--out", tmp_path)
    assert status == 2 and "did you mean 'speed'" in err
    assert len(err.strip().splitlines()) == 1
    status, _, err = run_cli("simulate", "--speed", 300, "--dt", 0.5, "--out", tmp_path)
    assert status == 2 and "at most" in err


@pytest.mark.slow
def test_cli_compare_writes_ratios_and_figure(run_cli, tmp_path):
    status, _, err = run_cli("compare", "--speed", 350, "--duration", 42, "--no-absorber",
                             "--out", tmp_path, "--quiet")
    assert status == 0, err
    doc = json.loads((tmp_path / "comparison.json").read_text())
    assert set(doc["ratios"]) == {"bounce", "pitch", "centre", "leading", "trailing"}
    assert 0.7 < doc["ratios"]["centre"]["0.3-3 Hz"] < 1.3
    assert (tmp_path / "comparison.png").stat().st_size > 10_000


# ------------------------------------------------------------------------------ studies
@pytest.mark.slow
def test_equipment_stiffness_study_finds_the_minimum_and_plots(tmp_path):
    from rail_mbs.io import save_figure
    from rail_mbs.linear.model import LinearModel
    from rail_mbs.linear.pem import pem_psd
    from rail_mbs.studies import equipment_stiffness_study
    from rail_mbs.track.spectra import load_spectrum

    grid = np.geomspace(8e3, 8e4, 9)
    study = equipment_stiffness_study("linear", stiffness_per_mount=grid, progress=False)
    assert grid[0] < study.optimum_per_mount < grid[-1]
    assert study.optimum_criterion <= min(study.criterion) + 1e-12
    assert study.optimum_criterion < study.no_absorber_criterion
    # independently: the PEM of the vehicle with 2 mounts of the optimum stiffness per support
    vehicle = Vehicle.load().with_overrides(
        {"absorber.stiffness_per_side": 2 * study.optimum_per_mount})
    psd = pem_psd(LinearModel.from_vehicle(vehicle), load_spectrum("german-high"), 350.0)
    assert psd.band_rms("bounce", 0.3, 3.0) == pytest.approx(study.optimum_criterion, rel=1e-9)
    # and the optimum is a minimum: 10 % either side is worse
    for factor in (0.9, 1.1):
        other = pem_psd(LinearModel.from_vehicle(Vehicle.load().with_overrides(
            {"absorber.stiffness_per_side": 2 * factor * study.optimum_per_mount})),
            load_spectrum("german-high"), 350.0)
        assert other.band_rms("bounce", 0.3, 3.0) > study.optimum_criterion
    assert study.to_json()["optimum_stiffness_n_per_m"] == study.optimum_per_mount
    assert save_figure(study.plot(), tmp_path / "fig16.png").stat().st_size > 10_000

@pytest.mark.slow
def test_amplitude_study_linear_scales_exactly_and_hslds_departs(vehicle, tmp_path):
    from rail_mbs.studies.amplitude import amplitude_study
    from rail_mbs.io import save_figure

    study = amplitude_study(scales=(0.5, 4.0), model=vehicle, duration_s=25.0)
    low = [lin["band_rms"]["centre"]["0.3-3 Hz"] for lin in study.linear]
    assert low[1] / low[0] == pytest.approx(8.0, rel=1e-6)     # linear: RMS ∝ scale
    ratio = study.ratio("centre", (0.3, 3.0))
    assert ratio[0] == pytest.approx(1.0, abs=0.01)
    assert abs(ratio[1] - 1.0) > abs(ratio[0] - 1.0)
    amplitude = study.isolator_amplitude()
    # the tangent rises away from equilibrium and the stops hold the travel: it grows less
    # than the input
    assert 2.0 * amplitude[0] < amplitude[1] < 0.9 * 8.0 * amplitude[0]
    assert study.working_range_used()[1] > 1.0
    # x0.5 stays well inside the stops; x4 strikes them, and the stiff stops (1000x the
    # tangent at equilibrium) hold every mount within 5 mm past a stop's clearance
    u_eq = study.hslds[0]["isolators"][0]["static_deflection_m"]
    assert amplitude[0] < 0.8 * u_eq
    assert study.left_loaded_branch() == [False, False]     # the law holds everywhere
    contact, force = study.stop_contact_fraction(), study.stop_force_max_n()
    assert contact[0] == 0.0 and 0.0 < contact[1] < 0.2
    assert force[1] > 10 * force[0]
    stops = study.hslds[1]["isolators"][0]
    for support in study.hslds[1]["isolators"]:
        u_r = 0.0
        u_b = support["static_deflection_m"] + 0.035        # working range 30 mm + 5 mm margin
        assert u_r - 0.005 <= support["min_deflection_m"] < u_r
        assert u_b < support["max_deflection_m"] <= u_b + 0.005
    assert stops["travel_max_m"] == stops["amplitude_m"]
    assert save_figure(study.plot(), tmp_path / "amplitude.png").stat().st_size > 10_000
