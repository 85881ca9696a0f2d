"""Equipment as a vibration source: a unit's own harmonic force as a deterministic line.

Independent routes: the spectral route's line (batched solve of the dynamic stiffness, the
closed-form weightings) against the covariance route's (state-space frequency response, the
weightings' realisations); a pure line against the classic single-frequency Sperling value; a
zero amplitude against the vehicle without the keys, bit for bit.
"""

import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rail_mbs.errors import VehicleFileError
from rail_mbs.linear.equipment import unit_psd
from rail_mbs.linear.covariance import harmonic_line_variances, weighted_variance
from rail_mbs.linear.modal import linear_modes, linear_relaxations
from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import harmonic_lines, pem_psd
from rail_mbs.mbs.analysis import compare_with_pem
from rail_mbs.mbs.simulation import simulate
from rail_mbs.mbs.sources import harmonic_amplitude
from rail_mbs.ride.indices import (
    band_rms_from_psd, line_weighted_variance, ride_indices, sperling_from_sigma,
    sperling_weighting, welch_psd,
)
from rail_mbs.studies.isolation import isolation_study, three_element_damping
from rail_mbs.studies.linear import ride_report
from rail_mbs.scenario import Scenario
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.units import kmh
from rail_mbs.vehicle.definition import Vehicle

POINTS = ("centre", "leading", "trailing")
MODEL = "crh-trailer-3-equipment"


@pytest.fixture(scope="module")
def spectrum():
    return load_spectrum("german-high")


def with_source(name=MODEL, amplitude=150.0, frequency=25.0, unit="converter_front"):
    return Vehicle.load(name).with_overrides({
        f"equipment.{unit}.excitation_amplitude": amplitude,
        f"equipment.{unit}.excitation_frequency": frequency})


def test_the_shipped_car_carries_the_converter_source():
    for name in (MODEL, "crh-trailer-flexible-3-equipment"):
        unit = Vehicle.load(name).unit("converter_front")
        assert (unit.excitation_amplitude, unit.excitation_frequency) == (150.0, 25.0)


@pytest.mark.parametrize("name", [MODEL, "crh-trailer-flexible-3-equipment"])
@pytest.mark.parametrize("frequency", [3.0, 9.0, 25.0])
@pytest.mark.parametrize("weighting", ["sperling", "wb"])
def test_spectral_line_equals_the_covariance_line(name, frequency, weighting):
    model = LinearModel.from_vehicle(with_source(name, 2000.0, frequency))
    (line,) = harmonic_lines(model)
    state_space = harmonic_line_variances(model, weighting, POINTS)
    for point in POINTS:
        spectral = line_weighted_variance([(line.frequency_hz, line.amplitude[point])],
                                          weighting)
        assert spectral > 0
        assert spectral == pytest.approx(state_space[point], rel=1e-3)


def test_a_dominant_line_gives_the_same_ride_index_by_both_routes(spectrum):
    # 20 kN at 9 Hz: the line outweighs the random part, so the totals test the line term
    vehicle = with_source(amplitude=2.0e4, frequency=9.0)
    model = LinearModel.from_vehicle(vehicle)
    doc = ride_report(vehicle, spectrum, [350.0])
    bare = ride_report(Vehicle.load(MODEL).with_overrides(
        {"equipment.converter_front.excitation_amplitude": 0.0}), spectrum, [350.0])
    for point in POINTS:
        assert doc["sperling"][point][0] > bare["sperling"][point][0] + 0.1
        assert doc["sperling"][point][0] == pytest.approx(doc["sperling_covariance"][point][0],
                                                          rel=1e-3)
    wb = weighted_variance(model, spectrum, kmh(350.0), weighting="wb", outputs=POINTS)
    for point in POINTS:
        assert doc["wb_rms_m_s2"][point][0] == pytest.approx(wb.weighted_rms[point], rel=1e-3)
    assert doc["excitation"] == {"converter_front": {"amplitude_n": 2.0e4, "frequency_hz": 9.0}}


