"""Flexible car body: free-free beam modes against closed forms and a finite-element beam, the
rigid limit, the coupled modes, PEM / covariance / extra floor points on the flexible model."""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import linalg

from rail_mbs.errors import InputError, VehicleFileError
from rail_mbs.linear.covariance import sperling_covariance
from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import pem_psd
from rail_mbs.mbs.analysis import exudyn_modes
from rail_mbs.mbs.build import build_exudyn_system, build_exudyn_vehicle, solver_settings
from rail_mbs.mbs.ode_reference import solve_ivp_reference
from rail_mbs.mbs.simulation import Scenario, simulate
from rail_mbs.ride.psd import read_psd_csv
from rail_mbs.linear.modal import linear_modes
from rail_mbs.studies.linear import ride_vs_speed
from rail_mbs.sweep.linear_engine import evaluate_case
from rail_mbs.studies import bending_frequency_study, equipment_frequency_study
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import GRAVITY, Vehicle
from rail_mbs.vehicle.elements import (Attachment, BeamBending, Body, SpringDamper, bodies,
                                       free_free_beta_l)

L, EI, M_B = 25.0, 4.8e9, 39000.0


@pytest.fixture(scope="module")
def flexible():
    return Vehicle.load("crh-trailer-flexible")


@pytest.fixture(scope="module")
def spectrum():
    return load_spectrum("german-high")


