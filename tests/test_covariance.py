"""Covariance (Lyapunov) route against the spectral route and its own convergence."""

import numpy as np
import pytest

from rail_mbs.linear.covariance import pade_delay, sperling_covariance, track_shaping_filter, weighted_variance
from rail_mbs.errors import InputError
from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import pem_psd
from rail_mbs.ride.indices import sperling_from_psd, weighted_variance_from_psd
from rail_mbs.track.spectra import load_spectrum

# a fine grid far beyond the vehicle's range, so the spectral route is an accurate integral
F = np.concatenate([np.arange(0.002, 5, 0.002), np.arange(5, 120, 0.02)])


@pytest.fixture(scope="module")
def spectrum():
    return load_spectrum("german-high")


def test_shaping_filter_reproduces_the_temporal_psd(spectrum):
    V = 300 / 3.6
    A, B, Cz, Czd = track_shaping_filter(spectrum, V)
    f = np.array([0.05, 0.5, 3.0, 30.0])
    for fi, target in zip(f, spectrum.temporal_psd(f, V, band=False)):
        s = 2j * np.pi * fi
        H = (Cz @ np.linalg.solve(s * np.eye(2) - A, B)).item()
        assert 2 * abs(H) ** 2 == pytest.approx(target, rel=1e-12)   # one-sided, unit intensity
        Hd = (Czd @ np.linalg.solve(s * np.eye(2) - A, B)).item()
        assert Hd == pytest.approx(s * H, rel=1e-12)


def test_pade_section_is_an_all_pass_delay():
    A, B, C, D = pade_delay(0.03, 4)
    for w in (1.0, 20.0, 60.0):
        H = (C @ np.linalg.solve(1j * w * np.eye(4) - A, B) + D).item()
        assert abs(H) == pytest.approx(1.0, abs=1e-12)
        assert H == pytest.approx(np.exp(-1j * w * 0.03), abs=2e-5)  # [4/4] Pade at w T <= 1.8


@pytest.mark.parametrize("absorber", [True, False])
@pytest.mark.parametrize("speed_kmh", [200.0, 350.0])
def test_covariance_agrees_with_spectral_sperling(vehicle, spectrum, absorber, speed_kmh):
    v = vehicle if absorber else vehicle.without_absorber()
    model = LinearModel.from_vehicle(v)
    cov = sperling_covariance(model, spectrum, speed_kmh / 3.6)
    psd = pem_psd(model, spectrum.with_band(1e-3, 1e6), speed_kmh, F)
    for point in ("centre", "leading", "trailing"):
        assert cov.sperling[point] == pytest.approx(sperling_from_psd(F, psd[point]), abs=0.01)
        # and much closer than the 0.01 asked for:
        assert cov.sperling[point] == pytest.approx(sperling_from_psd(F, psd[point]), abs=1e-3)


def test_covariance_wb_rms_agrees_with_spectral(vehicle, spectrum):
    model = LinearModel.from_vehicle(vehicle)
    cov = weighted_variance(model, spectrum, 300 / 3.6, weighting="wb")
    psd = pem_psd(model, spectrum.with_band(1e-3, 1e6), 300.0, F)
    for point in ("centre", "leading"):
        spectral = np.sqrt(weighted_variance_from_psd(F, psd[point], "wb"))
        assert cov.weighted_rms[point] == pytest.approx(spectral, rel=2e-3)


def test_pade_setting_is_converged(vehicle, spectrum):
    model = LinearModel.from_vehicle(vehicle)
    ref = sperling_covariance(model, spectrum, 250 / 3.6)
    for order, section in ((2, 0.02), (5, 0.05)):
        other = sperling_covariance(model, spectrum, 250 / 3.6, pade_order=order,
                                    section_delay_s=section)
        for point in ref.sperling:
            assert other.sperling[point] == pytest.approx(ref.sperling[point], abs=2e-4)


def test_covariance_needs_a_rational_spectrum(vehicle):
    with pytest.raises(InputError, match="German"):
        sperling_covariance(LinearModel.from_vehicle(vehicle), load_spectrum("china-hsr"), 80.0)