def test_zero_amplitude_gives_todays_numbers_exactly(spectrum):
    plain = Vehicle.load(MODEL)
    data = plain.to_dict()
    for unit in data["equipment"]:
        unit.pop("excitation_amplitude", None)
        unit.pop("excitation_frequency", None)
    without = Vehicle.from_dict(data, origin="test.toml")
    zero = with_source(amplitude=0.0)
    a, b = (ride_report(v, spectrum, [250.0, 350.0]) for v in (zero, without))
    a.pop("vehicle"), b.pop("vehicle")     # the name says the override
    assert a == b
    a = pem_psd(LinearModel.from_vehicle(zero), spectrum, 350.0)
    b = pem_psd(LinearModel.from_vehicle(without), spectrum, 350.0)
    assert a.lines == b.lines == ()
    for name in a.outputs:
        assert np.array_equal(a[name], b[name])
    assert without.digest != plain.digest      # the keys, when given, are part of the file


def test_a_pure_line_gives_the_classic_single_frequency_values():
    f = np.linspace(0.1, 40.0, 800)
    amplitude, f_line = 0.2, 4.0            # m/s^2 on a 5 s window line
    r = ride_indices(psd=np.zeros_like(f), f_hz=f, lines=[(f_line, amplitude)])
    classic = (100 * amplitude * sperling_weighting(f_line)) ** 0.3
    assert r.sperling == pytest.approx(classic, rel=1e-12)
    assert r.sperling_lines == pytest.approx(classic, rel=1e-12)   # the line's own bin
    assert r.sperling == pytest.approx(sperling_from_sigma(amplitude * sperling_weighting(
        f_line) / math.sqrt(2)), rel=1e-12)
    assert r.nmv_z == pytest.approx(6 * r.wb_rms)


def test_band_rms_counts_the_line_in_its_band(spectrum):
    result = pem_psd(LinearModel.from_vehicle(with_source(amplitude=5.0e3)), spectrum, 350.0)
    (line,) = result.lines
    random_part = np.sqrt(max(result.band_rms("centre", 20.0, 30.0) ** 2
                              - 0.5 * line.amplitude["centre"] ** 2, 0.0))
    plain = pem_psd(LinearModel.from_vehicle(with_source(amplitude=0.0)), spectrum, 350.0)
    assert random_part == pytest.approx(plain.band_rms("centre", 20.0, 30.0), rel=1e-9)
    assert result.band_rms("centre", 1.0, 20.0) == plain.band_rms("centre", 1.0, 20.0)


@pytest.mark.parametrize("keys, words", [
    ({"excitation_amplitude": 150.0, "excitation_frequency": 55.0},
     ["excitation_frequency = 55.0", "analysed range 0-40 Hz"]),
    ({"excitation_amplitude": 150.0}, ["excitation_amplitude (N) and excitation_frequency"]),
    ({"excitation_amplitude": -1.0, "excitation_frequency": 25.0},
     ["excitation_amplitude = -1.0", "must not be negative"]),
    ({"excitation_amplitude": 1.0, "excitation_frequency": 0.0},
     ["excitation_frequency = 0.0", "must be positive"]),
])
def test_bad_excitations_are_named(keys, words):
    data = Vehicle.load(MODEL).to_dict()
    unit = data["equipment"][1]
    unit.pop("excitation_amplitude")
    unit.pop("excitation_frequency")
    unit.update(keys)
    with pytest.raises(VehicleFileError) as info:
        Vehicle.from_dict(data, origin="bad.toml")
    for word in words:
        assert word in str(info.value)
    assert "bad.toml" in str(info.value) and "equipment.converter_front" in str(info.value)


