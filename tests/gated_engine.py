"""A sweep engine for the tests of :mod:`rail_mbs.sweep` (added with
``rail_mbs.sweep.register_engine("gated", "gated_engine")``; this folder on the path).

A case returns ``value = 2 x`` at once, except: ``x >= wait_from`` waits until the file ``gate``
exists (first touching ``<gate>.waiting.<pid>``, so the test knows which process waits) — a
kill test gates on it instead of on timing; ``x == fail_at`` raises an error (a failed case);
``x == interrupt_at`` raises a KeyboardInterrupt subclass (as an interrupted Exudyn run does).
"""

import os
import time
from pathlib import Path

METRICS = ("value",)
CASE_KEYS = {"x", "gate", "wait_from", "fail_at", "interrupt_at"}


class Interrupt(KeyboardInterrupt):
    """A KeyboardInterrupt subclass raised inside a case."""


def evaluate_case(params: dict) -> dict:
    x = params["x"]
    if x == params.get("fail_at"):
        raise ValueError(f"x = {x}: this case is told to fail")
    if x == params.get("interrupt_at"):
        raise Interrupt(f"interrupted at x = {x}")
    gate = params.get("gate")
    if gate is not None and x >= params.get("wait_from", 0):
        Path(f"{gate}.waiting.{os.getpid()}").touch()
        while not Path(gate).exists():
            time.sleep(0.01)
    return {"value": 2.0 * x}
