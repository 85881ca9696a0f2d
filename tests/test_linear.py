"""Linear model, modes and PEM against closed forms and independent routes."""

import numpy as np
import pytest

from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.modal import modal_analysis


@pytest.fixture
def model(vehicle):
    return LinearModel.from_vehicle(vehicle)


def test_assembled_matrices_match_hand_derivation(vehicle, model):
    ks, kp, ke = 192e3, 1280e3, 47e3
    cs = 10e3
    lb, lw, le = 8.9, 1.25, 2.0
    K, C = model.K, model.C
    assert K[0, 0] == pytest.approx(4 * ks + 2 * ke)
    assert K[1, 1] == pytest.approx(4 * ks * lb ** 2 + 2 * ke * le ** 2)
    assert K[2, 2] == pytest.approx(2 * ks + 4 * kp)
    assert K[3, 3] == pytest.approx(4 * kp * lw ** 2)
    assert K[0, 2] == pytest.approx(-2 * ks)
    assert K[1, 2] == pytest.approx(2 * ks * lb)     # car-body point z_b - l_b th_b over bogie 1
    assert K[1, 4] == pytest.approx(-2 * ks * lb)
    assert K[6, 6] == pytest.approx(2 * ke) and K[7, 7] == pytest.approx(2 * ke * le ** 2)
    assert C[0, 0] == pytest.approx(4 * cs + 2 * 8e3)
    # wheel inputs: w1 under bogie 1 at +l_w
    assert model.K_w[2, 0] == pytest.approx(2 * kp) and model.K_w[3, 0] == pytest.approx(-2 * kp * lw)
    assert model.K_w[3, 1] == pytest.approx(2 * kp * lw)
    assert np.diag(model.M).tolist() == [39000, 1.744e6, 2624, 1047, 2624, 1047, 6000, 47000]


def test_matrices_symmetric_and_definite(model):
    for mat in (model.M, model.C, model.K):
        assert np.allclose(mat, mat.T)
    assert np.linalg.eigvalsh(model.M).min() > 0
    assert np.linalg.eigvalsh(model.K).min() > 0          # wheels held: no rigid-body mode
    assert np.linalg.eigvalsh(model.C).min() > -1e-6


def test_uniform_track_lift_is_a_rigid_lift(vehicle):
    for v in (vehicle, vehicle.without_absorber()):
        m = LinearModel.from_vehicle(v)
        z = m.static_response([0.01] * 4)
        expected = np.tile([0.01, 0.0], m.n_dof // 2)
        assert np.allclose(z, expected, atol=1e-12)


def test_single_dof_receptance_matches_closed_form(vehicle):
    m, k, c = 1000.0, 4.0e5, 3.0e3
    one = LinearModel(vehicle, ["z_b"], np.array([[m]]), np.array([[c]]), np.array([[k]]),
                      np.array([[k, 0, 0, 0]]), np.array([[c, 0, 0, 0]]))
    f = np.array([0.5, 2.0, 3.18, 10.0])
    w = 2 * np.pi * f
    H = one.receptance(f)[:, 0, 0]
    expected = (k + 1j * c * w) / (k - m * w ** 2 + 1j * c * w)
    assert np.allclose(H, expected, rtol=1e-12)


def test_undamped_bounce_modes_match_two_dof_closed_form(vehicle, model):
    bare = LinearModel.from_vehicle(vehicle.without_absorber())
    modes = {m.name: m.natural_frequency_hz
             for m in modal_analysis(bare.M, 0 * bare.C, bare.K, bare.dofs)}
    # By symmetry the in-phase bounce of both bogies couples only with car body bounce:
    # mb zb'' + 4ks (zb - zt) = 0;  2 mt zt'' + 4 ks (zt - zb) + 8 kp zt = 0
    mb, mt, ks, kp = 39000.0, 2624.0, 192e3, 1280e3
    Mr = np.diag([mb, 2 * mt])
    Kr = np.array([[4 * ks, -4 * ks], [-4 * ks, 4 * ks + 8 * kp]])
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(Mr, Kr)).real)
    f_closed = np.sqrt(w2) / (2 * np.pi)
    assert modes["car body bounce"] == pytest.approx(f_closed[0], rel=1e-9)
    assert modes["bogie bounce (in-phase)"] == pytest.approx(f_closed[1], rel=1e-9)
    # Bogie pitch: J_t th'' + 4 kp lw^2 th = 0, identical for both bogies
    f_pitch = np.sqrt(4 * kp * 1.25 ** 2 / 1047.0) / (2 * np.pi)
    assert modes["leading bogie pitch"] == pytest.approx(f_pitch, rel=1e-9)
    assert modes["trailing bogie pitch"] == pytest.approx(f_pitch, rel=1e-9)


def test_mode_names_with_absorber(model):
    names = {m.name for m in modal_analysis(model.M, model.C, model.K, model.dofs)}
    assert {"bogie bounce (in-phase)", "bogie bounce (anti-phase)", "leading bogie pitch",
            "trailing bogie pitch"} <= names
    assert any("absorber bounce" in n for n in names)
    assert any("absorber pitch" in n for n in names)
    assert any("car body bounce" in n for n in names) and any("car body pitch" in n for n in names)


def test_state_space_reproduces_the_receptance(model):
    A, B = model.state_space()
    f = np.array([0.7, 5.0])
    n = model.n_dof
    for fi, H in zip(f, model.receptance(f)):
        s = 2j * np.pi * fi
        # u = [z_w; s z_w]  ->  X = (sI - A)^-1 B u, first n entries are Z
        G = np.linalg.solve(s * np.eye(2 * n) - A, B)
        H_ss = G[:n, :4] + s * G[:n, 4:]
        assert np.allclose(H_ss, H, rtol=1e-9, atol=1e-12)


def test_modal_superposition_receptance_equals_direct_solve(model):
    f = np.linspace(0.1, 40.0, 300)
    assert np.allclose(model.receptance(f, method="modal"), model.receptance(f, method="solve"),
                       rtol=1e-9, atol=1e-12)
