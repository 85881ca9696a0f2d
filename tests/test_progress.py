"""Progress on stderr (rail_mbs.progress): a bar on a terminal, lines in a log, nothing quiet.

The clock is the test's own: no test here depends on how fast the machine runs.
"""

from __future__ import annotations

import io
import sys
import textwrap

import pytest

from rail_mbs import progress
from rail_mbs.progress import Progress
from rail_mbs.sweep.run import load_sweep, run_sweep


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_log_writes_a_line_every_interval_and_a_closing_line():
    clock, log = Clock(), io.StringIO()
    with Progress(60.0, "simulate 60 s", stream=log, log_interval_s=5.0, clock=clock) as bar:
        for second in range(1, 13):          # 12 s of wall time, one update per second
            clock.t += 1.0
            bar.update(5.0 * second)
    lines = log.getvalue().splitlines()
    # at 5 s and 10 s of wall time, then the closing line
    assert lines[0] == ("simulate 60 s:  41.7 % (25/60), 5.0 s elapsed, ~7.0 s left")
    assert lines[1].startswith("simulate 60 s:  83.3 % (50/60), 10.0 s elapsed")
    assert lines[2] == "simulate 60 s: done after 12.0 s"
    assert len(lines) == 3 and "\r" not in log.getvalue()


def test_short_work_in_a_log_writes_nothing():
    clock, log = Clock(), io.StringIO()
    with Progress(10, "sweep", stream=log, clock=clock) as bar:
        clock.t += 4.9
        bar.update(10)
    assert log.getvalue() == ""


def test_quiet_writes_nothing_anywhere():
    clock, terminal = Clock(), Terminal()
    with Progress(10, "sweep", quiet=True, stream=terminal, log_interval_s=0.0,
                  clock=clock) as bar:
        bar.update(5, force=True)
    assert terminal.getvalue() == "" and not bar.enabled


def test_nested_lines_are_indented_under_the_outer_work():
    clock, log = Clock(), io.StringIO()
    with Progress(2, "sweep", stream=log, log_interval_s=0.0, clock=clock) as outer:
        for case in range(2):
            with Progress(20.0, "simulate 20 s", stream=log, log_interval_s=0.0,
                          clock=clock) as inner:
                clock.t += 1.0
                inner.update(20.0)
            outer.update(case + 1)
    lines = log.getvalue().splitlines()
    assert lines[0].startswith("  simulate 20 s: 100.0 % (20/20)")
    assert lines[1] == "  simulate 20 s: done after 1.0 s"
    assert lines[2].startswith("sweep:  50.0 % (1/2)")
    assert lines[-1] == "sweep: done after 2.0 s"
    assert progress._open == []


def test_an_interrupted_piece_of_work_says_stopped():
    clock, log = Clock(), io.StringIO()
    with pytest.raises(KeyboardInterrupt):
        with Progress(10, "sweep", stream=log, log_interval_s=0.0, clock=clock) as bar:
            clock.t += 2.0
            bar.update(3)
            raise KeyboardInterrupt
    assert log.getvalue().splitlines() == [
        "sweep:  30.0 % (3/10), 2.0 s elapsed, ~4.7 s left", "sweep: stopped after 2.0 s"]
    assert progress._open == []


def test_terminal_gets_a_tqdm_bar_that_ends_at_100_percent():
    terminal = Terminal()
    with Progress(4, "sweep", stream=terminal) as bar:
        for done in range(1, 5):
            bar.update(done, force=True)
    text = terminal.getvalue()
    assert "\r" in text and "sweep:" in text
    assert text.rstrip().endswith("| [00:00<00:00]") or "100%" in text
    assert "100%" in text.split("\r")[-1]


def test_a_sweep_reports_its_cases_in_a_log(tmp_path, monkeypatch):
    # every update writes a line (interval 0): what the sweep reports, not how fast it runs
    monkeypatch.setattr(progress, "LOG_INTERVAL_S", 0.0)
    log = io.StringIO()
    monkeypatch.setattr(sys, "stderr", log)
    path = tmp_path / "s.toml"
    path.write_text(textwrap.dedent("""\
        engine = "linear"
        model = "crh-trailer"
        metrics = ["sperling.centre"]
        [base]
        spectrum = "german-high"
        [grid]
        speed_kmh = [200, 300, 400]
        """))
    run_sweep(load_sweep(path), tmp_path / "out", workers=1, progress=True, label="speeds")
    lines = log.getvalue().splitlines()
    assert [line.split(" (")[1].split(")")[0] for line in lines[:3]] == ["1/3", "2/3", "3/3"]
    assert lines[-1].startswith("speeds: done after")
    log.truncate(0)
    log.seek(0)
    run_sweep(load_sweep(path), tmp_path / "quiet", workers=1, progress=False)
    assert log.getvalue() == ""


def test_a_quiet_run_shows_its_progress_under_a_sweep_that_asks_for_it():
    from rail_mbs.mbs import integrate

    clock, log = Clock(), io.StringIO()
    steps = integrate.PROGRESS_MIN_STEPS

    def monitor_shows(quiet):
        monitor = integrate.RunMonitor(None, [0.0], 1e-3, steps, quiet, "case")
        shown = monitor.bar.enabled
        monitor.bar.close()
        return shown

    assert not progress.nested_progress_wanted()
    assert not monitor_shows(quiet=True) and monitor_shows(quiet=False)
    with Progress(3, "sweep", stream=log, clock=clock, nested=True):
        assert progress.nested_progress_wanted()
        assert monitor_shows(quiet=True)            # a sweep case in this process
    with Progress(3, "sweep", stream=log, clock=clock):  # a pool: the cases are elsewhere
        assert not progress.nested_progress_wanted()
        assert not monitor_shows(quiet=True)
    with Progress(3, "sweep", quiet=True, nested=True):  # --quiet wins
        assert not monitor_shows(quiet=True)