def _fe_beam_frequencies(n_elements=40):
    """Free-free Euler-Bernoulli beam by Hermite cubic finite elements (consistent mass)."""
    h, mu = L / n_elements, M_B / L
    k = EI / h ** 3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                                [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    m = mu * h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                 [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    n = 2 * (n_elements + 1)
    K, M = np.zeros((n, n)), np.zeros((n, n))
    for e in range(n_elements):
        K[2 * e:2 * e + 4, 2 * e:2 * e + 4] += k
        M[2 * e:2 * e + 4, 2 * e:2 * e + 4] += m
    w2 = linalg.eigh(K, M, eigvals_only=True)
    return np.sqrt(np.clip(w2[2:5], 0, None)) / (2 * np.pi)   # skip the two rigid modes


def test_free_free_roots_and_frequencies_match_the_closed_form():
    assert [free_free_beta_l(k) for k in (1, 2, 3)] == pytest.approx(
        [4.73004, 7.85320, 10.99561], abs=1e-5)
    for k in (1, 2, 3, 8):
        x = free_free_beta_l(k)
        assert math.cos(x) * math.cosh(x) == pytest.approx(1.0, abs=1e-9 * math.cosh(x))
    beam = BeamBending(L, M_B, EI, 0.02, 3)
    f = beam.natural_frequencies_hz()
    closed = [b ** 2 / (2 * np.pi * L ** 2) * np.sqrt(EI * L / M_B)
              for b in (4.73004, 7.85320, 10.99561)]
    assert f == pytest.approx(closed, rel=1e-5)
    assert f[0] == pytest.approx(10.0, abs=0.01)          # the shipped body: 10.0 Hz
    assert f == pytest.approx(_fe_beam_frequencies(), rel=2e-4)   # an independent route


def test_mode_shapes_are_normalised_orthogonal_and_shaped_as_stated():
    beam = BeamBending(L, M_B, EI, 0.02, 6)
    x = np.linspace(-L / 2, L / 2, 100001)
    phi = beam.shapes(x)
    gram = np.trapezoid(phi[:, None, :] * phi[None, :, :], x, axis=-1)
    assert gram == pytest.approx(L * np.eye(6), abs=1e-6 * L)     # int phi^2 = L, orthogonal
    assert np.trapezoid(phi, x) == pytest.approx(np.zeros(6), abs=1e-6)        # to bounce
    assert np.trapezoid(phi * x, x) == pytest.approx(np.zeros(6), abs=1e-5)    # to pitch
    assert phi[:, 0] == pytest.approx(2.0) and np.abs(phi[:, -1]) == pytest.approx(2.0)
    first = phi[0]
    assert first[50000] == pytest.approx(-1.216, abs=1e-3)
    nodes = x[:-1][np.sign(first[:-1]) != np.sign(first[1:])] / L + 0.5
    assert nodes == pytest.approx([0.224, 0.776], abs=1e-3)


def test_vehicle_keys_are_validated_with_file_and_key(tmp_path, flexible):
    text = Path(flexible.path).read_text()
    cases = [
        ("length = 25.0 ", "length = -1.0 ", "car_body.length = -1.0: must be positive"),
        ("bending_modes = 3 ", "bending_modes = 11 ", "car_body.bending_modes = 11: must be an "
                                                      "integer from 0"),
        ("bending_modes = 3 ", "bending_modes = 1.5 ", "must be an integer"),
        ("bending_damping_ratio = 0.02 ", "bending_damping_ratio = 1.5 ", "0 <= zeta < 1"),
        ("bending_stiffness = 4.8e9 ", "", "car_body.bending_stiffness is missing"),
        ("length = 25.0 ", "length = 12.0 ", "car_body.bogie_half_spacing = 8.9 lies beyond"),
        ("bending_stifness", "bending_stifness", "did you mean 'bending_stiffness'"),
    ]
    for old, new, message in cases:
        if old == "bending_stifness":
            bad = text.replace("bending_stiffness =", "bending_stifness =")
        else:
            assert old in text
            bad = text.replace(old, new)
        path = tmp_path / "v.toml"
        path.write_text(bad)
        with pytest.raises(VehicleFileError) as err:
            Vehicle.load(path)
        assert str(path) in str(err.value) and message in str(err.value)


def test_rigid_vehicle_is_unchanged_bit_for_bit(vehicle, flexible):
    """bending_modes = 0 (default or explicit, with length and EI given) is the rigid body."""
    rigid = LinearModel.from_vehicle(vehicle)
    zero = LinearModel.from_vehicle(flexible.with_overrides({"car_body.bending_modes": 0}))
    assert zero.dofs == rigid.dofs and len(rigid.dofs) == 8
    for name in ("M", "C", "K", "K_w", "C_w"):
        assert np.array_equal(getattr(zero, name), getattr(rigid, name))
    assert np.array_equal(zero.output_rows(), rigid.output_rows())
    assert "bending_modes" not in vehicle.to_dict()["car_body"]
    assert Vehicle.from_dict(flexible.to_dict()).car_body == flexible.car_body


def _beyond_the_file_range(vehicle, bending_stiffness):
    """The vehicle with an EI no vehicle file may hold (its first bending far above 60 Hz):
    built directly, for the rigid limit of the mathematics."""
    with pytest.raises(InputError, match="car_body.bending_stiffness"):
        vehicle.with_overrides({"car_body.bending_stiffness": bending_stiffness})
    body = dataclasses.replace(vehicle.car_body, bending_stiffness=bending_stiffness)
    return dataclasses.replace(vehicle, car_body=body)


def test_infinitely_stiff_body_reproduces_the_rigid_sperling_index(vehicle, flexible, spectrum):
    stiff = _beyond_the_file_range(flexible, 1e17)
    rigid = ride_vs_speed(vehicle, spectrum, [250.0, 350.0])
    limit = ride_vs_speed(stiff, spectrum, [250.0, 350.0])
    soft = ride_vs_speed(flexible, spectrum, [350.0])
    for point in ("centre", "leading", "trailing"):
        assert limit.sperling[point] == pytest.approx(rigid.sperling[point], abs=1e-6)
    assert soft.sperling["centre"][0] > rigid.sperling["centre"][1] + 0.1  # bending matters


def test_coupled_modes_are_named_and_the_bending_mode_is_near_free_free(flexible):
    modes = linear_modes(flexible)
    names = [m.name for m in modes]
    for ordinal in ("first", "second", "third"):
        assert sum(n == f"car body {ordinal} bending" for n in names) == 1
    assert len(modes) == 11
    first = next(m for m in modes if m.name == "car body first bending")
    # the suspensions stiffen the free-free mode only slightly; modal damping 0.02 plus the
    # secondary and absorber dampers acting through the shapes
    assert 9.9 < first.frequency_hz < 10.3 and 0.02 < first.damping_ratio < 0.05
    rigid_names = {m.name for m in linear_modes(Vehicle.load())}
    assert rigid_names <= set(names)


def test_pem_equals_h_s_in_h_hermitian_on_the_flexible_body(flexible, spectrum):
    model = LinearModel.from_vehicle(flexible, points=(3.5, -12.5))
    f = np.array([0.7, 4.0, 9.9, 10.2, 27.5])
    V = 350 / 3.6
    result = pem_psd(model, spectrum, 350.0, f)
    lags = np.asarray(flexible.wheel_lags_m) / V
    rows = model.output_rows()
    for i, fi in enumerate(f):
        w = 2 * np.pi * fi
        S_in = (2 * np.pi / V) * spectrum.S_omega(w / V) * np.exp(
            -1j * w * (lags[:, None] - lags[None, :]))
        H = np.linalg.solve(model.K - w ** 2 * model.M + 1j * w * model.C,
                            model.K_w + 1j * w * model.C_w)
        Ha = -w ** 2 * rows @ H
        S_out = np.real(np.diag(Ha @ S_in @ Ha.conj().T))
        for j, name in enumerate(model.outputs):
            assert result[name][i] == pytest.approx(S_out[j], rel=1e-9)
    assert model.outputs[5:] == ("floor_x+3.5", "floor_x-12.5")


def test_floor_points_carry_the_bending(flexible, spectrum):
    lb = flexible.car_body.bogie_half_spacing
    model = LinearModel.from_vehicle(flexible, points=(0.0, lb, -lb))
    r = pem_psd(model, spectrum, 300.0)
    assert np.array_equal(r["floor_x+0"], r["centre"])
    assert np.array_equal(r["floor_x+8.9"], r["leading"])
    assert np.array_equal(r["floor_x-8.9"], r["trailing"])
    # on the flexible body the centre is not the rigid bounce: near 10 Hz bending dominates
    band = (r.f_hz > 9) & (r.f_hz < 11)
    assert r["centre"][band].max() > 3 * r["bounce"][band].max()
    with pytest.raises(InputError, match="beyond the car body's end"):
        LinearModel.from_vehicle(flexible, points=(13.0,))


def test_covariance_route_agrees_with_the_spectral_route(flexible, spectrum):
    model = LinearModel.from_vehicle(flexible, points=(4.0,))
    spectral = ride_vs_speed(flexible, spectrum, [300.0], floor_points=(4.0,))
    cov = sperling_covariance(model, spectrum, 300 / 3.6,
                              outputs=("centre", "leading", "trailing", "floor_x+4"))
    for point, value in cov.sperling.items():
        assert value == pytest.approx(spectral.sperling[point][0], abs=1e-3)


@pytest.mark.slow
def test_cli_modes_psd_and_ride_accept_the_flexible_model(run_cli, tmp_path):
    status, out, _ = run_cli("modes", "--model", "crh-trailer-flexible", "--json")
    assert status == 0
    assert any("bending" in m["name"] for m in json.loads(out)["modes"])
    status, _, _ = run_cli("psd", "--model", "crh-trailer-flexible", "--speed", "300",
                           "--points=-3.5,6", "--out", tmp_path)
    assert status == 0
    psd = read_psd_csv(tmp_path / "psd.csv")
    assert list(psd.psd) == ["bounce", "pitch", "centre", "leading", "trailing",
                             "floor_x-3.5", "floor_x+6"]
    status, out, _ = run_cli("ride", "--model", "crh-trailer-flexible", "--speeds", "300",
                             "--points", "6", "--json")
    doc = json.loads(out)
    assert status == 0 and set(doc["sperling"]) == {"centre", "leading", "trailing", "floor_x+6"}
    assert set(doc["sperling_covariance"]) == set(doc["sperling"])
    status, _, err = run_cli("ride", "--model", "crh-trailer-flexible", "--points", "20")
    assert status == 2 and "floor point x = 20 m" in err and len(err.strip().splitlines()) == 1


def test_bending_body_in_the_element_list(flexible):
    car = bodies(flexible)[0]
    assert car.n_bending == 3 and car.bending.length_m == 25.0
    assert bodies(Vehicle.load())[0].bending is None


# ------------------------------------------------------------------------------ Exudyn engine
def _ancf_first_bending_hz(length, mass, bending_stiffness, half_spacing, stiffness,
                           n_elements=10):
    """First bending frequency of an ANCF cable beam (ObjectANCFCable2D) on two springs."""
    import exudyn as exu
    from exudyn import itemInterface as ii

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    h = length / n_elements
    nodes = [mbs.AddNode(ii.NodePoint2DSlope1(referenceCoordinates=[-length / 2 + i * h, 2.0,
                                                                     1.0, 0.0]))
             for i in range(n_elements + 1)]
    # axial stiffness: first axial mode ~200 Hz, far above the bending modes compared
    cables = [mbs.AddObject(ii.ObjectANCFCable2D(
        nodeNumbers=[nodes[i], nodes[i + 1]], length=h, massPerLength=mass / length,
        bendingStiffness=bending_stiffness, axialStiffness=1.56e11)) for i in range(n_elements)]
    ground = mbs.AddObject(ii.ObjectGround())
    for x in (half_spacing, -half_spacing):
        xi = x + length / 2
        e = min(int(xi // h), n_elements - 1)
        beam_point = mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=cables[e],
                                                         localPosition=[xi - e * h, 0.0, 0.0]))
        ground_point = mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=ground,
                                                           localPosition=[x, 0.0, 0.0]))
        mbs.AddObject(ii.CartesianSpringDamper(markerNumbers=[ground_point, beam_point],
                                               stiffness=[0.0, stiffness, 0.0],
                                               damping=[0.0, 0.0, 0.0], offset=[0.0, 2.0, 0.0]))
    mbs.Assemble()
    values, _ = mbs.ComputeODE2Eigenvalues(solver_settings(), useAbsoluteValues=True)
    sc.Reset()
    f = np.sort(np.sqrt(np.abs(np.asarray(values))) / (2 * np.pi))
    return float(f[f > 2.0][0])     # above the rigid bounce and pitch on the springs


