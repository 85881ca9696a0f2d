"""A run looked at: history channels, history.npz, load_simulation, plots, simulate --json,
rail-mbs plot.

The force channels are checked against Newton's law on the car body and the bogie and
against the static loads of the vehicle's weight; the loader against the result in memory,
field for field and bit for bit.
"""

from __future__ import annotations

import json
import math
import zipfile

import numpy as np
import pytest

from rail_mbs.errors import InputError
from rail_mbs.mbs.simulation import (HISTORY_CHANNEL_UNITS, SIGNAL_UNITS, Scenario,
                                 SimulationResult, load_simulation, simulate)
from rail_mbs.vehicle.definition import GRAVITY, Vehicle


@pytest.fixture(scope="module")
def paper_vehicle():
    return Vehicle.load()


@pytest.fixture(scope="module")
def hslds_run(paper_vehicle):
    # 12 s: past the 50 m fade-in at 350 km/h, long enough for the ride indices
    return simulate(paper_vehicle, Scenario(duration_s=12.0, seed=3), isolator="hslds")


def _same_result(a: SimulationResult, b: SimulationResult) -> None:
    """Every field equal; arrays bit for bit (NaN where NaN)."""
    np.testing.assert_array_equal(a.time_s, b.time_s)
    assert list(a.signals) == list(b.signals)
    for name in a.signals:
        assert a.signals[name].dtype == b.signals[name].dtype
        np.testing.assert_array_equal(a.signals[name], b.signals[name])
    for f in ("fs_hz", "scenario", "vehicle_name", "isolator", "user_function", "wall_time_s",
              "integration_wall_time_s", "steps", "newton_iterations", "jacobian_updates",
              "completed", "failure"):
        assert getattr(a, f) == getattr(b, f), f
    # dicts of floats that may hold NaN: compare their exact JSON text
    assert json.dumps(a.supports) == json.dumps(b.supports)
    assert json.dumps(a.design) == json.dumps(b.design)


# ------------------------------------------------------------------------------ channels
def test_force_channels_obey_newton_on_the_car_body(hslds_run, paper_vehicle):
    """m_b z̈_b = 2(S_l + S_t) − (A_f + A_r) − m_b g and J_b θ̈_b = −Σ x F: the secondary
    side forces and isolator forces are the forces the integrator balanced (Newton tolerance
    1e-2 N), the car body accelerations are independent sensors."""
    v, s = paper_vehicle, hslds_run.signals
    mb, Jb = v.car_body.mass, v.car_body.pitch_inertia
    lb, le = v.car_body.bogie_half_spacing, v.absorber.half_support_span
    up_lead = 2.0 * s["secondary_leading_side_force"]
    up_trail = 2.0 * s["secondary_trailing_side_force"]
    down_front, down_rear = s["isolator_front_force"], s["isolator_rear_force"]
    bounce = up_lead + up_trail - down_front - down_rear - mb * GRAVITY
    assert np.std(bounce) > 1e3          # the track does excite the car
    np.testing.assert_allclose(mb * s["car_body_acc_bounce"], bounce, rtol=0, atol=0.05)
    # a force F up at x gives the nose-down moment −x F
    moment = -(lb * up_lead - lb * up_trail - le * down_front + le * down_rear)
    np.testing.assert_allclose(Jb * s["car_body_acc_pitch"], moment, rtol=0, atol=0.5)


def test_primary_channels_carry_the_track_input_and_the_weight(hslds_run, paper_vehicle):
    """At rest the eight axle boxes carry the whole weight equally; in motion the leading
    bogie obeys m_t z̈ = 2(P1 + P2) − 2 S_l − m_t g (z̈ by central differences of the bogie
    channel, so within ~1 %; a primary force without the wheel input is off by its whole
    dynamic part)."""
    v, s = paper_vehicle, hslds_run.signals
    weight = (v.car_body.mass + 2 * v.bogie.mass + v.absorber.mass) * GRAVITY
    for i in range(1, 5):
        assert s[f"primary_w{i}_axle_box_force"][0] == pytest.approx(weight / 8, rel=1e-9)
    for side in ("leading", "trailing"):
        assert s[f"secondary_{side}_side_force"][0] == pytest.approx(
            (v.car_body.mass + v.absorber.mass) * GRAVITY / 4, rel=1e-9)
    mounts_per_support = v.absorber.mounts // 2
    for side in ("front", "rear"):
        np.testing.assert_array_equal(s[f"isolator_{side}_mount_force"],
                                      s[f"isolator_{side}_force"] / mounts_per_support)
        assert s[f"isolator_{side}_mount_force"][0] == pytest.approx(
            v.absorber.mass * GRAVITY / v.absorber.mounts, rel=1e-9)
    dt = hslds_run.scenario.dt_s
    z = s["bogie_leading_z"]
    acc = (z[2:] - 2 * z[1:-1] + z[:-2]) / dt ** 2
    net = (2 * (s["primary_w1_axle_box_force"] + s["primary_w2_axle_box_force"])
           - 2 * s["secondary_leading_side_force"] - v.bogie.mass * GRAVITY)[1:-1]
    residual = v.bogie.mass * acc - net
    assert np.std(net) > 1e3
    assert np.std(residual) < 0.03 * np.std(net)
    # the wheel inputs are the track under each axle, wheel k lagging wheel 1 by its spacing
    speed = hslds_run.scenario.speed_kmh / 3.6
    lag = (v.wheel_positions_m[0] - v.wheel_positions_m[3]) / speed
    t = hslds_run.time_s
    assert np.max(np.abs(s["track_input_z_w1"])) > 1e-4
    later = t > lag
    np.testing.assert_allclose(s["track_input_z_w4"][later],
                               np.interp(t[later] - lag, t, s["track_input_z_w1"]),
                               atol=1e-3 * np.max(np.abs(s["track_input_z_w1"])))


