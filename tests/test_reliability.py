"""Reliability of runs and inputs: interrupts, output folders, limits, unreadable files.

Every test here checks one promise of the README's "Reliability" paragraph and fails for the
behaviour it replaced.
"""

from __future__ import annotations

import json
import os
import signal

import numpy as np
import pytest

from rail_mbs.mbs import simulation
from rail_mbs.errors import RunInterrupted, SimulationDivergedError
from rail_mbs.mbs.simulation import Scenario, simulate


def _interrupt_after(monkeypatch, t_s: float, send=None):
    """Deliver SIGINT to this process from the run's own 0.5 s check once t > t_s: a
    deterministic Ctrl-C in the middle of the integration (no timing, no second process)."""
    check = simulation._Monitor.check

    def check_then_interrupt(self, t):
        if t > t_s:
            (send or (lambda: os.kill(os.getpid(), signal.SIGINT)))()
        return check(self, t)

    monkeypatch.setattr(simulation._Monitor, "check", check_then_interrupt)


# ------------------------------------------------------------------------------ Ctrl-C
def test_ctrl_c_in_a_run_is_an_interrupt_with_the_time_not_a_divergence(vehicle, monkeypatch):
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


def test_cli_ctrl_c_exits_130_with_one_line_and_an_honest_summary(run_cli, tmp_path,
                                                                  monkeypatch):
    _interrupt_after(monkeypatch, 0.7)
    status, _, err = run_cli("simulate", "--speed", 300, "--duration", 3, "--no-absorber",
                             "--out", tmp_path, "--quiet")
    assert status == 130
    assert err.strip().splitlines() == [
        f"rail-mbs simulate: interrupted at t = 1 s; partial results in {tmp_path}"]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["completed"] is False and summary["interrupted"] is True
    assert summary["failure"] == "interrupted at t = 1 s" and "diverg" not in err
