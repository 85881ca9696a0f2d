"""The run loop of the reproduction report: the items chosen, each run in turn (a failing item
recorded, the run goes on), the report rewritten after each.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
import traceback
from pathlib import Path

from ..errors import InputError, closest
from ..io import remove_files, write_text
from ..scenario import check_speed_kmh
from . import paper
from .context import ItemOutcome, ItemOutput, ItemSkipped, ReportContext
from .provenance import run_provenance
from .registry import ITEMS
from .render import Report
from .settings import FULL, QUICK

__all__ = ["reproduce", "select_items", "run_item", "missing_module", "earlier_report_files"]


def missing_module(exc: BaseException) -> str | None:
    """A rail_mbs module (or a name in it) that is not there yet: report it as missing."""
    if isinstance(exc, ModuleNotFoundError) and (exc.name or "").startswith("rail_mbs"):
        return f"module {exc.name} is not available"
    if isinstance(exc, ImportError) and not isinstance(exc, ModuleNotFoundError) \
            and (getattr(exc, "name", "") or "").startswith("rail_mbs"):
        return f"{exc}"
    return None


def reproduce(out_dir="out/report", quick: bool = False, *, workers: int | None = None,
              dask_address: str | None = None, resume: bool = False, only=None,
              progress: bool = True, stream=None, command: str = "", model=None,
              speeds_kmh=None) -> Report:
    """Run every item of :data:`ITEMS` (or those named in ``only``) into ``out_dir``.

    Parameters
    ----------
    out_dir : output folder (created).
    quick : short records and fewer cases (:data:`QUICK`) instead of :data:`FULL`.
    workers, dask_address : where the sweep-based items run (see
        :func:`rail_mbs.sweep.run.open_executor`); one pool serves them all.
    resume : reuse finished sweep cases under ``out_dir/sweeps`` (an interrupted run); default
        recomputes everything.
    only : item keys to run (default all).
    progress : a line per item on ``stream`` (default stderr) and progress bars on a terminal.
    model : vehicle name or path (default the paper's ``crh-trailer``): every item runs on it
        (its HSLDS mounts designed for it, sweeps around its own values) and the report is
        titled with its name; the paper's published numbers stand beside ours only when the
        vehicle has the paper's content (:func:`rail_mbs.report.paper.is_paper_vehicle`).
    speeds_kmh : the speeds (km/h, each 0 < v <= 1000) of the items that sweep the ride over
        speed (Fig. 7, the absorber optimisation, the layout, the joint mount tuning); default
        each item's own.

    Returns
    -------
    Report (already written). ``report.status`` is 1 if an item failed or is missing.
    Ctrl-C: the report of what finished is written, then KeyboardInterrupt propagates.
    """
    stream = sys.stderr if stream is None else stream
    settings = QUICK if quick else FULL
    if speeds_kmh is not None:
        speeds = tuple(sorted({check_speed_kmh(v, "speeds_kmh") for v in speeds_kmh}))
        if not speeds:
            raise InputError("speeds_kmh: give at least one speed (km/h)")
        settings = dataclasses.replace(settings, speeds_kmh=speeds)
    out_dir = Path(out_dir)
    items = select_items(only)
    # the vehicle first: a bad --model is an input error before anything is written
    ctx = ReportContext(out_dir, settings, workers, dask_address, resume, progress, model)
    out_dir.mkdir(parents=True, exist_ok=True)
    ctx.shared["vehicle"] = {"name": ctx.vehicle.name, "model": ctx.model,
                             "path": ctx.vehicle.path,
                             "digest": paper.vehicle_digest(ctx.vehicle),
                             "is_paper_vehicle": ctx.is_paper}
    if ctx.vehicle.equipment and not ctx.vehicle.is_short_form:
        # an item made for one unit (Fig. 8, Fig. 16, the optimisation ...) takes the largest
        ctx.shared["vehicle"]["units"] = [u.name for u in ctx.vehicle.equipment]
        ctx.shared["vehicle"]["single_unit_items_use"] = ctx.vehicle.absorber.name
    ctx.shared["paper_reference"] = ctx.reference
    provenance = run_provenance(command, workers, dask_address) | {
        "vehicle": ctx.shared["vehicle"]}
    report = Report(out_dir, settings, [ItemOutcome(i.key, i.title, i.spec, i.shows)
                                        for i in items], provenance, _shared=ctx.shared)
    earlier = earlier_report_files(out_dir)
    start = time.perf_counter()
    (out_dir / "logs").mkdir(exist_ok=True)
    try:
        for n, (item, outcome) in enumerate(zip(items, report.outcomes), 1):
            if progress:
                stream.write(f"[{n:2d}/{len(items)}] {item.title} ...\n")
                stream.flush()
            try:
                run_item(item, outcome, ctx)
            finally:
                report.wall_time_s = time.perf_counter() - start
                if progress:
                    tail = f": {outcome.error}" if outcome.error else ""
                    stream.write(f"        {outcome.status} ({outcome.wall_time_s:.1f} s){tail}\n")
                    stream.flush()
                report.write()
    except KeyboardInterrupt:
        report.interrupted = True
        report.wall_time_s = time.perf_counter() - start
        report.write()
        _remove_stale(out_dir, earlier, report)
        raise
    finally:
        ctx.close()
    report.wall_time_s = time.perf_counter() - start
    report.write()
    _remove_stale(out_dir, earlier, report)
    return report


def earlier_report_files(out_dir) -> set:
    """The figures and item logs an earlier report in ``out_dir`` wrote (its results.json)."""
    try:
        items = json.loads((Path(out_dir) / "results.json").read_text())["items"]
    except (OSError, ValueError, KeyError, TypeError):
        return set()
    names = set()
    for key, item in items.items() if isinstance(items, dict) else ():
        names.update(str(f) for f in (item.get("figures") or ()) if "/" not in str(f))
        names.add(f"logs/{key}.txt")
    return names


def _remove_stale(out_dir, earlier: set, report) -> None:
    """An earlier report's figures and logs this one did not write are removed: the folder
    holds one report (its other files stay)."""
    written = {f for o in report.outcomes for f in o.figures}
    written |= {f"logs/{o.key}.txt" for o in report.outcomes if o.status not in ("ok", "skipped")}
    remove_files(out_dir, sorted(earlier - written))


def select_items(only=None) -> list:
    """The items of :data:`ITEMS` named in ``only`` (keys, a list or one comma-separated
    string), in the report's order; all of them without ``only``."""
    if not only:
        return list(ITEMS)
    known = {i.key for i in ITEMS}
    wanted = [k.strip() for k in (only.split(",") if isinstance(only, str) else only)]
    bad = [k for k in wanted if k not in known]
    if bad:
        raise InputError(f"unknown report item '{bad[0]}'{closest(bad[0], known)}; items: "
                         f"{', '.join(i.key for i in ITEMS)}")
    return [i for i in ITEMS if i.key in wanted]


def run_item(item, outcome: ItemOutcome, ctx: ReportContext) -> None:
    """Run one item into ``outcome``: ``ok``, or ``failed`` / ``missing`` with the one-line
    error (the traceback in ``logs/<key>.txt``); an interrupt marks it ``interrupted`` and
    propagates. What the item wrote is kept in every case."""
    out = ItemOutput(ctx)
    t0 = time.perf_counter()
    try:
        item.run(ctx, out)
        outcome.status = "ok"
    except KeyboardInterrupt:
        outcome.status = "interrupted"
        raise
    except ItemSkipped as exc:
        outcome.status, outcome.error = "skipped", " ".join(str(exc).split())
    except Exception as exc:  # noqa: BLE001 - one item must not end the report
        missing = missing_module(exc)
        outcome.status = "missing" if missing else "failed"
        outcome.error = missing or f"{type(exc).__name__}: {' '.join(str(exc).split())}"
        write_text(ctx.out_dir / "logs" / f"{item.key}.txt", traceback.format_exc())
    finally:
        outcome.wall_time_s = time.perf_counter() - t0
        outcome.figures, outcome.blocks = out.figures, out.blocks
        outcome.numbers, outcome.provenance = out.numbers, out.provenance
