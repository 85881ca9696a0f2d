"""PEM against the cross-spectral route H S_in H^H, and its conventions."""

import numpy as np
import pytest

from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import default_frequency_grid, pem_psd, pem_psd_speeds
from rail_mbs.track.spectra import load_spectrum


@pytest.fixture
def spectrum():
    return load_spectrum("german-high")


def test_pem_equals_h_s_in_h_hermitian(vehicle, spectrum):
    model = LinearModel.from_vehicle(vehicle)
    f = np.array([0.3, 0.7, 1.3, 4.0, 11.0, 27.0])
    V = 350 / 3.6
    result = pem_psd(model, spectrum, 350.0, f)
    lags = np.array([0.0, 2.5, 17.8, 20.3]) / V
    rows = model.output_rows()
    for i, fi in enumerate(f):
        w = 2 * np.pi * fi
        S_z = (2 * np.pi / V) * spectrum.S_omega(w / V)
        # S_in,jk = S_z exp(i w (t_j - t_k)) ... cross-spectral matrix of the four wheel inputs
        S_in = S_z * np.exp(-1j * w * (lags[:, None] - lags[None, :]))
        H = np.linalg.solve(model.K - w ** 2 * model.M + 1j * w * model.C,
                            model.K_w + 1j * w * model.C_w)
        Ha = -w ** 2 * rows @ H          # acceleration outputs per wheel input
        S_out = Ha @ S_in @ Ha.conj().T
        for j, name in enumerate(("bounce", "pitch", "centre", "leading", "trailing")):
            assert result[name][i] == pytest.approx(S_out[j, j].real, rel=1e-10)
            assert abs(S_out[j, j].imag) < 1e-12 * abs(S_out[j, j])


def test_point_outputs_follow_rigid_body_kinematics(vehicle, spectrum):
    """Centre equals bounce; leading/trailing PSDs come from z - x theta with coherent parts."""
    model = LinearModel.from_vehicle(vehicle)
    r = pem_psd(model, spectrum, 300.0)
    assert np.allclose(r["centre"], r["bounce"])
    # |a_b - l_b a_th|^2 + |a_b + l_b a_th|^2 = 2(|a_b|^2 + l_b^2 |a_th|^2)
    assert np.allclose(r["leading"] + r["trailing"], 2 * (r["bounce"] + 8.9 ** 2 * r["pitch"]),
                       rtol=1e-9)


def test_spectrum_band_is_honoured(vehicle, spectrum):
    model = LinearModel.from_vehicle(vehicle)
    f = np.array([0.15, 0.25])                     # at 350 km/h, lambda = V/f = 648 m, 389 m
    r = pem_psd(model, spectrum, 350.0, f)
    assert r["bounce"][0] == 0.0 and r["bounce"][1] > 0.0


def test_speed_sweep_shares_receptance(vehicle, spectrum):
    model = LinearModel.from_vehicle(vehicle)
    f = default_frequency_grid()
    assert f[0] == pytest.approx(0.1) and f[-1] == pytest.approx(40.0)
    assert np.diff(f[f < 5]).max() <= 0.005 + 1e-12
    a, b = pem_psd_speeds(model, spectrum, [200.0, 400.0], f)
    assert np.array_equal(a["pitch"], pem_psd(model, spectrum, 200.0, f)["pitch"])
    assert b.speed_kmh == 400.0
    # the shared (modal) receptance against the direct solve, at the second speed, whole grid
    V, w = 400 / 3.6, 2 * np.pi * f
    Ha = -(w**2)[:, None, None] * (model.output_rows() @ model.receptance(f, method="solve"))
    lags = np.array([0.0, 2.5, 17.8, 20.3]) / V
    direct = np.abs(Ha @ np.exp(-1j * w[:, None] * lags)[:, :, None])[:, :, 0] ** 2
    direct *= spectrum.temporal_psd(f, V)[:, None]
    for j, name in enumerate(("bounce", "pitch", "centre", "leading", "trailing")):
        np.testing.assert_allclose(b[name], direct[:, j], rtol=1e-9, atol=1e-12 * direct[:, j].max())


def test_absorber_lowers_the_car_body_bounce_peak(vehicle, spectrum):
    f = default_frequency_grid(f_max=3.0)
    with_ = pem_psd(LinearModel.from_vehicle(vehicle), spectrum, 350.0, f)
    without = pem_psd(LinearModel.from_vehicle(vehicle.without_absorber()), spectrum, 350.0, f)
    assert with_.peak("bounce", 0.3, 3)[1] < 0.7 * without.peak("bounce", 0.3, 3)[1]
