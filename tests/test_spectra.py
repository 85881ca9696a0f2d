"""Tests of rail_mbs.track.spectra: every formula against hand-computed values from the published constants,
unit conversions, the band, variances, and the file loader's errors."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from rail_mbs.errors import InputError, SpectrumError
from rail_mbs.track.spectra import Spectrum, available_spectra, load_spectrum

TWO_PI = 2 * math.pi

# docs/theory.md §2 constants, typed in here independently of the TOML files.
GERMAN = {"german-high": (1.080e-6, 6.125e-7), "german-low": (4.032e-7, 2.119e-7)}
OMEGA_C, OMEGA_R, OMEGA_S = 0.8246, 0.0206, 0.4380
FRA_A_CM2 = [1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339]
FRA_OMEGA_C, FRA_K = 0.8245, 0.25
CHINA = [  # (n_low, n_high, A in mm^2/(1/m), k)
    (0.0, 0.0187, 1.0544e-5, 3.3891),
    (0.0187, 0.0474, 3.5588e-3, 1.9271),
    (0.0474, 0.1533, 1.9784e-2, 1.3643),
    (0.1533, math.inf, 3.9488e-4, 3.4516),
]


def german_by_hand(omega, A):
    return A * OMEGA_C**2 / ((omega**2 + OMEGA_R**2) * (omega**2 + OMEGA_C**2))


def fra_by_hand(omega, A_cm2):
    A_m2 = A_cm2 * 1e-4
    return FRA_K * A_m2 * FRA_OMEGA_C**2 / (omega**2 * (omega**2 + FRA_OMEGA_C**2))


def china_S_n_by_hand(n):
    for lo, hi, A, k in CHINA:
        if lo <= n < hi:
            return A / n**k * 1e-6       # mm^2/(1/m) -> m^2/(1/m)
    raise AssertionError(n)


# -- shipped files -----------------------------------------------------------------------------

def test_available_spectra_lists_the_shipped_set():
    names = available_spectra()
    expected = {"german-high", "german-low", "china-hsr", "example-tabulated",
                *(f"fra-{i}" for i in range(1, 7))}
    assert expected <= set(names)
    assert names == sorted(names)


@pytest.mark.parametrize("name", available_spectra())
def test_every_shipped_spectrum_loads_with_meta_and_band(name):
    s = load_spectrum(name)
    assert s.name == name
    assert s.source.strip() and s.description.strip()
    assert 0 < s.lambda_min_m < s.lambda_max_m
    assert s.omega_min == pytest.approx(TWO_PI / s.lambda_max_m, rel=1e-15)
    assert s.omega_max == pytest.approx(TWO_PI / s.lambda_min_m, rel=1e-15)
    assert s.band_variance() > 0


@pytest.mark.parametrize("name, band", [("german-high", (1.0, 500.0)), ("german-low", (1.0, 500.0)),
                                        ("fra-3", (1.524, 304.8)), ("china-hsr", (2.0, 200.0))])
def test_default_bands_follow_the_spec(name, band):
    s = load_spectrum(name)
    assert (s.lambda_min_m, s.lambda_max_m) == band


# -- formula values ----------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["german-high", "german-low"])
@pytest.mark.parametrize("direction", ["vertical", "alignment"])
def test_german_spectrum_matches_hand_values(name, direction):
    A = GERMAN[name][0 if direction == "vertical" else 1]
    s = load_spectrum(name, direction=direction)
    assert s.kind == "german" and s.direction == direction
    assert s.constants["A_v"] == A
    assert (s.constants["omega_c"], s.constants["omega_r"], s.constants["omega_s"]) == (
        OMEGA_C, OMEGA_R, OMEGA_S)
    omega = np.array([0.02, 0.1, 0.8246, 3.0])
    np.testing.assert_allclose(s.S_omega(omega), german_by_hand(omega, A), rtol=1e-13)


def test_german_high_value_at_one_rad_per_m():
    # 1.080e-6 * 0.8246^2 / ((1 + 0.0206^2) (1 + 0.8246^2)), evaluated by hand
    assert load_spectrum("german-high").S_omega(1.0) == pytest.approx(4.36944e-7, rel=1e-5)


@pytest.mark.parametrize("cls", range(1, 7))
def test_fra_spectrum_matches_hand_values_with_cm2_converted(cls):
    s = load_spectrum(f"fra-{cls}")
    A_cm2 = FRA_A_CM2[cls - 1]
    assert s.kind == "fra"
    assert s.constants["A_v"] == pytest.approx(A_cm2 * 1e-4, rel=1e-15)   # cm^2 -> m^2
    omega = np.array([0.03, 0.3, 1.0, 4.0])
    np.testing.assert_allclose(s.S_omega(omega), fra_by_hand(omega, A_cm2), rtol=1e-13)


def test_china_spectrum_matches_power_law_in_mm2_converted():
    s = load_spectrum("china-hsr")
    n = np.array([0.006, 0.0187, 0.03, 0.0474, 0.1, 0.1533, 0.3, 0.49])
    expected = np.array([china_S_n_by_hand(v) for v in n])
    np.testing.assert_allclose(s.S_n(n), expected, rtol=1e-12)
    # and S_Ω = S_n / 2π at Ω = 2πn
    np.testing.assert_allclose(s.S_omega(TWO_PI * n), expected / TWO_PI, rtol=1e-12)


def test_tabulated_example_is_log_log_interpolated():
    s = load_spectrum("example-tabulated")
    n, S = s.constants["n"], s.constants["S_n"]
    inside = (n >= 1 / s.lambda_max_m) & (n <= 1 / s.lambda_min_m)
    np.testing.assert_allclose(s.S_n(n[inside]), S[inside], rtol=1e-12)
    mid = np.sqrt(n[:-1] * n[1:])                    # geometric midpoints
    keep = (mid >= 1 / s.lambda_max_m) & (mid <= 1 / s.lambda_min_m)
    np.testing.assert_allclose(s.S_n(mid[keep]), np.sqrt(S[:-1] * S[1:])[keep], rtol=1e-12)
    # the file says its pairs are german-high's S_n = 2π S_Ω(2πn), rounded to 5 digits
    np.testing.assert_allclose(S, TWO_PI * german_by_hand(TWO_PI * n, GERMAN["german-high"][0]),
                               rtol=5e-5)
    # the illustration was sampled from german-high: it reproduces it closely (log-log chords
    # lie slightly below the concave curve)
    g = load_spectrum("german-high")
    assert s.band_variance() == pytest.approx(g.band_variance(), rel=0.02)


# -- conversions -------------------------------------------------------------------------------

def test_S_n_is_two_pi_times_S_omega():
    s = load_spectrum("german-high")
    n = np.array([0.005, 0.05, 0.5])
    np.testing.assert_allclose(s.S_n(n), TWO_PI * german_by_hand(TWO_PI * n, 1.080e-6), rtol=1e-13)


def test_temporal_psd_keeps_the_two_pi():
    s = load_spectrum("german-high")
    V = 350 / 3.6
    f = np.array([0.5, 1.0, 5.0, 20.0])
    expected = (TWO_PI / V) * german_by_hand(TWO_PI * f / V, 1.080e-6)
    np.testing.assert_allclose(s.temporal_psd(f, V), expected, rtol=1e-13)
    np.testing.assert_allclose(s.temporal_psd(f, V), s.S_n(f / V) / V, rtol=1e-13)
    # variance is the same whether integrated over Ω or over f (fails if the 2π is dropped)
    f_lo, f_hi = s.frequency_band_hz(V)
    assert (f_lo, f_hi) == pytest.approx((V / 500.0, V / 1.0))
    var_f = quad(lambda x: s.temporal_psd(x, V), f_lo, f_hi, limit=400)[0]
    assert var_f == pytest.approx(s.band_variance(), rel=1e-6)


def test_temporal_psd_rejects_non_positive_speed():
    with pytest.raises(InputError, match="speed"):
        load_spectrum("german-high").temporal_psd(1.0, 0.0)


# -- band --------------------------------------------------------------------------------------

def test_spectrum_is_zero_outside_the_band_unless_asked():
    s = load_spectrum("german-high")
    outside = np.array([0.5 * s.omega_min, 1.5 * s.omega_max])
    assert np.all(s.S_omega(outside) == 0.0)
    np.testing.assert_allclose(s.S_omega(outside, band=False), german_by_hand(outside, 1.080e-6))
    assert s.S_omega(s.omega_min) > 0 and s.S_omega(s.omega_max) > 0
    V = 300 / 3.6
    assert s.temporal_psd(V / 600.0, V) == 0.0 and s.temporal_psd(V / 400.0, V) > 0


def test_vectorised_shapes_and_scalars():
    s = load_spectrum("fra-4")
    assert isinstance(s.S_omega(0.1), float)
    grid = np.full((3, 5), 0.1)
    assert s.S_omega(grid).shape == (3, 5)
    assert s.temporal_psd(np.ones((2, 2)), 50.0).shape == (2, 2)
    assert s.S_omega(0.0) == 0.0 and s.S_omega(-1.0, band=False) == 0.0


def test_with_band_returns_a_narrower_copy():
    s = load_spectrum("german-high")
    narrow = s.with_band(2.0, 100.0)
    assert (narrow.lambda_min_m, narrow.lambda_max_m) == (2.0, 100.0)
    assert (s.lambda_min_m, s.lambda_max_m) == (1.0, 500.0)
    assert narrow.S_omega(TWO_PI / 200.0) == 0.0 and s.S_omega(TWO_PI / 200.0) > 0
    assert narrow.band_variance() < s.band_variance()
    with pytest.raises(SpectrumError):
        s.with_band(10.0, 5.0)
    with pytest.raises(SpectrumError, match="not inside the table"):
        load_spectrum("example-tabulated").with_band(0.5, 500.0)


# -- variance ----------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["german-high", "german-low", "fra-1", "fra-6", "china-hsr",
                                  "example-tabulated"])
def test_band_variance_matches_quadrature_of_the_hand_formula(name):
    s = load_spectrum(name)
    if s.kind == "german":
        def density(w): return german_by_hand(w, s.constants["A_v"])
    elif s.kind == "fra":
        def density(w): return fra_by_hand(w, FRA_A_CM2[int(name[-1]) - 1])
    elif s.kind == "china":
        def density(w): return china_S_n_by_hand(w / TWO_PI) / TWO_PI
    else:
        def density(w): return s.S_omega(w)       # tabulated: interpolation is the definition
    if s.kind == "china":
        breaks = [TWO_PI * n for n in (0.0187, 0.0474, 0.1533)]
    elif s.kind == "tabulated":
        breaks = list(TWO_PI * s.constants["n"])    # kinks of the interpolation
    else:
        breaks = []
    edges = sorted({s.omega_min, s.omega_max, *[b for b in breaks if s.omega_min < b < s.omega_max]})
    total = 0.0
    for lo, hi in zip(edges[:-1], edges[1:]):   # integrate in log Ω for accuracy
        total += quad(lambda u: density(math.exp(u)) * math.exp(u), math.log(lo), math.log(hi),
                      epsabs=0, epsrel=1e-12, limit=200)[0]
    assert s.band_variance() == pytest.approx(total, rel=1e-9)


def test_german_variance_over_all_wavenumbers_has_the_closed_form():
    s = load_spectrum("german-high").with_band(1e-9, 1e12)
    A, c, r = 1.080e-6, OMEGA_C, OMEGA_R
    closed = A * c**2 * math.pi / (2 * r * c * (r + c))   # ∫0^∞ A c²/((w²+r²)(w²+c²)) dw
    assert s.band_variance() == pytest.approx(closed, rel=1e-6)


@pytest.mark.parametrize("name", ["german-high", "fra-2", "china-hsr", "example-tabulated"])
def test_variance_between_is_additive_over_many_narrow_cells(name):
    s = load_spectrum(name)
    edges = np.linspace(s.omega_min, s.omega_max, 200_001)
    cells = s.variance_between(edges[:-1], edges[1:])
    assert np.all(cells >= 0)
    assert cells.sum() == pytest.approx(s.band_variance(), rel=1e-12)


# -- loader errors -----------------------------------------------------------------------------

def test_unknown_name_lists_available_and_suggests():
    with pytest.raises(SpectrumError) as info:
        load_spectrum("german-hihg")
    message = str(info.value)
    assert "did you mean 'german-high'" in message
    assert "fra-1" in message and "china-hsr" in message


def test_alignment_only_for_german():
    with pytest.raises(SpectrumError, match="vertical profile only"):
        load_spectrum("fra-3", direction="alignment")
    with pytest.raises(SpectrumError, match="direction"):
        load_spectrum("german-high", direction="lateral")


GOOD_FILE = """kind = "german"
A_v_m2_rad_per_m = 1.0e-6
omega_c_rad_per_m = 0.8
omega_r_rad_per_m = 0.02
omega_s_rad_per_m = 0.4
lambda_min_m = 1.0
lambda_max_m = 300.0
{extra}
[meta]
name = "mine"
source = "test"
{meta_extra}
"""


def write(tmp_path, text, name="mine.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_user_file_loads_by_path(tmp_path):
    s = load_spectrum(write(tmp_path, GOOD_FILE.format(extra="", meta_extra="")))
    assert s.name == "mine" and s.lambda_max_m == 300.0
    assert s.S_omega(0.1) == pytest.approx(1e-6 * 0.64 / ((0.01 + 0.0004) * (0.01 + 0.64)))


def test_unknown_key_names_file_and_key(tmp_path):
    path = write(tmp_path, GOOD_FILE.format(extra="omega_x_rad_per_m = 1.0", meta_extra=""))
    with pytest.raises(SpectrumError) as info:
        load_spectrum(path)
    assert str(path) in str(info.value) and "omega_x_rad_per_m" in str(info.value)


def test_unknown_meta_key_and_missing_source(tmp_path):
    text = GOOD_FILE.format(extra="", meta_extra='auhtor = "x"').replace('source = "test"\n', "")
    with pytest.raises(SpectrumError) as info:
        load_spectrum(write(tmp_path, text))
    assert "meta.auhtor" in str(info.value) and "meta.source" in str(info.value)


def test_bad_kind_and_bad_values(tmp_path):
    with pytest.raises(SpectrumError, match="kind: 'germen'.*did you mean 'german'"):
        load_spectrum(write(tmp_path, GOOD_FILE.format(extra="", meta_extra="")
                            .replace('"german"', '"germen"')))
    with pytest.raises(SpectrumError, match="lambda_min_m"):
        load_spectrum(write(tmp_path, GOOD_FILE.format(extra="", meta_extra="")
                            .replace("lambda_min_m = 1.0", "lambda_min_m = -1.0")))
    with pytest.raises(SpectrumError, match="not valid TOML"):
        load_spectrum(write(tmp_path, "kind = = 3"))


def test_tabulated_file_rules(tmp_path):
    base = """kind = "tabulated"
