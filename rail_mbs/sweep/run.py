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

Engines (:data:`ENGINES`): ``linear`` — :func:`rail_mbs.studies.linear.evaluate_case` (PEM and
ride indices of the linear model); ``exudyn`` — :func:`rail_mbs.studies.exudyn.evaluate_case` (a
nonlinear time-domain run); ``exudyn-pem`` — :func:`evaluate_pem_comparison_case` (a run
against the PEM PSD, with the Welch PSD kept in the case record).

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
import contextlib
import csv
import hashlib
import io
import itertools
import json
import math
import os
import socket
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from .. import __version__
from ..data import data_dir, load_toml
from ..errors import InputError, RunError, Terminated, closest
from ..io import _json_default, save_figure, write_text
from ..mbs.analysis import compare_with_pem
from ..mbs.simulation import NO_SPECTRUM
from ..plotting import new_figure
from ..progress import Progress
from ..scenario import SCENARIO_KEYS as TABLE_KEYS
from ..scenario import Scenario, key_names, scenario_from_mapping
from ..studies.linear import case_vehicle
from ..track.events import events_from_list
from ..track.spectra import load_spectrum
from ..vehicle.definition import SCHEMA, resolve_model_path
from ..vehicle.outputs import BANDS_HZ, OUTPUTS, POINTS, band_suffix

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
]

#: Engines: the case function of each is ``evaluate_case`` of its module (``METRICS``: the
#: metric names it returns once flattened; ``CASE_KEYS``: the keys it takes).
#: ``exudyn-pem`` is the Exudyn run compared with the PEM PSD
#: (:func:`rail_mbs.mbs.analysis.compare_with_pem`): Welch/PEM band-RMS ratios and the Welch PSD
#: itself kept in the case record (the Monte Carlo study uses it).
ENGINES = ("linear", "exudyn", "exudyn-pem")
_ENGINE_MODULES = {"linear": "rail_mbs.studies.linear", "exudyn": "rail_mbs.studies.exudyn"}
# Keys a case of these engines cannot do without (checked when the sweep is loaded).
_REQUIRED = {"linear": ("speed_kmh",), "exudyn": ("speed_kmh",)}
#: Case keys whose value names a file the case reads (besides ``model``), with the value the
#: engines use when the key is absent: the file's content is part of the case key either way.
_INPUT_FILE_KEYS = {"spectrum": "german-high", "profile": None}
# Sweep keys -> Scenario fields (the time-domain engines build their Scenario from these).
_SCENARIO_FIELDS = {"speed_kmh": "speed_kmh", "spectrum": "spectrum", "seed": "seed",
                    "duration": "duration_s", "dt": "dt_s", "scale": "scale",
                    "wheelsets": "wheelsets"}

#: Known case keys (besides the vehicle's dotted keys) and what they mean; which an engine
#: takes is its own business (see :func:`engine_keys`). The scenario's keys and meanings are
#: the scenario table's (:data:`rail_mbs.scenario.SCENARIO_KEYS`); the rest are the studies'.
SCENARIO_KEYS = {k.name: k.meaning + (f", {k.unit}" if k.unit else "") for k in TABLE_KEYS} | {
    "window_s": "window of the frequency-line Sperling index, s",
    "mass_ratio": "absorber mass ratio m_e/m_b; the absorber is re-sized and re-tuned",
    "inertia_ratio": "absorber inertia ratio J_e/J_b; the pitch support is re-tuned",
}

# Per engine: keys accepted but without effect there (hashed and shown, not passed on).
_IGNORED = {"linear": ("seed", "duration", "dt"), "exudyn": (), "exudyn-pem": ()}
_TOP_KEYS = ("engine", "model", "metrics", "base", "grid", "cases", "meta")
_CSV_FLOAT = "%.10g"


class CaseFailed(RuntimeError):
    """A case raised; carries the one-line ``Type: message`` (always picklable)."""