# ------------------------------------------------------------------------------ history file
def test_history_npz_is_compressed_and_describes_itself(hslds_run, tmp_path):
    hslds_run.save(tmp_path)
    with zipfile.ZipFile(tmp_path / "history.npz") as archive:
        assert all(i.compress_type == zipfile.ZIP_DEFLATED for i in archive.infolist())
    with np.load(tmp_path / "history.npz") as history:   # no pickle needed
        channels = [str(c) for c in history["channels"]]
        units = [str(u) for u in history["units"]]
        assert channels[0] == "time_s" and units[0] == "s"
        assert set(channels[1:]) == set(hslds_run.signals)
        assert dict(zip(channels, units))["isolator_front_mount_force"] == "N"
        for name, unit in zip(channels[1:], units[1:]):
            assert unit == SIGNAL_UNITS[name]
        for name in HISTORY_CHANNEL_UNITS:   # wheel-rail forces: only with wheelset bodies
            assert name in channels or name.startswith("wheel_rail_"), name


def test_load_simulation_returns_the_result_exactly(hslds_run, tmp_path):
    hslds_run.save(tmp_path)
    again = load_simulation(tmp_path)
    _same_result(hslds_run, again)
    # and so everything computed from it: the summary document
    assert json.dumps(again.summary()) == json.dumps(hslds_run.summary())
    assert json.loads((tmp_path / "summary.json").read_text())["sperling"] == \
        again.summary()["sperling"]


def test_load_simulation_of_a_no_absorber_run_and_bad_folders(paper_vehicle, tmp_path):
    run = simulate(paper_vehicle.without_absorber(), Scenario(duration_s=2.0))
    run.save(tmp_path / "run")
    _same_result(run, load_simulation(tmp_path / "run"))
    assert "isolator_front_mount_force" not in run.signals
    with pytest.raises(InputError, match="no such run folder"):
        load_simulation(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match=r"history.npz: missing"):
        load_simulation(tmp_path / "empty")
    np.savez(tmp_path / "empty" / "history.npz", time_s=np.zeros(3))
    with pytest.raises(InputError, match="no 'channels' entry"):
        load_simulation(tmp_path / "empty")


def test_result_objects_plot_and_tabulate(hslds_run, tmp_path):
    fig = hslds_run.plot()
    assert len(fig.axes) == 6
    titles = " ".join(ax.get_title() for ax in fig.axes)
    assert "force of one mount" in titles and "PSD" in titles
    ride = hslds_run.ride()
    table = hslds_run.table_markdown()
    assert table.splitlines()[0].startswith("| point | sperling")
    assert f"{ride['leading'].sperling:.4g}" in table.splitlines()[3]
    path = hslds_run.to_csv(tmp_path / "history.csv")
    header = path.read_text().splitlines()[0].split(",")
    assert header == ["time_s"] + list(hslds_run.signals)
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(data[:, header.index("isolator_front_force")],
                                  hslds_run.signals["isolator_front_force"])
    assert hslds_run.to_json()["sperling"] == {p: ride[p].sperling for p in ride}


def test_a_short_record_has_band_rms_and_a_json_document(hslds_run):
    """A 12 s record: band_rms and to_json take the default segment rule (the record after the
    run-in) as summary() does, instead of a fixed 20 s segment that does not fit."""
    assert hslds_run.simulated_time_s < 20.0
    welch = hslds_run.welch()
    assert welch.meta["segment_s"] == hslds_run.default_segment_s() < 20.0
    assert hslds_run.band_rms("centre", 0.3, 3.0) == welch.band_rms("centre", 0.3, 3.0) > 0
    assert hslds_run.to_json() == hslds_run.summary()


