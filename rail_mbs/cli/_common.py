"""Argument helpers shared by the command modules."""

from __future__ import annotations

import argparse
import json
import sys
from ..io import ResultFolder, json_default
from ..scenario import MAX_SPEED_KMH, speed_problem
from ..vehicle.definition import Vehicle

__all__ = ["add_model_args", "vehicle_variants", "add_spectrum_arg", "number", "integer",
           "positive_float", "finite_float", "non_negative_float", "non_negative_int",
           "speed_kmh", "speed_list", "bounded_float", "print_json", "add_points_arg",
           "MAX_SPEED_KMH", "TOOL_FILES", "result_folder"]

#: The files the commands write into an output folder (names or glob patterns): a command's
#: result replaces the folder's earlier result of any command; other files stay.
TOOL_FILES = {
    "simulate": ("summary.json", "psd.csv", "history.npz", "simulation.png"),
    "compare": ("comparison.json", "comparison_psd.npz", "comparison.png"),
    "psd": ("psd.csv", "psd.json", "psd.png", "psd_variant_*.csv", "psd_comparison.csv",
            "psd_lines.csv", "psd_units.csv", "psd_units_variant_*.csv"),
    "ride": ("ride.csv", "ride.png"),
    "plot": ("psd.png", "time_history.png", "ride.png", "ride.csv"),
}


def result_folder(out, command: str, marker: str) -> ResultFolder:
    """The output folder ``out`` of ``command`` under the folder rule
    (:class:`rail_mbs.io.ResultFolder`): staged, swapped in whole, locked while written; an
    earlier result of any command in :data:`TOOL_FILES` is replaced, other files stay."""
    owned = tuple(dict.fromkeys(name for names in TOOL_FILES.values() for name in names))
    return ResultFolder(out, owned, marker=marker, kind=command)


def _parse(text: str, kind):
    try:
        return kind(text)
    except ValueError:
        noun = "an integer" if kind is int else "a number"
        raise argparse.ArgumentTypeError(f"'{text}' is not {noun}") from None


def number(text: str) -> float:
    """Any float; for options whose range the library checks and names."""
    return _parse(text, float)


def integer(text: str) -> int:
    """Any int; for options whose range the library checks and names."""
    return _parse(text, int)


def finite_float(text: str) -> float:
    """argparse type: a finite number."""
    value = _parse(text, float)
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"{text} must be finite")
    return value


def non_negative_float(text: str) -> float:
    """argparse type: a finite number >= 0."""
    value = _parse(text, float)
    if not (value >= 0 and value != float("inf")):
        raise argparse.ArgumentTypeError(f"{text} must be a finite number >= 0")
    return value


def non_negative_int(text: str) -> int:
    """argparse type: an integer >= 0."""
    value = _parse(text, int)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text} must be a non-negative integer")
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    value = _parse(text, float)
    if not value > 0 or value != value or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text} must be a positive finite number")
    return value


def bounded_float(low: float, high: float, unit: str):
    """argparse type: a number in [low, high] (``unit`` in the message)."""
    def parse(text: str) -> float:
        value = _parse(text, float)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{text} {unit} is outside {low:g}-{high:g} {unit}")
        return value

    return parse


def speed_kmh(text: str) -> float:
    """argparse type: a vehicle speed in km/h, 0 < v <= :data:`MAX_SPEED_KMH`."""
    value = _parse(text, float)
    problem = speed_problem(value)
    if problem:
        raise argparse.ArgumentTypeError(f"{text} {problem}")
    return value


def speed_list(text: str) -> list[float]:
    """Comma-separated speeds in km/h, each 0 < v <= :data:`MAX_SPEED_KMH`; at least one."""
    speeds = [speed_kmh(part.strip()) for part in text.split(",") if part.strip()]
    if not speeds:
        raise argparse.ArgumentTypeError(f"'{text}' holds no speed (give e.g. 200,300 km/h)")
    return speeds


def position_list(text: str) -> list[float]:
    """Comma-separated finite positions in m (car-body-local x, forward positive)."""
    return [finite_float(part.strip()) for part in text.split(",") if part.strip()]


def add_points_arg(parser: argparse.ArgumentParser) -> None:
    """Add ``--points``: extra car-body floor points (m) as outputs."""
    parser.add_argument("--points", type=position_list, default=[], metavar="X1,X2,...",
                        help="extra car-body floor points as outputs: body-local x in m, "
                             "forward positive (write --points=-3.5,6 when the first is "
                             "negative); named floor_x+6, floor_x-3.5 in the outputs")


