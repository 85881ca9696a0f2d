"""Tests of rail_mbs.track.profile and rail_mbs.track.check: synthesis against its spectrum, band limit,
reproducibility, fade-in and slope, measured-profile loading, wheel inputs, and the CLI."""

import csv
import json
import math
import re

import numpy as np
import pytest

from rail_mbs.errors import InputError, ProfileError
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.track.profile import TrackProfile, WheelInputs, load_profile_csv, synthesize_profile
from rail_mbs.track.check import band_ratios, estimate_spatial_psd, plot_check, plot_fig4, rms_check

TWO_PI = 2 * math.pi
L_B, L_W = 8.9, 1.25
WHEELS = [L_B + L_W, L_B - L_W, -L_B + L_W, -L_B - L_W]


@pytest.fixture(scope="module")
def long_profile():
    """50 km of german-high at the default dx (lambda_min/8 = 0.125 m)."""
    return synthesize_profile("german-high", 50_000.0, seed=7)


# -- synthesis matches its spectrum --------------------------------------------------------------

def test_long_profile_matches_spectrum_in_octave_bands_and_rms(long_profile):
    spectrum = load_spectrum("german-high")
    ratios = band_ratios(long_profile, spectrum)
    assert len(ratios) == 9                                    # 500 m ... 1 m
    assert np.all(ratios.reliable)
    assert np.all(np.abs(ratios.ratio - 1) <= 0.20), ratios.ratio
    assert ratios.within(0.20)
    rms = rms_check(long_profile, spectrum)
    assert rms.start_m == pytest.approx(50.0)
    assert abs(rms.ratio - 1) <= 0.05
    assert rms.target_rms_m == pytest.approx(math.sqrt(spectrum.band_variance()))
    # the profile's own RMS is the one reported
    assert rms.rms_m == pytest.approx(float(np.sqrt(np.mean(long_profile.z_m[400:] ** 2))))


def test_band_limited_rms_excludes_out_of_band_content():
    dx = 0.125
    x = np.arange(80_001) * dx                                   # 10 km
    in_band = 2e-3 * np.sin(TWO_PI * x / 20.0)                   # 20 m: inside 1-500 m
    out_of_band = 1e-3 * np.sin(TWO_PI * x / 0.5)                # 0.5 m: outside
    p = TrackProfile(x_m=x, z_m=in_band + out_of_band, dzdx=np.zeros_like(x), dx_m=dx)
    check = rms_check(p, "german-high")
    assert check.rms_m == pytest.approx(math.sqrt(2e-3**2 / 2 + 1e-3**2 / 2), rel=1e-3)
    assert check.band_limited_rms_m == pytest.approx(2e-3 / math.sqrt(2), rel=1e-3)
    assert check.band_limited_ratio == pytest.approx(check.band_limited_rms_m / check.target_rms_m)


@pytest.mark.parametrize("name", ["fra-5", "china-hsr"])
def test_other_spectra_synthesise_to_their_psd(name):
    profile = synthesize_profile(name, 30_000.0, seed=3)
    ratios = band_ratios(profile, name)
    assert np.all(np.abs(ratios.ratio[ratios.reliable] - 1) <= 0.20), ratios.ratio
    assert ratios.reliable.sum() >= len(ratios) - 1
    assert abs(rms_check(profile, name).ratio - 1) <= 0.05


def test_welch_estimate_units_are_rad_per_m(long_profile):
    omega, S = estimate_spatial_psd(long_profile, segment_m=4000.0)
    assert omega[1] - omega[0] == pytest.approx(TWO_PI / 4000.0, rel=1e-3)
    spectrum = load_spectrum("german-high")
    band = (omega > 0.05) & (omega < 2.0)
    # integral of the estimate over a band ≈ target variance there (S in m^2/(rad/m))
    est = np.sum(S[band]) * (omega[1] - omega[0])
    assert est == pytest.approx(spectrum.variance_between(omega[band][0], omega[band][-1]), rel=0.1)


