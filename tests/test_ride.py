"""Ride-quality indices (rail_mbs.ride.indices): weightings, PSD route, time-history route."""

import math

import numpy as np
import pytest
import scipy.signal

from rail_mbs.ride import indices as ride
from rail_mbs.errors import InputError

FS = 1000.0  # Hz, the Exudyn sensor rate

# Sinusoid used throughout: amplitude 0.5 m/s² at 2 Hz (a line of a 5 s window).
A_SINE, F_SINE = 0.5, 2.0
# By hand from docs/theory.md §4 at f = 2 Hz:
#   1.911·4 + (0.25·4)² = 7.644 + 1 = 8.644
#   (1 − 0.277·4)² + (1.563·2 − 0.0368·8)² = 0.011664 + 2.8316² = 8.029624
#   B(2) = 0.588·sqrt(8.644/8.029624) = 0.588·1.037551 = 0.610080
# Classic single-frequency value with the amplitude in cm/s² (50 cm/s²):
#   W = (50 · 0.610080)^0.3 = 30.50402^0.3 = 2.788092
B_2HZ = 0.610080
W_SINE = 2.788092


def sine(amplitude, f_hz, duration_s, fs=FS, phase=0.0):
    t = np.arange(int(round(duration_s * fs))) / fs
    return amplitude * np.sin(2 * np.pi * f_hz * t + phase)


def narrow_rectangle_psd(f0, variance, width=0.01, df=0.001, f_max=60.0):
    """A PSD on a grid that is a narrow rectangle of the given variance (trapezoid rule)."""
    f = np.arange(0.0, f_max + df / 2, df)
    g = np.where(np.abs(f - f0) <= width / 2 + 1e-9, 1.0, 0.0)
    return f, g * variance / np.trapezoid(g, f)


@pytest.fixture
def rng():
    return np.random.default_rng(20240611)


# ------------------------------------------------------------------------------------------
# weightings
# ------------------------------------------------------------------------------------------

def test_sperling_weighting_hand_value_and_limits():
    assert ride.sperling_weighting(F_SINE) == pytest.approx(B_2HZ, abs=2e-6)
    assert ride.sperling_weighting(0.0) == 0.0
    # low frequency: B ≈ 0.588 · sqrt(1.911) f; high: 0.588 · (0.25/0.0368)/f
    assert ride.sperling_weighting(1e-3) == pytest.approx(0.588 * math.sqrt(1.911) * 1e-3,
                                                         rel=1e-5)
    assert ride.sperling_weighting(1e4) == pytest.approx(0.588 * 0.25 / 0.0368 / 1e4, rel=1e-4)


def test_sperling_tf_matches_magnitude_formula():
    num, den = ride.sperling_weighting_tf()
    f = np.array([0.1, 0.5, 1.0, 2.0, 5.2, 10.0, 40.0, 100.0])
    _, h = scipy.signal.freqs(num, den, worN=2 * np.pi * f)
    # 1.3824 = sqrt(1.911) to four decimals: agreement to ~1e-5, not better
    np.testing.assert_allclose(np.abs(h), ride.sperling_weighting(f), rtol=2e-5)
    np.testing.assert_allclose(ride.weighting_frequency_response(f, "sperling"), h, rtol=1e-12)


def _wb_by_hand(f):
    """W_b from the docs/theory.md §4 factors, written out independently of the module."""
    s = 2j * np.pi * f
    w = lambda fc: 2 * np.pi * fc  # noqa: E731
    high = s**2 / (s**2 + np.sqrt(2) * w(0.4) * s + w(0.4) ** 2)
    low = w(100) ** 2 / (s**2 + np.sqrt(2) * w(100) * s + w(100) ** 2)
    transition = (1 + s / w(16)) / (1 + s / (0.55 * w(16)) + (s / w(16)) ** 2)
    step = (1 + s / (0.9 * w(2.5)) + (s / w(2.5)) ** 2) / (1 + s / (0.95 * w(4)) + (s / w(4)) ** 2)
    return 0.4 * high * low * transition * step


