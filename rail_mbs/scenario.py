"""The one scenario definition: what to run, as a declarative table of keys.

A *scenario* is everything about a run that is not the vehicle file: the speed, the track, the
record length and step, and the choices made on the vehicle for this run (which model, with or
without the absorber, which isolators). Every key is defined once, in :data:`SCENARIO_KEYS`, with
its unit, its rule, its default and its meaning; from this table come

- the :class:`Scenario` dataclass (its fields and their validation),
- the ``rail-mbs simulate`` / ``compare`` options (:func:`add_scenario_options`, used by the CLI),
- the keys of scenario files and of sweep files (:func:`scenario_from_mapping`),
- the sweep engines' case evaluation (:func:`scenario_from_mapping` on the case parameters),
- the provenance a result records (:meth:`Scenario.to_dict`).

Keys are written in files and sweeps as ``key = value``; ``speed`` and ``speed_kmh`` are the
same key (km/h). Paths in a file (``model``, ``spectrum`` when it is a path) are relative to that
file.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path

from .data import load_toml
from .errors import InputError, closest
from .track.events import check_events_met, events_from_list
from .track.profile import X_UNITS, Z_UNITS, parse_columns
from .track.structure import load_track_structure
from .units import kmh

__all__ = [
    "ScenarioKey", "SCENARIO_KEYS", "Scenario", "RunChoices", "scenario_from_mapping",
    "key_names", "load_scenario", "MAX_TIME_STEP_S", "MAX_STEPS", "DEFAULT_TIME_STEP_S",
    "WHEELSET_TIME_STEP_S", "MAX_WHEELSET_TIME_STEP_S", "MAX_SPEED_KMH", "check_speed_kmh",
]

#: Highest vehicle speed accepted, km/h: above any railway vehicle (the wheel-on-rail record is
#: 574.8 km/h); a larger number is a unit mistake (m/s, mph x 1000), not a study. The one speed
#: rule: scenarios, sweeps, the linear PEM and every command's ``--speed`` check it here.
MAX_SPEED_KMH = 1000.0


def speed_problem(value) -> str | None:
    """Why ``value`` is not a vehicle speed in km/h (0 < v <= :data:`MAX_SPEED_KMH`), or None."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"must be a number in km/h, got {type(value).__name__} {value!r}"
    if not math.isfinite(value) or not value > 0:
        return "must be a positive finite number (km/h)"
    if value > MAX_SPEED_KMH:
        return (f"is above {MAX_SPEED_KMH:g} km/h (faster than any railway vehicle: a unit "
                "mistake?)")
    return None


def check_speed_kmh(value, name: str = "speed_kmh") -> float:
    """``value`` as a float speed in km/h, or :class:`InputError` naming ``name`` and the rule."""
    problem = speed_problem(value)
    if problem:
        raise InputError(f"{name} = {value!r}: {problem}")
    return float(value)

#: Largest time step accepted, s: the sensors sample every step; PSDs and ride indices need at
#: least 100 Hz, and the PSD error is ~15 % already at 5 ms.
MAX_TIME_STEP_S = 0.01
#: Most integration steps in one run (2500 s at 1 ms), checked before any work: every step
#: keeps ~1 kB (wheel-force table, Exudyn's sensor storage and the histories read from it).
#: With the stored-sample limit of the run loop it admits 1200 s at 1 ms of every channel.
MAX_STEPS = 2_500_000
#: Default time step, s: the PSD error is ~0.6 % up to 30 Hz at 1 ms.
DEFAULT_TIME_STEP_S = 1e-3
#: Default (and largest advised) time step with wheelsets, s: each wheelset on its Hertzian
#: contacts is a ~180 Hz mode, ~22 steps per period at 0.25 ms.
WHEELSET_TIME_STEP_S = 2.5e-4
#: Largest time step accepted with wheelsets, s: at 1 ms (5.6 steps per period of the wheelset
#: mode) the wheel-rail forces come out ~12 % low and the car body is still right; at 4 ms the
#: run is meaningless (forces of MN, the wheels off the rail most of the time).
MAX_WHEELSET_TIME_STEP_S = 1e-3