class CaseInterrupted(RuntimeError):
    """A ``KeyboardInterrupt`` (or a subclass, e.g. SIGTERM's :class:`Terminated`) raised
    inside a case, carried as a plain picklable exception: it crosses a process or network
    boundary intact and does not end a Dask worker (which a ``KeyboardInterrupt`` would). The
    sweep raises it again as an interrupt (:meth:`as_interrupt`): it stops, and the case is not
    recorded."""

    def __init__(self, message: str, terminated: bool = False):
        super().__init__(message, terminated)

    def __str__(self) -> str:
        return self.args[0]

    def as_interrupt(self) -> KeyboardInterrupt:
        return (Terminated if self.args[1] else KeyboardInterrupt)(self.args[0])


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM, or an interrupt inside a case) during a sweep; ``.result`` holds
    what finished (already on disk); ``.how``: "interrupted" or "terminated (SIGTERM)"."""

    def __init__(self, result: "SweepResult", cause: BaseException | None = None):
        super().__init__("sweep interrupted")
        self.result = result
        self.how = "terminated (SIGTERM)" if isinstance(cause, Terminated) else "interrupted"


# ------------------------------------------------------------------------------ definition
@dataclass(frozen=True)
class Case:
    """One case: its position, its full parameters (base, case and grid values merged; the
    model is not among them) and its values of the varied keys (the CSV columns)."""

    index: int
    params: dict
    columns: dict
    key: str


@dataclass
class Sweep:
    """A validated sweep definition. Build with :func:`load_sweep` or :func:`sweep_from_dict`."""

    engine: str
    model: str
    metrics: tuple
    base: dict = field(default_factory=dict)
    grid: dict = field(default_factory=dict)
    cases: list = field(default_factory=list)
    origin: str = "<dict>"
    meta: dict = field(default_factory=dict)
    #: resolved input-file path -> the value as written (what results.csv shows)
    written: dict = field(default_factory=dict)

    @property
    def columns(self) -> list:
        """The varied keys: grid keys (file order), then keys of the explicit cases."""
        cols = list(self.grid)
        for case in self.cases:
            cols += [k for k in case if k not in cols]
        return cols

    def expand(self, keys: bool = True) -> list:
        """The cases in order (see the module docstring); ``keys=False``: without their keys
        (no input file is read)."""
        digests = {}  # path -> sha256 of its content, each file read once
        model_digest = _file_digest(resolve_model_path(self.model), digests) if keys else ""
        grid_keys = list(self.grid)
        points = [dict(zip(grid_keys, values))
                  for values in itertools.product(*(self.grid[k] for k in grid_keys))]
        explicit = self.cases or [{}]
        out, seen = [], {}
        columns = self.columns
        for case in explicit:
            for point in points:
                params = {**self.base, **case, **point}
                same = _canonical(_normal(params))  # 200 and 200.0 are one case
                if same in seen:
                    raise InputError(f"{self.origin}: case {len(out) + 1} repeats case "
                                     f"{seen[same] + 1} ({_describe(params)})")
                seen[same] = len(out)
                key = case_key(self.engine, model_digest, params,
                               _input_digests(params, digests, self.origin)) if keys else ""
                cols = {c: self.written.get(params.get(c), params.get(c))
                        if c in _INPUT_FILE_KEYS else params.get(c) for c in columns}
                out.append(Case(len(out), params, cols, key))
        return out

    def shape(self) -> list:
        """``[(name, values), ...]`` of the dimensions with more than one value (a
        ``"case"`` dimension for several explicit cases), for plotting."""
        dims = []
        if len(self.cases) > 1:
            dims.append(("case", [_describe(c) for c in self.cases]))
        dims += [(k, list(v)) for k, v in self.grid.items() if len(v) > 1]
        return dims


def load_sweep(path) -> Sweep:
    """Parse and validate a sweep file (TOML); every problem is reported, naming file and key."""
    path = Path(path)
    data = load_toml(path, InputError)
    return sweep_from_dict(data, origin=str(path), base_dir=path.parent)


def sweep_from_dict(data: dict, origin: str = "<dict>", base_dir=None) -> Sweep:
    """Validate a sweep mapping (the parsed TOML). Raises :class:`InputError` listing every
    problem; a model path is resolved relative to ``base_dir`` (the sweep file's folder)."""
    errors: list[str] = []
    if not isinstance(data, dict):
        raise InputError(f"{origin}: a sweep file must be a TOML table")
    for key in data:
        if key not in _TOP_KEYS:
            errors.append(f"{origin}: unknown key '{key}'{closest(key, _TOP_KEYS)}; "
                          f"top-level keys: {', '.join(_TOP_KEYS)}")
    engine = data.get("engine", "linear")
    engines = _engine_names()
    if engine not in engines:
        errors.append(f"{origin}: engine = {engine!r}: must be one of {', '.join(engines)}"
                      f"{closest(str(engine), engines)}")
        engine = None
    model = data.get("model", "crh-trailer")
    if not isinstance(model, str):
        errors.append(f"{origin}: model = {model!r}: must be a model name or a path (string)")
        model = "crh-trailer"
    else:
        model = _resolve_model(model, base_dir, origin, errors)
    metrics = data.get("metrics")
    if metrics is None:
        errors.append(f"{origin}: metrics is missing (a list of metric names such as "
                      f"'sperling.centre')")
        metrics = []
    elif not isinstance(metrics, list) or not metrics or \
            not all(isinstance(m, str) for m in metrics):
        errors.append(f"{origin}: metrics must be a non-empty list of strings")
        metrics = []
    elif len(set(metrics)) != len(metrics):
        errors.append(f"{origin}: metrics lists a name twice")
    if engine is not None and metrics:
        errors += _check_metrics(engine, metrics, origin)

    base = _table(data, "base", origin, errors)
    grid = _table(data, "grid", origin, errors)
    cases = data.get("cases", [])
    if not isinstance(cases, list) or not all(isinstance(c, dict) for c in cases):
        errors.append(f"{origin}: cases must be an array of tables ([[cases]])")
        cases = []
    base, grid = _flatten_dotted(base), _flatten_dotted(grid)
    cases = [_flatten_dotted(c) for c in cases]
    allowed = _allowed_keys(engine)
    written: dict = {}

    def resolved(where, key, value):
        return _resolve_input_file(where, key, value, base_dir, written, errors)

    for key, value in base.items():
        errors += _check_key(f"{origin}: [base] {key}", key, allowed, engine)
        scalar = _check_case_value(f"{origin}: [base] {key}", key, value)
        errors += scalar
        if not scalar:
            base[key] = resolved(f"{origin}: [base] {key}", key, value)
    for key, values in grid.items():
        where = f"{origin}: [grid] {key}"
        errors += _check_key(where, key, allowed, engine)
        if not isinstance(values, list) or not values:
            errors.append(f"{where}: must be a non-empty list of values")
            continue
        scalar = [e for i, value in enumerate(values)
                  for e in _check_case_value(f"{where}[{i}]", key, value)]
        errors += scalar
        if scalar:
            continue  # (a NaN cannot be compared, nor hashed)
        same = [_canonical(_normal(v)) for v in values]  # 200 and 200.0 are one value
        if len(set(same)) != len(values):
            i = next(i for i, v in enumerate(same) if v in same[:i])
            errors.append(f"{where}: lists a value twice ({values[same.index(same[i])]!r} "
                          f"and {values[i]!r})")
        grid[key] = [resolved(f"{where}[{i}]", key, v) for i, v in enumerate(values)]
    for i, case in enumerate(cases):
        for key, value in case.items():
            where = f"{origin}: cases[{i}] {key}"
            errors += _check_key(where, key, allowed, engine)
            scalar = _check_case_value(where, key, value)
            errors += scalar
            if key in grid:
                errors.append(f"{where}: also a [grid] key (give it in one place)")
            if not scalar:
                case[key] = resolved(where, key, value)
    if not grid and not cases:
        errors.append(f"{origin}: no cases: give a [grid] (lists of values) and/or [[cases]]")
    meta = _table(data, "meta", origin, errors)
    if errors:
        raise InputError(errors[0] if len(errors) == 1 else
                         f"{len(errors)} problems: " + "; ".join(errors))
    sweep = Sweep(engine, model, tuple(metrics), base, grid, cases, origin, meta, written)
    errors = _check_case_inputs(sweep)
    if errors:
        raise InputError(errors[0] if len(errors) == 1 else
                         f"{len(errors)} problems: " + "; ".join(errors))
    return sweep


def _resolve_input_file(where, key, value, base_dir, written, errors):
    """A path-valued input (a ``spectrum`` or ``profile`` file) -> absolute, relative to the
    sweep file's folder (the working directory for a mapping without a file); a missing file
    is an error now. Shipped names (``spectrum = "german-high"``) stay names."""
    if key not in _INPUT_FILE_KEYS or not isinstance(value, str) or \
            not _names_a_path(key, value):
        return value
    path = Path(value).expanduser()
    if not path.is_absolute():
        path = (Path(base_dir) if base_dir is not None else Path.cwd()) / path
    path = path.resolve()
    if not path.is_file():
        relative = "the sweep file's folder" if base_dir is not None else "the working directory"
        errors.append(f"{where} = {value!r}: file {path} not found (paths are relative to "
                      f"{relative})")
    written[str(path)] = value
    return str(path)


def _names_a_path(key: str, text: str) -> bool:
    """Same rule as :func:`rail_mbs.track.spectra.load_spectrum`: a ``.toml`` ending or a separator
    makes a path; a profile is always a file."""
    return key == "profile" or text.endswith(".toml") or "/" in text or os.sep in text


def _input_path(key: str, value: str) -> Path:
    """The file a case reads for input key ``key`` (a path, or a shipped spectrum's file)."""
    if _names_a_path(key, value):
        return Path(value)
    return data_dir("irregularity") / f"{value}.toml"


def _input_digests(params: dict, digests: dict, origin: str) -> dict:
    """sha256 of every input file (besides the model) the case reads, by key."""
    out = {}
    for key, default in _INPUT_FILE_KEYS.items():
        value = params.get(key, default)
        if isinstance(value, str) and (_names_a_path(key, value) or
                                       _input_path(key, value).is_file()):
            # (a name without a file, such as spectrum = "none", is hashed as a parameter)
            try:
                out[key] = _file_digest(_input_path(key, value), digests)
            except OSError as exc:
                raise InputError(f"{origin}: {key} = {value!r}: cannot read: "
                                 f"{exc.strerror or exc}") from None
    return out


def _file_digest(path: Path, digests: dict) -> str:
    text = str(path)
    if text not in digests:
        digests[text] = hashlib.sha256(Path(path).read_bytes()).hexdigest()
    return digests[text]


def _normal(value):
    """Numbers as floats (``200`` and ``200.0`` are one value), recursively; for comparing."""
    if isinstance(value, dict):
        return {k: _normal(v) for k, v in value.items()}
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    return value


def _where(sweep: Sweep, key: str, value) -> str:
    """Where in the sweep file ``key`` takes ``value`` (for a message)."""
    if key in sweep.grid:
        return f"[grid] {key}[{sweep.grid[key].index(value)}]"
    for i, case in enumerate(sweep.cases):
        if case.get(key, object()) == value:
            return f"cases[{i}] {key}"
    return f"[base] {key}"


def _check_case_inputs(sweep: Sweep) -> list:
    """Every case's inputs, checked before anything runs: the keys the engine requires, each
    spectrum, each distinct vehicle (model, absorber, ratios, dotted keys) and each scenario
    value. Returns the messages, each naming the file and the key."""
    origin, engine = sweep.origin, sweep.engine
    try:
        cases = sweep.expand(keys=False)
    except InputError as exc:
        return [str(exc)]
    module = _engine_module(engine, required=False)
    takes = set(getattr(module, "CASE_KEYS", ())) if engine not in ENGINES else None
    errors = []
    params_all = [c.params for c in cases]
    for key in _REQUIRED.get(engine, ()):
        if any(key not in p for p in params_all):
            errors.append(f"{origin}: {key} is required by engine '{engine}' (give it in "
                          f"[base], [grid] or [[cases]])")
    ignored = set(_IGNORED.get(engine, ()))
    checked = set()
    for params in params_all:
        for key, value in params.items():
            if (key, _canonical(value)) in checked:
                continue
            checked.add((key, _canonical(value)))
            shown = sweep.written.get(value, value) if key in _INPUT_FILE_KEYS else value
            where = f"{origin}: {_where(sweep, key, value)} = {shown!r}"
            try:
                if key == "spectrum" and not (value == NO_SPECTRUM and engine != "linear"):
                    load_spectrum(value)  # (level track, "none", is the time-domain engines')
                elif key in _SCENARIO_FIELDS and key not in ignored and \
                        (takes is None or key in takes):
                    Scenario(**{"speed_kmh": 1.0, _SCENARIO_FIELDS[key]: value})
            except (InputError, TypeError, ValueError) as exc:
                errors.append(f"{where}: {_one_line_text(exc)}")
    if errors:
        return errors
    try:
        sweep.expand()  # every input file can be read
    except InputError as exc:
        return [str(exc)]
    vehicle_keys = ("model", "absorber", "mass_ratio", "inertia_ratio")
    if takes is None or "model" in takes:
        seen = set()
        for case in cases:
            vehicle = {k: v for k, v in case.params.items() if k in vehicle_keys or "." in k}
            if _canonical(vehicle) in seen:
                continue
            seen.add(_canonical(vehicle))
            try:
                case_vehicle({"model": sweep.model, **vehicle, "speed_kmh": 1.0},
                             (*vehicle_keys, "speed_kmh"), engine)
            except (InputError, TypeError, ValueError) as exc:
                errors.append(f"{origin}: case {case.index + 1} ({_describe(vehicle)}): "
                              f"{_one_line_text(exc)}")
    fields = {k: f for k, f in _SCENARIO_FIELDS.items() if k not in ignored}
    if engine != "linear" and (takes is None or "speed_kmh" in takes):
        for case in cases:  # the checks that need two values (dt against duration)
            try:
                Scenario(**{f: case.params[k] for k, f in fields.items() if k in case.params})
            except (InputError, TypeError, ValueError) as exc:
                errors.append(f"{origin}: case {case.index + 1} "
                              f"({_describe(case.params)}): {_one_line_text(exc)}")
                break
    return errors


def _one_line_text(exc) -> str:
    return " ".join(str(exc).split())


def _resolve_model(model: str, base_dir, origin: str, errors: list) -> str:
    """A shipped model name stays a name; a path becomes absolute, relative to the sweep
    file's folder (as every path in a sweep file)."""
    text = model
    candidate = Path(model).expanduser()
    looks_like_path = candidate.suffix == ".toml" or "/" in model
    if looks_like_path and not candidate.is_absolute() and base_dir is not None:
        text = str((Path(base_dir) / candidate).resolve())
    elif looks_like_path:
        text = str(candidate.resolve())
    try:
        resolve_model_path(text)
    except InputError as exc:
        errors.append(f"{origin}: model = {model!r}: {exc}")
    return text


def _table(data, name, origin, errors) -> dict:
    value = data.get(name, {})
    if not isinstance(value, dict):
        errors.append(f"{origin}: [{name}] must be a table")
        return {}
    return value


def _flatten_dotted(table: dict, prefix: str = "") -> dict:
    """TOML parses ``absorber.stiffness_per_side = 1`` as a nested table: flatten to dots."""
    out = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flatten_dotted(value, name + "."))
        else:
            out[name] = value
    return out