def test_wb_weighting_against_hand_formula_and_iso8041_value():
    f = np.array([0.5, 1.0, 4.0, 8.0, 16.0, 31.5, 80.0])
    np.testing.assert_allclose(ride.wb_weighting(f), np.abs(_wb_by_hand(f)), rtol=1e-12)
    # ISO 8041 reference value of W_b at 100 rad/s (15.915 Hz): 0.8126 — the same weighting
    # in ISO's convention (K = 1.024, upward step unity at high frequency).
    assert ride.wb_weighting(100 / (2 * np.pi)) == pytest.approx(0.8126, abs=1e-4)
    # mid band close to unity, 1 Hz about -8 dB
    assert 1.0 < ride.wb_weighting(6.3) < 1.1
    assert ride.wb_weighting(1.0) == pytest.approx(0.3853, abs=1e-4)


def test_wb_limits_and_unity_conventions():
    # f -> 0: K (f/f1)² (high-pass; the upward step is unity at DC)
    assert ride.wb_weighting(1e-3) == pytest.approx(0.4 * (1e-3 / 0.4) ** 2, rel=1e-4)
    # f >> 100 Hz: K · 2.56 (step) · f4²/(f3 f) (a-v) · (f2/f)² (low-pass)
    f = 1e5
    assert ride.wb_weighting(f) == pytest.approx(0.4 * 2.56 * 16**2 / (16 * f) * (100 / f) ** 2,
                                                 rel=1e-3)
    num, den = ride.wb_weighting_tf()
    fq = np.array([0.3, 2.0, 12.0, 60.0])
    _, h = scipy.signal.freqs(num, den, worN=2 * np.pi * fq)
    np.testing.assert_allclose(h, _wb_by_hand(fq), rtol=1e-9)


@pytest.mark.parametrize("weighting", ["sperling", "wb"])
def test_weighted_signal_gain_and_phase_of_sinusoids(weighting):
    """Steady-state complex gain of the discrete filter vs the analytic W(i 2π f)."""
    for f in (0.5, 2.0, 8.0, 20.0, 40.0):
        settle = 8.0
        periods = max(int(4 * f), 4)
        n = int(round((settle + periods / f) * FS))
        t = np.arange(n) / FS
        y = ride.weighted_signal(np.sin(2 * np.pi * f * t), FS, weighting)
        keep = t >= settle
        m = int(round(periods / f * FS))
        tt, yy = t[keep][:m], y[keep][:m]
        gain = 1j * 2 / m * np.sum(yy * np.exp(-2j * np.pi * f * tt))  # y = Im(G e^{iωt})
        expected = ride.weighting_frequency_response(f, weighting)
        assert abs(gain / expected - 1) < 2e-4, (weighting, f, gain, expected)


def test_weighted_signal_none_is_identity_and_rejects_unknown():
    x = np.arange(10.0)
    np.testing.assert_array_equal(ride.weighted_signal(x, FS, None), x)
    with pytest.raises(InputError, match="unknown weighting 'wk'"):
        ride.weighted_signal(x, FS, "wk")


# ------------------------------------------------------------------------------------------
# Sperling of a pure sinusoid: the classic value by every route
# ------------------------------------------------------------------------------------------

def test_sperling_from_sigma_is_the_spec_formula():
    assert ride.sperling_from_sigma(0.1) == pytest.approx((2e4 * 0.01) ** 0.15, rel=1e-14)
    assert ride.sperling_from_sigma(0.1) == pytest.approx(4.42 * 0.1**0.3, rel=1e-3)
    # sinusoid: σ_w = A B/√2
    assert ride.sperling_from_sigma(A_SINE * B_2HZ / math.sqrt(2)) == pytest.approx(W_SINE,
                                                                                 rel=1e-6)


def test_sperling_time_history_of_sinusoid_is_classic_value():
    a = sine(A_SINE, F_SINE, 62.0)
    assert ride.sperling_from_time_history(a, FS, discard_s=2.0) == pytest.approx(W_SINE,
                                                                                   rel=1e-5)


