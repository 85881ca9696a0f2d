"""2-DOF absorber theory (rail_mbs.absorber.theory), the `absorber tune` command and Fig. 2."""

import json
import math

import numpy as np
import pytest

from rail_mbs.absorber import theory as absorber
from rail_mbs.cli import main
from rail_mbs.errors import InputError

MU_PAPER = 0.1
MU_VEHICLE = 6000.0 / 39000.0  # m_e/m_b of docs/theory.md §1


def accelerance_from_equations_of_motion(lam, mu, beta, zeta):
    """|ẍ_main|/(F/M) by solving the 2-DOF equations of motion (M = 1, k = 1, F = 1).

    Absorber: mass μ, stiffness μβ², damping 2ζμ (ζ = c/(2 m_a ω_main)).
    """
    k_a, c_a = mu * beta**2, 2 * zeta * mu
    out = []
    for w in np.atleast_1d(lam):
        z = k_a + 1j * w * c_a
        dyn = np.array([[1 + z - w**2, -z], [-z, z - mu * w**2]])
        x = np.linalg.solve(dyn, [1.0, 0.0])
        out.append(w**2 * abs(x[0]))
    return np.array(out)


def test_amplification_matches_equations_of_motion():
    rng = np.random.default_rng(7)
    lam = np.linspace(0.05, 2.5, 37)
    for _ in range(5):
        mu, beta, zeta = rng.uniform(0.02, 0.5), rng.uniform(0.7, 1.2), rng.uniform(0.01, 0.6)
        np.testing.assert_allclose(absorber.amplification(lam, mu, beta, zeta),
                                   accelerance_from_equations_of_motion(lam, mu, beta, zeta),
                                   rtol=1e-10)


def test_rigid_limit_and_high_frequency_limit():
    lam = np.array([0.3, 0.8, 1.3, 2.0])
    mu, beta = 0.1, 0.95
    np.testing.assert_allclose(absorber.amplification_squared(lam, mu, beta, np.inf),
                               lam**4 / (1 - (1 + mu) * lam**2) ** 2, rtol=1e-12)
    np.testing.assert_allclose(absorber.amplification_squared(lam, mu, beta, np.inf),
                               absorber.amplification_squared(lam, mu, beta, 1e6), rtol=1e-6)
    assert absorber.amplification(1e4, mu, beta, 0.2) == pytest.approx(1.0, rel=1e-6)


@pytest.mark.parametrize("beta", [0.85, 0.95, 1.0])
def test_every_damping_curve_passes_through_p_and_q(beta):
    lam_p, lam_q, (h_p, h_q) = absorber.fixed_points(MU_PAPER, beta)
    assert 0 < lam_p < lam_q
    for zeta in (0.0, 0.03, 0.18, 0.7, 5.0, np.inf):
        got = absorber.amplification([lam_p, lam_q], MU_PAPER, beta, zeta)
        np.testing.assert_allclose(got, [h_p, h_q], rtol=1e-9)


def test_optimal_frequency_ratio_makes_p_and_q_equally_high():
    beta = absorber.optimal_frequency_ratio(MU_PAPER)
    assert beta == pytest.approx(1 / math.sqrt(1.1), rel=1e-15)
    _, _, (h_p, h_q) = absorber.fixed_points(MU_PAPER, beta)
    assert h_p == pytest.approx(h_q, rel=1e-12)
    assert h_p == pytest.approx(absorber.fixed_point_height(MU_PAPER), rel=1e-12)
    assert h_p == pytest.approx(math.sqrt(2 / 0.11), rel=1e-12)
    # Den Hartog's displacement tuning 1/(1+μ) does not equalise the acceleration heights
    _, _, (h_p, h_q) = absorber.fixed_points(MU_PAPER, 1 / 1.1)
    assert abs(h_p - h_q) > 0.1


def test_fixed_point_dampings_put_horizontal_tangents_at_p_and_q():
    beta = absorber.optimal_frequency_ratio(MU_PAPER)
    lam_p, lam_q, _ = absorber.fixed_points(MU_PAPER, beta)
    zeta_p, zeta_q = absorber.fixed_point_damping_ratios(MU_PAPER)
    h = 1e-6
    for lam, zeta in ((lam_p, zeta_p), (lam_q, zeta_q)):
        slope = (absorber.amplification_squared(lam + h, MU_PAPER, beta, zeta)
                 - absorber.amplification_squared(lam - h, MU_PAPER, beta, zeta)) / (2 * h)
        other = (absorber.amplification_squared(lam + h, MU_PAPER, beta, 1.3 * zeta)
                 - absorber.amplification_squared(lam - h, MU_PAPER, beta, 1.3 * zeta)) / (2 * h)
        assert abs(slope) < 1e-5 * abs(other)