def test_no_content_outside_the_band():
    # 65536 points = one full FFT period: the DFT of the record is the line spectrum itself
    spectrum = load_spectrum("german-high")
    dx = 0.125
    profile = synthesize_profile(spectrum, 65535 * dx, dx_m=dx, seed=11, fade_in_m=0.0)
    assert profile.n_points == 65536
    X = np.fft.rfft(profile.z_m)
    omega = TWO_PI * np.fft.rfftfreq(profile.n_points, d=dx)
    inside = (omega >= spectrum.omega_min) & (omega <= spectrum.omega_max)
    power = np.abs(X) ** 2
    assert power[~inside].max() < 1e-24 * power[inside].max()
    assert np.count_nonzero(power[inside] > 0) == inside.sum()     # every line in band present
    # full period: the variance equals the band variance exactly
    assert np.mean(profile.z_m ** 2) == pytest.approx(spectrum.band_variance(), rel=1e-9)
    # the slope is band limited too
    P_slope = np.abs(np.fft.rfft(profile.dzdx)) ** 2
    assert P_slope[~inside].max() < 1e-24 * P_slope[inside].max()


@pytest.mark.parametrize("name", ["german-high", "fra-5", "china-hsr"])
def test_line_amplitudes_are_sqrt_2_S_dOmega_and_slope_lines_are_omega_times_them(name):
    # docs/theory.md §2: z = sum sqrt(2 S(Omega_k) dOmega) cos(Omega_k x + phi_k). Over one full FFT
    # period (2^16 points) the DFT gives each harmonic's amplitude 2|X_k|/N; the spectrum is
    # evaluated here from the hand formulas, not from the synthesis.
    spectrum = load_spectrum(name)
    dx, n = spectrum.lambda_min_m / 8, 65536
    profile = synthesize_profile(spectrum, (n - 1) * dx, dx_m=dx, seed=11, fade_in_m=0.0)
    omega = TWO_PI * np.fft.rfftfreq(n, d=dx)
    d_omega = omega[1]
    inside = np.flatnonzero((omega >= spectrum.omega_min) & (omega <= spectrum.omega_max))
    interior = inside[1:-1]              # the two end cells are cut by the band limits
    w = omega[interior]
    if spectrum.kind == "german":
        c, r = 0.8246, 0.0206
        S = 1.080e-6 * c**2 / ((w**2 + r**2) * (w**2 + c**2))
    elif spectrum.kind == "fra":
        c = 0.8245
        S = 0.25 * 0.2095e-4 * c**2 / (w**2 * (w**2 + c**2))
    else:
        nu = w / TWO_PI                              # cycles/m; S(n) in mm^2/(1/m)
        A = np.select([nu < 0.0187, nu < 0.0474, nu < 0.1533], [1.0544e-5, 3.5588e-3, 1.9784e-2],
                      3.9488e-4)
        k = np.select([nu < 0.0187, nu < 0.0474, nu < 0.1533], [3.3891, 1.9271, 1.3643], 3.4516)
        S = A * 1e-6 / nu**k / TWO_PI
    amplitude = 2 * np.abs(np.fft.rfft(profile.z_m)[interior]) / n
    # cell integral vs S(Omega_k) dOmega: equal to second order in dOmega (kinks: a bit more)
    np.testing.assert_allclose(amplitude, np.sqrt(2 * S * d_omega), rtol=1e-3)
    slope_amplitude = 2 * np.abs(np.fft.rfft(profile.dzdx)[interior]) / n
    np.testing.assert_allclose(slope_amplitude, w * amplitude, rtol=1e-9)


def test_same_seed_identical_other_seed_different():
    a = synthesize_profile("german-high", 2000.0, seed=5)
    b = synthesize_profile("german-high", 2000.0, seed=5)
    c = synthesize_profile("german-high", 2000.0, seed=6)
    assert np.array_equal(a.z_m, b.z_m) and np.array_equal(a.dzdx, b.dzdx)
    assert a.seed == 5 and a.spectrum_name == "german-high"
    assert not np.allclose(a.z_m, c.z_m)
    assert np.corrcoef(a.z_m[400:], c.z_m[400:])[0, 1] < 0.9


def test_seed_none_records_a_reusable_seed():
    a = synthesize_profile("german-low", 500.0, seed=None)
    assert isinstance(a.seed, int)
    assert np.array_equal(a.z_m, synthesize_profile("german-low", 500.0, seed=a.seed).z_m)