def test_sperling_psd_of_sinusoid_is_classic_value():
    f, g = narrow_rectangle_psd(F_SINE, A_SINE**2 / 2)
    assert ride.sperling_from_psd(f, g) == pytest.approx(W_SINE, rel=1e-5)


def test_cubic_sperling_of_sinusoid_on_a_line_is_classic_value():
    mean, std = ride.sperling_cubic_from_time_history(sine(A_SINE, F_SINE, 20.0), FS,
                                                      window_s=5.0)
    assert mean == pytest.approx(W_SINE, rel=1e-6)
    assert std < 1e-9
    f, g = narrow_rectangle_psd(F_SINE, A_SINE**2 / 2)
    assert ride.sperling_cubic_from_psd(f, g, window_s=5.0) == pytest.approx(W_SINE, rel=1e-6)


def test_cubic_psd_splits_a_peak_between_lines_by_bin_integration():
    # a peak at 2.1 Hz sits on the edge between the 2.0 and 2.2 Hz lines of a 5 s window:
    # half its variance goes to each line, A_i² = A²/2
    f, g = narrow_rectangle_psd(2.1, A_SINE**2 / 2)
    b = 100 * ride.sperling_weighting(np.array([2.0, 2.2]))
    expected = np.sum((A_SINE / math.sqrt(2) * b) ** 3) ** 0.1
    assert ride.sperling_cubic_from_psd(f, g, window_s=5.0) == pytest.approx(expected, rel=1e-6)


def test_cubic_psd_lines_carry_the_band_variance():
    # flat PSD: Σ A_i² = 2 × variance over the union of the bins (0.5 .. 40.1 Hz for T_w = 5)
    f = np.linspace(0.0, 50.0, 5001)
    g = np.full_like(f, 1e-4)
    w = ride.sperling_cubic_from_psd(f, g, window_s=5.0)
    lines = np.arange(3, 201) * 0.2  # 0.6 … 40 Hz
    a = math.sqrt(2 * 1e-4 * 0.2)
    assert w == pytest.approx(np.sum((a * 100 * ride.sperling_weighting(lines)) ** 3) ** 0.1,
                              rel=1e-12)


# ------------------------------------------------------------------------------------------
# random signals: time-history route vs PSD route
# ------------------------------------------------------------------------------------------

@pytest.fixture
def white_noise(rng):
    fs, duration, sigma = 500.0, 200.0, 0.1
    x = sigma * rng.standard_normal(int(fs * duration))
    f = np.linspace(0.0, fs / 2, 25001)
    g = np.full_like(f, 2 * sigma**2 / fs)  # one-sided PSD of sampled white noise
    return x, fs, f, g


def test_sperling_of_noise_time_history_agrees_with_psd_route(white_noise):
    x, fs, f, g = white_noise
    w_th = ride.sperling_from_time_history(x, fs, discard_s=5.0)
    assert w_th == pytest.approx(ride.sperling_from_psd(f, g), rel=1e-2)
    fw, pw = ride.welch_psd(x, fs, discard_s=5.0)
    assert w_th == pytest.approx(ride.sperling_from_psd(fw, pw), rel=5e-3)


def test_wb_rms_of_noise_time_history_agrees_with_psd_route(white_noise):
    x, fs, f, g = white_noise
    assert ride.wb_rms_from_time_history(x, fs, discard_s=5.0) == pytest.approx(
        ride.wb_rms_from_psd(f, g), rel=2e-2)


def test_cubic_of_noise_time_history_vs_psd_route_rayleigh_factor(white_noise):
    # line amplitudes of one realisation are Rayleigh: E[A³] = (3√π/4) E[A²]^{3/2}
    x, fs, f, g = white_noise
    mean, std = ride.sperling_cubic_from_time_history(x, fs, window_s=5.0, discard_s=5.0)
    expected = ride.sperling_cubic_from_psd(f, g, window_s=5.0) * (3 * math.sqrt(math.pi) / 4) ** 0.1
    assert mean == pytest.approx(expected, rel=1e-2)
    assert 0 < std < 0.1 * mean


