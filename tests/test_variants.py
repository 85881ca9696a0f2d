"""Comparing variants: named overrides, several --model in psd and ride, PSD figures that
read well."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import pem_psd
from rail_mbs.ride.psd import energy_band_limits
from rail_mbs.track.spectra import load_spectrum


def test_a_vehicle_with_overrides_is_named_for_what_changed(vehicle):
    stiffer = vehicle.with_overrides({"absorber.stiffness_per_side": 60e3})
    assert stiffer.name == "crh-trailer (absorber.stiffness_per_side = 60000)"
    two = vehicle.with_overrides({"absorber.mass": 8000.0, "absorber.mounts": 6})
    assert two.name == "crh-trailer (absorber.mass = 8000, absorber.mounts = 6)"
    same = vehicle.with_overrides({"car_body.mass": vehicle.car_body.mass})
    assert same.name == vehicle.name
    assert stiffer.absorber.stiffness_per_side == 60e3


def test_psd_plot_takes_a_label_and_overlays(vehicle):
    spectrum = load_spectrum("german-high")
    a = pem_psd(LinearModel.from_vehicle(vehicle), spectrum, 350.0)
    b = pem_psd(LinearModel.from_vehicle(vehicle.without_absorber()), spectrum, 350.0)
    fig = a.plot(("bounce", "pitch", "centre", "leading", "trailing"), label="with absorber")
    b.plot(("bounce", "pitch", "centre", "leading", "trailing"), axes=fig.axes[:5],
           label="without", color="k")
    assert len(fig.axes) == 6 and not fig.axes[5].axison      # 2 x 3 grid, one cell free
    rows = {round(ax.get_position().y0, 3) for ax in fig.axes[:5]}
    assert len(rows) == 2
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["with absorber", "without"]
    # the y-range follows the energy, not the wheelbase notches near 1e-14
    low, high = ax.get_ylim()
    tops = (np.max(a["bounce"]), np.max(b["bounce"]))   # each line's band maximum
    assert high == pytest.approx(3 * max(tops), rel=1e-9)
    assert low == pytest.approx(min(tops) * 1e-5, rel=1e-9)
    assert np.min(a["bounce"][a["bounce"] > 0]) < 1e-12   # the notches are there


def test_energy_band_limits_on_a_peak_with_a_notch():
    f = np.linspace(0.0, 50.0, 50001)
    psd = 1.0 / (1.0 + ((f - 1.0) / 0.05) ** 2)      # all energy near 1 Hz
    psd[(f > 5.0) & (f < 5.01)] = 1e-14
    low, high = energy_band_limits(f, psd)
    assert high == pytest.approx(3.0, rel=1e-6) and low == pytest.approx(1e-5, rel=1e-6)
    assert energy_band_limits(f, np.zeros_like(f)) is None


@pytest.mark.slow
def test_cli_psd_several_models_side_by_side(run_cli, tmp_path, vehicle):
    single = tmp_path / "single"
    status, out, err = run_cli("psd", "--speed", 300, "--out", single)
    assert status == 0, err
    # the per-unit table comes first; the last line says where the files went
    assert out.strip().splitlines()[-1].startswith("wrote") and "psd.csv" in out
    both = tmp_path / "both"
    status, out, err = run_cli("psd", "--speed", 300, "--model", "crh-trailer", "--variant",
                               "no-absorber", "--out", both)
    assert status == 0, err
    # today's single-model file is unchanged
    assert (both / "psd.csv").read_bytes() == (single / "psd.csv").read_bytes()
    rows = list(csv.reader((both / "psd_comparison.csv").read_text().splitlines()))
    header = rows[0]
    assert header[:2] == ["variant", "file"] and len(rows) == 3
    bare = pem_psd(LinearModel.from_vehicle(vehicle.without_absorber()),
                   load_spectrum("german-high"), 300.0)
    assert rows[2][:2] == ["crh-trailer, no absorber", "psd_variant_2.csv"]
    column = header.index("bounce_rms_0.3_3")
    assert float(rows[2][column]) == pytest.approx(bare.band_rms("bounce", 0.3, 3.0), rel=1e-9)
    np.testing.assert_allclose(np.loadtxt(both / "psd_variant_2.csv", delimiter=",",
                                          skiprows=1)[:, 1], bare["bounce"], rtol=1e-9)
    assert (both / "psd.png").is_file()


def test_cli_ride_several_models_keeps_the_single_document(run_cli, tmp_path):
    status, out, _ = run_cli("ride", "--speeds", "300,350", "--json")
    single = json.loads(out)
    status, out, _ = run_cli("ride", "--speeds", "300,350", "--no-absorber", "--json")
    bare = json.loads(out)
    status, out, err = run_cli("ride", "--speeds", "300,350", "--variant", "no-absorber",
                               "--json", "--out", tmp_path)
    assert status == 0, err
    both = json.loads(out)
    variants = both.pop("variants")
    assert both == single
    assert [v.pop("label") for v in variants] == ["crh-trailer", "crh-trailer, no absorber"]
    assert variants[0] == single and variants[1] == bare
    assert (tmp_path / "ride.png").is_file()
    csv = (tmp_path / "ride.csv").read_text().splitlines()
    assert len(csv) == 1 + 2 * 2 * 3
    status, out, _ = run_cli("ride", "--speeds", "300", "--model", "crh-trailer", "--model",
                             "crh-trailer")
    assert "[1] crh-trailer (#1)" in out and "[2] crh-trailer (#2)" in out


# ------------------------------------------------------------------------------ sweep.png
SPEED_SEED = """engine = "linear"
model = "crh-trailer"
metrics = ["sperling.centre", "band_rms.pitch_0.3_3", "wb_rms.centre"]
[base]
spectrum = "german-high"
[grid]
speed_kmh = [200, 300, 400]
seed = [1, 2]
"""


def test_sweep_plot_against_the_first_numeric_key_with_units(tmp_path, run_cli):
    from rail_mbs.errors import InputError
    from rail_mbs.sweep.linear_engine import evaluate_case
    from rail_mbs.sweep.run import load_sweep, plot_sweep, run_sweep

    path = tmp_path / "s.toml"
    path.write_text(SPEED_SEED)
    result = run_sweep(load_sweep(path), None, workers=1, progress=False, plot=False)
    fig = plot_sweep(result)
    panels = [ax for ax in fig.axes if ax.get_visible()]
    assert len(panels) == 3                              # one per metric
    assert {ax.get_xlabel() for ax in panels} == {"speed_kmh (km/h)"}
    assert [ax.get_ylabel() for ax in panels] == [
        "sperling.centre (-)", "band_rms.pitch_0.3_3 (rad/s$^2$)", "wb_rms.centre (m/s$^2$)"]
    line = panels[0].get_lines()[0]
    np.testing.assert_array_equal(line.get_xdata(), [200, 300, 400])
    direct = evaluate_case({"model": "crh-trailer", "spectrum": "german-high",
                            "speed_kmh": 300})["sperling"]["centre"]
    assert line.get_ydata()[1] == pytest.approx(direct, rel=1e-12)
    # the two seeds give the same curve on the linear engine: both stay visible
    first, second = panels[0].get_lines()
    assert first.get_marker() != second.get_marker()
    assert first.get_linestyle() != second.get_linestyle()
    # the legend sits beside the panels, not over a curve
    assert all(ax.get_legend() is None for ax in panels) and len(fig.legends) == 1
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["seed = 1", "seed = 2"]
    by_seed = plot_sweep(result, x_key="seed")
    assert by_seed.axes[0].get_xlabel() == "seed (-)"
    with pytest.raises(InputError, match="numeric varied keys: speed_kmh, seed"):
        plot_sweep(result, x_key="spectrum")
    status, _, err = run_cli("sweep", path, "--workers", 1, "--out", tmp_path / "o", "--quiet",
                             "--x", "absorber")
    assert status == 2 and "--x absorber" in err and not (tmp_path / "o").exists()


def test_psd_writes_the_first_vehicle_once(tmp_path, run_cli):
    from rail_mbs.folders import load_psd_variants

    out = tmp_path / "both"
    status, stdout, err = run_cli("psd", "--speed", 300, "--model", "crh-trailer", "--variant",
                                  "no-absorber", "--out", out)
    assert status == 0, err
    assert not (out / "psd_variant_1.csv").exists()      # psd.csv is the first vehicle
    rows = list(csv.reader((out / "psd_comparison.csv").read_text().splitlines()))
    assert [r[1] for r in rows[1:]] == ["psd.csv", "psd_variant_2.csv"]
    variants = load_psd_variants(out)
    assert list(variants) == ["crh-trailer", "crh-trailer, no absorber"]
    first = np.loadtxt(out / "psd.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(variants["crh-trailer"]["bounce"], first[:, 1], rtol=1e-12)
    assert "psd.csv (the first vehicle)" in stdout