def _vehicle_keys() -> list:

    return [f"{s}.{k}" for s, keys in SCHEMA.items() if s != "meta" for k in keys]


def engine_keys(engine: str) -> tuple:
    """The case keys an engine takes (its module's ``CASE_KEYS``), without ``model``; ``()``
    when the engine's module is not available."""
    module = _engine_module(engine, required=False)
    if module is None:
        return ()
    keys = module.CASE_KEYS
    return tuple(sorted(set(keys) - {"model"}))


def _allowed_keys(engine) -> dict:
    """key -> None (accepted) or a reason it is refused for this engine."""
    # no engine, or its module missing (run_case will say so): every scenario key
    taken = set(engine_keys(engine) if engine else ()) or set(SCENARIO_KEYS)
    taken |= set(_IGNORED.get(engine, ()))
    allowed = {k: None for k in taken}
    allowed.update({k: None for k in _vehicle_keys()})
    for key in SCENARIO_KEYS:
        if key not in allowed:
            users = [e for e in ENGINES if e != engine and key in engine_keys(e)]
            allowed[key] = (f"it is a key of the {' and '.join(users) or 'other'} engine"
                            f"{'s' if len(users) > 1 else ''}" + (
                                "; the frequency-domain linear model has no isolator "
                                "nonlinearity and scales exactly with amplitude"
                                if engine == "linear" and key in ("isolator", "scale") else ""))
    return allowed


