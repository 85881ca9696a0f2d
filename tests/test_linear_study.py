"""Linear study: CLI contracts, absorber re-tuning, ride table consistency."""

import json

import numpy as np
import pytest

from rail_mbs.absorber.theory import optimal_frequency_ratio, tune
from rail_mbs.errors import InputError
from rail_mbs.linear.model import LinearModel
from rail_mbs.absorber.tuning import main_system_frequencies, retune_absorber
from rail_mbs.studies.linear import ride_vs_speed
from rail_mbs.sweep.linear_engine import evaluate_case
from rail_mbs.linear.modal import modal_analysis
from rail_mbs.linear.pem import pem_psd
from rail_mbs.ride.indices import sperling_from_psd
from rail_mbs.track.spectra import load_spectrum


@pytest.mark.slow
def test_psd_command_writes_contract_csv(tmp_path, run_cli):
    status, out, err = run_cli("psd", "--speed", 350, "--out", tmp_path)
    assert status == 0, err
    lines = (tmp_path / "psd.csv").read_text().splitlines()
    assert lines[0] == "frequency_hz,bounce,pitch,centre,leading,trailing"
    data = np.loadtxt(tmp_path / "psd.csv", delimiter=",", skiprows=1)
    assert data[0, 0] == pytest.approx(0.1) and data[-1, 0] == pytest.approx(40.0)
    # the columns are in header order: rigid-body kinematics of the car body (x = 0, +-l_b)
    f, bounce, pitch, centre, leading, trailing = data.T
    np.testing.assert_allclose(centre, bounce, rtol=1e-9)
    np.testing.assert_allclose(leading + trailing, 2 * (bounce + 8.9**2 * pitch), rtol=1e-8)
    assert not np.allclose(leading, trailing, rtol=1e-3)
    assert (tmp_path / "psd.png").stat().st_size > 10_000
    assert not list(tmp_path.glob(".*"))  # no temporary files left behind


def test_ride_command_json_contract_and_routes_agree(run_cli):
    status, out, err = run_cli("ride", "--speeds", "200,300,400", "--json")
    assert status == 0, err
    doc = json.loads(out)
    assert doc["speeds_kmh"] == [200.0, 300.0, 400.0]
    for key in ("sperling", "sperling_cubic", "sperling_gbt5599", "sperling_covariance"):
        assert set(doc[key]) == {"centre", "leading", "trailing"}
        assert all(len(v) == 3 for v in doc[key].values())
    for p in ("centre", "leading", "trailing"):
        assert np.allclose(doc["sperling"][p], doc["sperling_covariance"][p], atol=0.01)


@pytest.mark.parametrize("argv, text", [
    (("ride", "--speeds", "200,-5"), "positive"),
    (("ride", "--speeds", ","), "no speed"),
    (("psd", "--speed", "350", "--spectrum", "german-hihg", "--out", "x"), "german-high"),
    (("modes", "--model", "nope"), "unknown vehicle"),
])
def test_bad_arguments_one_line_exit_2(run_cli, argv, text, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, out, err = run_cli(*argv)
    assert status == 2 and text in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "x").exists()


def test_ride_table_matches_direct_psd_route(vehicle):
    spectrum = load_spectrum("german-high")
    table = ride_vs_speed(vehicle, spectrum, [300.0])
    direct = pem_psd(LinearModel.from_vehicle(vehicle), spectrum, 300.0)
    assert table.sperling["leading"][0] == pytest.approx(
        sperling_from_psd(direct.f_hz, direct["leading"]), rel=1e-12)
    case = evaluate_case({"speed_kmh": 300.0})
    assert case["sperling"]["leading"] == pytest.approx(table.sperling["leading"][0], rel=1e-12)


