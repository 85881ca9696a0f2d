"""Parameter sweeps: a grid (or a list) of cases run on a process pool or a Dask cluster.

A sweep file (TOML) names the engine, the base vehicle and scenario, the cases and the metrics::

    engine = "linear"                 # or "exudyn", "exudyn-pem"
    model = "crh-trailer"             # name in models/ or a path
    metrics = ["sperling.centre", "sperling.leading", "sperling.trailing"]
    [base]                            # same keys as the simulate/scenario options
    spectrum = "german-high"
    absorber = true
    [grid]                            # Cartesian product of all lists
    speed_kmh = [200, 300, 400]
    absorber.stiffness_per_side = [4e4, 5e4]   # any vehicle parameter by its dotted key

``[[cases]]`` (a list of tables) gives explicit cases instead of, or as well as, a grid; with
both, every explicit case is combined with every grid point (cases outer, grid inner). Case
order: cases in file order, then the grid with its last key varying fastest.

Engines (:data:`ENGINES`), one module each: ``linear`` —
:func:`rail_mbs.sweep.linear_engine.evaluate_case` (PEM and ride indices of the linear model);
``exudyn`` — :func:`rail_mbs.sweep.exudyn_engine.evaluate_case` (a nonlinear time-domain run);
``exudyn-pem`` — :func:`rail_mbs.sweep.pem_engine.evaluate_pem_comparison_case` (a run against
the PEM PSD, with the Welch PSD kept in the case record).

Keys (``[base]``, ``[grid]``, ``[[cases]]``): the case keys the engine takes
(:func:`engine_keys`; all are described in :data:`SCENARIO_KEYS`) and any vehicle parameter
``section.key`` of :data:`rail_mbs.vehicle.definition.SCHEMA`. Keys that do not act on an engine (``seed``,
``duration``, ``dt`` for the frequency-domain linear engine) are accepted, hashed and shown, and
not passed on; keys an engine cannot honour are errors. Metric names are checked against the
engine's ``METRICS`` before anything runs, and so is every case's input (its vehicle, spectrum,
speed and scenario values): a mistake is an :class:`InputError` naming the file and the key
when the sweep is loaded, not a failed case. Paths (``model``, a ``spectrum`` or ``profile``
file) are relative to the sweep file's folder and must exist.

Execution (:func:`run_sweep`): every case goes through one :class:`concurrent.futures.Executor`
— a local :class:`~concurrent.futures.ProcessPoolExecutor` (spawned workers), an in-process
executor for one worker, or ``dask.distributed.Client(address).get_executor()``. The submitted
function is :func:`run_case` ``(engine, params) -> dict``: plain parameters in, plain floats
out; each worker rebuilds its vehicle and model (nothing Exudyn is pickled).

Nothing is lost: each result is written atomically, as it arrives, to
``DIR/cases/<key>.json`` with ``key`` a hash of the canonical JSON of the engine, the case
parameters, the content (sha256) of every input file the case reads (vehicle, spectrum,
profile) and the rail_mbs version; a re-run skips finished cases (failed ones are retried
unless ``retry_failed=False``; a record that does not parse or holds a non-number metric is
run again); a failing case is recorded as ``failed: <Type: message>`` and the others go on.
Ctrl-C, or a ``KeyboardInterrupt`` raised inside a case, stops the workers, keeps every
finished case, is recorded as no failure and writes ``results.csv`` from the case files on disk
(:class:`SweepInterrupted`). One sweep at a time writes into ``DIR``: it holds an OS lock on
``DIR/.sweep.lock`` (released when the process ends, however it ends); a second one is refused
with the holder's pid, host and command. Pool workers end when their parent process ends, even
by ``kill -9``.

``DIR/results.csv``: one row per case in case order; a column per varied key (grid keys, then
keys of the explicit cases), a column per metric named as in ``metrics``, then ``status``.
Formatting is deterministic (parameters as written, metrics ``%.10g``), so one worker, a pool
and a Dask cluster give byte-identical files. 1-D and 2-D sweeps also get ``DIR/sweep.png``.
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import io
import json
import math
import socket
import time
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError, RunError, Terminated, closest
from ..io import folder_lock, json_default, save_figure, write_text
from ..progress import Progress
from ..tables import markdown_table

# The sweep's parts live in their own modules (definition, engines, executors, plots); their
# public names are importable from here too.
from .definition import (SCENARIO_KEYS, Case, Sweep, format_value, case_key, engine_keys,
                         engine_metrics, load_sweep, sweep_from_dict)
from .engines import (ENGINE_MODULES, ENGINES, CaseFailed, CaseInterrupted, one_line,
                      register_engine, run_case)
from .pem_engine import PEM_METRICS, WELCH_KEEP_MAX_HZ, evaluate_pem_comparison_case
from .executors import ExecutorInfo, SerialExecutor, available_cpus, open_executor, stop_executor
from .plots import axis_label, check_x_key, plot_sweep

__all__ = [
    "ENGINES",
    "SCENARIO_KEYS",
    "PEM_METRICS",
    "WELCH_KEEP_MAX_HZ",
    "ExecutorInfo",
    "register_engine",
    "engine_keys",
    "evaluate_pem_comparison_case",
    "Sweep",
    "Case",
    "SweepResult",
    "SWEEP_FILE",
    "sweep_document",
    "SweepInterrupted",
    "CaseFailed",
    "CaseInterrupted",
    "SerialExecutor",
    "load_sweep",
    "sweep_from_dict",
    "engine_metrics",
    "run_case",
    "run_sweep",
    "open_executor",
    "case_key",
    "plot_sweep",
    "available_cpus",
    "axis_label",
    "check_x_key",
]

_CSV_FLOAT = "%.10g"




class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM, or an interrupt inside a case) during a sweep; ``.result`` holds
    what finished (already on disk); ``.how``: "interrupted" or "terminated (SIGTERM)"."""

    def __init__(self, result: "SweepResult", cause: BaseException | None = None):
        super().__init__("sweep interrupted")
        self.result = result
        self.how = "terminated (SIGTERM)" if isinstance(cause, Terminated) else "interrupted"