def _check_key(where: str, key: str, allowed: dict, engine) -> list:
    if key == "model":
        return [f"{where}: the model is set once, at the top of the file (model = ...)"]
    if key not in allowed:
        taken = sorted(k for k, refused in allowed.items() if not refused and "." not in k)
        return [f"{where}: unknown key{closest(key, allowed)}; case keys of engine "
                f"'{engine}': {', '.join(taken)}, or a vehicle parameter section.key"]
    if allowed[key]:
        return [f"{where}: not available with engine '{engine}': {allowed[key]}"]
    return []


def _check_case_value(where: str, key: str, value) -> list:
    """A case value: a scalar, or for ``events`` a list of events (``kind:key=value`` strings
    or tables, as in a scenario file; in ``[grid]`` one such list per value)."""
    if key != "events":
        return _check_scalar(where, value)
    if not isinstance(value, list):
        return [f"{where} = {value!r}: must be a list of events, e.g. "
                "[\"cosine:depth=0.01,length=20,at=300\"] (in [grid]: a list of such lists)"]
    try:
        events_from_list(value, where)
    except InputError as exc:
        return [_one_line_text(exc)]
    return []


def _check_scalar(where: str, value) -> list:
    if isinstance(value, (int, str)):  # bool is an int
        return []
    if isinstance(value, float):
        return [] if math.isfinite(value) else [f"{where} = {value!r}: must be finite"]
    return [f"{where} = {value!r}: must be a number, a boolean or a string"]


def engine_metrics(engine: str) -> tuple:
    """The metric names (dotted) an engine returns; ``()`` when its module is not available."""
    module = _engine_module(engine, required=False)
    return tuple(getattr(module, "METRICS", ())) if module is not None else ()


def _check_metrics(engine: str, metrics, origin: str) -> list:
    available = engine_metrics(engine)
    if not available:
        return []  # checked against the first result instead
    errors = []
    for i, name in enumerate(metrics):
        if name not in available:
            errors.append(f"{origin}: metrics[{i}] = '{name}': unknown metric for engine "
                          f"'{engine}'{closest(name, available)}; available: "
                          f"{', '.join(available)}")
    return errors


# ------------------------------------------------------------------------------ hashing
def _canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def case_key(engine: str, model_digest: str, params: dict, inputs: dict | None = None) -> str:
    """Hash naming a case's result file: the engine, the model file's content (sha256), the
    parameters, the content (sha256) of the other input files the case reads (``inputs``:
    key -> digest, e.g. the spectrum file, named or by path) and the rail_mbs version, as
    canonical JSON (sorted keys). An edited model or spectrum file does not reuse stale
    results. A code change within one version is not seen: run with ``fresh=True``
    (``--fresh``) then."""

    doc = {"engine": engine, "model_sha256": model_digest, "params": params,
           "rail_mbs": __version__}
    if inputs:
        doc["inputs_sha256"] = inputs
    return hashlib.sha256(_canonical(doc).encode()).hexdigest()[:24]


def _describe(params: dict) -> str:
    return ", ".join(f"{k}={_format_value(v)}" for k, v in params.items())


# ------------------------------------------------------------------------------ the case function
def register_engine(name: str, module: str, ignored=()) -> None:
    """Add an engine of your own: ``module`` is the name of a module importable in every worker
    (local or Dask) that defines ``evaluate_case(params) -> dict`` of metrics, ``METRICS`` (the
    flattened names) and ``CASE_KEYS`` (the keys it takes; ``model`` if it builds a vehicle).
    ``ignored``: keys accepted but without effect. A sweep file then names it as ``engine``."""
    if name in ENGINES:
        raise InputError(f"engine '{name}' is built in")
    _ENGINE_MODULES[name] = module
    _IGNORED[name] = tuple(ignored)


def _engine_names() -> tuple:
    return ENGINES + tuple(k for k in _ENGINE_MODULES if k not in ENGINES)