def test_nmv_of_gaussian_noise_close_to_six_sigma(white_noise):
    x, fs, f, g = white_noise
    six_sigma = 6 * ride.wb_rms_from_psd(f, g)
    assert ride.nmv_z_from_psd(f, g) == pytest.approx(six_sigma, rel=1e-12)
    n5 = ride.nmv_z_from_time_history(x, fs, discard_s=5.0)
    assert 1.0 < n5 / six_sigma < 1.15  # 95th percentile of 5 s RMS values: a little above σ
    n_long = ride.nmv_z_from_time_history(x, fs, discard_s=5.0, window_s=65.0)
    assert n_long == pytest.approx(six_sigma, rel=2e-2)
    # ride_indices (one W_b filtering for both) gives the single-index functions' values
    both = ride.ride_indices(acceleration=x, fs_hz=fs, discard_s=5.0)
    assert both.nmv_z == pytest.approx(n5, rel=1e-12)
    assert both.wb_rms == pytest.approx(ride.wb_rms_from_time_history(x, fs, discard_s=5.0),
                                        rel=1e-12)


def test_nmv_of_sinusoid_is_six_times_weighted_rms():
    a = sine(A_SINE, 4.0, 65.0)
    expected = 6 * A_SINE * ride.wb_weighting(4.0) / math.sqrt(2)
    assert ride.nmv_z_from_time_history(a, FS, discard_s=5.0) == pytest.approx(expected, rel=1e-4)


# ------------------------------------------------------------------------------------------
# Welch PSD and band RMS
# ------------------------------------------------------------------------------------------

def test_welch_psd_of_sinusoid_integrates_to_half_amplitude_squared():
    f, p = ride.welch_psd(sine(A_SINE, 3.3, 125.0), FS, segment_s=20.0, discard_s=5.0)
    assert f[1] == pytest.approx(1 / 20.0)
    assert np.trapezoid(p, f) == pytest.approx(A_SINE**2 / 2, rel=1e-3)
    assert f[np.argmax(p)] == pytest.approx(3.3, abs=0.05)


def test_welch_psd_too_short_names_the_lengths():
    with pytest.raises(InputError, match=r"15 s .*run-in 5 s leaves 10 s.*need at least 20 s"):
        ride.welch_psd(np.zeros(15000), FS, segment_s=20.0, discard_s=5.0)


def test_band_rms_both_routes_pick_the_component_in_band():
    a = sine(0.3, 1.0, 100.0) + sine(0.2, 8.0, 100.0)
    assert ride.band_rms_from_time_history(a, FS, 0.5, 2.0) == pytest.approx(0.3 / math.sqrt(2),
                                                                            rel=1e-6)
    assert ride.band_rms_from_time_history(a, FS, 0.0, FS / 2) == pytest.approx(
        np.sqrt(np.mean(a**2)), rel=1e-12)
    f, g1 = narrow_rectangle_psd(1.0, 0.3**2 / 2)
    _, g2 = narrow_rectangle_psd(8.0, 0.2**2 / 2)
    assert ride.band_rms_from_psd(f, g1 + g2, 5.0, 10.0) == pytest.approx(0.2 / math.sqrt(2),
                                                                          rel=1e-6)


def test_weighted_variance_unweighted_is_the_integral():
    f = np.linspace(0, 10, 101)
    g = 1e-3 * f
    assert ride.weighted_variance_from_psd(f, g, None) == pytest.approx(1e-3 * 50, rel=1e-12)


def test_psd_input_errors():
    with pytest.raises(InputError, match="strictly increasing"):
        ride.sperling_from_psd([0, 2, 1], [1, 1, 1])
    with pytest.raises(InputError, match="non-negative"):
        ride.sperling_from_psd([0, 1, 2], [1, -1, 1])


# ------------------------------------------------------------------------------------------
# all indices, grades
# ------------------------------------------------------------------------------------------