def test_grid_defaults_and_exact_end():
    p = synthesize_profile("china-hsr", 1001.0, seed=0)             # lambda_min = 2 m
    assert p.x_m[0] == 0.0
    assert p.x_m[-1] == pytest.approx(1001.0, abs=1e-9)
    assert p.dx_m <= 2.0 / 8 and p.dx_m == pytest.approx(0.25, rel=1e-3)
    np.testing.assert_allclose(np.diff(p.x_m), p.dx_m, rtol=1e-9)


def test_fade_in_starts_level_and_leaves_the_rest_unchanged():
    faded = synthesize_profile("german-high", 3000.0, seed=2, fade_in_m=50.0)
    raw = synthesize_profile("german-high", 3000.0, seed=2, fade_in_m=0.0)
    assert faded.z_m[0] == 0.0 and faded.dzdx[0] == 0.0
    assert abs(raw.z_m[0]) > 0
    after = faded.x_m >= 50.0
    assert np.array_equal(faded.z_m[after], raw.z_m[after])
    assert np.array_equal(faded.dzdx[after], raw.dzdx[after])
    # inside the fade the profile is w z with w = (1 - cos(pi x / 50)) / 2
    i = 100                                                   # x = 12.5 m
    w = 0.5 * (1 - math.cos(math.pi * faded.x_m[i] / 50.0))
    assert faded.z_m[i] == pytest.approx(w * raw.z_m[i], rel=1e-12)


def test_slope_equals_numerical_derivative_including_fade():
    p = synthesize_profile("german-high", 1500.0, dx_m=1.0 / 64, seed=4)
    numeric = np.gradient(p.z_m, p.dx_m)
    error = numeric[1:-1] - p.dzdx[1:-1]
    assert np.sqrt(np.mean(error ** 2)) < 0.005 * np.sqrt(np.mean(p.dzdx ** 2))
    fade = slice(1, int(50 / p.dx_m))
    assert np.max(np.abs(numeric[fade] - p.dzdx[fade])) < 0.01 * np.max(np.abs(p.dzdx[fade]))


def test_synthesis_input_errors():
    with pytest.raises(ProfileError, match="lambda_min/2"):
        synthesize_profile("german-high", 1000.0, dx_m=0.6)
    with pytest.raises(ProfileError, match="length_m"):
        synthesize_profile("german-high", -5.0)
    with pytest.raises(ProfileError, match="length_m"):
        synthesize_profile("german-high", 0.0)
    with pytest.raises(ProfileError, match="fade_in_m"):
        synthesize_profile("german-high", 30.0)                # default fade 50 m > length
    with pytest.raises(ProfileError, match="seed"):
        synthesize_profile("german-high", 100.0, seed=-1)


def test_short_profile_is_a_window_of_a_long_track():
    # shorter than lambda_max: allowed, and it still carries long-wave content
    p = synthesize_profile("german-high", 200.0, seed=1, fade_in_m=10.0)
    assert p.n_points == 1601
    assert 0.2 < p.rms() / load_spectrum("german-high").band_rms() < 3.0
    assert not np.all(band_ratios(synthesize_profile("german-high", 3000.0, seed=1), "german-high")
                      .reliable)                                        # flagged as too short


# -- TrackProfile ---------------------------------------------------------------------------------

def small_profile():
    x = np.arange(11) * 0.5
    return TrackProfile(x_m=x, z_m=x ** 2, dzdx=2 * x, dx_m=0.5, source="test")


def test_at_interpolates_linearly_and_is_level_before_zero():
    p = small_profile()
    z, s = p.at(np.array([0.25, 1.0, 4.75, -3.0, 5.0]))
    np.testing.assert_allclose(z, [0.125, 1.0, (4.5**2 + 25) / 2, 0.0, 25.0])
    np.testing.assert_allclose(s, [0.5, 2.0, 9.5, 0.0, 10.0])
    assert isinstance(p.at(1.3)[0], float)
    with pytest.raises(ProfileError, match="beyond the end"):
        p.at(5.01)


def test_rms_from_a_start_position():
    p = small_profile()                                  # z = x^2 on 0, 0.5, ..., 5 m
    assert p.rms(4.0) == pytest.approx(math.sqrt((4.0**4 + 4.5**4 + 5.0**4) / 3))
    assert p.rms() == pytest.approx(math.sqrt(np.mean(p.z_m ** 2)))     # no fade-in: all
    with pytest.raises(ProfileError, match="start_m"):
        p.rms(-1.0)                                      # not the tail of the array