def test_modal_body_in_exudyn_matches_an_ancf_beam():
    lb, k = 8.9, 384e3
    beam = BeamBending(L, M_B, EI, 0.0, 3)
    # the uniform beam's own pitch inertia m L^2/12, as the ANCF beam has
    body = [Body("car_body", M_B, M_B * L * L / 12, 0.0, 2.0, beam)]
    springs = [SpringDamper(f"spring {i}", "secondary", Attachment("car_body", x),
                            Attachment(wheel=i), k, 0.0) for i, x in enumerate((lb, -lb))]
    with build_exudyn_system(body, springs, with_sensors=False) as model:
        values = model.complex_eigenvalues()
    f_modal = np.sort(values.imag[values.imag > 0]) / (2 * np.pi)
    f_modal = f_modal[f_modal > 2.0][0]
    f_ancf = _ancf_first_bending_hz(L, M_B, EI, lb, k)
    assert f_modal == pytest.approx(f_ancf, rel=0.01)
    assert f_modal == pytest.approx(10.0, abs=0.05)   # the free-free mode, slightly stiffened


def test_exudyn_modes_of_the_flexible_vehicle_agree_with_the_linear_engine(flexible):
    linear = linear_modes(flexible)
    exudyn = exudyn_modes(flexible)
    assert sorted(m.name for m in exudyn) == sorted(m.name for m in linear)
    for mode in linear:
        other = min((m for m in exudyn if m.name == mode.name),
                    key=lambda m: abs(m.frequency_hz - mode.frequency_hz))
        assert other.frequency_hz == pytest.approx(mode.frequency_hz, rel=1e-6)
        assert other.damping_ratio == pytest.approx(mode.damping_ratio, rel=1e-6)