@dataclass(frozen=True)
class ScenarioKey:
    """One key of the scenario table.

    Attributes
    ----------
    name : str
        The key in scenario and sweep files (and the Python keyword).
    field : str or None
        The :class:`Scenario` field it sets; None for a run choice on the vehicle
        (:class:`RunChoices`).
    kind : {"number", "integer", "text", "bool", "choice", "path", "columns", "events"}
    rule : str
        For numbers: "positive", "non_negative", "finite" or "speed" (0 < v <=
        :data:`MAX_SPEED_KMH`); "" otherwise.
    unit : str
        SI unit (km/h for speeds), "" for none.
    default : object
        Default value (None: taken from the vehicle file, or required).
    meaning : str
        One line for help texts and documentation.
    flag : str or None
        The ``simulate``/``compare`` option (None: file and sweep only).
    aliases : tuple of str
        Other accepted spellings in files and sweeps.
    choices : tuple of str
        Allowed values of a "choice" key.
    required : bool
        Required on the command line (the Python default is then for library calls).
    """

    name: str
    field: str | None
    kind: str
    rule: str
    unit: str
    default: object
    meaning: str
    flag: str | None = None
    aliases: tuple = ()
    choices: tuple = ()
    required: bool = False

    @property
    def names(self) -> tuple:
        return (self.name, *self.aliases)

    def check(self, value, where: str) -> tuple[object, str | None]:
        """(value converted, None) or (None, message naming ``where`` and the rule broken)."""
        label = f"{where}{self.name} = {value!r}"
        if self.kind in ("number", "integer"):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                return None, f"{label}: must be a number" + (f" ({self.unit})" if self.unit
                                                             else "")
            if self.kind == "integer" and (isinstance(value, float) and not value.is_integer()):
                return None, f"{label}: must be an integer"
            x = float(value)
            if not math.isfinite(x):
                return None, f"{label}: must be a finite number"
            if self.rule in ("positive", "speed") and not x > 0:
                return None, f"{label}: must be positive"
            if self.rule == "speed" and speed_problem(x):
                return None, f"{label}: {speed_problem(x)}"
            if self.rule == "non_negative" and not x >= 0:
                return None, f"{label}: must be >= 0"
            return (int(x) if self.kind == "integer" else x), None
        if self.kind == "bool":
            if not isinstance(value, bool):
                return None, f"{label}: must be true or false"
            return value, None
        if self.kind in ("text", "path"):
            if isinstance(value, Path):
                value = str(value)
            if self.field is not None and value is None and self.default is None:
                return None, None
            if not isinstance(value, str) or not value:
                return None, f"{label}: must be a non-empty string"
            return value, None
        if self.kind == "columns":
            try:
                return parse_columns(value, f"{where}{self.name}"), None
            except InputError as exc:
                return None, str(exc)
        if self.kind == "events":
            try:
                return events_from_list(value if value is not None else (),
                                        f"{where}{self.name}"), None
            except InputError as exc:
                return None, str(exc)
        if self.kind == "choice":
            if value not in self.choices:
                return None, (f"{label}: must be one of {', '.join(self.choices)}"
                              f"{closest(str(value), self.choices)}")
            return value, None
        raise AssertionError(self.kind)