def _engine_module(engine: str, required: bool = True, module_name: str | None = None):
    """The module-like object of an engine (``evaluate_case``, ``METRICS``, ``CASE_KEYS``);
    ``module_name`` as sent by the parent (a worker does not see :func:`register_engine`)."""
    import importlib

    if engine == "exudyn-pem":
        return _PemComparisonEngine
    name = module_name or _ENGINE_MODULES.get(engine)
    try:
        module = importlib.import_module(name)
    except ImportError as exc:
        if required:
            raise RunError(f"engine '{engine}': cannot import {name}: {_one_line(exc)}") from None
        module = None
    if module is not None and hasattr(module, "evaluate_case"):
        return module
    if required:
        raise RunError(f"engine '{engine}': {name}.evaluate_case is not available")
    return None


def run_case(engine: str, params: dict, module: str | None = None) -> dict:
    """Run one case: ``params`` = the model (``"model"``) and the case parameters; ``module``:
    the engine's module name (for an engine added by :func:`register_engine`).

    Returns the flattened scalar metrics ``{"sperling.centre": 2.1, ...}`` (plain floats). A
    failure raises :class:`CaseFailed` with the one-line ``Type: message`` (picklable, so it
    crosses process and network boundaries intact); an interrupt inside the case raises
    :class:`CaseInterrupted`. Top-level and free of global state, so a process pool or a Dask
    worker can run it.
    """
    try:
        engine_module = _engine_module(engine, module_name=module)
        passed = {k: v for k, v in params.items() if k not in _IGNORED.get(engine, ())}
        return _flatten_metrics(engine_module.evaluate_case(passed))
    except KeyboardInterrupt as exc:  # any subclass: an interrupt, never a failed case
        raise CaseInterrupted(_one_line(exc), isinstance(exc, Terminated)) from None
    except Exception as exc:  # noqa: BLE001 - every failure becomes the case's status
        raise CaseFailed(_one_line(exc)) from None


# ------------------------------------------------------------------------------ exudyn engine
_BANDS = tuple((lo, hi, band_suffix(lo, hi)) for lo, hi in BANDS_HZ)
#: Highest frequency of the Welch PSD kept in a case record (``welch.f_hz``, ``welch.<output>``).
WELCH_KEEP_MAX_HZ = 30.0

PEM_METRICS = (
    tuple(f"ratio.{o}_{b}" for o in OUTPUTS for _, _, b in _BANDS)
    + tuple(f"band_rms.{o}_{b}" for o in OUTPUTS for _, _, b in _BANDS)
    + tuple(f"{kind}.{p}" for kind in ("sperling", "sperling_cubic", "wb_rms", "nmv_z")
            for p in POINTS))
_PEM_CASE_KEYS = tuple(k for k in key_names(include_aliases=False) if k != "model") + (
    "mass_ratio", "inertia_ratio")


def evaluate_pem_comparison_case(params: dict) -> dict:
    """One ``exudyn-pem`` case: an Exudyn run and its Welch PSD against the PEM PSD of the
    linear model (:func:`rail_mbs.mbs.analysis.compare_with_pem`, the Fig. 15 function).

    ``params``: ``model``, ``absorber``, ``isolator``, ``mass_ratio``/``inertia_ratio``,
    dotted vehicle keys (:func:`rail_mbs.studies.linear.case_vehicle`); ``speed_kmh`` (default
    350), ``spectrum``, ``seed``, ``duration`` (s), ``dt`` (s), ``scale``, ``user_function``
    (defaults of :class:`rail_mbs.scenario.Scenario`).

    Returns nested metrics (:data:`PEM_METRICS` once flattened): ``ratio`` = Welch band RMS /
    PEM band RMS per output and band (0.3–3, 3–20 Hz), the Welch ``band_rms``, the ride
    indices of the run, and the Welch PSD up to :data:`WELCH_KEEP_MAX_HZ` (arrays
    ``welch.f_hz``, ``welch.<output>``; kept in the case record, not CSV columns).
    """
    import numpy as np


    vehicle = case_vehicle({"speed_kmh": Scenario.speed_kmh, **params},
                           (*_PEM_CASE_KEYS, "model"), "exudyn-pem")
    scenario, choices, _ = scenario_from_mapping(params, "exudyn-pem case",
                                                 extra_keys=("mass_ratio", "inertia_ratio"))
    comparison = compare_with_pem(vehicle, scenario, isolator=choices.isolator,
                                  user_function=choices.user_function)
    welch, pem = comparison.welch, comparison.pem
    out = {"ratio": {}, "band_rms": {}}
    for o in OUTPUTS:
        for lo, hi, tag in _BANDS:
            ref = pem.band_rms(o, lo, hi)
            sim = welch.band_rms(o, lo, hi)
            out["ratio"][f"{o}_{tag}"] = sim / ref if ref > 0 else float("nan")
            out["band_rms"][f"{o}_{tag}"] = sim
    for kind in ("sperling", "sperling_cubic", "nmv_z"):
        out[kind] = dict(comparison.summary.get(kind, {}))
    out["wb_rms"] = dict(comparison.summary.get("wb_rms_m_s2", {}))
    keep = welch.f_hz <= WELCH_KEEP_MAX_HZ
    out["welch"] = {"f_hz": welch.f_hz[keep],
                    **{o: np.asarray(welch.psd[o])[keep] for o in OUTPUTS}}
    return out


class _PemComparisonEngine:
    """The ``exudyn-pem`` engine as seen by :func:`run_case` (module-like)."""

    METRICS = PEM_METRICS
    CASE_KEYS = _PEM_CASE_KEYS
    evaluate_case = staticmethod(evaluate_pem_comparison_case)


def _one_line(exc: BaseException) -> str:
    if isinstance(exc, CaseFailed):
        return str(exc)
    text = " ".join(str(exc).split())
    if len(text) > 400:
        text = text[:397] + "..."
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _flatten_metrics(result, prefix: str = "") -> dict:
    """Nested dicts of numbers -> ``{"a.b": float}``; 1-D numeric arrays are kept as lists of
    floats (stored in the case record, never a CSV column); strings and the rest dropped."""
    out = {}
    if isinstance(result, dict):
        for key, value in result.items():
            out.update(_flatten_metrics(value, f"{prefix}{key}."))
        return out
    if isinstance(result, bool):
        return out
    try:
        import numpy as np

        if isinstance(result, (list, tuple)):
            result = np.asarray(result)
        if isinstance(result, np.ndarray):
            if result.ndim == 1 and result.dtype.kind in "fiu":
                out[prefix[:-1]] = [float(x) for x in result]
                return out
            if result.ndim != 0:
                return out
            result = result.item()
        elif isinstance(result, np.generic):
            result = result.item()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(result, (int, float)) and not isinstance(result, bool):
        out[prefix[:-1]] = float(result)
    return out