def test_the_range_is_exit_2_from_the_command_line(tmp_path):
    text = (Path(Vehicle.load(MODEL).path).read_text()
            .replace("excitation_frequency = 25.0", "excitation_frequency = 45.0"))
    path = tmp_path / "loud.toml"
    path.write_text(text)
    run = subprocess.run([sys.executable, "-m", "rail_mbs", "ride", "--model", str(path),
                          "--speeds", "300"], capture_output=True, text=True)
    assert run.returncode == 2
    assert "analysed range 0-40 Hz" in run.stderr and "Traceback" not in run.stderr


@pytest.mark.slow
def test_psd_writes_the_line_beside_the_psd(tmp_path):
    run = subprocess.run([sys.executable, "-m", "rail_mbs", "psd", "--model", MODEL,
                          "--speed", "300", "--out", str(tmp_path)], capture_output=True,
                         text=True)
    assert run.returncode == 0, run.stderr
    rows = (tmp_path / "psd_lines.csv").read_text().splitlines()
    assert rows[0].startswith("source,frequency_hz,bounce,pitch,centre")
    assert rows[1].startswith("converter_front,25,")


# ------------------------------------------------------------------ the three-element mount
def three_element(k2, c2, c=0.0, unit="converter_front"):
    return Vehicle.load(MODEL).with_overrides({
        f"equipment.{unit}.isolator": "three-element",
        f"equipment.{unit}.damping_per_support": c,
        f"equipment.{unit}.series_stiffness_per_support": k2,
        f"equipment.{unit}.series_damping_per_support": c2})


def ride_numbers(vehicle, spectrum):
    model = LinearModel.from_vehicle(vehicle)
    psd = pem_psd(model, spectrum, 350.0)
    indices = ride_indices(psd=psd["leading"], f_hz=psd.f_hz, lines=psd.line_pairs("leading"))
    covariance = weighted_variance(model, spectrum, kmh(350.0), outputs=("leading",))
    return indices.sperling, covariance.sperling["leading"]


def test_a_rigid_series_spring_is_the_spring_damper(spectrum):
    c2 = 12064.0
    spring_damper = Vehicle.load(MODEL).with_overrides(
        {"equipment.converter_front.damping_per_support": c2})
    stiff = three_element(1.0e10, c2)
    for got, want in zip(ride_numbers(stiff, spectrum), ride_numbers(spring_damper, spectrum)):
        assert got == pytest.approx(want, rel=1e-5)
    f = np.linspace(0.5, 40.0, 60)
    a = LinearModel.from_vehicle(stiff).dynamic_stiffness(f)
    b = LinearModel.from_vehicle(spring_damper).dynamic_stiffness(f)
    assert np.abs(a - b).max() <= 1e-4 * np.abs(b).max()

    # the two converters' modes are near-degenerate (their names may mix): compare frequencies
    got = sorted(m.natural_frequency_hz for m in linear_modes(stiff))
    want = sorted(m.natural_frequency_hz for m in linear_modes(spring_damper))
    assert got == pytest.approx(want, rel=1e-4)


def test_a_vanishing_series_damper_leaves_the_spring(spectrum):
    spring = Vehicle.load(MODEL).with_overrides(
        {"equipment.converter_front.damping_per_support": 0.0})
    loose = three_element(3.0e6, 1.0e-3)
    for got, want in zip(ride_numbers(loose, spectrum), ride_numbers(spring, spectrum)):
        assert got == pytest.approx(want, rel=1e-6)


def test_three_element_state_space_equals_its_complex_stiffness(spectrum):
    model = LinearModel.from_vehicle(three_element(3.0e6, 2.0e4, c=2000.0))
    assert model.n_states == 2 * model.n_dof + 2
    f = np.linspace(0.1, 40.0, 200)
    solve, modal = model.receptance(f, "solve"), model.receptance(f, "modal")
    assert np.abs(solve - modal).max() <= 1e-9 * np.abs(solve).max()
    spectral, covariance = ride_numbers(three_element(3.0e6, 2.0e4, c=2000.0), spectrum)
    assert spectral == pytest.approx(covariance, rel=1e-3)