#: The scenario table. Order is the order of the options in ``--help``.
SCENARIO_KEYS = (
    ScenarioKey("model", None, "path", "", "", None,
                "vehicle definition: a name in models/ or a TOML path (default crh-trailer)",
                flag="--model"),
    ScenarioKey("absorber", None, "bool", "", "", True,
                "keep the under-frame equipment (false: the 6-DOF vehicle without any unit)"),
    ScenarioKey("isolator", None, "choice", "", "", None,
                "isolators of every equipment unit: built-in linear spring-dampers or nonlinear "
                "HSLDS mounts (default: each unit's own in the vehicle file)", flag="--isolator",
                choices=("linear", "hslds")),
    ScenarioKey("speed_kmh", "speed_kmh", "number", "speed", "km/h", 350.0,
                "vehicle speed", flag="--speed", aliases=("speed",), required=True),
    ScenarioKey("spectrum", "spectrum", "text", "", "", "german-high",
                "track irregularity spectrum: a name in irregularity/ or a TOML path; "
                "'none' for level track (events alone)",
                flag="--spectrum"),
    ScenarioKey("seed", "seed", "integer", "non_negative", "", 0,
                "seed of the synthesised track (same seed, same run, bit for bit)",
                flag="--seed"),
    ScenarioKey("duration", "duration_s", "number", "positive", "s", 120.0,
                "simulated time", flag="--duration"),
    ScenarioKey("dt", "dt_s", "number", "positive", "s", None,
                "integration (and sampling) time step (default 0.001 s; 0.00025 s with "
                "wheelsets, at most 0.001 s with them)", flag="--dt"),
    ScenarioKey("output_rate", "output_rate_hz", "number", "positive", "Hz", 1000.0,
                "rate at which the sensor channels are stored: every step up to this rate, "
                "else every n-th step (the highest rate of at least this); the force metrics "
                "(wheel-rail forces, stop forces) are computed from every step all the same",
                flag="--output-rate"),
    ScenarioKey("scale", "scale", "number", "non_negative", "", 1.0,
                "factor on the irregularity amplitude", flag="--scale"),
    ScenarioKey("fade_in", "fade_in_m", "number", "non_negative", "m", 50.0,
                "cosine fade-in at the start of the track"),
    ScenarioKey("profile", "profile", "path", "", "", None,
                "run over a measured profile (CSV) instead of a synthesised track: the "
                "leading wheelset starts at its first chainage, faded in like a synthesised "
                "track; the run must end inside the file", flag="--profile"),
    ScenarioKey("profile_columns", "profile_columns", "columns", "", "", None,
                "header names of the profile's chainage and height columns, X,Z or X,ZL,ZR "
                "(left and right rail, averaged); other columns are ignored (default x_m,z_m)",
                flag="--columns"),
    ScenarioKey("profile_z_unit", "profile_z_unit", "choice", "", "", "m",
                "unit of the profile's height column(s)", flag="--z-unit",
                choices=tuple(Z_UNITS)),
    ScenarioKey("profile_x_unit", "profile_x_unit", "choice", "", "", "m",
                "unit of the profile's chainage column", flag="--x-unit",
                choices=tuple(X_UNITS)),
    ScenarioKey("events", "events", "events", "", "", (),
                "a discrete event on the track, repeatable, lengths in m: "
                "cosine:depth=D,length=L,at=A; dipped-joint:depth=D,half_length=L,at=A; "
                "step:height=H[,length=0.5],at=A (smoothed by a raised cosine over length); "
                "ramp:height=H,length=L,at=A. Positive depth: the rail drops; positive "
                "height: it rises. 'at' is the chainage where it starts (on a synthesised "
                "track 0 is the leading wheelset at t = 0); in a scenario file "
                "[[track.events]] tables", flag="--event"),
    ScenarioKey("wheelsets", "wheelsets", "bool", "", "", False,
                "wheelsets as bodies (the vehicle's unsprung mass) on nonlinear Hertzian "
                "wheel-rail contacts that may lose contact; without, each wheelset follows the "
                "rail (--no-wheelsets: over a scenario file's true)", flag="--wheelsets"),
    ScenarioKey("track_structure", "track_structure", "text", "", "", "rigid",
                "the track under the wheelsets: 'rigid' (the rail fixed to ground), a name in "
                "models/tracks/ (e.g. p2-reference, ballasted-high-speed) or a TOML path; "
                "only with wheelsets", flag="--track-structure"),
    ScenarioKey("user_function", None, "choice", "", "", "symbolic",
                "HSLDS force law as a compiled symbolic or a Python user function",
                flag="--user-function", choices=("symbolic", "python")),
)

_BY_NAME = {n: k for k in SCENARIO_KEYS for n in k.names}


def key_names(include_aliases: bool = True) -> tuple:
    """Every key a scenario or sweep file may hold."""
    return tuple(_BY_NAME) if include_aliases else tuple(k.name for k in SCENARIO_KEYS)


def _key_of_field(field_name: str) -> ScenarioKey:
    return next(k for k in SCENARIO_KEYS if k.field == field_name)