@pytest.mark.parametrize("mu", [MU_PAPER, MU_VEHICLE, 0.5])
def test_optimal_damping_minimises_the_peak(mu):
    t = absorber.tune(mu)
    peak = t.peak_amplification
    assert peak == pytest.approx(absorber.peak_amplification(mu, t.frequency_ratio,
                                                             t.zeta_main), rel=1e-12)
    for factor in (0.97, 0.995, 1.005, 1.03):
        assert absorber.peak_amplification(mu, t.frequency_ratio,
                                           factor * t.zeta_main) > peak * (1 + 1e-7)
    zeta_p, zeta_q = absorber.fixed_point_damping_ratios(mu)
    assert zeta_p < t.zeta_main < zeta_q
    # no curve can be below the fixed points
    assert absorber.fixed_point_height(mu) < peak < 1.1 * absorber.fixed_point_height(mu)
    # the peak found is the true maximum of a dense grid (and not above it)
    lam = np.linspace(0.5, 1.5, 200001)
    grid_max = absorber.amplification(lam, mu, t.frequency_ratio, t.zeta_main).max()
    assert grid_max <= peak * (1 + 1e-12)
    assert grid_max == pytest.approx(peak, rel=1e-8)


def test_closed_form_damping_is_close_to_numerical_minimax():
    for mu in (MU_PAPER, MU_VEHICLE):
        assert absorber.optimal_damping_ratio(mu) == pytest.approx(
            absorber.optimal_damping_ratio_closed_form(mu), rel=1e-3)
    assert absorber.optimal_damping_ratio_closed_form(0.1) == pytest.approx(
        math.sqrt(0.3 / (4 * 1.1 * 2.1)), rel=1e-15)


def test_reference_tunings():
    # Reference results (2025, this module; backed by the tests above):
    t = absorber.tune(MU_PAPER)
    assert (t.frequency_ratio, t.zeta_main, t.peak_amplification) == pytest.approx(
        (0.9534626, 0.1800832, 4.323291), rel=1e-6)
    t = absorber.tune(MU_VEHICLE)
    assert (t.frequency_ratio, t.zeta_main, t.peak_amplification) == pytest.approx(
        (0.9309493, 0.2154412, 3.428031), rel=1e-6)


def test_small_mass_ratio_limits():
    mu = 1e-4
    t = absorber.tune(mu)
    assert t.frequency_ratio == pytest.approx(1.0, abs=1e-4)
    assert t.zeta_main == pytest.approx(math.sqrt(3 * mu / 8), rel=1e-3)
    assert t.peak_amplification == pytest.approx(math.sqrt(2 / mu), rel=1e-3)


def test_bad_mass_ratio_is_an_input_error():
    for bad in (0.0, -0.1, float("nan"), "x"):
        with pytest.raises(InputError, match="mass_ratio"):
            absorber.tune(bad)


# ------------------------------------------------------------------------------------------
# H2 optimum
# ------------------------------------------------------------------------------------------

def test_h2_variance_matches_closed_form_integral():
    rng = np.random.default_rng(3)
    for _ in range(5):
        mu, beta, zeta = rng.uniform(0.02, 1.0), rng.uniform(0.6, 1.3), rng.uniform(0.02, 0.8)
        closed = (1 - 2 * beta**2 + (1 + mu) * beta**4 + 4 * zeta**2) / (4 * mu * zeta)
        assert absorber.h2_variance(mu, beta, zeta) == pytest.approx(closed, rel=1e-9)


@pytest.mark.parametrize("response", sorted(absorber.H2_RESPONSES))
def test_h2_optimum_matches_closed_forms(response):
    for mu in (MU_PAPER, MU_VEHICLE):
        h2 = absorber.h2_optimum(mu, response)
        beta, zeta = absorber.h2_optimum_closed_form(mu, response)
        assert h2.frequency_ratio == pytest.approx(beta, rel=1e-6)
        assert h2.damping_ratio == pytest.approx(zeta, rel=1e-6)
        # and it is a minimum
        for db, dz in ((1.01, 1), (0.99, 1), (1, 1.05), (1, 0.95)):
            assert absorber.h2_variance(mu, beta * db, zeta * dz, response) > h2.variance
    h2 = absorber.h2_optimum(MU_PAPER)
    assert h2.variance == pytest.approx(1 / math.sqrt(0.11), rel=1e-9)