def test_ride_indices_from_psd_and_time_history_agree_for_sinusoid():
    f, g = narrow_rectangle_psd(F_SINE, A_SINE**2 / 2)
    from_psd = ride.ride_indices(psd=g, f_hz=f)
    from_th = ride.ride_indices(acceleration=sine(A_SINE, F_SINE, 65.0), fs_hz=FS, discard_s=5.0)
    assert from_psd.source == "psd" and from_psd.sperling_lines_std is None
    assert from_th.source == "time history"
    for name in ("sperling", "sperling_lines", "sperling_gbt5599", "wb_rms", "nmv_z"):
        assert getattr(from_th, name) == pytest.approx(getattr(from_psd, name), rel=1e-4), name
    assert from_psd.sperling == pytest.approx(W_SINE, rel=1e-5)
    assert set(from_th.to_dict()) == {"sperling", "sperling_lines", "sperling_lines_std",
                                      "sperling_cubic", "sperling_cubic_std",
                                      "wb_rms", "nmv_z", "source", "window_s",
                                      "sperling_gbt5599", "sperling_gbt5599_std",
                                      "nmv_z_values", "nmv_note", "f_band_hz"}
    assert from_psd.sperling_grade == "acceptable"  # 2.788


def test_ride_indices_needs_exactly_one_input():
    with pytest.raises(InputError, match="either"):
        ride.ride_indices()
    with pytest.raises(InputError, match="either"):
        ride.ride_indices(psd=[1, 1], f_hz=[0, 1], acceleration=[0, 1], fs_hz=1.0)


@pytest.mark.parametrize("w, grade", [(2.49, "excellent"), (2.5, "good"), (2.74, "good"),
                                      (2.75, "acceptable"), (3.0, "acceptable"),
                                      (3.01, "not acceptable")])
def test_sperling_grade(w, grade):
    assert ride.sperling_grade(w) == grade


@pytest.mark.parametrize("n, grade", [(0.9, "very comfortable"), (1.5, "comfortable"),
                                      (3.9, "medium"), (4.5, "uncomfortable"),
                                      (5.1, "very uncomfortable")])
def test_nmv_grade(n, grade):
    assert ride.nmv_grade(n) == grade


@pytest.mark.parametrize("weighting", ["sperling", "wb"])
def test_weighting_sections_multiply_to_the_weighting(weighting):
    f = np.array([0.2, 1.0, 5.0, 25.0, 150.0])
    s = 2j * np.pi * f
    product = np.ones_like(s)
    for num, den in ride.weighting_sections(weighting):
        product *= np.polyval(num, s) / np.polyval(den, s)
    np.testing.assert_allclose(product, ride.weighting_frequency_response(f, weighting),
                               rtol=1e-12)
    expected = ride.sperling_weighting(f) if weighting == "sperling" else np.abs(_wb_by_hand(f))
    np.testing.assert_allclose(np.abs(product), expected, rtol=2e-5)


# ------------------------------------------------------------------------------------------
# GB/T 5599-2019 Annex E frequency-line Sperling
# ------------------------------------------------------------------------------------------

# Three tones on lines of a 5 s window, one in each branch of F(f):
#   2 Hz, A = 0.5 m/s²:  F = 0.325·2² = 1.3     A³F/f = 0.125·1.3/2    = 0.08125
#  10 Hz, A = 0.2 m/s²:  F = 400/10² = 4        A³F/f = 0.008·4/10     = 0.0032
#  30 Hz, A = 0.1 m/s²:  F = 1                  A³F/f = 0.001/30       = 0.0000333…
#   Σ = 0.0844833…;  W = 3.57 · Σ^0.1 = 3.57 · 0.781047 = 2.788337
TONES = ((2.0, 0.5), (10.0, 0.2), (30.0, 0.1))
W_GBT_TONES = 3.57 * (0.08125 + 0.0032 + 0.001 / 30) ** 0.1


def test_gbt5599_correction_branches():
    assert ride.gbt5599_correction([0.5, 2.0, 5.9]) == pytest.approx([0.08125, 1.3, 11.31325])
    assert ride.gbt5599_correction([6.0, 10.0, 20.0]) == pytest.approx([400 / 36, 4.0, 1.0])
    assert ride.gbt5599_correction([20.5, 40.0]) == pytest.approx([1.0, 1.0])