@dataclass(frozen=True)
class Scenario:
    """What to run: track, speed, record length and step (SI, speed in km/h).

    Fields, units, rules and defaults are those of :data:`SCENARIO_KEYS`: ``speed_kmh``
    (km/h, > 0), ``spectrum`` (name or TOML path), ``seed`` (≥ 0), ``duration_s`` (s, > 0),
    ``dt_s`` (s, > 0, ≤ :data:`MAX_TIME_STEP_S`), ``output_rate_hz`` (Hz, > 0: the sensor
    channels are stored every :attr:`output_stride` steps), ``scale`` (factor on the irregularity
    amplitude), ``fade_in_m`` (m, ≥ 0), a measured ``profile`` (CSV path, read with
    ``profile_columns``, ``profile_z_unit``, ``profile_x_unit``) instead of a synthesised
    track, and discrete ``events`` (:mod:`rail_mbs.track.events`; mappings and
    ``kind:key=value`` strings are converted). ``spectrum = "none"``: level track.
    ``wheelsets``: the wheelsets are bodies on Hertzian contacts; ``track_structure``: the
    track under them (``"rigid"``, a name in ``models/tracks/`` or a TOML path; only with
    wheelsets, :mod:`rail_mbs.track.structure`). ``dt_s`` None (the default)
    is :data:`DEFAULT_TIME_STEP_S`, or :data:`WHEELSET_TIME_STEP_S` with wheelsets.
    """

    speed_kmh: float = 350.0
    spectrum: str = "german-high"
    seed: int = 0
    duration_s: float = 120.0
    dt_s: float | None = None
    output_rate_hz: float = 1000.0
    scale: float = 1.0
    fade_in_m: float = 50.0
    profile: str | None = None
    profile_columns: tuple | None = None
    profile_z_unit: str = "m"
    profile_x_unit: str = "m"
    events: tuple = ()
    wheelsets: bool = False
    track_structure: str = "rigid"

    def __post_init__(self):
        errors = []
        # the step left to its default follows the model: the wheelset mode needs a finer one
        object.__setattr__(self, "_dt_defaulted", self.dt_s is None)
        if self.dt_s is None:
            object.__setattr__(self, "dt_s", WHEELSET_TIME_STEP_S if self.wheelsets is True
                               else DEFAULT_TIME_STEP_S)
        for f in fields(self):
            key = _key_of_field(f.name)
            value = getattr(self, f.name)
            if key.kind == "integer" and isinstance(value, float):
                errors.append(f"scenario {key.name} = {value!r}: must be an integer")
                continue
            converted, error = key.check(value, "scenario ")
            if error:
                errors.append(error)
            else:
                object.__setattr__(self, f.name, converted)
        if not errors and self.dt_s > MAX_TIME_STEP_S:
            errors.append(f"scenario dt = {self.dt_s:g} s: at most {MAX_TIME_STEP_S:g} s (the "
                          "sensors sample every step; PSDs and ride indices need at least "
                          "100 Hz, and the PSD error is ~15 % already at 5 ms)")
        if not errors and self.wheelsets and self.dt_s > MAX_WHEELSET_TIME_STEP_S * (1 + 1e-9):
            errors.append(f"scenario dt = {self.dt_s:g} s with wheelsets: at most "
                          f"{MAX_WHEELSET_TIME_STEP_S:g} s (the wheelset on its Hertzian contacts "
                          f"is a ~180 Hz mode; {WHEELSET_TIME_STEP_S:g} s, the default, "
                          "resolves it)")
        if not errors and self.track_structure != "rigid" and not self.wheelsets:
            errors.append(f"scenario track_structure = {self.track_structure!r}: a track "
                          "structure carries wheelset bodies; give wheelsets = true "
                          "(--wheelsets) or track_structure = 'rigid'")
        if not errors and self.track_structure != "rigid":
            try:   # the file is read and checked before any work
                load_track_structure(self.track_structure)
            except InputError as exc:
                errors.append(f"scenario {exc}")
        if not errors and self.dt_s > self.duration_s:
            errors.append(f"scenario dt = {self.dt_s:g} s is longer than duration = "
                          f"{self.duration_s:g} s")
        if not errors and round(self.duration_s / self.dt_s) > MAX_STEPS:
            errors.append(f"scenario duration = {self.duration_s:g} s at a step of "
                          f"{self.dt_s:g} s is {round(self.duration_s / self.dt_s):.4g} steps; "
                          f"at most {MAX_STEPS} steps are allowed ({MAX_STEPS * self.dt_s:g} s "
                          "at this step)")
        longest_fade = max(self.travel_m, _key_of_field("fade_in_m").default) \
            if not errors else math.inf
        if not errors and self.fade_in_m > longest_fade:   # never the full irregularity
            errors.append(f"scenario fade_in = {self.fade_in_m:g} m is longer than the run's "
                          f"travel ({self.travel_m:.6g} m at {self.speed_kmh:g} km/h for "
                          f"{self.duration_s:g} s): the track would never reach its full "
                          f"irregularity; give at most {longest_fade:.6g} m")
        if not errors and self.profile is None and self.events:
            # on a synthesised or level track the leading wheelset runs from chainage 0;
            # on a profile from its first chainage (checked when the profile is read)
            try:
                check_events_met(self.events, 0.0, self.travel_m, "scenario events")
            except InputError as exc:
                errors.append(str(exc))
        if errors:
            raise InputError("; ".join(errors))

    @property
    def travel_m(self) -> float:
        """Distance the vehicle travels in the run, m (speed times duration)."""
        return kmh(self.speed_kmh) * self.duration_s

    @property
    def time_step_defaulted(self) -> bool:
        """True when ``dt_s`` was not given (it is the default for the model)."""
        return self._dt_defaulted

    @property
    def time_step_warning(self) -> str | None:
        """Why this step is too coarse for the model, or None."""
        if self.wheelsets and self.dt_s > WHEELSET_TIME_STEP_S * (1 + 1e-9):
            return (f"dt = {self.dt_s:g} s with wheelsets: the wheelset on its Hertzian "
                    f"contacts is a ~180 Hz mode that needs dt <= {WHEELSET_TIME_STEP_S:g} s "
                    "(its wheel-rail forces and contact loss are not resolved at this step)")
        return None

    @property
    def steps(self) -> int:
        """Number of integration steps."""
        return max(1, int(round(self.duration_s / self.dt_s)))

    @property
    def output_stride(self) -> int:
        """Steps per stored sample: 1 while the step rate is at most ``output_rate_hz``, else
        the most whole steps whose rate is still at least ``output_rate_hz``."""
        return max(1, int(math.floor(1.0 / (self.output_rate_hz * self.dt_s) + 1e-9)))

    @property
    def output_interval_s(self) -> float:
        """Time between stored samples, s (``output_stride`` steps)."""
        return self.output_stride * self.dt_s

    def to_dict(self) -> dict:
        """The fields (Python names), as recorded in ``summary.json``."""
        out = asdict(self)
        out["events"] = [event.to_dict() for event in self.events]
        out["profile_columns"] = list(self.profile_columns) if self.profile_columns else None
        return out

    def to_keys(self) -> dict:
        """The scenario as file/sweep keys (``speed_kmh``, ``duration``, ``dt`` ...); keys at
        their default are left out."""
        out = {}
        for name, value in self.to_dict().items():
            key = _key_of_field(name)
            if name in ("profile", "profile_columns", "events") and not value:
                continue
            if name in ("spectrum", "seed") and self.profile is not None:
                continue   # not used on a measured profile (and refused beside it)
            if name == "dt_s" and self.time_step_defaulted:   # stays the model's default
                continue
            if name == "output_rate_hz" and value == key.default:
                continue
            out[key.name] = value
        return out