# ------------------------------------------------------------------------------ executors
class SerialExecutor(cf.Executor):
    """Runs each submitted call at once, in this process (one worker, no pickling)."""

    def __init__(self):
        self._shutdown = False

    def submit(self, fn, /, *args, **kwargs):
        if self._shutdown:
            raise RuntimeError("cannot schedule new futures after shutdown")
        future = cf.Future()
        future.set_running_or_notify_cancel()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:  # noqa: BLE001 - KeyboardInterrupt propagates
            future.set_exception(exc)
        return future

    def shutdown(self, wait=True, *, cancel_futures=False):
        self._shutdown = True


def _worker_init(parent_pid: int | None = None) -> None:
    """Pool workers: one BLAS thread each (as Dask's nanny does), Ctrl-C left to the parent,
    which stops the pool itself, and no life after the parent's: a worker whose parent ends
    (even by ``kill -9``) ends too, so neither it nor the resource tracker it keeps open lingers.
    On Linux the kernel kills it (``PR_SET_PDEATHSIG``; the pool starts its workers from the
    thread that submits); everywhere a watcher thread checks the parent pid every second."""
    import signal
    import threading

    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if parent_pid is None:
        return
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # 1: PR_SET_PDEATHSIG
    if os.getppid() != parent_pid:  # the parent ended before the line above
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True,
                     name="rail-mbs-parent-watch").start()


def _watch_parent(parent_pid: int) -> None:
    while True:
        time.sleep(1.0)
        if os.getppid() != parent_pid:  # re-parented: the sweep process is gone
            os._exit(1)