def test_gbt5599_two_tone_time_history_is_the_hand_sum_of_lines():
    assert W_GBT_TONES == pytest.approx(2.788337, abs=2e-6)
    a = sum(sine(amp, f, 20.0, phase=0.3 * f) for f, amp in TONES)
    mean, std = ride.sperling_gbt5599_from_time_history(a, FS, window_s=5.0)
    assert mean == pytest.approx(W_GBT_TONES, rel=1e-9)
    assert std == pytest.approx(0.0, abs=1e-9)  # every window sees the same lines
    # the band decides which lines count: without the 30 Hz tone
    mean_25, _ = ride.sperling_gbt5599_from_time_history(a, FS, f_max=25.0)
    assert mean_25 == pytest.approx(3.57 * (0.08125 + 0.0032) ** 0.1, rel=1e-9)


def test_gbt5599_from_psd_of_the_tones_is_the_hand_sum_of_lines():
    f, g = narrow_rectangle_psd(*TONES[0][:1], TONES[0][1] ** 2 / 2)
    for f0, amp in TONES[1:]:
        g = g + narrow_rectangle_psd(f0, amp**2 / 2)[1]
    assert ride.sperling_gbt5599_from_psd(f, g, window_s=5.0) == pytest.approx(W_GBT_TONES,
                                                                               rel=1e-6)


def test_gbt5599_and_garg_dukkipati_lines_differ_as_the_weightings_do():
    # Per line at equal amplitude: 3.57 (A³F/f)^0.1 against (100 A B(f))^0.3
    ratio = {f: ride.sperling_gbt5599_from_lines([f], [0.3])
             / (100 * 0.3 * ride.sperling_weighting(f)) ** 0.3 for f in (0.5, 2.0, 20.0, 30.0)}
    assert ratio[0.5] == pytest.approx(1.037, abs=2e-3)
    assert ratio[2.0] == pytest.approx(0.996, abs=2e-3)
    assert ratio[20.0] == pytest.approx(1.056, abs=2e-3)
    assert ratio[30.0] == pytest.approx(1.157, abs=2e-3)
    with pytest.raises(InputError, match="positive frequencies"):
        ride.sperling_gbt5599_from_lines([0.0, 1.0], [0.1, 0.1])


# ------------------------------------------------------------------------------------------
# W_d and the full EN 12299 N_MV
# ------------------------------------------------------------------------------------------

def wd_closed_form(f):
    """|W_d| as a product of magnitudes written out (not via the polynomials)."""
    hp2 = (f / 0.4) ** 4 / (1 + (f / 0.4) ** 4)
    lp2 = 1 / (1 + (f / 100.0) ** 4)
    av2 = (1 + (f / 2.0) ** 2) / ((1 - (f / 2.0) ** 2) ** 2 + (f / (0.63 * 2.0)) ** 2)
    return np.sqrt(hp2 * lp2 * av2)


def test_wd_weighting_against_closed_form_and_iso2631_table():
    f = np.array([0.1, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 80.0])
    assert ride.wd_weighting(f) == pytest.approx(wd_closed_form(f), rel=1e-10)
    # ISO 2631-1 table A.2 (W_d): 1 Hz 1.011, 2 Hz 0.890, 4 Hz 0.512, 8 Hz 0.253, 16 Hz 0.125
    assert ride.wd_weighting([1.0, 2.0, 4.0, 8.0, 16.0]) == pytest.approx(
        [1.011, 0.890, 0.512, 0.253, 0.125], abs=1.5e-3)
    # the one-sample-ahead discrete filter reproduces it on a sinusoid
    a = sine(1.0, 3.0, 20.0)
    rms = np.sqrt(np.mean(ride.weighted_signal(a, FS, "wd")[5000:] ** 2))
    assert rms == pytest.approx(wd_closed_form(3.0) / math.sqrt(2), rel=1e-4)