# ------------------------------------------------------------------------------ running
@dataclass
class SweepResult:
    """What a sweep produced. ``records[i]`` is case i's record (``None`` if it did not run):
    ``{"status": "ok"|"failed: ...", "metrics": {...}, "params": {...}, ...}``."""

    sweep: Sweep
    cases: list
    records: list
    out_dir: Path | None = None
    n_cached: int = 0
    n_run: int = 0
    wall_time_s: float = 0.0
    executor: str = ""
    interrupted: bool = False

    @property
    def n_failed(self) -> int:
        return sum(1 for r in self.records if r is not None and r["status"] != "ok")

    @property
    def n_finished(self) -> int:
        return sum(1 for r in self.records if r is not None)

    def values(self, metric: str) -> list:
        """Metric per case (NaN where the case failed or did not run)."""
        return [r["metrics"].get(metric, math.nan) if r and r["status"] == "ok" else math.nan
                for r in self.records]

    def status(self) -> list:
        return [r["status"] if r else "not run" for r in self.records]

    def csv_text(self) -> str:
        """The ``results.csv`` content: finished cases only, in case order."""
        return _csv_text(self.sweep, self.cases, self.records)

    def plot(self, x_key: str | None = None):
        """The sweep's figure (:func:`plot_sweep`), against ``x_key`` if given."""
        return plot_sweep(self, x_key=x_key)

    # ---------------------------------------------------------------- the result protocol
    def to_dict(self) -> dict:
        """The definition, each case's parameters and its record (JSON-ready)."""
        return {"sweep": sweep_document(self.sweep),
                "cases": [{"index": c.index, "key": c.key, "params": c.params}
                          for c in self.cases],
                "records": self.records}

    def summary(self) -> dict:
        """The short document: engine, model, how many cases finished and failed."""
        return {"engine": self.sweep.engine, "model": self.sweep.model,
                "metrics": list(self.sweep.metrics), "cases": len(self.cases),
                "finished": self.n_finished, "failed": self.n_failed,
                "interrupted": self.interrupted}

    def table_markdown(self) -> str:
        """The finished cases as a Markdown table (the columns of ``results.csv``)."""
        rows = list(csv.reader(io.StringIO(self.csv_text())))
        return markdown_table(rows[0], rows[1:])

    def save(self, directory) -> Path:
        """Write ``sweep.json``, ``cases/<key>.json`` and ``results.csv`` into ``directory``;
        :meth:`load` reads them back."""
        directory = Path(directory)
        (directory / "cases").mkdir(parents=True, exist_ok=True)
        for case, record in zip(self.cases, self.records):
            if record is not None:
                _write_record(directory / "cases" / f"{case.key}.json", record)
        write_text(directory / SWEEP_FILE, json.dumps(sweep_document(self.sweep), indent=2,
                                                      default=json_default) + "\n")
        write_text(directory / "results.csv", self.csv_text())
        return directory

    @classmethod
    def load(cls, directory) -> "SweepResult":
        """The sweep run into ``directory``: its definition (``sweep.json``) and every case
        record found under ``cases/`` (``None`` for a case that did not run)."""
        directory = Path(directory)
        path = directory / SWEEP_FILE
        if not path.is_file():
            raise InputError(f"{path}: missing (not a sweep folder of this version)")
        try:
            doc = json.loads(path.read_text())
            sweep = Sweep(**{k: doc[k] for k in SWEEP_DOCUMENT_KEYS if k in doc})
        except (ValueError, TypeError) as exc:
            raise InputError(f"{path}: not a sweep definition ({exc})") from None
        sweep.metrics = tuple(sweep.metrics)
        cases = sweep.expand()
        records = [_read_record(directory / "cases", case) for case in cases]
        return cls(sweep, cases, records, out_dir=directory)