def test_cli_modes_exudyn_engine_lists_the_bending_modes(run_cli):
    status, out, err = run_cli("modes", "--model", "crh-trailer-flexible", "--engine", "exudyn",
                               "--json")
    assert status == 0, err
    names = [m["name"] for m in json.loads(out)["modes"]]
    assert "car body first bending" in names and sum("bending" in n for n in names) == 3


def test_static_bending_and_hslds_mounts_on_the_flexible_body(flexible):
    with build_exudyn_vehicle(flexible, "hslds", with_sensors=False) as model:
        model.solve_static()
        assert all(abs(s.static_deflection_m - s.design_deflection_m) < 1e-6
                   for s in model.supports)
    # linear isolators: Exudyn's static state equals K^-1 F_g of the linear model, including
    # the bending the equipment's weight causes at its supports
    lin = LinearModel.from_vehicle(flexible)
    gravity = np.zeros(lin.n_dof)
    for dof, body in (("z_b", "car_body"), ("z_t1", "bogie_1"), ("z_t2", "bogie_2"),
                      ("z_e", "absorber")):
        gravity[lin.dofs.index(dof)] = -GRAVITY * next(b.mass for b in lin.body_list
                                                       if b.name == body)
    expected = np.linalg.solve(lin.K, gravity)
    with build_exudyn_vehicle(flexible, "linear", with_sensors=False) as model:
        q_static = model.solve_static()
        Z = np.linalg.lstsq(model.dof_transform(), q_static, rcond=None)[0]
    i = lin.dofs.index("q_b1")
    assert abs(expected[i]) > 1e-4
    assert Z == pytest.approx(expected, rel=1e-6, abs=1e-9)


