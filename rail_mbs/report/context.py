"""What a report item gets and gives: the run's context (the vehicle, the settings, one executor
for every sweep), the item's output (blocks, figures, numbers, provenance), the item and its
outcome.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from ..io import save_figure
from ..sweep.run import open_executor
from ..track.spectra import load_spectrum
from ..vehicle.definition import Vehicle
from . import paper
from .settings import REPORT_DPI, Settings

__all__ = ["ItemSkipped", "ItemOutput", "Item", "ItemOutcome", "ReportContext", "paper_rows", "fmt"]


class ItemSkipped(Exception):
    """An item that does not apply to the report's vehicle (the message says why): its outcome
    is ``skipped`` with that reason, not a failure."""


@dataclass
class ItemOutput:
    """What an item writes: blocks of the report, numbers for results.json, provenance."""

    ctx: "ReportContext"
    blocks: list = field(default_factory=list)
    figures: list = field(default_factory=list)
    numbers: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)

    def figure(self, fig, name: str, caption: str = "") -> None:

        # 100 dpi and a 256-colour palette: sharp on screen, and the page embedding all the
        # figures stays small (about 0.6 MB instead of 2.7 MB)
        save_figure(fig, self.ctx.out_dir / name, dpi=REPORT_DPI, palette=True)
        self.figures.append(name)
        self.blocks.append(("figure", name, caption))

    def table(self, markdown: str, caption: str = "") -> None:
        if caption:
            self.blocks.append(("text", f"*{caption}*"))
        self.blocks.append(("table", markdown.strip()))

    def text(self, markdown: str) -> None:
        self.blocks.append(("text", markdown.strip()))

    def how(self, markdown: str) -> None:
        self.blocks.append(("text", "**How.** " + " ".join(markdown.split())))


@dataclass(frozen=True)
class Item:
    key: str
    title: str
    spec: str | None          # the docs/theory.md §8 item it reproduces (None: beyond the paper)
    shows: str                # what it shows
    run: object               # f(ctx, out) -> None


@dataclass
class ItemOutcome:
    key: str
    title: str
    spec: str | None
    shows: str
    status: str = "not run"   # "ok", "failed", "missing", "interrupted", "not run", "skipped"
    error: str = ""
    wall_time_s: float = 0.0
    figures: list = field(default_factory=list)
    blocks: list = field(default_factory=list)
    numbers: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)


class ReportContext:
    def __init__(self, out_dir: Path, settings: Settings, workers, dask_address, resume,
                 progress, model=None):
        # ``model`` as the sweeps take it (a shipped name or a path); the vehicle loaded once.
        self.model = str(model) if model is not None else paper.PAPER_VEHICLE
        self.vehicle = Vehicle.load(self.model)
        if self.vehicle.absorber is None:
            raise InputError(f"{self.vehicle.path}: the vehicle has no [absorber] section; the "
                             f"study (absorber tuning, HSLDS mounts, Fig. 8, 12, 13, 16) needs one")
        # The paper's numbers stand beside ours only for the paper's vehicle (by content).
        self.is_paper = paper.is_paper_vehicle(self.vehicle)
        self.reference = paper.load_reference() if self.is_paper else None
        self.out_dir = out_dir
        self.settings = settings
        self.workers = workers
        self.dask_address = dask_address
        self.resume = resume
        self.progress = progress
        self.shared: dict = {"paper_inputs": {}}
        self._stack = contextlib.ExitStack()
        self._executor = None

    @property
    def executor(self):
        """One process pool (or Dask client) for every sweep-based item, opened on first use."""
        if self._executor is None:

            self._executor = self._stack.enter_context(
                open_executor(self.workers, self.dask_address))
        return self._executor

    def sweep_options(self) -> dict:
        return {"out_dir": self.out_dir / "sweeps", "executor": self.executor,
                "progress": self.progress, "fresh": not self.resume}

    def close(self):
        self._stack.close()

    @property
    def spectrum(self):

        return load_spectrum("german-high")


def paper_rows(ctx, out, item: str, **computed) -> None:
    """Record numbers the paper comparison needs; for the paper's vehicle, show this item's
    rows (paper | reproduced | deviation | status) and keep them with its numbers."""
    ctx.shared["paper_inputs"].update(computed)
    if ctx.reference is None:
        return
    rows = paper.compare(ctx.shared["paper_inputs"], ctx.reference, items=[item])
    if rows:
        out.table(paper.comparison_table_markdown(rows),
                  "The paper beside the reproduction (deviation = reproduced − paper; status "
                  "from the stated tolerance)")
        out.numbers["paper_comparison"] = rows


def fmt(x, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.{digits}g}" if isinstance(x, float) else str(x)