def test_retuned_absorber_has_the_fixed_point_frequency_ratios(vehicle):
    mu_m, mu_J = 0.1, 0.05
    tuned = retune_absorber(vehicle, mass_ratio=mu_m, inertia_ratio=mu_J)
    f_b, f_p = main_system_frequencies(vehicle)
    ab = tuned.absorber
    assert ab.mass == pytest.approx(mu_m * vehicle.car_body.mass)
    # absorber alone on its supports (car body held): bounce and pitch natural frequencies
    f_abs_bounce = np.sqrt(2 * ab.stiffness_per_side / ab.mass) / (2 * np.pi)
    f_abs_pitch = np.sqrt(2 * ab.stiffness_per_side * ab.half_support_span ** 2
                          / ab.pitch_inertia) / (2 * np.pi)
    assert f_abs_bounce / f_b == pytest.approx(optimal_frequency_ratio(mu_m), rel=1e-9)
    assert f_abs_pitch / f_p == pytest.approx(optimal_frequency_ratio(mu_J), rel=1e-9)
    zeta = 2 * ab.damping_per_side / (2 * ab.mass * 2 * np.pi * f_b)
    assert zeta == pytest.approx(tune(mu_m).zeta_main, rel=1e-9)


def test_main_system_frequency_is_the_six_dof_car_body_bounce(vehicle):
    bare = LinearModel.from_vehicle(vehicle.without_absorber())
    modes = modal_analysis(bare.M, 0 * bare.C, bare.K, bare.dofs)
    f_b, f_p = main_system_frequencies(vehicle)
    assert f_b == pytest.approx(next(m.natural_frequency_hz for m in modes
                                     if m.name == "car body bounce"))
    assert 0.6 < f_b < 0.8 and 0.8 < f_p < 1.0
    # Closed forms (undamped, 6 DOF, docs/theory.md §1 values). By symmetry car-body bounce couples only
    # with the in-phase bogie bounce zt1 = zt2 = q, car-body pitch only with the anti-phase
    # bounce zt1 = -zt2 = q (secondary deflections -(l_b th + q) and +(l_b th + q)):
    #   bounce: diag(m_b, 2 m_t), K = [[4ks, -4ks], [-4ks, 4ks + 8kp]]
    #   pitch:  diag(J_b, 2 m_t), K = [[4ks lb^2, 4ks lb], [4ks lb, 4ks + 8kp]]
    mb, jb, mt, ks, kp, lb = 39000.0, 1.744e6, 2624.0, 192e3, 1280e3, 8.9

    def lowest_hz(masses, stiffness):
        w2 = np.linalg.eigvals(np.linalg.solve(np.diag(masses), np.array(stiffness))).real
        return np.sqrt(w2.min()) / (2 * np.pi)

    assert f_b == pytest.approx(lowest_hz([mb, 2 * mt], [[4 * ks, -4 * ks],
                                                         [-4 * ks, 4 * ks + 8 * kp]]), rel=1e-9)
    assert f_p == pytest.approx(lowest_hz([jb, 2 * mt], [[4 * ks * lb**2, 4 * ks * lb],
                                                         [4 * ks * lb, 4 * ks + 8 * kp]]),
                                rel=1e-9)


def test_retune_without_absorber_is_an_input_error(vehicle):
    with pytest.raises(InputError, match="no absorber"):
        retune_absorber(vehicle.without_absorber(), mass_ratio=0.1)


def test_unwritable_output_is_one_line_exit_2(run_cli, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    status, out, err = run_cli("psd", "--speed", 300, "--out", blocker / "sub")
    assert status == 2 and "cannot write" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_output_into_a_closed_pipe_is_not_an_error():
    """BrokenPipeError (an OSError) must not be reported as 'cannot write', exit 2."""
    import subprocess
    import sys

    code = ("import io, sys\n"
            "from rail_mbs.cli import main\n"
            "class Closed(io.StringIO):\n"
            "    def write(self, s): raise BrokenPipeError(32, 'Broken pipe')\n"
            "    def fileno(self): return sys.__stdout__.fileno()\n"
            "sys.stdout = Closed()\n"
            "status = main(['absorber', 'tune', '--mass-ratio', '0.1'])\n"
            "sys.stdout = sys.__stdout__\n"
            "sys.stderr.write(f'status={status}')\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.stderr.strip() == "status=0"