def test_scaled_and_bad_grid():
    p = small_profile().scaled(2.0)
    assert p.at(1.0) == (2.0, 4.0)
    with pytest.raises(ProfileError, match="uniform grid"):
        TrackProfile(x_m=[0.0, 1.0, 3.0], z_m=[0, 0, 0], dzdx=[0, 0, 0], dx_m=1.0)


def test_with_fade_in_for_measured_profiles():
    x = np.arange(401) * 0.25
    p = TrackProfile(x_m=x, z_m=np.full(401, 0.003), dzdx=np.zeros(401), dx_m=0.25)
    faded = p.with_fade_in(20.0)
    assert faded.z_m[0] == 0.0 and faded.dzdx[0] == 0.0
    assert faded.z_m[-1] == 0.003
    assert faded.dzdx[40] == pytest.approx(0.003 * 0.5 * math.pi / 20 * math.sin(math.pi * 10 / 20))


# -- CSV round trip and measured profiles ---------------------------------------------------------

def test_csv_round_trip(tmp_path):
    p = synthesize_profile("german-high", 2000.0, seed=9)
    path = p.to_csv(tmp_path / "p.csv")
    with open(path) as fh:
        assert fh.readline().strip() == "x_m,z_m,dzdx"
    q = load_profile_csv(path)
    assert q.n_points == p.n_points and q.dx_m == pytest.approx(p.dx_m, rel=1e-12)
    np.testing.assert_allclose(q.x_m, p.x_m, rtol=0, atol=1e-9)
    np.testing.assert_allclose(q.z_m, p.z_m, rtol=1e-10, atol=1e-15)
    np.testing.assert_allclose(q.dzdx, p.dzdx, rtol=1e-10, atol=1e-15)
    assert "p.csv" in q.source


def test_nonuniform_offset_csv_is_resampled(tmp_path):
    rng = np.random.default_rng(0)
    x = 1000.0 + np.cumsum(rng.uniform(0.05, 0.15, 3000))
    z = 1e-3 * np.sin(TWO_PI * x / 20.0)
    path = tmp_path / "measured.csv"
    with open(path, "w") as fh:
        fh.write("# measured somewhere\nz_m,x_m\n")
        fh.writelines(f"{zi:.12g},{xi:.12g}\n" for xi, zi in zip(x, z))
    p = load_profile_csv(path)
    assert p.x_m[0] == 0.0 and p.length_m == pytest.approx(x[-1] - x[0])
    assert p.dx_m == pytest.approx(0.1, rel=0.05)
    truth = 1e-3 * np.sin(TWO_PI * (p.x_m + x[0]) / 20.0)
    np.testing.assert_allclose(p.z_m, truth, atol=2e-6)
    slope = 1e-3 * TWO_PI / 20 * np.cos(TWO_PI * (p.x_m + x[0]) / 20.0)
    np.testing.assert_allclose(p.dzdx[1:-1], slope[1:-1], atol=5e-6)
    assert "shifted" in p.source


@pytest.mark.parametrize("body, match", [
    ("x_m,z_m\n0,0\n1,0\n3,0\n2,0\n4,0\n", r"line 5: positions must increase strictly"),
    ("x_m,z_m\n0,0\n1,nan\n2,0\n3,0\n", r"line 3: z_m is 'nan'"),
    ("x_m,z_m\n0,0\n1,0\n2,0\n", r"3 data row\(s\); a profile needs at least 4"),
    ("x_m,z_m\n0,0\n1,0\n2,abc\n3,0\n", r"line 4: 'abc' is not a number"),
    ("x_m,z_m\n0,0\n1,0,5\n2,0\n3,0\n", r"line 3: 3 field\(s\), the header has 2"),
    ("x_m,zz_m\n0,0\n1,0\n2,0\n3,0\n", r"unknown column 'zz_m' \(did you mean 'z_m'\?\)"),
    ("x_m,dzdx\n0,0\n1,0\n2,0\n3,0\n", r"missing column 'z_m'"),
    ("0,0\n1,0\n2,0\n3,0\n", r"must be a header"),
    ("# only a comment\n", r"empty file"),
])
def test_bad_csv_gives_profile_error_naming_the_file(tmp_path, body, match):
    path = tmp_path / "bad_profile.csv"
    path.write_text(body)
    with pytest.raises(ProfileError, match=match) as info:
        load_profile_csv(path)
    assert "bad_profile.csv" in str(info.value)


