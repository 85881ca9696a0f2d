"""``rail-mbs simulate`` and ``rail-mbs compare``: the Exudyn multibody model in time domain.

``simulate`` runs the nonlinear model over a synthesised or measured track (``--profile``), with
discrete events (``--event``) if asked, and writes ``DIR/summary.json``, ``DIR/psd.csv``
(Welch, same header as ``rail-mbs psd``), ``DIR/history.npz`` (compressed: time, every sensor,
the force-element, bogie and wheel-input channels, with the channel list, units and the run's
description in the file; :func:`rail_mbs.mbs.simulation.load_simulation` reads it back) and
``DIR/simulation.png`` (the run at a glance). ``compare`` runs it and the linear PEM on the same
vehicle, speed and spectrum and writes ``DIR/comparison.json`` (band-RMS ratios Welch/PEM per
output), ``DIR/comparison_psd.npz`` (both PSDs, for
:func:`rail_mbs.studies.folders.load_comparison`) and ``DIR/comparison.png`` (Fig. 15).

A scenario TOML (``--scenario FILE``) holds the same keys as the flags — ``model``,
``absorber`` (bool), ``isolator``, ``speed`` (km/h; ``speed_kmh`` also accepted), ``spectrum``,
``seed``, ``duration`` (s), ``dt`` (s), ``scale``, ``fade_in`` (m), ``profile`` (a measured
profile CSV), ``profile_columns``, ``profile_z_unit``, ``profile_x_unit``, and
``[[track.events]]`` tables (discrete events, like ``--event``); flags given on the command line
override it. A run that diverges saves what it computed and exits with status 1; Ctrl-C
saves what it computed, prints "interrupted at t = ... s" and exits with status 130.
"""

from __future__ import annotations

import argparse
import sys

from ._common import finite_float, non_negative_int, positive_float
from .track import add_profile_args

_FLAG_TO_FIELD = {"speed": "speed_kmh", "spectrum": "spectrum", "seed": "seed",
                  "duration": "duration_s", "dt": "dt_s", "scale": "scale",
                  "profile": "profile", "columns": "profile_columns",
                  "z_unit": "profile_z_unit", "x_unit": "profile_x_unit", "event": "events"}


def _add_run_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--model", default=None, metavar="NAME|PATH",
                   help="vehicle definition: a name in models/ or a TOML path "
                        "(default: crh-trailer)")
    p.add_argument("--no-absorber", action="store_true",
                   help="remove the under-frame absorber and its suspension (6-DOF vehicle)")
    p.add_argument("--isolator", choices=("linear", "hslds"), default=None,
                   help="absorber isolators: built-in linear spring-dampers or nonlinear HSLDS "
                        "mounts (default: the vehicle file's)")
    p.add_argument("--speed", type=positive_float, default=None, metavar="KMH",
                   help="vehicle speed in km/h (required here or in the scenario file)")
    p.add_argument("--spectrum", default=None, metavar="NAME",
                   help="track irregularity spectrum (default german-high); 'none' for level "
                        "track (events alone)")
    p.add_argument("--profile", default=None, metavar="FILE.csv",
                   help="run over a measured profile instead of a synthesised track: the "
                        "leading wheelset starts at its first chainage, faded in like a "
                        "synthesised track; the run must end inside the file")
    add_profile_args(p)
    p.add_argument("--event", action="append", default=None, metavar="KIND:KEY=V,...",
                   help="a discrete event on the track, repeatable, lengths in m: "
                        "cosine:depth=D,length=L,at=A; dipped-joint:depth=D,half_length=L,at=A; "
                        "step:height=H[,length=0.5],at=A (smoothed by a raised cosine over "
                        "length); ramp:height=H,length=L,at=A. Positive depth: the rail drops; "
                        "positive height: it rises. 'at' is the chainage where it starts (on a "
                        "synthesised track 0 is the leading wheelset at t = 0)")
    p.add_argument("--seed", type=non_negative_int, default=None, metavar="N",
                   help="seed of the synthesised track (default 0)")
    p.add_argument("--duration", type=positive_float, default=None, metavar="S",
                   help="simulated time in s (default 120)")
    p.add_argument("--dt", type=positive_float, default=None, metavar="S",
                   help="time step in s (default 0.001)")
    p.add_argument("--scale", type=finite_float, default=None, metavar="X",
                   help="factor on the irregularity amplitude (default 1)")
    p.add_argument("--scenario", default=None, metavar="FILE.toml",
                   help="scenario file with the same keys as these flags (profile, "
                        "profile_columns, profile_z_unit, profile_x_unit; events as "
                        "[[track.events]] tables); flags override it")
    p.add_argument("--user-function", choices=("symbolic", "python"), default="symbolic",
                   help="HSLDS force law as compiled symbolic (default) or Python user function")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary line")
    p.add_argument("--json", action="store_true",
                   help="print the result document (simulate: summary.json; compare: "
                        "comparison.json) on stdout")


def register(sub) -> None:
    commands = (
        ("simulate", "time-domain run of the nonlinear Exudyn multibody model",
         ("Run the planar multibody vehicle (Exudyn, generalized-alpha) over a synthesised "
          "or measured track with optional discrete events; write DIR/summary.json, "
          "DIR/psd.csv (Welch), DIR/history.npz and DIR/simulation.png. SI units; speed in "
          "km/h. `rail-mbs plot DIR ...` overlays saved runs."), run_simulate),
        ("compare", "Exudyn run vs linear PEM (Fig. 15): band-RMS ratios and plot",
         ("Run the Exudyn model and the linear PEM for the same vehicle, speed and spectrum; "
          "write DIR/comparison.json (Welch/PEM band-RMS ratios in 0.3-3 and 3-20 Hz per "
          "output) and DIR/comparison.png."), run_compare),
    )
    for name, summary, description, func in commands:
        p = sub.add_parser(name, help=summary, description=description)
        _add_run_args(p)
        p.set_defaults(func=func)