@dataclass(frozen=True)
class RunChoices:
    """The run's choices on the vehicle (keys of :data:`SCENARIO_KEYS` without a field)."""

    model: str | None = None
    absorber: bool = True
    isolator: str | None = None
    user_function: str = "symbolic"


def scenario_from_mapping(data: dict, origin: str = "<scenario>", base_dir=None, *,
                          extra_keys=(), defaults: dict | None = None):
    """Validate a mapping of scenario keys; return ``(Scenario, RunChoices, extra)``.

    Parameters
    ----------
    data : dict
        Keys of :data:`SCENARIO_KEYS` (``speed`` or ``speed_kmh``, ``spectrum``, ``seed``,
        ``duration``, ``dt``, ``scale``, ``fade_in``, ``model``, ``absorber``, ``isolator``,
        ``user_function``), plus any of ``extra_keys`` (returned untouched in ``extra``).
    origin : str
        File (and table) named in messages.
    base_dir : path, optional
        Folder that relative paths (``model``, a ``spectrum`` ending in ``.toml``) are read
        against: the folder of the file the keys came from.
    extra_keys : iterable of str
        Further keys the caller handles (e.g. dotted vehicle keys are always passed through).
    defaults : dict, optional
        Scenario keys to use where ``data`` has none (e.g. flags over a file).

    Raises
    ------
    InputError
        Every problem at once: unknown keys (with the closest valid key), a key given twice
        under two spellings, a value of the wrong kind or out of its rule.
    """
    if not isinstance(data, dict):
        raise InputError(f"{origin}: a scenario must be a table of keys")
    extra_keys = set(extra_keys)
    errors, values, extra = [], dict(defaults or {}), {}
    seen = {}
    for raw_key, value in data.items():
        key = str(raw_key)
        if key == "track":          # [[track.events]] tables in a file
            if not isinstance(value, dict):
                errors.append(f"{origin}: track must be a table ([track] or [[track.events]])")
                continue
            for sub in value:
                if sub != "events":
                    errors.append(f"{origin}: unknown key 'track.{sub}'"
                                  f"{closest(str(sub), ('events',))}; valid: track.events")
            converted, error = _BY_NAME["events"].check(value.get("events", []),
                                                        f"{origin}: track.")
            if error:
                errors.append(error)
            else:
                values["events"] = converted
                seen["events"] = "track.events"
            continue
        if key in extra_keys or "." in key:
            extra[key] = value
            continue
        entry = _BY_NAME.get(key)
        if entry is None:
            valid = key_names(include_aliases=False) + tuple(sorted(extra_keys))
            spellings = key_names() + ("track",) + tuple(sorted(extra_keys))
            errors.append(f"{origin}: unknown key '{key}'{closest(key, spellings)}; valid "
                          f"keys: {', '.join(valid)}")
            continue
        if entry.name in seen:
            errors.append(f"{origin}: give '{seen[entry.name]}' or '{key}', not both")
            continue
        seen[entry.name] = key
        converted, error = entry.check(value, f"{origin}: ")
        if error:
            errors.append(error)
            continue
        values[entry.name] = converted
    if "profile" in seen:   # a measured profile is the whole track: nothing synthesised
        errors += [f"{origin}: '{seen[name]}' with 'profile': a run over a measured profile has "
                   f"no synthesised track, so {name} is not used; give one of them"
                   for name in ("spectrum", "seed") if name in seen
                   and not (name == "spectrum" and values.get(name) == "none")]
    if errors:
        raise InputError("; ".join(errors))
    if base_dir is not None:
        for name in ("model", "spectrum", "profile", "track_structure"):
            text = values.get(name)
            if isinstance(text, str) and (name == "profile" or text.endswith(".toml")
                                          or "/" in text):
                path = Path(text).expanduser()
                values[name] = str(path if path.is_absolute() else Path(base_dir) / path)
    scenario = Scenario(**{k.field: values[k.name] for k in SCENARIO_KEYS
                           if k.field is not None and k.name in values})
    choices = RunChoices(**{k.name: values[k.name] for k in SCENARIO_KEYS
                            if k.field is None and k.name in values})
    return scenario, choices, extra


def load_scenario(path, overrides: dict | None = None, *, extra_keys=()):
    """Read a scenario TOML file; keys in ``overrides`` (e.g. command-line flags) win.

    Paths in the file are relative to the file; paths in ``overrides`` to the working
    directory. Returns ``(Scenario, RunChoices, extra)`` as :func:`scenario_from_mapping`.
    """
    path = Path(path)
    scenario, choices, extra = scenario_from_mapping(load_toml(path, InputError), str(path),
                                                     base_dir=path.parent,
                                                     extra_keys=extra_keys)
    if not overrides:
        return scenario, choices, extra
    merged = scenario.to_keys() | {k: v for k, v in asdict(choices).items() if v is not None}
    return scenario_from_mapping(merged | extra | dict(overrides), "command line",
                                 extra_keys=extra_keys)
