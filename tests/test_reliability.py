"""Reliability of runs and inputs: interrupts, output folders, limits, unreadable files.

Every test here checks one promise of docs/cli.md ("Input, output, exit status") and fails for
the behaviour it replaced.
"""

from __future__ import annotations

import json
import os
import signal

import numpy as np
import pytest

from rail_mbs.mbs import integrate, simulation
from rail_mbs.errors import RunInterrupted, SimulationDivergedError
from rail_mbs.mbs.simulation import Scenario, simulate


def _interrupt_after(monkeypatch, t_s: float, send=None):
    """Deliver SIGINT to this process from the run's own 0.5 s check once t > t_s: a
    deterministic Ctrl-C in the middle of the integration (no timing, no second process)."""
    check = integrate.RunMonitor.check

    def check_then_interrupt(self, t):
        if t > t_s:
            (send or (lambda: os.kill(os.getpid(), signal.SIGINT)))()
        return check(self, t)

    monkeypatch.setattr(integrate.RunMonitor, "check", check_then_interrupt)


# ------------------------------------------------------------------------------ Ctrl-C
def test_ctrl_c_in_a_run_is_an_interrupt_with_the_time_not_a_divergence(vehicle, monkeypatch,
                                                                        ctrl_c):
    _interrupt_after(monkeypatch, 0.7)
    with pytest.raises(RunInterrupted) as info:
        simulate(vehicle.without_absorber(), Scenario(duration_s=3.0))
    exc = info.value
    assert isinstance(exc, KeyboardInterrupt) and not isinstance(exc, SimulationDivergedError)
    # the check at 1.0 s is the first after 0.7 s; the step after it is not computed
    assert exc.time_s == pytest.approx(1.0, abs=2e-3)
    assert str(exc) == "interrupted at t = 1 s"
    partial = exc.partial_result
    assert partial.interrupted and not partial.completed
    assert partial.failure == "interrupted at t = 1 s"
    assert partial.time_s[-1] == pytest.approx(exc.time_s)
    assert np.all(np.isfinite(partial.signals["car_body_acc_centre"]))
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler   # handler restored


def test_keyboard_interrupt_raised_by_another_handler_is_an_interrupt_too(vehicle,
                                                                          monkeypatch):
    def raising_handler(signum, frame):   # e.g. a SIGTERM handler that raises, as sweeps do
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGUSR1, raising_handler)
    try:
        _interrupt_after(monkeypatch, 0.2, send=lambda: os.kill(os.getpid(), signal.SIGUSR1))
        with pytest.raises(RunInterrupted) as info:
            simulate(vehicle.without_absorber(), Scenario(duration_s=2.0))
    finally:
        signal.signal(signal.SIGUSR1, previous)
    assert 0.4 < info.value.time_s <= 0.5 + 1e-9
    assert info.value.partial_result.interrupted


@pytest.mark.parametrize("started_with", [signal.default_int_handler, signal.SIG_IGN],
                         ids=["default", "ignored"])
def test_cli_ctrl_c_exits_130_with_one_line_and_an_honest_summary(run_cli, tmp_path,
                                                                  monkeypatch, ctrl_c,
                                                                  started_with):
    # SIG_IGN: how a background job of a script or `nohup ... &` starts; the command makes
    # SIGINT Ctrl-C for its run all the same, and gives the disposition back at the end
    signal.signal(signal.SIGINT, started_with)
    before = signal.getsignal(signal.SIGINT)
    _interrupt_after(monkeypatch, 0.7)
    status, _, err = run_cli("simulate", "--speed", 300, "--duration", 3, "--no-absorber",
                             "--out", tmp_path, "--quiet")
    assert status == 130
    assert err.strip().splitlines() == [
        f"rail-mbs simulate: interrupted at t = 1 s; partial results in {tmp_path}"]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["completed"] is False and summary["interrupted"] is True
    assert summary["failure"] == "interrupted at t = 1 s" and "diverg" not in err
    assert signal.getsignal(signal.SIGINT) == before


# ------------------------------------------------------------------------------ output folder
def test_a_run_removes_an_earlier_runs_files_it_does_not_write(run_cli, tmp_path):
    for name in ("psd.csv", "summary.json", "comparison.json", "comparison_psd.npz",
                 "comparison.png"):
        (tmp_path / name).write_text("an earlier run's result\n")
    (tmp_path / "notes.txt").write_text("not a result: left alone\n")
    # diverges at 0.5 s (a track 100x too rough): too short for psd.csv
    status, _, err = run_cli("simulate", "--speed", 350, "--duration", 5, "--scale", 100,
                             "--no-absorber", "--out", tmp_path, "--quiet")
    assert status == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["history.npz", "notes.txt",
                                                          "simulation.png", "summary.json"]
    assert json.loads((tmp_path / "summary.json").read_text())["completed"] is False