def resolve(args):
    """(vehicle, scenario, isolator) from the flags over the scenario file (flags win)."""
    from ..errors import InputError
    from ..mbs.simulation import Scenario, load_scenario
    from ..track.events import parse_event
    from ..vehicle.definition import Vehicle

    fields, choices = ({}, {}) if args.scenario is None else load_scenario(args.scenario)
    for flag, name in _FLAG_TO_FIELD.items():
        value = getattr(args, flag)
        if value is not None:
            fields[name] = value
    if args.event is not None:
        fields["events"] = tuple(parse_event(text) for text in args.event)
    if "speed_kmh" not in fields:
        raise InputError("the speed is required: give --speed KMH or speed in the scenario file")
    scenario = Scenario(**fields)
    model = args.model
    if model is None and choices.get("model") is not None:
        model = choices["model"]
        if model.endswith(".toml") or "/" in model:   # a path: relative to the scenario file
            from pathlib import Path

            path = Path(model).expanduser()
            model = str(path if path.is_absolute() else Path(args.scenario).parent / path)
    vehicle = Vehicle.load(model)
    if args.no_absorber or not choices.get("absorber", True):
        vehicle = vehicle.without_absorber()
    isolator = args.isolator or choices.get("isolator")
    if isolator is not None:
        vehicle = vehicle.with_isolator(isolator)
    return vehicle, scenario, isolator


def _run(args, vehicle, scenario, isolator):
    from ..errors import RunInterrupted, SimulationDivergedError
    from ..mbs.simulation import simulate

    try:
        return simulate(vehicle, scenario, isolator=isolator, user_function=args.user_function,
                        quiet=args.quiet, label=f"simulate {scenario.duration_s:g} s")
    except RunInterrupted as exc:   # Ctrl-C: keep what was computed, exit 130 (not a failure)
        if exc.partial_result is not None:
            exc.partial_result.save(args.out)
            raise RunInterrupted(exc.time_s, f"{exc}; partial results in {args.out}") from None
        raise
    except SimulationDivergedError as exc:
        partial = getattr(exc, "partial_result", None)
        if partial is not None:
            _save_run(partial, args.out)
            raise SimulationDivergedError(f"{exc}; partial results in {args.out}",
                                          exc.time_s) from None
        raise


def _save_run(result, out) -> None:
    """summary.json, psd.csv, history.npz, and simulation.png (the run at a glance)."""
    from pathlib import Path

    from ..io import save_figure

    result.save(out)
    save_figure(result.plot(), Path(out) / "simulation.png")


def run_simulate(args) -> int:
    import json
    from pathlib import Path

    from ._common import print_json

    vehicle, scenario, isolator = resolve(args)
    result = _run(args, vehicle, scenario, isolator)
    _save_run(result, args.out)
    if args.json:   # the document just written, not a second computation
        print_json(json.loads((Path(args.out) / "summary.json").read_text()))
    if not args.quiet:
        from ..errors import InputError

        peak = result.peak_acceleration()
        text = ("peak |a| centre/leading/trailing "
                f"{peak['centre']:.3f}/{peak['leading']:.3f}/{peak['trailing']:.3f} m/s^2")
        try:
            ride = result.ride()
        except InputError:      # a record too short for the ride indices (a short event run)
            pass
        else:
            text += (f"; Sperling centre/leading/trailing {ride['centre'].sperling:.3f}/"
                     f"{ride['leading'].sperling:.3f}/{ride['trailing'].sperling:.3f}")
        print(f"simulated {result.simulated_time_s:g} s in {result.integration_wall_time_s:.2f} s "
              f"({result.speed_ratio:.0f} simulated s per s), {result.isolator} isolators; "
              f"{text}; wrote {args.out}", file=sys.stderr)
    return 0


def run_compare(args) -> int:
    from pathlib import Path

    from ..errors import InputError
    from ..io import save_figure, write_json
    from ..mbs.analysis import compare_with_pem
    from ..mbs.simulation import NO_SPECTRUM
    from ..studies.folders import save_comparison_psds

    vehicle, scenario, isolator = resolve(args)
    if scenario.spectrum == NO_SPECTRUM:
        raise InputError(f"compare needs a spectrum for the linear PEM reference (spectrum "
                         f"'{NO_SPECTRUM}' has none); name the spectrum the track should follow")
    result = _run(args, vehicle, scenario, isolator)
    comparison = compare_with_pem(vehicle, result=result)
    out = Path(args.out)
    document = comparison.to_json()
    if result.profile is not None:
        document["profile"] = result.profile
    write_json(out / "comparison.json", document)
    save_comparison_psds(comparison, out)   # both PSDs: load_comparison(DIR) reads them back
    save_figure(comparison.plot(), out / "comparison.png")
    if args.json:
        from ._common import print_json

        print_json(document)
    if not args.quiet:
        r = comparison.ratios
        text = ", ".join(f"{o} {r[o]['0.3-3 Hz']:.3f}" for o in ("bounce", "centre", "leading",
                                                                 "trailing"))
        print(f"Welch/PEM band RMS 0.3-3 Hz: {text}; wrote {out}", file=sys.stderr)
    return 0