def add_model_args(parser: argparse.ArgumentParser, multiple: bool = False) -> None:
    """Add ``--model`` and ``--no-absorber`` (with ``multiple``: ``--model`` repeatable and
    ``--variant no-absorber``, see :func:`vehicle_variants`)."""
    if multiple:
        parser.add_argument("--model", action="append", default=None, metavar="NAME|PATH",
                            help="vehicle definition: a name in models/ or a path to a TOML "
                                 "file (default: crh-trailer); repeat to compare vehicles, "
                                 "overlaid in one figure and tabulated side by side")
        parser.add_argument("--variant", action="append", default=None,
                            choices=("no-absorber",),
                            help="add a variant of each --model beside it: no-absorber = the "
                                 "same vehicle without its absorber")
    else:
        parser.add_argument("--model", default="crh-trailer", metavar="NAME|PATH",
                            help="vehicle definition: a name in models/ or a path to a TOML "
                                 "file (default: crh-trailer)")
    parser.add_argument("--no-absorber", action="store_true",
                        help="remove every under-frame equipment unit and its suspension "
                             "(6-DOF vehicle; their mass is not added to the car body)")


def add_spectrum_arg(parser: argparse.ArgumentParser) -> None:
    """Add ``--spectrum``."""
    parser.add_argument("--spectrum", default="german-high", metavar="NAME",
                        help="track irregularity spectrum (name in irregularity/ or a TOML path; "
                             "default german-high); `rail-mbs track spectra` lists them")


def print_json(obj) -> None:
    """Print ``obj`` as indented JSON on stdout (numpy scalars and arrays allowed)."""

    json.dump(obj, sys.stdout, indent=2, default=json_default)
    sys.stdout.write("\n")


def vehicle_variants(args) -> list:
    """(label, Vehicle) for each ``--model`` (and its ``--variant`` copies), in order.

    Labels are the vehicles' names (a vehicle with overrides names what changed), with
    ", no absorber" for the 6-DOF variant; a label that would repeat gets its place ``#n``.
    """

    models = args.model if isinstance(args.model, list) else [args.model]
    models = [m for m in models if m is not None] or ["crh-trailer"]
    out = []
    for name in models:
        vehicle = Vehicle.load(name)
        if args.no_absorber:
            vehicle = vehicle.without_absorber()
        out.append((vehicle.name + (", no absorber" if args.no_absorber else ""), vehicle))
        for variant in getattr(args, "variant", None) or []:
            if variant == "no-absorber" and vehicle.absorber is not None:
                out.append((f"{vehicle.name}, no absorber", vehicle.without_absorber()))
    labels = [label for label, _ in out]
    return [(f"{label} (#{i + 1})" if labels.count(label) > 1 else label, vehicle)
            for i, (label, vehicle) in enumerate(out)]
# ------------------------------------------------------------------ scenario options
_TYPES = {("number", "positive"): positive_float, ("number", "non_negative"): non_negative_float,
          ("number", "finite"): finite_float, ("integer", "non_negative"): non_negative_int,
          ("number", "speed"): speed_kmh}


def _help(key) -> str:
    unit = f" in {key.unit}" if key.unit else ""
    if unit and " (default" in key.meaning:   # the unit with the quantity, before its default
        meaning, _, rest = key.meaning.partition(" (default")
        return f"{meaning}{unit} (default{rest}"
    if key.required:
        default = " (required here or in the scenario file)"
    elif key.default in (None, ()) or key.kind == "bool" or "default" in key.meaning:
        default = ""
    else:
        default = f" (default {key.default:g})" if isinstance(key.default, float) \
            else f" (default {key.default})"
    return f"{key.meaning}{unit}{default}"


_METAVARS = {"km/h": "KMH", "s": "S", "m": "M"}


def scenario_option(key) -> dict:
    """``add_argument`` keywords of a scenario key's option, from the scenario table."""
    kw = {"default": None, "dest": key.name, "help": _help(key)}
    if key.kind == "choice":
        kw["choices"] = key.choices
    elif key.kind == "events":
        kw |= {"action": "append", "metavar": "KIND:KEY=V,..."}
    elif key.kind == "bool":   # --key / --no-key; absent leaves the file's value
        kw["action"] = argparse.BooleanOptionalAction
    else:
        kw["type"] = _TYPES.get((key.kind, key.rule), str)
        kw["metavar"] = (_METAVARS.get(key.unit, key.name.upper())
                         if key.kind in ("number", "integer")
                         else "X,Z|X,ZL,ZR" if key.kind == "columns"
                         else "FILE.csv" if key.name == "profile" else "NAME|PATH")
    return kw