def test_an_unwritable_out_is_found_before_any_work(run_cli, tmp_path, monkeypatch):
    def no_work(*args, **kwargs):
        raise AssertionError("the run started although --out cannot be written")

    monkeypatch.setattr(simulation, "simulate", no_work)
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    for out in (blocker / "run", ""):
        status, _, err = run_cli("simulate", "--speed", 300, "--duration", 2, "--out", out)
        assert status == 2 and len(err.strip().splitlines()) == 1, err
        assert "--out" in err


def test_disk_full_names_the_file_and_is_a_failed_run(run_cli, tmp_path, monkeypatch):
    import errno

    import rail_mbs.io

    def full(src, dst):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(rail_mbs.io.os, "replace", full)
    status, _, err = run_cli("psd", "--speed", 300, "--out", tmp_path)
    assert status == 1
    assert err.strip() == (f"rail-mbs psd: run failed: cannot write '{tmp_path / 'psd.csv'}': "
                           "No space left on device")
    assert not any(p.name.startswith(".psd") for p in tmp_path.iterdir())   # no temp left


# ------------------------------------------------------------------------------ short runs, limits
def test_a_valid_short_run_exits_0_and_names_the_indices_it_cannot_give(run_cli, tmp_path):
    status, _, err = run_cli("simulate", "--speed", 300, "--duration", 5, "--no-absorber",
                             "--out", tmp_path)
    assert status == 0, err
    assert len(err.strip().splitlines()) == 1
    assert "not computed: sperling_cubic" in err and "record too short" in err
    summary = json.loads((tmp_path / "summary.json").read_text())
    # 5 s minus the 1 s run-in: the RMS route works, the 5 s windows do not fit
    assert all(1.0 < summary["sperling"][p] < 4.0 for p in ("centre", "leading", "trailing"))
    assert summary["sperling_cubic"]["centre"] is None and summary["nmv_z"]["centre"] is None
    assert set(summary["ride_missing"]) >= {"sperling_cubic", "nmv_z"}
    assert "sperling" not in summary["ride_missing"]


def test_step_and_sample_limits_are_checked_before_any_work(run_cli, tmp_path, monkeypatch,
                                                            vehicle):
    from rail_mbs.mbs.build import build_exudyn_vehicle

    def no_work(*args, **kwargs):
        raise AssertionError("the run started although it exceeds the limits")

    monkeypatch.setattr(simulation, "simulate", no_work)
    status, _, err = run_cli("simulate", "--speed", 1, "--duration", 1e6, "--out", tmp_path)
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert f"at most {integrate.MAX_STEPS} steps" in err and "duration = 1e+06 s" in err
    # the limits admit a 1200 s record at 1 ms with every channel the vehicle model stores
    assert Scenario(duration_s=1200.0).steps == 1_200_000   # accepted
    channels = []
    for keys in ({}, {"wheelsets": True, "track_structure": "p2-reference"}):
        # the plain model and the largest: wheelset bodies on a lumped track
        model = build_exudyn_vehicle(vehicle, "hslds", **keys)
        try:
            channels.append(len(model.sensors))
        finally:
            model.close()
    assert max(channels) <= len(simulation.SIGNAL_UNITS)
    assert (1_200_000 + 1) * max(channels) <= integrate.MAX_STORED_SAMPLES
    assert 1_200_000 <= integrate.MAX_STEPS


@pytest.mark.parametrize("argv, needle", [
    (("ride", "--window", "1e9"), "1e9 s is outside 1-600 s"),
    (("ride", "--window", "0.01"), "outside 1-600 s"),
    (("ride", "--speeds", "200,1e12"), "above 1000 km/h"),
    (("psd", "--speed", "1e12", "--out", "{tmp}"), "above 1000 km/h"),
    (("simulate", "--speed", "300", "--scale", "-1", "--out", "{tmp}"), "--scale"),
])
def test_absurd_options_are_refused_up_front(run_cli, tmp_path, argv, needle):
    status, out, err = run_cli(*(a.format(tmp=tmp_path) for a in argv))
    assert status == 2 and out == "" and len(err.strip().splitlines()) == 1, err
    assert needle in err


# ------------------------------------------------------------------------------ unreadable files
NOT_UTF8 = {"random bytes": bytes(range(128, 256)) * 4,
            "UTF-16": "speed = 300.0\n".encode("utf-16")}


@pytest.mark.parametrize("content", NOT_UTF8.values(), ids=NOT_UTF8.keys())
@pytest.mark.parametrize("kind", ["vehicle", "spectrum", "scenario", "sweep", "profile"])
def test_a_file_that_is_not_utf8_is_one_line_exit_2(run_cli, tmp_path, kind, content):
    path = tmp_path / ("bad.csv" if kind == "profile" else "bad.toml")
    path.write_bytes(content)
    argv = {"vehicle": ("modes", "--model", path),
            "spectrum": ("psd", "--speed", 300, "--spectrum", path, "--out", tmp_path / "o"),
            "scenario": ("simulate", "--scenario", path, "--out", tmp_path / "o"),
            "sweep": ("sweep", path, "--out", tmp_path / "o"),
            "profile": ("track", "check", path, "--spectrum", "german-high")}[kind]
    status, _, err = run_cli(*argv)
    assert status == 2 and len(err.strip().splitlines()) == 1, err
    assert str(path) in err and "not UTF-8" in err


