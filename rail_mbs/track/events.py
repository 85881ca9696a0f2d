"""Discrete track events: cosine dip, dipped joint, smoothed step and ramp, with exact slopes.

Each event is a closed-form vertical geometry z(x) (z up, m) with its analytic slope dz/dx,
placed at a track chainage ``at_m`` where it starts. Events are evaluated at the wheel
positions themselves, never sampled on a grid: the primary dampers see ż_w = V dz/dx, so
the slope must be the geometry's own (a step smoothed over a number of samples would make
the bogie impulse c_p h / Δt depend on the grid).

Kinds (s = x - a, the distance past the event's start a):

``cosine`` (depth d, length L)
    z = -(d/2)(1 - cos 2πs/L) for 0 ≤ s ≤ L, else 0; positive depth: the rail drops.
``dipped-joint`` (depth d, half_length L)
    two straight ramps meeting at depth d at s = L: z = -d s/L on [0, L],
    z = -d (2L - s)/L on [L, 2L], else 0 (a kink at the joint, as at a worn rail joint).
``step`` (height h, length L = 0.5 m by default)
    a rise of h smoothed by a raised cosine over L: z = (h/2)(1 - cos πs/L) on [0, L],
    h beyond; positive height: the rail rises.
``ramp`` (height h, length L)
    a straight transition of h over L (a bridge approach): z = h s/L on [0, L], h beyond.

Chainage: on a measured profile the file's own chainage; on a synthesised track (or none)
chainage 0 is where the leading wheelset stands at t = 0.

Examples
--------
>>> from rail_mbs.track.events import parse_event
>>> dip = parse_event("cosine:depth=0.01,length=20,at=600")
>>> z, slope = dip.evaluate(610.0)          # the bottom of the dip: z = -d (m)
>>> round(z, 9), abs(round(slope, 9))
(-0.01, 0.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, closest

__all__ = ["TrackEvent", "EVENT_KINDS", "DEFAULT_STEP_LENGTH_M", "parse_event", "event_from_dict",
           "events_from_list", "evaluate_events", "check_events_met", "PLAUSIBLE_EVENT_SIZE_M",
           "event_warnings"]

#: Default smoothing length of a step, m.
DEFAULT_STEP_LENGTH_M = 0.5
#: kind -> (name of the size parameter, name of the length parameter, default length or None).
EVENT_KINDS = {
    "cosine": ("depth", "length", None),
    "dipped-joint": ("depth", "half_length", None),
    "step": ("height", "length", DEFAULT_STEP_LENGTH_M),
    "ramp": ("height", "length", None),
}
_EXAMPLE = "cosine:depth=0.01,length=20,at=600"
#: Largest depth or height of a plausible track event, m: dipped joints and welds are a few
#: mm, cosine dips and settlement troughs up to ~30 mm, bridge-approach ramps a few cm; beyond
#: 50 mm the event is a unit mistake (mm for m) or a derailment study, not a ride study.
PLAUSIBLE_EVENT_SIZE_M = 0.05


@dataclass(frozen=True)
class TrackEvent:
    """One discrete event of the vertical track geometry.

    Attributes
    ----------
    kind : {"cosine", "dipped-joint", "step", "ramp"}
    at_m : float
        Chainage where the event starts, m.
    size_m : float
        ``depth`` (cosine, dipped-joint: positive = the rail drops) or ``height`` (step, ramp:
        positive = the rail rises), m.
    length_m : float
        ``length`` (cosine, step, ramp) or ``half_length`` (dipped-joint), m (> 0).
    """

    kind: str
    at_m: float
    size_m: float
    length_m: float

    def __post_init__(self):
        if self.kind not in EVENT_KINDS:
            raise InputError(f"event kind '{self.kind}': must be one of "
                             f"{', '.join(EVENT_KINDS)}{closest(str(self.kind), EVENT_KINDS)}")
        for name, value in (("at", self.at_m), ("size", self.size_m), ("length", self.length_m)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise InputError(f"{self.kind} event: {name} = {value!r} must be a finite number")
        if not self.length_m > 0:
            raise InputError(f"{self.kind} event: {EVENT_KINDS[self.kind][1]} = "
                             f"{self.length_m!r} m must be positive")

    # -------------------------------------------------------------- geometry
    @property
    def extent_m(self) -> float:
        """Length of track the event changes, m (2 half-lengths for a dipped joint)."""
        return 2.0 * self.length_m if self.kind == "dipped-joint" else self.length_m

    @property
    def end_m(self) -> float:
        """Chainage where the event ends, m."""
        return self.at_m + self.extent_m

    @property
    def _drop(self) -> float:
        """Signed z change scale: -depth for dips, +height for rises (z up)."""
        return -self.size_m if EVENT_KINDS[self.kind][0] == "depth" else self.size_m

    def evaluate(self, x):
        """z (m) and dz/dx (dimensionless) at chainages ``x`` (m); float or ndarray like x."""
        x_arr = np.asarray(x, dtype=float)
        z, slope = self._evaluate_array(x_arr.reshape(-1))
        if x_arr.ndim == 0:
            return float(z[0]), float(slope[0])
        return z.reshape(x_arr.shape), slope.reshape(x_arr.shape)

    def _evaluate_array(self, x):
        L = self.length_m
        a = self._drop
        s = x - self.at_m
        z = np.zeros_like(x)
        slope = np.zeros_like(x)
        if self.kind == "cosine":
            inside = (s >= 0.0) & (s <= L)
            phase = 2.0 * math.pi * s[inside] / L
            z[inside] = 0.5 * a * (1.0 - np.cos(phase))
            slope[inside] = a * math.pi / L * np.sin(phase)
        elif self.kind == "dipped-joint":
            down = (s >= 0.0) & (s < L)
            up = (s >= L) & (s <= 2.0 * L)
            z[down] = a * s[down] / L
            slope[down] = a / L
            z[up] = a * (2.0 * L - s[up]) / L
            slope[up] = -a / L
        elif self.kind == "step":
            inside = (s >= 0.0) & (s <= L)
            phase = math.pi * s[inside] / L
            z[inside] = 0.5 * a * (1.0 - np.cos(phase))
            slope[inside] = 0.5 * a * math.pi / L * np.sin(phase)
            z[s > L] = a
        else:   # ramp
            inside = (s >= 0.0) & (s <= L)
            z[inside] = a * s[inside] / L
            slope[inside] = a / L
            z[s > L] = a
        return z + 0.0, slope + 0.0     # + 0.0: no "-0"

    def evaluate_scalar(self, x: float):
        """Same as :meth:`evaluate` for one chainage, in plain Python (per-step calls)."""
        s = x - self.at_m
        if s < 0.0:
            return 0.0, 0.0
        L = self.length_m
        a = self._drop
        kind = self.kind
        if kind == "cosine":
            if s > L:
                return 0.0, 0.0
            phase = 2.0 * math.pi * s / L
            return 0.5 * a * (1.0 - math.cos(phase)), a * math.pi / L * math.sin(phase)
        if kind == "dipped-joint":
            if s < L:
                return a * s / L, a / L
            if s <= 2.0 * L:
                return a * (2.0 * L - s) / L, -a / L
            return 0.0, 0.0
        if s > L:
            return a, 0.0
        if kind == "step":
            phase = math.pi * s / L
            return 0.5 * a * (1.0 - math.cos(phase)), 0.5 * a * math.pi / L * math.sin(phase)
        return a * s / L, a / L

    # -------------------------------------------------------------- text forms
    def to_dict(self) -> dict:
        """The event in the keys of a scenario file: kind, depth|height, length|half_length, at."""
        size_name, length_name, _ = EVENT_KINDS[self.kind]
        return {"kind": self.kind, size_name: self.size_m, length_name: self.length_m,
                "at": self.at_m}

    def to_json(self) -> dict:
        """:meth:`to_dict` plus the end chainage (m)."""
        out = self.to_dict()
        out["end"] = self.end_m
        return out

    def __str__(self) -> str:
        d = self.to_dict()
        return f"{d.pop('kind')}:" + ",".join(f"{k}={v:g}" for k, v in d.items())


def event_from_dict(data, origin: str = "event") -> TrackEvent:
    """An event from a mapping ``{kind, depth|height, length|half_length, at}`` (m).

    Raises
    ------
    InputError
        Naming ``origin``: not a table, unknown kind or key (closest suggested), a missing
        key, or a value that is not a finite number (lengths must be positive).
    """
    if not isinstance(data, dict):
        raise InputError(f"{origin}: an event must be a table of keys (kind, ...), got {data!r}")
    kind = data.get("kind")
    if kind is None:
        raise InputError(f"{origin}: missing key 'kind' (one of {', '.join(EVENT_KINDS)})")
    if kind not in EVENT_KINDS:
        raise InputError(f"{origin}: kind '{kind}': must be one of {', '.join(EVENT_KINDS)}"
                         f"{closest(str(kind), EVENT_KINDS)}")
    size_name, length_name, default_length = EVENT_KINDS[kind]
    allowed = ("kind", size_name, length_name, "at")
    for key in data:
        if key not in allowed:
            raise InputError(f"{origin}: unknown key '{key}' for a {kind} event"
                             f"{closest(str(key), allowed)}; keys: {', '.join(allowed[1:])} (m)")
    values = {}
    for key in (size_name, length_name, "at"):
        if key not in data:
            if key == length_name and default_length is not None:
                values[key] = default_length
                continue
            raise InputError(f"{origin}: a {kind} event needs '{key}' (m); e.g. {_EXAMPLE}")
        value = data[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            raise InputError(f"{origin}: {key} = {value!r}: must be a finite number (m)")
        values[key] = float(value)
    if not values[length_name] > 0:
        raise InputError(f"{origin}: {length_name} = {values[length_name]:g} m: must be positive")
    return TrackEvent(kind=kind, at_m=values["at"], size_m=values[size_name],
                      length_m=values[length_name])


def parse_event(text: str, origin: str | None = None) -> TrackEvent:
    """An event from ``kind:key=value,...`` (the ``--event`` option), values in m.

    Example: ``cosine:depth=0.01,length=20,at=600``; ``step:height=0.005,at=300`` (smoothed
    over the default 0.5 m).
    """
    origin = origin or f"--event '{text}'"
    kind, sep, rest = str(text).partition(":")
    if not sep or not rest.strip():
        raise InputError(f"{origin}: expected kind:key=value,... e.g. {_EXAMPLE}")
    data = {"kind": kind.strip()}
    for item in rest.split(","):
        key, eq, value = item.partition("=")
        key = key.strip()
        if not eq or not key:
            raise InputError(f"{origin}: '{item.strip()}' is not key=value; e.g. {_EXAMPLE}")
        if key in data:
            raise InputError(f"{origin}: key '{key}' given twice")
        try:
            data[key] = float(value)
        except ValueError:
            raise InputError(f"{origin}: {key} = '{value.strip()}' is not a number (m)") from None
    return event_from_dict(data, origin)


def events_from_list(items, origin: str = "track.events") -> tuple:
    """A tuple of :class:`TrackEvent` from events, mappings or ``--event`` strings."""
    if isinstance(items, (str, dict, TrackEvent)):
        items = [items]
    if not isinstance(items, (list, tuple)):
        raise InputError(f"{origin}: must be a list of event tables, got {items!r}")
    out = []
    for i, item in enumerate(items):
        where = f"{origin}[{i}]"
        if isinstance(item, TrackEvent):
            out.append(item)
        elif isinstance(item, str):
            out.append(parse_event(item, where))
        else:
            out.append(event_from_dict(item, where))
    return tuple(out)


def evaluate_events(events, x):
    """Sum of the events' z (m) and dz/dx at chainages ``x`` (m); arrays shaped like ``x``."""
    x_arr = np.asarray(x, dtype=float)
    z = np.zeros(x_arr.shape)
    slope = np.zeros(x_arr.shape)
    for event in events:
        dz, ds = event.evaluate(x_arr)
        z += dz
        slope += ds
    return z, slope