def test_relaxations_are_real_eigenvalues_named_by_unit():

    k2, c2 = 3.0e6, 2.0e4
    vehicle = three_element(k2, c2)
    found = linear_relaxations(vehicle)
    assert [r.name for r in found] == ["converter_front relaxation"] * 2
    assert {r.support for r in found} == {"converter_front front", "converter_front rear"}
    # a series node on a nearly still body relaxes at about (k2/c2) k/(k + k2) ... k2/c2
    assert all(0.3 * k2 / c2 < -r.eigenvalue < 3 * k2 / c2 for r in found)
    assert not any("relaxation" in m.name for m in linear_modes(vehicle))


@pytest.mark.parametrize("keys, words", [
    ({"isolator": "three-element"}, ["series_stiffness_per_support is missing"]),
    ({"series_damping_per_support": 10.0}, ["only for isolator = 'three-element'"]),
])
def test_three_element_keys_go_together(keys, words):
    data = Vehicle.load(MODEL).to_dict()
    data["equipment"][1].update(keys)
    with pytest.raises(VehicleFileError) as info:
        Vehicle.from_dict(data, origin="bad.toml")
    assert all(word in str(info.value) for word in words)


# ------------------------------------------------------------------ frequency responses
def test_single_wheel_transmissibility_at_rest_is_the_lever_ratio():
    vehicle = Vehicle.load(MODEL)
    lb = vehicle.car_body.bogie_half_spacing
    model = LinearModel.from_vehicle(vehicle, points=(-12.0, 3.5, 11.0))
    frf = model.frf([0.0])
    xs = (0.0, lb, -lb, -12.0, 3.5, 11.0)
    T = frf.wheel_transmissibility[0].real                     # (points, 4)
    assert np.abs(frf.wheel_transmissibility[0].imag).max() == 0.0
    for i, x in enumerate(xs):
        front, rear = 0.5 * (0.5 + x / (2 * lb)), 0.5 * (0.5 - x / (2 * lb))
        assert T[i] == pytest.approx([front, front, rear, rear], abs=1e-12)
        assert T[i].sum() == pytest.approx(1.0, abs=1e-12)     # the whole vehicle lifted
    for unit, force in frf.force_transmissibility.items():
        assert force[0] == pytest.approx(1.0, abs=1e-12)        # all of it, at rest


def test_accelerance_of_one_unit_on_a_very_heavy_body_is_the_two_dof():

    base = Vehicle.load("crh-trailer")
    unit = base.absorber
    model = LinearModel.from_vehicle(base)
    M = model.M.copy()
    big = 1.0e8                               # the body barely moves: a free mass
    M[0, 0], M[1, 1] = big, big * 100.0
    heavy = dataclasses.replace(model, M=M)
    f = np.linspace(2.0, 40.0, 39)
    w = 2 * np.pi * f
    frf = heavy.frf(f)
    k, c, m = 2 * unit.stiffness_per_support, 2 * unit.damping_per_support, unit.mass
    for i, wi in enumerate(w):
        mount = k + 1j * wi * c
        dynamic = np.array([[mount - wi ** 2 * m, -mount], [-mount, mount - wi ** 2 * big]])
        z_unit, z_body = np.linalg.solve(dynamic, [1.0, 0.0])
        assert frf.accelerance["absorber"][i, 0] == pytest.approx(-wi ** 2 * z_body, rel=1e-3)
        assert frf.force_transmissibility["absorber"][i] == pytest.approx(
            mount / (mount - wi ** 2 * m), rel=1e-3)