def run_sweep(sweep: Sweep, out_dir=None, *, workers: int | None = None,
              dask_address: str | None = None, executor=None, retry_failed: bool = True,
              fresh: bool = False, progress: bool = True, plot: bool = True,
              label: str = "sweep") -> SweepResult:
    """Run every case of ``sweep`` not already finished under ``out_dir`` and write
    ``out_dir/results.csv`` (and ``sweep.png`` for 1-D and 2-D sweeps).

    Parameters
    ----------
    sweep : the validated definition (:func:`load_sweep`).
    out_dir : output folder; ``None`` keeps results in memory only (no resuming).
    workers, dask_address : see :func:`open_executor` (ignored when ``executor`` is given).
    executor : an :class:`ExecutorInfo` from :func:`open_executor`, to share one pool between
        several sweeps.
    retry_failed : run again cases recorded as failed (default) or keep their failure.
    fresh : ignore finished cases under ``out_dir`` and run everything again (their files are
        replaced as the new results arrive).
    progress : progress on stderr (a bar on a terminal, a line every few seconds in a log).

    Raises
    ------
    SweepInterrupted : on Ctrl-C (or an interrupt inside a case), after writing what finished;
        ``.result`` has it.
    InputError : a metric not returned by the engine (checked on the first result), or an
        empty ``out_dir``.
    RunError : another sweep holds ``out_dir`` (its pid, host and command in the message).
    """
    if out_dir is not None and not str(out_dir).strip():
        raise InputError("--out '': give the name of the output folder")
    with _folder_lock(None if out_dir is None else Path(out_dir)):
        return _run_sweep(sweep, out_dir, workers, dask_address, executor, retry_failed, fresh,
                          progress, plot, label)


def _run_sweep(sweep, out_dir, workers, dask_address, executor, retry_failed, fresh, progress,
               plot, label) -> SweepResult:
    start = time.perf_counter()
    cases = sweep.expand()
    out_dir = Path(out_dir) if out_dir is not None else None
    cases_dir = out_dir / "cases" if out_dir is not None else None
    records = [None] * len(cases)
    for case in cases:
        record = _read_record(cases_dir, case) if cases_dir is not None and not fresh \
            else None
        if record is not None and (record["status"] == "ok" or not retry_failed):
            records[case.index] = record
    n_cached = sum(r is not None for r in records)
    todo = [c for c in cases if records[c.index] is None]
    result = SweepResult(sweep, cases, records, out_dir, n_cached=n_cached)
    if todo:
        if executor is not None:
            _execute(sweep, todo, records, cases_dir, executor, progress, label, result)
        else:
            with open_executor(workers, dask_address) as info:
                _execute(sweep, todo, records, cases_dir, info, progress, label, result)
    result.wall_time_s = time.perf_counter() - start
    _check_first_metrics(sweep, records)
    if out_dir is not None:
        _write_outputs(result, plot)
    return result


