"""The folder rule: a command's result is written whole into its folder or not at all — never
an earlier run's file beside the new one, the folder's other files kept, a failure while
writing (disk full) leaving the previous state, Ctrl-C while writing finishing it, and one
writer at a time."""

from __future__ import annotations

import errno
import json
import signal

import numpy as np
import pytest
from matplotlib.figure import Figure

from rail_mbs.io import ResultFolder, folder_lock, interrupts_deferred
from rail_mbs.mbs.simulation import SimulationResult, load_simulation
from rail_mbs.folders import load_psd_variants

RUN = ("--speed", 300, "--duration", 1.5, "--quiet")


def _files(folder):
    return sorted(p.name for p in folder.iterdir())


def _no_staging_beside(folder):
    return not [p for p in folder.parent.iterdir() if ".staging-" in p.name]


def _summary(folder):
    return json.loads((folder / "summary.json").read_text())


def test_a_run_replaces_every_earlier_result_and_keeps_other_files(run_cli, tmp_path):
    out = tmp_path / "o"
    assert run_cli("psd", "--speed", 300, "--variant", "no-absorber", "--out", out)[0] == 0
    (out / "notes.txt").write_text("mine")
    status, _, err = run_cli("simulate", *RUN, "--seed", 4, "--out", out)
    assert status == 0, err
    assert _files(out) == ["history.npz", "notes.txt", "psd.csv",
                           "simulation.png", "summary.json"]
    assert _summary(out)["seed"] == 4 and _no_staging_beside(out)
    # a PEM psd into the run folder replaces the run: no summary beside a PEM psd.csv
    assert run_cli("psd", "--speed", 300, "--out", out)[0] == 0
    assert _files(out) == ["notes.txt", "psd.csv", "psd.json", "psd.png", "psd_units.csv"]


def test_psd_leaves_no_variant_of_an_earlier_call(run_cli, tmp_path):
    out = tmp_path / "o"
    assert run_cli("psd", "--speed", 300, "--variant", "no-absorber", "--out", out)[0] == 0
    assert len(load_psd_variants(out)) == 2
    assert run_cli("psd", "--speed", 250, "--out", out)[0] == 0
    assert _files(out) == ["psd.csv", "psd.json", "psd.png", "psd_units.csv"]


def test_a_full_disk_while_writing_leaves_the_previous_run(run_cli, tmp_path, monkeypatch):
    out = tmp_path / "o"
    assert run_cli("simulate", *RUN, "--seed", 1, "--out", out)[0] == 0
    before = {name: (out / name).read_bytes() for name in _files(out) if name != ".sweep.lock"}

    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", full)
    status, _, err = run_cli("simulate", *RUN, "--seed", 2, "--out", out)
    assert status == 1
    assert err.strip() == (f"rail-mbs simulate: run failed: cannot write "
                           f"'{out / 'simulation.png'}': No space left on device")
    assert {name: (out / name).read_bytes() for name in before} == before
    assert _summary(out)["seed"] == 1 and _summary(out)["completed"] is True
    assert _no_staging_beside(out)


def test_ctrl_c_while_writing_finishes_the_run_and_keeps_it(run_cli, tmp_path, monkeypatch):
    out = tmp_path / "o"
    assert run_cli("psd", "--speed", 300, "--variant", "no-absorber", "--out", out)[0] == 0
    save = SimulationResult.save

    def interrupted_save(self, directory, *args, **kwargs):
        signal.raise_signal(signal.SIGINT)       # Ctrl-C after the solve, during the writing
        return save(self, directory, *args, **kwargs)

    monkeypatch.setattr(SimulationResult, "save", interrupted_save)
    status, _, err = run_cli("simulate", *RUN, "--seed", 3, "--out", out)
    assert status == 130 and f"{out} holds it whole" in err
    summary = _summary(out)
    assert summary["seed"] == 3 and summary["completed"] is True
    assert _files(out) == ["history.npz", "psd.csv", "simulation.png",
                           "summary.json"]
    assert load_simulation(out).scenario.seed == 3