def test_stiff_flexible_body_runs_like_the_rigid_body_in_exudyn(vehicle, flexible):
    scenario = Scenario(speed_kmh=300.0, duration_s=6.0, seed=1)
    rigid = simulate(vehicle, scenario, isolator="linear")
    stiff = simulate(_beyond_the_file_range(flexible, 1e15), scenario, isolator="linear")
    for name in ("centre", "leading", "trailing", "bounce", "pitch"):
        a, b = (r.signals[f"car_body_acc_{name}"][1000:] for r in (rigid, stiff))
        assert np.sqrt(np.mean((a - b) ** 2)) < 1e-4 * np.sqrt(np.mean(a ** 2)), name


@pytest.mark.slow
def test_exudyn_welch_matches_pem_on_the_flexible_body(flexible):
    result = simulate(flexible, Scenario(speed_kmh=350.0, duration_s=40.0, seed=2),
                      isolator="linear")
    welch = result.welch(segment_s=10.0)
    pem = pem_psd(LinearModel.from_vehicle(flexible), load_spectrum("german-high"), 350.0)
    for output in ("centre", "leading", "trailing"):
        ratio = welch.band_rms(output, 5.0, 15.0) / pem.band_rms(output, 5.0, 15.0)
        assert 0.9 <= ratio <= 1.1, (output, ratio)
    # the bending mode is what the centre sees between 5 and 15 Hz
    assert welch.band_rms("centre", 5.0, 15.0) > 2 * welch.band_rms("bounce", 5.0, 15.0)


@pytest.mark.slow
def test_simulate_compare_and_sweep_accept_the_flexible_model_with_the_same_keys(run_cli,
                                                                                tmp_path):
    summaries = {}
    for model in ("crh-trailer", "crh-trailer-flexible"):
        out = tmp_path / model
        status, _, err = run_cli("simulate", "--model", model, "--speed", 300, "--duration", 8,
                                 "--out", out, "--quiet")
        assert status == 0, err
        summaries[model] = json.loads((out / "summary.json").read_text())
        assert (out / "psd.csv").read_text().splitlines()[0].startswith(
            "frequency_hz,bounce,pitch,centre,leading,trailing")
    rigid, flexible = summaries.values()
    assert set(flexible) == set(rigid)
    assert set(flexible["sperling"]) == set(rigid["sperling"]) == {"centre", "leading",
                                                                    "trailing"}
    status, _, err = run_cli("compare", "--model", "crh-trailer-flexible", "--speed", 300,
                             "--duration", 42, "--out", tmp_path / "cmp", "--quiet")
    assert status == 0, err
    doc = json.loads((tmp_path / "cmp" / "comparison.json").read_text())
    assert set(doc["ratios"]) == {"bounce", "pitch", "centre", "leading", "trailing"}
    case = {"speed_kmh": 300.0}
    assert set(evaluate_case(case | {"model": "crh-trailer-flexible"})) == \
        set(evaluate_case(case))


