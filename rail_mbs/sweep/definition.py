"""Sweep definitions: the file (or mapping) read, every case's inputs checked, cases expanded
and keyed.

:func:`load_sweep` / :func:`sweep_from_dict` return a :class:`Sweep` or raise one
:class:`rail_mbs.errors.InputError` naming every problem (file, table, key, rule) before any
case runs; :meth:`Sweep.expand` gives the cases in order, each with its :func:`case_key` (a
hash of the engine, the parameters, the content of every input file and the package version).
The file format is described in :mod:`rail_mbs.sweep.run`.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from .. import __version__
from ..data import data_dir, load_toml
from ..errors import InputError, closest
from ..mbs.simulation import NO_SPECTRUM
from ..scenario import SCENARIO_KEYS as TABLE_KEYS
from ..scenario import Scenario
from .cases import case_vehicle
from ..track.events import events_from_list
from ..track.spectra import load_spectrum
from ..vehicle.definition import SCHEMA, Vehicle, resolve_model_path
from ..vehicle.equipment import EQUIPMENT_SCHEMA
from .engines import ENGINES, engine_module, engine_names, ignored_keys

__all__ = [
    "SCENARIO_KEYS",
    "Case",
    "Sweep",
    "load_sweep",
    "sweep_from_dict",
    "engine_keys",
    "canonical",
    "format_value",
    "engine_metrics",
    "case_key",
]

# Keys a case of these engines cannot do without (checked when the sweep is loaded).
_REQUIRED = {"linear": ("speed_kmh",), "exudyn": ("speed_kmh",)}
#: Case keys whose value names a file the case reads (besides ``model``), with the value the
#: engines use when the key is absent: the file's content is part of the case key either way.
_INPUT_FILE_KEYS = {"spectrum": "german-high", "profile": None, "track_structure": "rigid"}
# Sweep keys -> Scenario fields (the time-domain engines build their Scenario from these).
_SCENARIO_FIELDS = {"speed_kmh": "speed_kmh", "spectrum": "spectrum", "seed": "seed",
                    "duration": "duration_s", "dt": "dt_s", "scale": "scale",
                    "wheelsets": "wheelsets", "track_structure": "track_structure",
                    "output_rate": "output_rate_hz"}

#: Known case keys (besides the vehicle's dotted keys) and what they mean; which an engine
#: takes is its own business (see :func:`engine_keys`). The scenario's keys and meanings are
#: the scenario table's (:data:`rail_mbs.scenario.SCENARIO_KEYS`); the rest are the studies'.
SCENARIO_KEYS = {k.name: k.meaning + (f", {k.unit}" if k.unit else "") for k in TABLE_KEYS} | {
    "window_s": "window of the frequency-line Sperling index, s",
    "mass_ratio": "absorber mass ratio m_e/m_b; the absorber is re-sized and re-tuned",
    "inertia_ratio": "absorber inertia ratio J_e/J_b; the pitch support is re-tuned",
}

_TOP_KEYS = ("engine", "model", "metrics", "base", "grid", "cases", "meta")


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
                same = canonical(_normal(params))  # 200 and 200.0 are one case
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
    engines = engine_names()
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
        errors += _check_metrics(engine, metrics, origin, model)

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
        same = [canonical(_normal(v)) for v in values]  # 200 and 200.0 are one value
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
    """The file a case reads for input key ``key`` (a path, or a shipped spectrum's or track
    structure's file; the rigid track has none)."""
    if _names_a_path(key, value):
        return Path(value)
    if key == "track_structure":
        return data_dir("models") / "tracks" / f"{value}.toml"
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
    module = engine_module(engine, required=False)
    takes = set(getattr(module, "CASE_KEYS", ())) if engine not in ENGINES else None
    errors = []
    params_all = [c.params for c in cases]
    for key in _REQUIRED.get(engine, ()):
        if any(key not in p for p in params_all):
            errors.append(f"{origin}: {key} is required by engine '{engine}' (give it in "
                          f"[base], [grid] or [[cases]])")
    ignored = set(ignored_keys(engine))
    checked = set()
    for params in params_all:
        for key, value in params.items():
            if (key, canonical(value)) in checked:
                continue
            checked.add((key, canonical(value)))
            shown = sweep.written.get(value, value) if key in _INPUT_FILE_KEYS else value
            where = f"{origin}: {_where(sweep, key, value)} = {shown!r}"
            try:
                if key == "spectrum" and not (value == NO_SPECTRUM and engine != "linear"):
                    load_spectrum(value)  # (level track, "none", is the time-domain engines')
                elif key in _SCENARIO_FIELDS and key not in ignored and \
                        (takes is None or key in takes):
                    # (a track structure alone: its file; wheelsets are checked per case)
                    Scenario(**{"speed_kmh": 1.0, _SCENARIO_FIELDS[key]: value,
                                **({"wheelsets": True} if key == "track_structure" else {})})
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
            if canonical(vehicle) in seen:
                continue
            seen.add(canonical(vehicle))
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
    module = engine_module(engine, required=False)
    if module is None:
        return ()
    keys = module.CASE_KEYS
    return tuple(sorted(set(keys) - {"model"}))


def _allowed_keys(engine) -> dict:
    """key -> None (accepted) or a reason it is refused for this engine."""
    # no engine, or its module missing (run_case will say so): every scenario key
    taken = set(engine_keys(engine) if engine else ()) or set(SCENARIO_KEYS)
    taken |= set(ignored_keys(engine))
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
    if key.startswith("equipment."):   # equipment.<unit>.<key>: the unit is the model's
        parts = key.split(".")
        if len(parts) == 3 and parts[2] in EQUIPMENT_SCHEMA and parts[2] != "name":
            return []
        return [f"{where}: an equipment key is equipment.<unit>.<key>, <key> one of "
                f"{', '.join(k for k in EQUIPMENT_SCHEMA if k != 'name')}"
                f"{closest(parts[-1], EQUIPMENT_SCHEMA) if len(parts) == 3 else ''}"]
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
    module = engine_module(engine, required=False)
    return tuple(getattr(module, "METRICS", ())) if module is not None else ()


def _check_metrics(engine: str, metrics, origin: str, model: str | None = None) -> list:
    """Every metric a name the engine returns; ``equipment.<unit>.<quantity>`` for an engine
    with per-unit metrics (its module's ``UNIT_METRICS``), the unit one of the model's."""
    available = engine_metrics(engine)
    if not available:
        return []  # checked against the first result instead
    errors = []
    for i, name in enumerate(metrics):
        if name.startswith("equipment."):
            errors += _check_unit_metric(engine, name, f"{origin}: metrics[{i}] = '{name}'",
                                         model)
        elif name not in available:
            errors.append(f"{origin}: metrics[{i}] = '{name}': unknown metric for engine "
                          f"'{engine}'{closest(name, available)}; available: "
                          f"{', '.join(available)}")
    return errors


# ------------------------------------------------------------------------------ hashing
def canonical(obj) -> str:
    """``obj`` as compact, key-sorted JSON: equal parameters give equal text."""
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
    return hashlib.sha256(canonical(doc).encode()).hexdigest()[:24]


def _describe(params: dict) -> str:
    return ", ".join(f"{k}={format_value(v)}" for k, v in params.items())


def format_value(value) -> str:
    """A case value as a table or plot shows it (lists joined by ``;``, a table as ``kind:k=v``)."""
    if value is None:
        return ""
    if isinstance(value, list):   # events: "kind:key=value,..." each, "; " between
        return "; ".join(format_value(v) for v in value)
    if isinstance(value, dict):
        rest = {k: v for k, v in value.items() if k != "kind"}
        return f"{value.get('kind', '')}:" + ",".join(f"{k}={format_value(v)}"
                                                      for k, v in rest.items())
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def engine_unit_metrics(engine: str) -> tuple:
    """The per-unit metric quantities an engine returns (``equipment.<unit>.<quantity>``)."""
    module = engine_module(engine, required=False)
    return tuple(getattr(module, "UNIT_METRICS", ())) if module is not None else ()


def _check_unit_metric(engine: str, name: str, where: str, model: str | None) -> list:
    quantities = engine_unit_metrics(engine)
    parts = name.split(".")
    if not quantities:
        return [f"{where}: engine '{engine}' has no per-unit metrics"]
    if len(parts) != 3 or parts[2] not in quantities:
        return [f"{where}: a unit metric is equipment.<unit>.<quantity>, <quantity> one of "
                f"{', '.join(quantities)}{closest(parts[-1], quantities)}"]
    if model is None:
        return []
    try:
        names = [u.name for u in Vehicle.load(model).equipment]
    except InputError:
        return []   # the model's own error is reported where the model is checked
    if parts[1] not in names:
        return [f"{where}: the model has no equipment unit '{parts[1]}'"
                f"{closest(parts[1], names)} (units: {', '.join(names) or 'none'})"]
    return []