def check_events_met(events, first_m: float, last_m: float, origin: str = "event") -> None:
    """Refuse an event the run never meets or starts inside.

    The leading wheelset runs from chainage ``first_m`` (at t = 0, the other wheelsets behind
    it) to ``last_m`` (at the end of the run), m. An event must start in ``[first_m, last_m)``:
    one that starts behind the leading wheelset is one the run starts inside (or behind the
    vehicle, never met by the leading wheelset), one at or beyond ``last_m`` is never met.

    Raises
    ------
    InputError
        Naming the event, its chainage and the chainage the run reaches.
    """
    for i, event in enumerate(events):
        where = f"{origin}[{i}] {event}"
        if event.at_m < first_m:
            raise InputError(
                f"{where}: starts at {event.at_m:g} m, behind the leading wheelset's start at "
                f"{first_m:g} m: the run would start inside it or never meet it; the run "
                f"reaches chainage {first_m:g}-{last_m:.6g} m: give at in that range")
        if event.at_m >= last_m:
            raise InputError(
                f"{where}: starts at {event.at_m:g} m, beyond the chainage the run reaches "
                f"({first_m:g}-{last_m:.6g} m: the leading wheelset's travel in the run): the "
                "vehicle never meets it; give at in that range or a longer duration")


def event_warnings(events) -> list[str]:
    """A warning for each event beyond :data:`PLAUSIBLE_EVENT_SIZE_M` (run, but said)."""
    out = []
    for event in events:
        name = EVENT_KINDS[event.kind][0]
        if abs(event.size_m) > PLAUSIBLE_EVENT_SIZE_M:
            out.append(f"event {event}: {name} {abs(event.size_m):g} m is beyond "
                       f"{PLAUSIBLE_EVENT_SIZE_M:g} m, the largest plausible track event (a unit "
                       "mistake, mm for m?)")
    return out