# ------------------------------------------------------------------------------ studies
def test_bending_frequency_study_has_the_rigid_body_as_its_limit(vehicle, spectrum):
    study = bending_frequency_study(frequencies_hz=(6.0, 10.0, 40.0), progress=False,
                                    workers=1)
    rigid = ride_vs_speed(vehicle, spectrum, [350.0])
    bare = ride_vs_speed(vehicle.without_absorber(), spectrum, [350.0])
    for p in ("centre", "leading", "trailing"):
        assert study.rigid["with_absorber"][p] == pytest.approx(rigid.sperling[p][0], abs=1e-12)
        assert study.rigid["without_absorber"][p] == pytest.approx(bare.sperling[p][0],
                                                                    abs=1e-12)
    centre = study.flexible["with_absorber"]["centre"]
    gap = [abs(w - study.rigid["with_absorber"]["centre"]) for w in centre]
    assert gap[0] > gap[1] > gap[2] and gap[2] < 0.02   # stiffer body -> nearer the rigid one
    assert study.model_frequency_hz == pytest.approx(9.994, abs=1e-3)
    assert "rigid" in study.table_markdown()


def test_equipment_frequency_study_finds_each_body_its_best_suspension(spectrum):
    f_design = math.sqrt(2 * 47e3 / 6000.0) / (2 * math.pi)   # the vehicle file's suspension
    freqs = (0.4, f_design, 1.0, 4.0, 7.0, 10.0, 14.0)
    study = equipment_frequency_study(frequencies_hz=freqs, progress=False, workers=1)
    for body in ("rigid", "flexible"):
        worst = np.max([study.sperling[body][p] for p in ("centre", "leading", "trailing")],
                       axis=0)
        best = max(study.best[body]["sperling"].values())
        assert best <= worst.min() + 1e-3       # the refined optimum is no worse than the grid
        # that grid case rebuilds the vehicle file's own k_e and c_e (same damping ratio)
        assert study.sperling[body]["centre"][1] == pytest.approx(
            study.design[body]["sperling"]["centre"], abs=1e-9)
        assert study.design[body]["frequency_hz"] == pytest.approx(f_design)
    assert study.best["rigid"]["frequency_hz"] < 2.0          # rigid modes: soft suspension
    assert 4.0 < study.best["flexible"]["frequency_hz"] < 14.0  # flexible: the bending absorber


def test_hslds_mounts_and_an_event_on_the_flexible_body_equal_solve_ivp():
    """Exudyn's modal body with HSLDS mounts over a cosine dip against scipy RK45 on the same
    small-angle equations with the bending coordinates (rail_mbs.mbs.ode_reference)."""
    vehicle = Vehicle.load("crh-trailer-flexible")
    scenario = Scenario(speed_kmh=200.0, spectrum="none", duration_s=3.0,
                        events=("cosine:depth=0.01,length=10,at=20",))
    exudyn = simulate(vehicle, scenario, isolator="hslds")
    reference = solve_ivp_reference(vehicle, scenario, isolator="hslds", rtol=1e-8, atol=1e-11)
    for name in ("car_body_acc_centre", "car_body_acc_leading", "car_body_acc_trailing",
                 "car_body_acc_bounce", "isolator_front_deflection"):
        want = reference.signals[name]
        error = np.sqrt(np.mean((exudyn.signals[name] - want) ** 2)) / np.std(want)
        assert error < 5e-3, (name, error)
    # the dip excites the bending: the centre departs from the rigid bounce
    centre, bounce = (reference.signals[f"car_body_acc_{n}"] for n in ("centre", "bounce"))
    assert np.std(centre - bounce) > 0.1 * np.std(bounce)