@pytest.mark.parametrize("name", [MODEL, "crh-trailer-flexible-3-equipment"])
def test_track_transmissibility_squared_times_the_track_is_the_pem_psd(name, spectrum):
    model = LinearModel.from_vehicle(Vehicle.load(name))
    f = np.geomspace(0.2, 40.0, 300)
    frf = model.frf(f, 300.0)
    psd = pem_psd(model, spectrum, 300.0, f)
    s_z = spectrum.temporal_psd(f, kmh(300.0))
    for i, point in enumerate(frf.points):
        want = psd[point]
        got = np.abs(frf.track_transmissibility[:, i]) ** 2 * (2 * np.pi * f) ** 4 * s_z
        assert np.abs(got - want).max() <= 1e-9 * want.max()


@pytest.mark.slow
def test_frf_command_writes_csv_png_and_json(tmp_path):
    run = subprocess.run([sys.executable, "-m", "rail_mbs", "frf", "--model", MODEL,
                          "--speed", "350", "--out", str(tmp_path), "--json"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr

    doc = json.loads(run.stdout)
    front = doc["units"]["converter_front"]
    assert front["excitation"] == {"amplitude_n": 150.0, "frequency_hz": 25.0}
    assert front["force_transmissibility_at_excitation"] < 1.0     # 25 Hz > sqrt 2 x 8 Hz
    header = (tmp_path / "frf.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "frequency_hz"
    for column in ("accelerance_converter_front_centre_m_s2_per_n",
                   "force_transmissibility_converter_front", "wheel_transmissibility_centre_w1",
                   "track_transmissibility_trailing"):
        assert column in header
    assert (tmp_path / "frf.png").stat().st_size > 0


# ------------------------------------------------------------------ the isolation study
def test_isolation_study_compares_three_mounts_at_one_load():

    study = isolation_study()
    d = study.designs
    assert set(d) == {"spring-damper", "HSLDS (linearised)", "three-element"}
    assert d["three-element"]["static_sag_m"] == d["spring-damper"]["static_sag_m"]
    # a fixed-base unit: T(25 Hz) of the 8 Hz, 10 % mount is sqrt(1 + (2 zeta r)^2)/|1 - r^2 +
    # 2 i zeta r| ~ 0.134; the car body's own motion changes it by a few per cent at most
    r, zeta = 25.0 / 8.0, 0.1
    fixed = abs((1 + 2j * zeta * r) / (1 - r ** 2 + 2j * zeta * r))
    assert d["spring-damper"]["force_transmissibility_at_excitation"] == pytest.approx(
        fixed, rel=0.05)
    assert d["HSLDS (linearised)"]["transmitted_force_amplitude_n"] < \
        d["spring-damper"]["transmitted_force_amplitude_n"]
    for entry in d.values():
        assert entry["transmitted_force_amplitude_n"] == pytest.approx(
            150.0 * entry["force_transmissibility_at_excitation"], rel=1e-12)
    # the chosen c2 is the least peak: a factor 2 either way peaks higher
    m, k = 2400.0, 3.0319e6
    c2 = three_element_damping(m, k, 2 * k)
    f = np.geomspace(0.5, 80.0, 3000)
    w = 2 * np.pi * f

    def peak(c):
        dyn = 2 * (k + 2 * k * 1j * w * c / (2 * k + 1j * w * c))
        return np.abs(dyn / (dyn - w ** 2 * m)).max()
    assert peak(c2) < min(peak(c2 / 2), peak(2 * c2))


# ------------------------------------------------------------------ the Exudyn model
def _steady_state_matches_the_accelerance(vehicle, amplitude, frequency):
    """Exudyn on level track, the unit's force alone: the steady amplitude at each car-body
    point within 2 % of |accelerance| F (the car body's own modes, < 1.5 Hz and 15-30 %
    damped, have died out after 4 s). Returns the run and the FRF."""
    result = simulate(vehicle, Scenario(spectrum="none", duration_s=8.0, dt_s=0.0005),
                      quiet=True)
    keep = result.time_s >= 4.0
    frf = LinearModel.from_vehicle(vehicle).frf([frequency])
    for i, point in enumerate(POINTS):
        got = harmonic_amplitude(result.time_s[keep],
                                 result.signals[f"car_body_acc_{point}"][keep], frequency)
        assert got == pytest.approx(abs(frf.accelerance["converter_front"][0, i]) * amplitude,
                                    rel=0.02)
    return result, frf


@pytest.mark.parametrize("amplitude, frequency", [(2000.0, 9.0), (150.0, 25.0)])
def test_exudyn_steady_state_is_the_linear_harmonic_response(amplitude, frequency):
    vehicle = with_source(amplitude=amplitude, frequency=frequency)
    result, frf = _steady_state_matches_the_accelerance(vehicle, amplitude, frequency)
    summary = result.summary(discard_s=4.0)
    assert summary["excitation"] == {"converter_front": {"amplitude_n": amplitude,
                                                         "frequency_hz": frequency}}
    assert summary["transmitted_force_amplitude_n"]["converter_front"] == pytest.approx(
        abs(frf.force_transmissibility["converter_front"][0]) * amplitude, rel=0.02)


def test_a_run_without_a_source_has_no_excitation_keys():
    result = simulate(Vehicle.load("crh-trailer"), Scenario(spectrum="none", duration_s=0.5),
                      quiet=True)
    summary = result.summary()
    assert "excitation" not in summary and "transmitted_force_amplitude_n" not in summary


THREE_ELEMENT = {"equipment.converter_front.isolator": "three-element",
                 "equipment.converter_front.damping_per_support": 2000.0,
                 "equipment.converter_front.series_stiffness_per_support": 6.0e6,
                 "equipment.converter_front.series_damping_per_support": 5.0e4}


@pytest.mark.parametrize("frequency", [9.0, 25.0])
def test_exudyn_three_element_mount_is_its_complex_stiffness(frequency):
    # the series node of the multibody model against k + i w c + k2 i w c2/(k2 + i w c2)
    vehicle = with_source(amplitude=2000.0, frequency=frequency).with_overrides(THREE_ELEMENT)
    result, frf = _steady_state_matches_the_accelerance(vehicle, 2000.0, frequency)
    assert result.summary(discard_s=4.0)["transmitted_force_amplitude_n"][
        "converter_front"] == pytest.approx(
        abs(frf.force_transmissibility["converter_front"][0]) * 2000.0, rel=0.02)


@pytest.mark.slow      # two 120 s multibody runs on a random track (about a minute)
def test_exudyn_band_rms_with_a_three_element_mount_matches_pem():
    vehicle = Vehicle.load(MODEL).with_overrides(THREE_ELEMENT)
    scenario = Scenario(speed_kmh=350.0, duration_s=120.0, seed=4)
    result = simulate(vehicle, scenario, quiet=True)
    comparison = compare_with_pem(result=result)
    plain = compare_with_pem(result=simulate(Vehicle.load(MODEL), scenario, quiet=True))
    for output in POINTS:
        for band, ratio in comparison.ratios[output].items():
            assert 0.75 <= ratio <= 1.25, (output, band, ratio)
            # the same track under both cars: the realisation's scatter cancels
            assert ratio == pytest.approx(plain.ratios[output][band], rel=0.05)
    # the unit's own bounce, where the mount acts, 3-20 Hz (below its 25 Hz line)
    discard = result.default_discard_s()
    f, welch = welch_psd(result.signals["converter_front_acc_z"], result.fs_hz,
                         segment_s=20.0, discard_s=discard)
    pem = unit_psd(LinearModel.from_vehicle(vehicle), load_spectrum("german-high"), 350.0)
    got = band_rms_from_psd(f, welch, 3.0, 20.0)
    want = band_rms_from_psd(pem.f_hz, pem["converter_front_acc_z"], 3.0, 20.0)
    assert got == pytest.approx(want, rel=0.05)