# ------------------------------------------------------------------------------------------
# physical suspension
# ------------------------------------------------------------------------------------------

def test_bounce_suspension_realises_the_tuning():
    m_b, f_main = 39000.0, 0.9
    s = absorber.absorber_suspension(m_b, f_main, MU_VEHICLE)
    t = absorber.tune(MU_VEHICLE)
    m_a = 6000.0
    assert s.absorber_mass_or_inertia == pytest.approx(m_a)
    assert math.sqrt(s.stiffness / m_a) / (2 * math.pi) == pytest.approx(
        t.frequency_ratio * f_main, rel=1e-12)
    assert s.damping / (2 * m_a * 2 * math.pi * f_main) == pytest.approx(t.zeta_main,
                                                                         rel=1e-12)
    assert s.stiffness_per_support * 2 == pytest.approx(s.stiffness)
    assert s.damping_per_support * 2 == pytest.approx(s.damping)


def test_pitch_suspension_uses_the_papers_damping_definition():
    j_b, f_main, l_e = 1.744e6, 1.2, 2.0
    mu_j = 47000.0 / j_b
    s = absorber.absorber_suspension(j_b, f_main, mu_j, mode="pitch", support_half_span_m=l_e)
    t = absorber.tune(mu_j)
    omega = 2 * math.pi * f_main
    # two supports k, c at ±l_e: k_θ = 2 k l_e², and ζ = c l_e²/(J_a ω_main)
    assert 2 * s.stiffness_per_support * l_e**2 == pytest.approx(47000.0 * (t.frequency_ratio
                                                                            * omega) ** 2)
    assert s.damping_per_support * l_e**2 / (47000.0 * omega) == pytest.approx(t.zeta_main)
    assert absorber.support_half_span_for_pitch(s.stiffness, s.stiffness_per_support) == (
        pytest.approx(l_e))


def test_suspension_rejects_a_tuning_for_another_mass_ratio():
    with pytest.raises(InputError, match="mass_ratio"):
        absorber.absorber_suspension(39000.0, 0.9, 0.2, tuning=absorber.tune(0.1))


# ------------------------------------------------------------------------------------------
# CLI and figure
# ------------------------------------------------------------------------------------------

def test_cli_tune_json(capsys):
    assert main(["absorber", "tune", "--mass-ratio", "0.1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out) == ["mass_ratio", "frequency_ratio", "damping_ratio", "peak_amplification"]
    t = absorber.tune(0.1)
    assert out == pytest.approx(t.to_json(), rel=1e-12)
    assert out["frequency_ratio"] == pytest.approx(1 / math.sqrt(1.1))
    # independent of the code under test: Den Hartog-style closed form and the P/Q height
    assert out["damping_ratio"] == pytest.approx(math.sqrt(0.3 / (4 * 1.1 * 2.1)), rel=1e-3)
    assert math.sqrt(2 / 0.11) < out["peak_amplification"] < 1.02 * math.sqrt(2 / 0.11)


def test_cli_tune_table(capsys):
    assert main(["absorber", "tune", "--mass-ratio", "0.1"]) == 0
    assert "0.953463" in capsys.readouterr().out


@pytest.mark.parametrize("bad", ["0", "-0.2", "abc", "nan"])
def test_cli_bad_mass_ratio_exits_2_with_one_line(bad, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["absorber", "tune", f"--mass-ratio={bad}"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--mass-ratio" in err


def test_fig2_marks_p_and_q_on_the_curves():
    from rail_mbs.absorber.plots import plot_fig2
    import matplotlib.pyplot as plt

    fig = plot_fig2(mass_ratio=0.1)
    ax = fig.axes[0]
    labels = [line.get_label() for line in ax.get_lines()]
    assert labels[:2] == ["ζ = 0", "ζ = ∞"] and labels[2].startswith("ζ_opt")
    lam_p, lam_q, (h_p, h_q) = absorber.fixed_points(0.1, absorber.optimal_frequency_ratio(0.1))
    markers = ax.get_lines()[3]
    np.testing.assert_allclose(markers.get_xdata(), [lam_p, lam_q])
    np.testing.assert_allclose(markers.get_ydata(), [h_p, h_q])
    plt.close(fig)