def test_missing_csv_file(tmp_path):
    with pytest.raises(ProfileError, match="cannot read"):
        load_profile_csv(tmp_path / "none.csv")


# -- wheel inputs ---------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def inputs():
    profile = synthesize_profile("german-high", 3000.0, seed=21)
    return WheelInputs(profile, WHEELS, speed_m_s=300 / 3.6)


def test_wheel_lags_are_d_over_v(inputs):
    V = inputs.speed_m_s
    d = np.array([0.0, 2 * L_W, 2 * L_B, 2 * (L_B + L_W)])
    np.testing.assert_allclose(inputs.lags_m, d, atol=1e-12)
    np.testing.assert_allclose(inputs.delays_s, d / V)
    t = np.linspace(1.0, 25.0, 4001)
    z, zdot = inputs.evaluate(t)
    assert z.shape == (4001, 4) and zdot.shape == (4001, 4)
    for i in range(1, 4):
        z1_delayed, zd1_delayed = inputs.evaluate(t - d[i] / V)
        np.testing.assert_allclose(z[:, i], z1_delayed[:, 0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(zdot[:, i], zd1_delayed[:, 0], rtol=0, atol=1e-10)
    assert np.std(z[:, 0] - z[:, 3]) > 0.1 * np.std(z[:, 0])      # they really differ


def test_wheel_inputs_follow_the_profile(inputs):
    t = np.array([0.7, 3.3, 12.0])
    x1 = inputs.speed_m_s * t
    z_ref, s_ref = inputs.profile.at(x1)
    np.testing.assert_allclose(inputs.displacement(t)[:, 0], z_ref, rtol=1e-12)
    np.testing.assert_allclose(inputs.velocity(t)[:, 0], inputs.speed_m_s * s_ref, rtol=1e-12)


def test_trailing_wheels_see_level_track_before_x0(inputs):
    V = inputs.speed_m_s
    t = 0.5 * 2 * (L_B + L_W) / V                     # wheel 4 still before x = 0
    z, zdot = inputs.evaluate(np.array([t]))
    assert z[0, 3] == 0.0 and zdot[0, 3] == 0.0
    assert z[0, 0] != 0.0
    assert inputs.evaluate(np.array([0.0]))[0].tolist() == [[0.0, 0.0, 0.0, 0.0]]


def test_scalar_path_equals_vector_path(inputs):
    t = np.array([0.0, 0.01, 0.3, 5.5, 17.123, inputs.duration_s])
    z, zdot = inputs.evaluate(t)
    for k, tk in enumerate(t):
        zs, zds = inputs.evaluate_scalar(float(tk))
        np.testing.assert_allclose(zs, z[k], rtol=1e-13, atol=1e-18)
        np.testing.assert_allclose(zds, zdot[k], rtol=1e-13, atol=1e-18)
        assert inputs.evaluate_scalar(float(tk)) == (zs, zds)        # cached call


def test_beyond_the_end_names_the_time(inputs):
    assert inputs.duration_s == pytest.approx(inputs.profile.length_m / inputs.speed_m_s)
    with pytest.raises(ProfileError, match=r"t = 40 s is beyond the end"):
        inputs.evaluate(np.array([1.0, 40.0]))
    with pytest.raises(ProfileError, match=r"t = 40 s"):
        inputs.evaluate_scalar(40.0)


def test_scale_start_and_argument_checks(inputs):
    profile = inputs.profile
    scaled = WheelInputs(profile, WHEELS, inputs.speed_m_s, scale=0.5, start_x_m=100.0)
    t = np.array([1.0, 2.0])
    np.testing.assert_allclose(scaled.displacement(t)[:, 0],
                               0.5 * profile.at(100.0 + inputs.speed_m_s * t)[0])
    assert scaled.duration_s == pytest.approx((profile.length_m - 100.0) / inputs.speed_m_s)
    with pytest.raises(InputError, match="front to back"):
        WheelInputs(profile, WHEELS[::-1], 50.0)
    with pytest.raises(InputError, match="speed"):
        WheelInputs(profile, WHEELS, -1.0)


def test_wheel_inputs_accept_a_vehicle(vehicle, inputs):
    w = WheelInputs(inputs.profile, vehicle, inputs.speed_m_s)
    np.testing.assert_allclose(w.wheel_positions_m, vehicle.wheel_positions_m)
    assert w.lags_m[-1] == pytest.approx(2 * (L_B + L_W))


# -- figures ----------------------------------------------------------------------------------

def test_figures_build(long_profile):
    import matplotlib.pyplot as plt

    fig = plot_fig4("german-high", speed_kmh=350)
    assert len(fig.axes) == 2
    assert "350 km/h" in fig.axes[1].get_title()
    plt.close(fig)
    short = synthesize_profile("german-high", 4000.0, seed=1)
    fig = plot_check(short, "german-high")
    assert len(fig.axes) == 2
    plt.close(fig)


# -- CLI --------------------------------------------------------------------------------------

def test_cli_synth_writes_header_and_exits_zero(run_cli, tmp_path):
    out = tmp_path / "track.csv"
    status, stdout, stderr = run_cli("track", "synth", "--spectrum", "german-high", "--length",
                                     "600", "--seed", "3", "--out", out)
    assert status == 0, stderr
    with open(out) as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["x_m", "z_m", "dzdx"]
    assert float(rows[1][0]) == 0.0 and len(rows) == 4802
    ref = synthesize_profile("german-high", 600.0, seed=3)
    assert float(rows[100][1]) == pytest.approx(ref.z_m[99], rel=1e-10)


@pytest.mark.parametrize("argv, match", [
    (["--spectrum", "german-hgh", "--length", "600"], "unknown spectrum 'german-hgh'"),
    (["--length", "-5"], "--length"),
    (["--length", "600", "--dx", "0.7"], "lambda_min/2"),
])
def test_cli_synth_bad_input_exits_2_with_one_line(run_cli, tmp_path, argv, match):
    out = tmp_path / "never.csv"
    status, stdout, stderr = run_cli("track", "synth", *argv, "--out", out)
    assert status == 2
    assert len(stderr.strip().splitlines()) == 1 and match in stderr
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []                       # nothing half-written


@pytest.mark.slow
def test_cli_check_prints_ratios_and_writes_png(run_cli, tmp_path):
    path = synthesize_profile("german-high", 8000.0, seed=1).to_csv(tmp_path / "p.csv")
    status, stdout, stderr = run_cli("track", "check", path, "--spectrum", "german-high",
                                     "--skip", "50")
    assert status == 0, stderr
    assert "est/target" in stdout and "RMS" in stdout
    assert (tmp_path / "p.check.png").stat().st_size > 1000
    rows = [re.match(r"\s*\S+ - \S+\s+\S+ - \S+\s+(\d+)\s+([\d.]+)(.*)$", line)
            for line in stdout.splitlines()]
    rows = [m for m in rows if m]
    assert len(rows) == 9                                         # octaves 500 m ... 1 m
    for m in rows:
        if "unreliable" not in m.group(3):
            assert 0.8 <= float(m.group(2)) <= 1.2, m.group(0)
    assert "unreliable" in rows[0].group(3)                       # 8 km holds too few 500 m waves


def test_cli_check_bad_csv_exits_2(run_cli, tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("x_m,z_m\n0,0\n1,0\n0.5,0\n2,0\n")
    status, stdout, stderr = run_cli("track", "check", path)
    assert status == 2 and len(stderr.strip().splitlines()) == 1
    assert "bad.csv, line 4" in stderr
    assert not (tmp_path / "bad.check.png").exists()


def test_cli_spectra_lists_names_bands_sources(run_cli):
    status, stdout, _ = run_cli("track", "spectra", "--json")
    assert status == 0
    entries = {e["name"]: e for e in json.loads(stdout)}
    assert entries["german-high"]["lambda_max_m"] == 500.0
    assert "alignment" in entries["german-high"]["directions"]
    assert entries["fra-6"]["source"]
    status, stdout, _ = run_cli("track", "spectra")
    assert status == 0 and "china-hsr" in stdout and "304.8" in stdout