def _execute(sweep, todo, records, cases_dir, info, progress, label, result) -> None:
    """Submit the cases through ``info.executor`` (a bounded window of them in flight), record
    each as it finishes. A worker process that dies breaks a local pool: the pool is renewed,
    the cases that were in flight are run again one at a time, and one that kills its worker
    when alone is recorded as failed."""
    from collections import deque


    result.executor = info.description
    model_param = {"model": sweep.model}
    module_name = ENGINE_MODULES.get(sweep.engine) if sweep.engine not in ENGINES else None
    window = 1 if info.kind == "serial" else max(2 * info.slots, 2)
    pending = {}
    queue = deque(todo)
    isolate = deque()          # cases in flight when a worker died: run alone
    suspected = set()
    # cases run in this process (serial) show their own progress under the sweep's
    bar = Progress(len(todo), label, quiet=not progress, nested=info.kind == "serial")

    def record(case, record_):
        # The file first: a Ctrl-C during the write leaves the case unfinished everywhere.
        if cases_dir is not None:
            _write_record(cases_dir / f"{case.key}.json", record_)
        records[case.index] = record_
        result.n_run += 1
        bar.update(result.n_run)
        if result.n_run == 1 and record_["status"] == "ok":
            _check_first_metrics(sweep, records)

    try:
        while True:
            broken = []
            limit = 1 if isolate else window
            source = isolate if isolate else queue
            while len(pending) < limit and source:
                case = source.popleft()
                try:
                    future = info.executor.submit(run_case, sweep.engine,
                                                  {**model_param, **case.params}, module_name)
                except cf.BrokenExecutor:
                    broken.append(case)
                    break
                pending[future] = (case, time.perf_counter())
            if pending and not broken:
                finished, _ = cf.wait(list(pending), return_when=cf.FIRST_COMPLETED)
                interrupt = None
                for future in sorted(finished, key=lambda f: pending[f][0].index):
                    case, t0 = pending.pop(future)
                    if isinstance(future.exception(), CaseInterrupted):
                        interrupt = future.exception().as_interrupt()  # stop; not a failure
                    elif isinstance(future.exception(), KeyboardInterrupt):
                        interrupt = future.exception()
                    elif isinstance(future.exception(), cf.BrokenExecutor):
                        broken.append(case)
                    else:
                        record(case, _make_record(sweep, case, future, time.perf_counter() - t0))
                if interrupt is not None:
                    raise interrupt
            if broken:
                for future in list(pending):  # the rest of the pool's cases are lost too
                    broken.append(pending.pop(future)[0])
                info.renew()
                for case in sorted(broken, key=lambda c: c.index):
                    if case.index in suspected or len(broken) == 1 and limit == 1:
                        record(case, _failed_record(sweep, case, "BrokenProcessPool: the worker "
                                                    "process died while running this case"))
                    else:
                        suspected.add(case.index)
                        isolate.append(case)
                continue
            if not pending and not queue and not isolate:
                break
    except KeyboardInterrupt as exc:
        stop_executor(info)
        bar.close(complete=False)
        result.interrupted = True
        if result.out_dir is not None:
            # One source: the case files. One written just before the interrupt, not yet
            # counted, is a finished case all the same (a row in results.csv).
            for case in result.cases:
                if records[case.index] is None:
                    records[case.index] = _read_record(cases_dir, case)
            _write_outputs(result, plot=False)
        raise SweepInterrupted(result, exc) from None
    finally:
        if not result.interrupted:
            bar.__exit__(None, None, None)


