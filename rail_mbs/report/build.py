"""The reproduction report: every study of docs/theory.md §8, and those beyond the paper, in one run.

:func:`reproduce` runs each item of :data:`ITEMS` in turn — the same library functions the
``scripts/figNN_*.py`` call — and writes into ``out_dir``:

* one PNG per figure (named as the scripts name them);
* ``report.md`` and a self-contained ``report.html`` (images embedded as base64): per item the
  figure, the key numbers in tables, what was computed and how, and its provenance (functions,
  seeds, record lengths, wall time); a provenance section for the run (package versions, git
  commit, host, settings);
* ``results.json``: every key number, machine-readable — ``modes`` (``{"linear": [...],
  "exudyn": [...]}`` with the entries of ``rail-mbs modes --json``), ``sperling`` (speeds,
  with / without absorber at the three points), ``welch_pem_band_ratio`` (per output, 0.3–3 Hz),
  ``equipment_optimum_stiffness_per_mount_n_per_m``, then ``items`` (each item's numbers and
  status) and ``provenance``;
* ``sweeps/`` — the cases of the sweep-based studies (resumable with ``resume=True``);
  ``logs/`` — the traceback of any item that failed.

An item that fails (or whose module is not installed) is recorded as such and the run goes on;
:attr:`Report.status` is then 1. Every file is written atomically, and ``report.md``,
``report.html`` and ``results.json`` are rewritten after each item, so an interrupted run leaves
a consistent report of what finished.

``quick=True`` uses short records and fewer cases (about a minute on 2 cores); the full run
(:data:`FULL`) takes a few minutes.

The parts: :mod:`rail_mbs.report.settings` (what a run is), :mod:`rail_mbs.report.context`
(what an item gets and gives), :mod:`rail_mbs.report.items` (the items, by part of the study),
:mod:`rail_mbs.report.registry` (their order), :mod:`rail_mbs.report.provenance`,
:mod:`rail_mbs.report.render` (results.json, report.md, report.html) and
:mod:`rail_mbs.report.run` (the run loop). This module gathers their public names.
"""

from __future__ import annotations

from .context import Item, ItemOutcome
from .registry import ITEMS
from .render import Report
from .run import reproduce
from .settings import FULL, PAPER_ITEMS, QUICK, Settings

__all__ = ["Settings", "QUICK", "FULL", "Item", "ITEMS", "ItemOutcome", "Report", "reproduce",
           "PAPER_ITEMS"]
