"""Equipment as a vibration source: a unit's own harmonic force as a deterministic line.

Independent routes: the spectral route's line (batched solve of the dynamic stiffness, the
closed-form weightings) against the covariance route's (state-space frequency response, the
weightings' realisations); a pure line against the classic single-frequency Sperling value; a
zero amplitude against the vehicle without the keys, bit for bit.
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rail_mbs.errors import VehicleFileError
from rail_mbs.linear.covariance import harmonic_line_variances, weighted_variance
from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import harmonic_lines, pem_psd
from rail_mbs.ride.indices import (
    line_weighted_variance, ride_indices, sperling_from_sigma, sperling_weighting,
)
from rail_mbs.studies.linear import ride_report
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
    assert r.sperling_cubic == pytest.approx(classic, rel=1e-12)   # the line's own bin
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


def test_psd_writes_the_line_beside_the_psd(tmp_path):
    run = subprocess.run([sys.executable, "-m", "rail_mbs", "psd", "--model", MODEL,
                          "--speed", "300", "--out", str(tmp_path)], capture_output=True,
                         text=True)
    assert run.returncode == 0, run.stderr
    rows = (tmp_path / "psd_lines.csv").read_text().splitlines()
    assert rows[0].startswith("source,frequency_hz,bounce,pitch,centre")
    assert rows[1].startswith("converter_front,25,")