def available_cpus() -> int:
    """CPUs this process may run on (its affinity mask where the OS has one)."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


@dataclass
class ExecutorInfo:
    executor: cf.Executor
    description: str
    slots: int              # how many cases run at once
    kind: str               # "serial", "pool", "dask"
    factory: object = None  # makes a fresh executor (local pools), see renew()

    def renew(self) -> None:
        """Replace a broken local pool by a fresh one (a worker process died)."""
        if self.factory is None:
            raise RunError(f"{self.description}: the executor broke and cannot be renewed")
        with contextlib.suppress(Exception):
            self.executor.shutdown(wait=False, cancel_futures=True)
        self.executor = self.factory()


@contextlib.contextmanager
def open_executor(workers: int | None = None, dask_address: str | None = None):
    """Yield an :class:`ExecutorInfo`: a Dask client's executor when ``dask_address`` is given
    (``tcp://host:8786``, or a ``distributed`` cluster object), one in-process worker for
    ``workers == 1``, else a spawned :class:`~concurrent.futures.ProcessPoolExecutor` with
    ``workers`` processes (default ``os.cpu_count()``)."""
    if dask_address is not None:
        try:
            from distributed import Client
        except ImportError:
            raise InputError("--dask needs the 'distributed' package: "
                             "pip install \"rail-mbs[cluster]\"") from None
        if isinstance(dask_address, str):
            _probe_dask(dask_address)
        try:
            client = Client(dask_address, timeout=f"{_DASK_TIMEOUT_S}s")
        except ValueError as exc:  # a malformed address: no scheme, port or host
            raise InputError(f"--dask {dask_address}: not a scheduler address "
                             f"({_one_line(exc)}); give e.g. tcp://HOST:8786") from None
        except Exception as exc:  # noqa: BLE001 - OSError, TimeoutError, a garbled handshake
            raise RunError(f"cannot connect to the Dask scheduler at {dask_address}: "
                           f"{_one_line(exc)}") from None
        try:
            threads = sum(client.nthreads().values()) or 1
            address = getattr(client.scheduler, "address", str(dask_address))
            yield ExecutorInfo(client.get_executor(pure=False),
                               f"Dask scheduler {address} ({threads} worker threads)",
                               threads, "dask")
        finally:
            client.close()
        return
    cpus = available_cpus()
    asked = int(workers or cpus)
    if asked < 1:
        raise InputError(f"--workers {asked}: must be at least 1")
    # More processes than CPUs only share them, each with its own copy of the model
    workers = min(asked, cpus)
    capped = f" (asked for {asked}; this machine has {cpus} CPUs)" if asked > workers else ""
    if workers == 1:
        yield ExecutorInfo(SerialExecutor(), f"1 worker (in-process){capped}", 1, "serial")
        return
    import multiprocessing

    def factory():
        return cf.ProcessPoolExecutor(max_workers=workers, initializer=_worker_init,
                                      initargs=(os.getpid(),),
                                      mp_context=multiprocessing.get_context("spawn"))

    info = ExecutorInfo(factory(), f"local process pool, {workers} workers{capped}", workers,
                        "pool", factory)
    try:
        yield info
    finally:
        info.executor.shutdown(wait=True, cancel_futures=True)


#: Seconds to wait for a Dask scheduler's first answer (and Client's connect timeout).
_DASK_TIMEOUT_S = 20


def _probe_dask(address: str) -> None:
    """Before Client: is a Dask endpoint listening at a ``tcp://`` address? A Dask listener
    speaks first (its handshake: an 8-byte little-endian frame length and a small msgpack
    message); a server that says nothing, or an 8-byte header that is not a small length
    (``HTTP/1.1``: 3 EiB), is not one. Without this Client can wait forever or try to allocate
    the garbage length. Other schemes (tls://, inproc://) go straight to Client."""
    text = address.strip()
    if "://" in text:
        scheme, _, rest = text.partition("://")
        if scheme != "tcp":
            return
    else:
        rest = text
    host, sep, port = rest.rstrip("/").rpartition(":")
    if not sep or not port.isdigit():
        return  # malformed: Client says so (an InputError above)
    host = host.strip("[]") or "127.0.0.1"
    deadline = time.monotonic() + _DASK_TIMEOUT_S  # connecting and the first bytes together
    try:
        with socket.create_connection((host, int(port)), timeout=_DASK_TIMEOUT_S) as conn:
            header = b""
            while len(header) < 8:
                conn.settimeout(max(deadline - time.monotonic(), 0.01))
                chunk = conn.recv(8 - len(header))
                if not chunk:
                    break
                header += chunk
    except socket.timeout:
        raise RunError(f"--dask {address}: no Dask scheduler there (the server sent nothing "
                       f"in {_DASK_TIMEOUT_S} s)") from None
    except OSError as exc:
        raise RunError(f"cannot connect to the Dask scheduler at {address}: "
                       f"{exc.strerror or exc}") from None
    if len(header) < 8 or not 0 < int.from_bytes(header, "little") < 1 << 20:
        raise RunError(f"--dask {address}: no Dask scheduler there (the server's first bytes "
                       f"{header[:8]!r} are not a Dask handshake)")


def _stop_executor(info: ExecutorInfo) -> None:
    """After Ctrl-C: drop queued cases and stop running ones now."""
    executor = info.executor
    if info.kind == "pool":
        processes = list(getattr(executor, "_processes", {}).values())
        executor.shutdown(wait=False, cancel_futures=True)
        terminate = getattr(executor, "terminate_workers", None)  # Python >= 3.14
        if terminate is not None:
            terminate()
        else:
            for proc in processes:
                with contextlib.suppress(Exception):
                    proc.terminate()
    elif info.kind == "dask":
        executor.shutdown(wait=False)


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
    module_name = _ENGINE_MODULES.get(sweep.engine) if sweep.engine not in ENGINES else None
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
        _stop_executor(info)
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
        record["status"] = f"failed: {_one_line(exc)}"
        record["metrics"] = {}
    record["elapsed_s"] = round(elapsed_s, 6)
    record["finished_at"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    record["recorded_by"] = socket.gethostname()
    return record


def _write_record(path: Path, record: dict) -> None:
    """Atomic (temp file + rename), compact JSON: PSD arrays make indented files large."""

    write_text(path, json.dumps(record, separators=(",", ":"), default=_json_default) + "\n")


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


_LOCK_NAME = ".sweep.lock"


@contextlib.contextmanager
def _folder_lock(out_dir):
    """Hold an exclusive OS lock on ``out_dir/.sweep.lock`` while a sweep writes there. The
    kernel drops it when the process ends, however it ends, so a crashed run leaves no stale
    lock; the file says who holds it (pid, host, start, command). Without ``fcntl`` (Windows),
    no lock."""
    if out_dir is None:
        yield
        return
    try:
        import fcntl
    except ImportError:  # pragma: no cover
        yield
        return
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / _LOCK_NAME
    handle = open(path, "a+", encoding="utf-8")
    try:
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.seek(0)
            try:
                holder = json.loads(handle.read() or "{}")
            except ValueError:
                holder = {}
            who = (f"pid {holder.get('pid', '?')} on {holder.get('host', '?')}, started "
                   f"{holder.get('started', '?')}: {holder.get('command', '?')}")
            raise RunError(f"{out_dir} is in use by another sweep ({who}); wait for it to "
                           f"finish or give another output folder") from None
        handle.seek(0)
        handle.truncate()
        handle.write(json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                                 "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                                 "command": " ".join(sys.argv)}) + "\n")
        handle.flush()
        yield
    finally:
        handle.close()  # releases the lock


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


def _format_value(value) -> str:
    if value is None:
        return ""
    if isinstance(value, list):   # events: "kind:key=value,..." each, "; " between
        return "; ".join(_format_value(v) for v in value)
    if isinstance(value, dict):
        rest = {k: v for k, v in value.items() if k != "kind"}
        return f"{value.get('kind', '')}:" + ",".join(f"{k}={_format_value(v)}"
                                                      for k, v in rest.items())
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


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
        row = [_format_value(case.columns[c]) for c in sweep.columns]
        ok = record["status"] == "ok"
        row += [_format_metric(record["metrics"].get(m)) if ok else "" for m in sweep.metrics]
        row.append(record["status"])
        writer.writerow(row)
    return buffer.getvalue()


def _write_outputs(result: SweepResult, plot: bool) -> None:

    write_text(result.out_dir / "results.csv", result.csv_text())
    if plot and len(result.sweep.shape()) in (1, 2) and result.n_finished:
        fig = plot_sweep(result)
        if fig is not None:
            save_figure(fig, result.out_dir / "sweep.png")


# ------------------------------------------------------------------------------ plot
def _is_numeric(values) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


#: Units of sweep keys and metrics, by name or suffix (shown on the axes).
_KEY_UNITS = {"speed_kmh": "km/h", "duration": "s", "dt": "s", "scale": "-", "seed": "-",
              "mass_ratio": "-", "inertia_ratio": "-", "window_s": "s", "fade_in": "m"}
_METRIC_UNITS = {"sperling": "-", "sperling_cubic": "-", "sperling_gbt5599": "-", "nmv_z": "-",
                 "wb_rms": "m/s$^2$", "rms_acceleration": "m/s$^2$"}
_SUFFIX_UNITS = (("_n_per_m", "N/m"), ("_n_s_per_m", "N s/m"), ("_kmh", "km/h"), ("_hz", "Hz"),
                 ("_kg", "kg"), ("_m", "m"), ("_s", "s"), ("_n", "N"))


def axis_label(name: str) -> str:
    """A sweep key or metric with its unit, e.g. ``speed_kmh (km/h)``,
    ``band_rms.pitch_0.3_3 (rad/s^2)``."""
    head, _, tail = name.partition(".")
    unit = _KEY_UNITS.get(name) or _METRIC_UNITS.get(head if tail else "")
    if unit is None and head == "band_rms":
        unit = "rad/s$^2$" if tail.startswith("pitch") else "m/s$^2$"
    if unit is None and name.startswith("isolator.") and name.endswith("_used"):
        unit = "-"
    if unit is None:
        for suffix, text in _SUFFIX_UNITS:
            if name.endswith(suffix):
                unit = text
                break
    return f"{name} ({unit})" if unit else name


def check_x_key(sweep, x_key: str) -> None:
    """``x_key`` must be a numeric key the sweep varies (the x axis of :func:`plot_sweep`)."""
    dims = sweep.shape()
    if not any(name == x_key and _is_numeric(values) for name, values in dims):
        numeric = [name for name, values in dims if _is_numeric(values)]
        raise InputError(f"--x {x_key}: not a numeric key varied by this sweep (numeric varied "
                         f"keys: {', '.join(numeric) or 'none'})")


def plot_sweep(result: SweepResult, x_key: str | None = None):
    """The sweep's figure, one panel per metric with its unit.

    1-D sweep: the metric against the varied key. 2-D sweep with a numeric dimension and a short
    other one (<= 6 values, e.g. with/without absorber, a few seeds): the metric against the
    numeric dimension — ``x_key`` if given, else the first numeric grid key — with a line per
    value of the other, each its own marker and dash so coinciding lines stay visible, and the
    legend beside the panels (it covers no curve). Any other 2-D sweep: a heat map per metric
    (minimum starred). ``None`` for other shapes. Failed cases are gaps.

    Raises
    ------
    InputError
        ``x_key`` is not a varied numeric dimension of the sweep.
    """
    import numpy as np


    dims = result.sweep.shape()
    metrics = list(result.sweep.metrics)
    names = [name for name, _ in dims]
    if x_key is not None:
        check_x_key(result.sweep, x_key)
    if len(dims) not in (1, 2):
        return None
    index = _dimension_index(result, dims)
    n = len(metrics)
    values_by_metric = {m: result.values(m) for m in metrics}
    lines = None
    if len(dims) == 1:
        lines = (0, None)
    elif x_key is not None:
        x_dim = names.index(x_key)
        lines = (x_dim, 1 - x_dim)
    else:
        for x_dim, c_dim in ((0, 1), (1, 0)):   # the first numeric key in the file's order
            if _is_numeric(dims[x_dim][1]) and len(dims[c_dim][1]) <= 6:
                lines = (x_dim, c_dim)
                break
    if lines is not None:
        x_dim, c_dim = lines
        name, values = dims[x_dim]
        numeric = _is_numeric(values)
        ncols = 1 if n < 3 else 2
        nrows = math.ceil(n / ncols)
        fig, axes = new_figure(nrows, ncols, width=6.0 * ncols + (2.2 if c_dim is not None
                                                                  else 0.0),
                               height=2.9 * nrows + 0.6)
        axes = np.atleast_1d(np.asarray(axes, dtype=object)).reshape(-1)
        groups = [None] if c_dim is None else list(range(len(dims[c_dim][1])))
        styles = [("o", "-"), ("s", "--"), ("^", ":"), ("D", "-."), ("v", (0, (5, 1))),
                  ("x", (0, (1, 1)))]
        for ax, metric in zip(axes, metrics):
            for g in groups:
                y = np.full(len(values), np.nan)
                for case_i, pos in index.items():
                    if g is None or pos[c_dim] == g:
                        y[pos[x_dim]] = values_by_metric[metric][case_i]
                x = values if numeric else np.arange(len(values))
                label = None if g is None else (
                    f"{_format_value(dims[c_dim][1][g])}" if dims[c_dim][0] == "case"
                    else f"{dims[c_dim][0]} = {_format_value(dims[c_dim][1][g])}")
                marker, dash = styles[(g or 0) % len(styles)]
                ax.plot(x, y, marker=marker, ls=dash, ms=5 if g is None else 7 - g % 3,
                        mfc="none" if g else None, label=label)
            ax.set_ylabel(axis_label(metric), fontsize=8)
            ax.set_title(metric, fontsize=9)
            ax.set_xlabel(axis_label(name))
            if not numeric:
                ax.set_xticks(np.arange(len(values)), [_format_value(v) for v in values],
                              rotation=30, ha="right", fontsize=7)
        if c_dim is not None:   # one legend, outside the panels
            handles, labels = axes[0].get_legend_handles_labels()
            fig.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.0, 0.95),
                       fontsize=8, title=dims[c_dim][0], title_fontsize=8)
    else:
        (name0, values0), (name1, values1) = dims
        ncols = min(n, 2)
        nrows = math.ceil(n / ncols)
        fig, axes = new_figure(nrows, ncols, width=5.8 * ncols, height=4.4 * nrows)
        axes = np.atleast_1d(np.asarray(axes, dtype=object)).reshape(-1)
        for ax, metric in zip(axes, metrics):
            z = np.full((len(values0), len(values1)), np.nan)
            for case_i, (i, j) in index.items():
                z[i, j] = values_by_metric[metric][case_i]
            ax.grid(False)
            image = ax.imshow(z, origin="lower", aspect="auto", cmap="viridis")
            ax.set_xticks(np.arange(len(values1)), [_format_value(v) for v in values1],
                          rotation=30, ha="right", fontsize=7)
            ax.set_yticks(np.arange(len(values0)), [_format_value(v) for v in values0],
                          fontsize=7)
            ax.set_xlabel(axis_label(name1))
            ax.set_ylabel(axis_label(name0))
            ax.set_title(metric, fontsize=9)
            fig.colorbar(image, ax=ax, label=axis_label(metric))
            if np.isfinite(z).any():
                i, j = np.unravel_index(np.nanargmin(z), z.shape)
                ax.plot(j, i, "w*", ms=10)
    for ax in axes[n:]:
        ax.set_visible(False)
    model = result.sweep.model
    fig.suptitle(f"{Path(result.sweep.origin).name}: engine {result.sweep.engine}, "
                 f"{Path(model).name if '/' in model else model}", fontsize=9)
    fig.tight_layout()
    return fig


def _dimension_index(result: SweepResult, dims) -> dict:
    """case index -> tuple of positions along the varied dimensions."""
    sweep = result.sweep
    n_grid = max(len(result.cases) // max(len(sweep.cases), 1), 1)
    positions = {}
    for case in result.cases:
        pos = []
        for name, values in dims:
            if name == "case":
                pos.append(case.index // n_grid)  # explicit cases are the outer loop
            else:
                pos.append([_canonical(v) for v in values].index(_canonical(case.params[name])))
        positions[case.index] = tuple(pos)
    return positions