def windows_with_rms(values, n):
    """A record whose consecutive n-sample windows have exactly these RMS values (±c)."""
    sign = np.where(np.arange(n) % 2, -1.0, 1.0)
    return np.concatenate([c * sign for c in values])


def test_nmv_one_value_per_five_minutes_with_known_percentiles(rng):
    fs, n = 10.0, 50  # 5 s windows of 50 samples
    block1 = rng.permutation(np.arange(1.0, 61.0))
    block2 = 2.0 * rng.permutation(np.arange(1.0, 61.0))
    tail = np.full(10, 1000.0)  # 50 s that do not fill a block: not used
    z = np.concatenate([windows_with_rms(block1, n), windows_with_rms(block2, n),
                        windows_with_rms(tail, n), np.full(20, 1e6)])  # + a partial window
    # 95th percentile of 1..60 (linear): position 0.95·59 = 56.05 -> 57 + 0.05 = 57.05
    result = ride.comfort_index_from_weighted(z, fs)
    assert result.a_zp95 == pytest.approx((57.05, 114.1), rel=1e-12)
    assert result.nmv_z == pytest.approx((6 * 57.05, 6 * 114.1), rel=1e-12)
    assert result.windows == (60, 60) and result.nmv is None
    assert "last 10 windows (50 s)" in result.note
    # the full index: lateral windows at half the vertical RMS, longitudinal constant 3 m/s²
    y = 0.5 * z
    x = windows_with_rms(np.full(z.size // n, 3.0), n)
    x = np.concatenate([x, np.zeros(z.size - x.size)])
    full = ride.comfort_index_from_weighted(z, fs, lateral_wd=y, longitudinal_wd=x)
    assert full.a_yp95 == pytest.approx((28.525, 57.05), rel=1e-12)
    assert full.a_xp95 == pytest.approx((3.0, 3.0), rel=1e-12)
    assert full.nmv == pytest.approx(
        [6 * math.sqrt(57.05**2 + 28.525**2 + 9), 6 * math.sqrt(114.1**2 + 57.05**2 + 9)],
        rel=1e-12)
    with pytest.raises(InputError, match="both the lateral and the longitudinal"):
        ride.comfort_index_from_weighted(z, fs, lateral_wd=y)


def test_nmv_shorter_record_says_so_and_uses_its_windows():
    z = windows_with_rms([4.0, 1.0, 7.0, 2.0, 6.0, 3.0, 5.0], 50)
    result = ride.comfort_index_from_weighted(z, 10.0)
    # 1..7: position 0.95·6 = 5.7 -> 6 + 0.7 = 6.7
    assert result.a_zp95 == pytest.approx((6.7,), rel=1e-12)
    assert result.windows == (7,)
    assert "shorter than EN 12299's 300 s: one value from 7 windows of 5 s" in result.note
    with pytest.raises(InputError, match="too short for one 5 s RMS window"):
        ride.comfort_index_from_weighted(z[:49], 10.0)


def test_full_nmv_of_three_sinusoids_uses_wb_and_wd():
    fs = 200.0
    z, y, x = sine(0.4, 4.0, 20.0, fs), sine(0.3, 1.0, 20.0, fs), sine(0.2, 1.5, 20.0, fs)
    result = ride.nmv_from_time_history(z, fs, lateral=y, longitudinal=x, discard_s=5.0)
    a_z = 0.4 * ride.wb_weighting(4.0) / math.sqrt(2)
    a_y = 0.3 * wd_closed_form(1.0) / math.sqrt(2)
    a_x = 0.2 * wd_closed_form(1.5) / math.sqrt(2)
    assert result.windows == (3,) and "shorter" in result.note
    assert result.nmv_z == pytest.approx((6 * a_z,), rel=1e-3)
    assert result.nmv == pytest.approx((6 * math.sqrt(a_x**2 + a_y**2 + a_z**2),), rel=1e-3)
    assert ride.nmv_z_from_time_history(z, fs, discard_s=5.0) == pytest.approx(6 * a_z, rel=1e-3)