n_per_m = {n}
S_n_mm2_per_inv_m = {S}
lambda_min_m = 2.0
lambda_max_m = 100.0
[meta]
name = "tab"
source = "test"
"""
    good = load_spectrum(write(tmp_path, base.format(n="[0.005, 0.05, 0.6]", S="[100.0, 1.0, 0.01]")))
    assert good.S_n(0.05) == pytest.approx(1.0e-6)          # mm^2 -> m^2
    assert good.S_n(math.sqrt(0.005 * 0.05)) == pytest.approx(1e-5)   # log-log midpoint
    with pytest.raises(SpectrumError, match="strictly increasing"):
        load_spectrum(write(tmp_path, base.format(n="[0.005, 0.5, 0.05]", S="[1.0, 1.0, 1.0]")))
    with pytest.raises(SpectrumError, match="not inside the table"):
        load_spectrum(write(tmp_path, base.format(n="[0.02, 0.05, 0.6]", S="[1.0, 1.0, 1.0]")))
    with pytest.raises(SpectrumError, match="equal lengths"):
        load_spectrum(write(tmp_path, base.format(n="[0.005, 0.05, 0.6]", S="[1.0, 1.0]")))


def test_spectrum_constructor_checks_constants():
    with pytest.raises(SpectrumError, match="missing"):
        Spectrum("x", "fra", {"A_v": 1e-5, "k": 0.25}, 1.0, 100.0)