def _failed_record(sweep: Sweep, case: Case, reason: str) -> dict:
    future = cf.Future()
    future.set_exception(CaseFailed(reason))
    return _make_record(sweep, case, future, 0.0)


def _make_record(sweep: Sweep, case: Case, future, elapsed_s: float) -> dict:
    record = {"engine": sweep.engine, "model": sweep.model, "params": case.params,
              "case_key": case.key}
    exc = future.exception()
    if exc is None:
        record["status"] = "ok"
        record["metrics"] = future.result()
    else:
        record["status"] = f"failed: {one_line(exc)}"
        record["metrics"] = {}
    record["elapsed_s"] = round(elapsed_s, 6)
    record["finished_at"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    record["recorded_by"] = socket.gethostname()
    return record


def _write_record(path: Path, record: dict) -> None:
    """Atomic (temp file + rename), compact JSON: PSD arrays make indented files large."""

    write_text(path, json.dumps(record, separators=(",", ":"), default=json_default) + "\n")


def _read_record(cases_dir: Path, case: Case):
    path = cases_dir / f"{case.key}.json"
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError):
        return None  # absent (or unreadable: run it again)
    if not isinstance(record, dict) or record.get("params") != case.params or \
            not isinstance(record.get("status"), str) or \
            not isinstance(record.get("metrics"), dict) or \
            not all(_is_metric_value(v) for v in record["metrics"].values()):
        return None  # not a record of this case, or corrupt: run it again
    return record


def _is_metric_value(value) -> bool:
    """A number (NaN allowed: a ride index with no value), or a list of numbers (a PSD)."""
    if isinstance(value, list):
        return all(_is_metric_value(v) and not isinstance(v, list) for v in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _folder_lock(out_dir):
    """The folder lock of every folder writer (:func:`rail_mbs.io.folder_lock`), held by a
    sweep while it writes ``out_dir``."""
    return folder_lock(out_dir, "sweep")


def _check_first_metrics(sweep: Sweep, records) -> None:
    first = next((r for r in records if r is not None and r["status"] == "ok"), None)
    if first is None:
        return
    missing = [m for m in sweep.metrics if not isinstance(first["metrics"].get(m), float)]
    if missing:
        available = sorted(k for k, v in first["metrics"].items() if isinstance(v, float))
        raise InputError(f"{sweep.origin}: metric '{missing[0]}' is not returned by engine "
                         f"'{sweep.engine}'{closest(missing[0], available)}; available: "
                         f"{', '.join(available)}")


def _format_metric(value) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return _CSV_FLOAT % value


def _csv_text(sweep: Sweep, cases, records) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(list(sweep.columns) + list(sweep.metrics) + ["status"])
    for case, record in zip(cases, records):
        if record is None:
            continue
        row = [format_value(case.columns[c]) for c in sweep.columns]
        ok = record["status"] == "ok"
        row += [_format_metric(record["metrics"].get(m)) if ok else "" for m in sweep.metrics]
        row.append(record["status"])
        writer.writerow(row)
    return buffer.getvalue()


#: The definition of a sweep beside its results (:meth:`SweepResult.load` reads it).
SWEEP_FILE = "sweep.json"
SWEEP_DOCUMENT_KEYS = ("engine", "model", "metrics", "base", "grid", "cases", "origin", "meta",
                       "written")


def sweep_document(sweep: Sweep) -> dict:
    """The definition as JSON-ready data (the fields :meth:`SweepResult.load` rebuilds it
    from)."""
    return {k: (list(getattr(sweep, k)) if k == "metrics" else getattr(sweep, k))
            for k in SWEEP_DOCUMENT_KEYS}


def _write_outputs(result: SweepResult, plot: bool) -> None:
    write_text(result.out_dir / SWEEP_FILE, json.dumps(sweep_document(result.sweep), indent=2,
                                                       default=json_default) + "\n")
    write_text(result.out_dir / "results.csv", result.csv_text())
    if plot and len(result.sweep.shape()) in (1, 2) and result.n_finished:
        fig = plot_sweep(result)
        if fig is not None:
            save_figure(fig, result.out_dir / "sweep.png")