# ------------------------------------------------------------------------------ messages
@pytest.mark.parametrize("line, needle", [
    ("fade_in = -100.0", "/s.toml: fade_in = -100"),
    ('isolator = "foo"', "/s.toml: isolator"),
    ("seed = -3", "/s.toml: seed = -3"),
    ("duration = 1e7", "duration = 1e+07 s at a step of 0.001 s is 1e+10 steps; at most"),
])
def test_scenario_file_messages_name_the_file_and_key(run_cli, tmp_path, line, needle):
    scenario = tmp_path / "s.toml"
    scenario.write_text(f"speed = 300.0\n{line}\n")
    status, _, err = run_cli("simulate", "--scenario", scenario, "--out", tmp_path / "o")
    assert status == 2 and len(err.strip().splitlines()) == 1, err
    assert needle in err and ("/s.toml" not in needle or f"{tmp_path}{needle}" in err)


def _vehicle_file(tmp_path, old, new):
    from rail_mbs.vehicle.definition import resolve_model_path

    text = resolve_model_path("crh-trailer").read_text()
    assert old in text
    path = tmp_path / "v.toml"
    path.write_text(text.replace(old, new, 1))
    return path


def test_hslds_with_zero_stiffness_names_the_file_and_key(run_cli, tmp_path):
    path = _vehicle_file(tmp_path, "stiffness_per_support = 47e3", "stiffness_per_support = 0")
    status, _, err = run_cli("simulate", "--model", path, "--isolator", "hslds", "--speed", 300,
                             "--out", tmp_path / "o")
    assert status == 2 and len(err.strip().splitlines()) == 1, err
    assert f"{path}: absorber.stiffness_per_support = 0" in err
    hslds = _vehicle_file(tmp_path, 'isolator = "linear"', 'isolator = "hslds"')
    hslds.write_text(hslds.read_text().replace("stiffness_per_support = 47e3",
                                               "stiffness_per_support = 0"))
    status, _, err = run_cli("modes", "--model", hslds)
    assert status == 2 and f"{hslds}: absorber.stiffness_per_support = 0" in err


@pytest.mark.parametrize("old, new, needle", [
    ("mass = 39000.0", "mass = 1e300", "car_body.mass = 1e+300: outside the plausible range"),
    ("mass = 39000.0", "mass = 1e-300", "car_body.mass = 1e-300: outside the plausible range"),
    ("half_wheelbase = 1.25", "half_wheelbase = 1250.0", "bogie.half_wheelbase = 1250.0"),
    ("mass = 39000.0", "mass = 1e400", "car_body.mass = inf: must be finite (TOML reads a "
                                       "number beyond 1.8e308, such as 1e400, as inf)"),
])
def test_implausible_vehicle_values_are_refused(run_cli, tmp_path, old, new, needle):
    path = _vehicle_file(tmp_path, old, new)
    status, _, err = run_cli("ride", "--model", path)
    assert status == 2 and len(err.strip().splitlines()) == 1, err
    assert needle in err


def test_the_schema_document_states_every_plausible_range():
    from pathlib import Path

    from rail_mbs.vehicle.definition import PLAUSIBLE_RANGES

    doc = (Path(__file__).parents[1] / "docs" / "vehicle-schema.md").read_text()
    rows = {}
    for line in doc.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 5 and cells[0].startswith("`"):
            rows[cells[0].strip("`")] = cells[3]
    for (section, key), (low, high) in PLAUSIBLE_RANGES.items():
        text_low, text_high = rows[f"{section}.{key}"].split(" – ")
        assert (float(text_low), float(text_high)) == (low, high), (section, key)


def test_wording_of_subcommand_errors_and_top_level_keys(run_cli, tmp_path):
    status, _, err = run_cli("track", "check", tmp_path / "none.csv", "--spectrum", "german-high")
    assert status == 2 and err.startswith("rail-mbs track check: error: ")
    path = _vehicle_file(tmp_path, "[meta]", "colour = 'red'\n[meta]")
    status, _, err = run_cli("modes", "--model", path)
    assert status == 2 and "unknown top-level key 'colour'" in err and "[colour]" not in err


def test_a_profile_too_short_for_every_band_is_refused_without_warnings(run_cli, tmp_path):
    path = tmp_path / "short.csv"
    x = np.arange(16) * 1e-3          # 15 mm: no Welch line reaches the 1-500 m band
    path.write_text("x_m,z_m\n" + "\n".join(f"{a:g},{1e-3 * np.sin(a):g}" for a in x))
    status, out, err = run_cli("track", "check", path, "--spectrum", "german-high",
                               "--png", tmp_path / "c.png")
    assert status == 2 and "RMS" not in out and len(err.strip().splitlines()) == 1
    assert f"{path}: no Welch line" in err and not (tmp_path / "c.png").exists()