# ------------------------------------------------------------------------------ CLI
@pytest.mark.slow
def test_cli_simulate_json_png_and_plot_overlay(run_cli, tmp_path):
    runs = []
    for name, extra in (("hslds", ["--isolator", "hslds"]), ("bare", ["--no-absorber"])):
        out = tmp_path / name
        status, stdout, err = run_cli("simulate", "--speed", 300, "--duration", 12, *extra,
                                      "--out", out, "--quiet", "--json")
        assert status == 0, err
        assert json.loads(stdout) == json.loads((out / "summary.json").read_text())
        assert (out / "simulation.png").stat().st_size > 10_000
        runs.append(out)
    plots = tmp_path / "plots"
    status, stdout, err = run_cli("plot", *runs, "--out", plots, "--json")
    assert status == 0, err
    doc = json.loads(stdout)
    labels = [r["label"] for r in doc["runs"]]
    assert labels[0] != labels[1] and "no absorber" in labels[1] and "300 km/h" in labels[0]
    for name in ("psd.png", "time_history.png", "ride.png", "ride.csv"):
        assert (plots / name).is_file(), name
    loaded = load_simulation(runs[1]).ride()
    rows = [r for r in doc["ride"] if r["run"] == labels[1]]
    assert [r["sperling"] for r in rows] == [loaded[p].sperling for p in
                                             ("centre", "leading", "trailing")]
    csv = (plots / "ride.csv").read_text().splitlines()
    assert csv[0] == "run,point,sperling,sperling_cubic,wb_rms_m_s2,nmv_z" and len(csv) == 7
    assert math.isclose(float(csv[4].rsplit(",", 4)[1]), loaded["centre"].sperling,
                        rel_tol=1e-9)


def test_cli_plot_bad_folder_is_one_line_exit_2(run_cli, tmp_path):
    status, _, err = run_cli("plot", tmp_path / "missing", "--out", tmp_path / "p")
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert "no such run folder" in err
    status, _, err = run_cli("plot", tmp_path, tmp_path, "--label", "one", "--out",
                             tmp_path / "p")
    assert status == 2 and "--label given 1 times for 2 run folders" in err


@pytest.mark.slow
def test_every_cli_folder_loads_back(run_cli, tmp_path):
    from rail_mbs.folders import (load_comparison, load_folder, load_psd_variants,
                                          load_ride_table)

    out = tmp_path / "cmp"
    status, stdout, err = run_cli("compare", "--speed", 300, "--duration", 42, "--out", out,
                                  "--quiet", "--json")
    assert status == 0, err
    document = json.loads(stdout)
    comparison = load_comparison(out)
    assert comparison.ratios == document["ratios"]
    assert comparison.to_json() == json.loads((out / "comparison.json").read_text())
    # the ratios follow from the two PSDs read back (not only copied)
    lo, hi = comparison.bands[0]
    assert comparison.welch.band_rms("centre", lo, hi) / comparison.pem.band_rms(
        "centre", lo, hi) == pytest.approx(document["ratios"]["centre"]["0.3-3 Hz"], rel=1e-12)
    assert isinstance(load_folder(out), type(comparison))
    psd_dir = tmp_path / "psd"
    assert run_cli("psd", "--speed", 300, "--variant", "no-absorber", "--out", psd_dir)[0] == 0
    variants = load_psd_variants(psd_dir)
    assert list(variants) == ["crh-trailer", "crh-trailer, no absorber"]
    rows = load_ride_table(psd_dir, "psd_comparison.csv")
    assert rows[1]["bounce_rms_0.3_3"] == pytest.approx(
        variants["crh-trailer, no absorber"].band_rms("bounce", 0.3, 3.0), rel=1e-8)
    ride_dir = tmp_path / "ride"
    assert run_cli("ride", "--speeds", "300", "--out", ride_dir, "--json")[0] == 0
    rows = load_folder(ride_dir)
    assert [r["point"] for r in rows] == ["centre", "leading", "trailing"]
    assert rows[0]["speed_kmh"] == 300.0
    with pytest.raises(InputError, match="holds no result file"):
        load_folder(tmp_path)   # folders only, no result file


def test_channel_tables_follow_the_sensor_sample_count():
    """A long run's sensors may hold one sample more than the nominal step grid (Exudyn's
    time accumulates round-off; a 600 s run at 1 ms gave 600002 samples against 600001
    table rows): the tabulated wheel inputs are held at their last row, never misaligned."""
    from rail_mbs.mbs.integrate import held_rows

    table = np.arange(12.0).reshape(6, 2)
    longer = held_rows(table, 8)
    assert longer.shape == (8, 2)
    np.testing.assert_array_equal(longer[:6], table)
    np.testing.assert_array_equal(longer[6:], [table[-1], table[-1]])
    np.testing.assert_array_equal(held_rows(table, 4), table[:4])