def test_a_folder_another_command_holds_is_refused(run_cli, tmp_path):
    out = tmp_path / "o"
    with folder_lock(out, "sweep"):     # a sweep (here: this process, another open file)
        status, _, err = run_cli("simulate", *RUN, "--out", out)
    assert status == 1 and f"{out} is in use by another sweep (pid" in err
    assert _files(out) == []
    with folder_lock(out, "simulate"):
        status, _, err = run_cli("psd", "--speed", 300, "--out", out)
    assert status == 1 and "in use by another simulate" in err


def test_plot_into_a_run_it_reads_is_refused(run_cli, tmp_path):
    run = tmp_path / "run"
    assert run_cli("simulate", *RUN, "--out", run)[0] == 0
    status, _, err = run_cli("plot", run, "--out", run)
    assert status == 2 and "is the run folder" in err and (run / "summary.json").exists()


def test_the_folder_rule_in_the_library(tmp_path):
    target = tmp_path / "t"
    target.mkdir()
    (target / "a.csv").write_text("old")
    (target / "b_1.csv").write_text("old")
    (target / "keep.txt").write_text("mine")
    with pytest.raises(ValueError):
        with ResultFolder(target, ("a.csv", "b_*.csv"), marker="a.csv") as folder:
            folder.path("a.csv").write_text("half")
            raise ValueError("bad input found while writing")
    assert (target / "a.csv").read_text() == "old" and _no_staging_beside(target)
    with ResultFolder(target, ("a.csv", "b_*.csv"), marker="a.csv") as folder:
        folder.path("a.csv").write_text("new")
        assert folder.commit() == ["a.csv"]
    assert _files(target) == ["a.csv", "keep.txt"]
    assert (target / "a.csv").read_text() == "new"
    # an interrupt noted inside nested writing blocks is raised once, by the outer one
    with pytest.raises(KeyboardInterrupt, match="outer"):
        with interrupts_deferred("outer"):
            with interrupts_deferred("inner"):
                signal.raise_signal(signal.SIGINT)
            np.zeros(1)        # still writing


def test_a_report_of_fewer_items_leaves_no_figure_of_the_earlier_one(run_cli, tmp_path):
    out = tmp_path / "report"
    assert run_cli("reproduce", "--quick", "--only", "fig02,fig04", "--out", out,
                   "--quiet")[0] == 0
    (out / "mine.png").write_bytes(b"not the report's")
    assert {"fig02_absorber_amplification.png", "fig04_track_spectrum.png"} <= set(_files(out))
    assert run_cli("reproduce", "--quick", "--only", "fig04", "--out", out, "--quiet")[0] == 0
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs == ["fig04_track_spectrum.png", "mine.png"]
    assert list(json.loads((out / "results.json").read_text())["items"]) == ["fig04"]


def test_ride_and_psd_tables_hold_the_extra_floor_points(run_cli, tmp_path):
    out = tmp_path / "ride"
    assert run_cli("ride", "--speeds", "300", "--points=-6,6", "--out", out)[0] == 0
    points = [line.split(",")[2] for line in (out / "ride.csv").read_text().splitlines()[1:]]
    assert points == ["centre", "leading", "trailing", "floor_x-6", "floor_x+6"]
    psd = tmp_path / "psd"
    assert run_cli("psd", "--speed", 300, "--points=-6,6", "--variant", "no-absorber",
                   "--out", psd)[0] == 0
    header = (psd / "psd_comparison.csv").read_text().splitlines()[0].split(",")
    assert "floor_x-6_rms_0.3_3" in header and "floor_x+6_rms_3_20" in header


def test_a_null_settling_time_says_why(run_cli, tmp_path):
    out = tmp_path / "o"
    assert run_cli("simulate", *RUN, "--out", out)[0] == 0
    summary = _summary(out)
    assert summary["settling_time_s"] is None
    assert summary["settling_note"] == "no events: settling is measured after the last event"
