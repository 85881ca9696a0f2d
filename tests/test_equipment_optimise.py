"""Joint tuning of equipment mounts: the search against an independent grid, and its limits.

The grid evaluates W_z by the PEM PSD and the ride module's Sperling function (not the
optimiser's own objective code) and refines around its best point; the optimiser must land
within 5 % of it on k and zeta. A design outside a limit is never returned.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import pem_psd
from rail_mbs.ride.indices import ride_indices, sperling_from_psd
from rail_mbs.studies.mount_optimisation import (
    MountLimits, OptimisationFailed, evaluate_design, optimise_mounts, worst_point_sperling,
)
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import GRAVITY, Vehicle

ROOT = Path(__file__).resolve().parents[1]
# resolves the car body modes (0.5-1.5 Hz) finely, the rest coarsely: cheap and accurate
F_HZ = np.concatenate([np.arange(0.2, 3.0, 0.01), np.arange(3.0, 30.0, 0.1)])
SPEEDS = [350.0]


@pytest.fixture(scope="module")
def spectrum():
    return load_spectrum("german-high")


@pytest.fixture(scope="module")
def one_unit(tmp_path_factory) -> Path:
    """crh-trailer with its 6 t absorber as one [[equipment]] unit 'tank' at the centre,
    travel not binding (working range 0.5 m)."""
    text = (ROOT / "models" / "crh-trailer.toml").read_text()
    text = text.replace("[absorber]\n", '[[equipment]]\nname = "tank"\nposition = 0.0\n')
    text = text.replace("working_range = 0.03         # m", "working_range = 0.5")
    path = tmp_path_factory.mktemp("one") / "one-unit.toml"
    path.write_text(text)
    return path


def grid_worst(vehicle, spectrum, k, zeta):
    m = vehicle.unit("tank").mass
    v = vehicle.with_overrides({"equipment.tank.stiffness_per_support": k,
                                "equipment.tank.damping_per_support": zeta * math.sqrt(2 * k * m)})
    r = pem_psd(LinearModel.from_vehicle(v), spectrum, SPEEDS[0], F_HZ)
    return max(sperling_from_psd(r.f_hz, r[p]) for p in ("centre", "leading", "trailing"))


def test_finds_the_optimum_of_a_single_centred_unit(one_unit, spectrum):
    vehicle = Vehicle.load(one_unit)
    result = optimise_mounts(vehicle, spectrum, ["tank"], SPEEDS,
                             limits=MountLimits(max_sag_m=2.0), f_hz=F_HZ)
    got = result.after.units["tank"]
    # the independent grid: 9 x 9, then twice 7 x 7 around the best, each 3x narrower
    k_lo, k_hi, z_lo, z_hi = math.log(2e4), math.log(1.8e5), 0.02, 0.4
    best = None
    for n in (9, 7, 7):
        for lk in np.linspace(k_lo, k_hi, n):
            for z in np.linspace(z_lo, z_hi, n):
                value = grid_worst(vehicle, spectrum, math.exp(lk), z)
                if best is None or value < best[0]:
                    best = (value, lk, z)
        dk, dz = (k_hi - k_lo) / 6, (z_hi - z_lo) / 6
        k_lo, k_hi = best[1] - dk, best[1] + dk
        z_lo, z_hi = max(best[2] - dz, 0.02), best[2] + dz
    assert got["stiffness_per_support"] == pytest.approx(math.exp(best[1]), rel=0.05)
    assert got["damping_ratio"] == pytest.approx(best[2], rel=0.05)
    assert result.after.worst_sperling <= best[0] + 1e-4
    assert result.after.worst_sperling < result.before.worst_sperling
    assert result.status == "ok" and result.after.within_limits(MountLimits(max_sag_m=2.0)) == []


def test_the_objective_is_the_worst_point_of_the_ride_module(one_unit, spectrum):
    vehicle = Vehicle.load("crh-trailer-3-equipment")
    model = LinearModel.from_vehicle(vehicle)
    worst, table = worst_point_sperling(model, spectrum, [300.0], F_HZ)
    r = pem_psd(model, spectrum, 300.0, F_HZ)
    for p in table:
        want = ride_indices(psd=r[p], f_hz=F_HZ, lines=r.line_pairs(p)).sperling
        assert table[p][0] == pytest.approx(want, rel=1e-12)
    assert worst == max(v[0] for v in table.values())


def test_a_binding_travel_limit_is_kept(one_unit, spectrum):
    vehicle = Vehicle.load(one_unit)
    free = evaluate_design(vehicle, spectrum, SPEEDS, ["tank"], F_HZ).units["tank"]
    # a working range just below today's travel: the search must stay inside it or fail
    tight = vehicle.with_overrides({"equipment.tank.working_range":
                                    0.8 * free["travel_3sigma_m"]})
    limits = MountLimits(max_sag_m=0.5)
    try:
        result = optimise_mounts(tight, spectrum, ["tank"], SPEEDS, limits=limits, f_hz=F_HZ)
    except OptimisationFailed as failure:
        assert failure.result.status != "ok"
        return
    u = result.after.units["tank"]
    assert u["travel_3sigma_m"] <= u["working_range_m"]
    assert u["static_sag_m"] <= 0.5 + 1e-12
    assert u["stiffness_per_support"] >= 6000.0 * GRAVITY / (2 * 0.5) * (1 - 1e-12)


def test_an_impossible_limit_is_a_failure_not_a_design(one_unit, spectrum):
    vehicle = Vehicle.load(one_unit).with_overrides({"equipment.tank.working_range": 1e-4})
    with pytest.raises(OptimisationFailed) as info:
        optimise_mounts(vehicle, spectrum, ["tank"], SPEEDS, limits=MountLimits(max_sag_m=2.0),
                        f_hz=F_HZ, max_evaluations=60)
    assert info.value.result.status in ("outside the limits", "not converged")
    assert "travel" in str(info.value) or "did not converge" in str(info.value)


@pytest.mark.slow      # three command runs on the full frequency grid (about 35 s)
def test_command_writes_the_file_table_and_plot_or_exits_1(one_unit, tmp_path):
    run = subprocess.run([sys.executable, "-m", "rail_mbs", "equipment", "optimise", "--model",
                          str(one_unit), "--units", "tank", "--speeds", "350", "--max-sag",
                          "2", "--out", str(tmp_path), "--json"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    doc = json.loads(run.stdout)
    assert doc["status"] == "ok" and doc["after"]["worst_sperling"] < doc["before"]["worst_sperling"]
    written = Vehicle.load(tmp_path / "one-unit-optimised.toml")
    assert written.unit("tank").stiffness_per_support == pytest.approx(
        doc["after"]["units"]["tank"]["stiffness_per_support"], rel=1e-12)
    assert (tmp_path / "optimise.md").read_text().count("| tank |") == 2
    assert (tmp_path / "optimise_convergence.png").stat().st_size > 0
    # too few evaluations: exit 1 with the reason, no vehicle file
    out = tmp_path / "short"
    run = subprocess.run([sys.executable, "-m", "rail_mbs", "equipment", "optimise", "--model",
                          str(one_unit), "--units", "tank", "--speeds", "350", "--max-sag", "2",
                          "--max-evaluations", "4", "--out", str(out)], capture_output=True,
                         text=True)
    assert run.returncode == 1 and "did not converge" in run.stderr
    assert not (out / "one-unit-optimised.toml").exists()
    run = subprocess.run([sys.executable, "-m", "rail_mbs", "equipment", "optimise", "--model",
                          str(one_unit), "--units", "tnak", "--out", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 2 and "tnak" in run.stderr and "Traceback" not in run.stderr
