"""``rail-mbs simulate`` and ``rail-mbs compare``: the Exudyn multibody model in time domain.

``simulate`` runs the nonlinear model over a synthesised or measured track (``--profile``), with
discrete events (``--event``) if asked, and writes ``DIR/summary.json``, ``DIR/psd.csv``
(Welch, same header as ``rail-mbs psd``), ``DIR/history.npz`` (compressed: time, every sensor,
the force-element, bogie and wheel-input channels, with the channel list, units and the run's
description in the file; :func:`rail_mbs.mbs.simulation.load_simulation` reads it back) and
``DIR/simulation.png`` (the run at a glance). ``compare`` runs it and the linear PEM on the same
vehicle, speed and spectrum and writes ``DIR/comparison.json`` (band-RMS ratios Welch/PEM per
output), ``DIR/comparison_psd.npz`` (both PSDs, for
:func:`rail_mbs.folders.load_comparison`) and ``DIR/comparison.png`` (Fig. 15).

A scenario TOML (``--scenario FILE``) holds the same keys as the flags — ``model``,
``absorber`` (bool), ``isolator``, ``speed`` (km/h; ``speed_kmh`` also accepted), ``spectrum``,
``seed``, ``duration`` (s), ``dt`` (s), ``scale``, ``fade_in`` (m), ``profile`` (a measured
profile CSV), ``profile_columns``, ``profile_z_unit``, ``profile_x_unit``, ``wheelsets``
(bool: wheelset bodies on Hertzian contacts) and ``[[track.events]]`` tables (discrete events,
like ``--event``); flags given on the command line override it. A run that diverges saves what
it computed and exits with status 1; Ctrl-C saves what it computed, prints "interrupted at
t = ... s" and exits with status 130.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..data import load_toml
from ..errors import InputError, RunInterrupted, SimulationDivergedError
from ..folders import save_comparison_psds
from ..io import check_writable, interrupts_deferred, save_figure, write_json
from ..mbs.analysis import check_pem_reference, compare_with_pem
from ..mbs.simulation import simulate
from ..scenario import SCENARIO_KEYS, load_scenario, scenario_from_mapping
from ..vehicle.definition import Vehicle
from ._common import TOOL_FILES, print_json, result_folder, scenario_option

def _add_run_args(p: argparse.ArgumentParser) -> None:
    # The scenario options come from the one scenario table (rail_mbs.scenario.SCENARIO_KEYS).
    for key in SCENARIO_KEYS:
        if key.flag is None:
            continue
        p.add_argument(key.flag, **scenario_option(key))
    p.add_argument("--no-absorber", action="store_true",
                   help="remove every under-frame equipment unit and its suspension "
                        "(6-DOF vehicle)")
    p.add_argument("--scenario", default=None, metavar="FILE.toml",
                   help="scenario file with the same keys as these options (speed, spectrum, "
                        "seed, duration, dt, scale, fade_in, profile, profile_columns, "
                        "profile_z_unit, profile_x_unit, wheelsets, track_structure, "
                        "[[track.events]] tables, model, absorber, isolator, user_function); "
                        "paths in it are relative to it; options override it")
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
    """(vehicle, scenario, run choices) from the options over the scenario file (options win)."""
    given = {k.name: getattr(args, k.name) for k in SCENARIO_KEYS
             if k.flag is not None and getattr(args, k.name) is not None}
    if args.no_absorber:
        given["absorber"] = False
    if args.scenario is None:
        scenario, choices, _ = scenario_from_mapping(given, "command line")
        speed_given = "speed_kmh" in given
    else:
        scenario, choices, _ = load_scenario(args.scenario, given)
        speed_given = "speed_kmh" in given or _file_has_speed(args.scenario)
    if not speed_given:
        raise InputError("the speed is required: give --speed KMH or speed in the scenario file")
    vehicle = Vehicle.load(choices.model)
    if not choices.absorber:
        vehicle = vehicle.without_absorber()
    if choices.isolator is not None:
        vehicle = vehicle.with_isolator(choices.isolator)
    return vehicle, scenario, choices


def _file_has_speed(path) -> bool:
    return any(name in load_toml(Path(path), InputError) for name in ("speed", "speed_kmh"))


#: Files ``simulate`` writes (a partial run may leave out psd.csv) and files ``compare``
#: writes: together the files a simulate/compare run owns in its folder.
SIMULATE_FILES = TOOL_FILES["simulate"]
COMPARE_FILES = TOOL_FILES["compare"]


def _prepare(args):
    """Inputs resolved and the output folder proved writable, before any work; a step too
    coarse for the model is said before the run (also with --quiet: it is not progress)."""
    check_writable(args.out)
    vehicle, scenario, choices = resolve(args)
    if scenario.time_step_warning:
        print(f"warning: {scenario.time_step_warning}", file=sys.stderr)
    return vehicle, scenario, choices


def _run(args, vehicle, scenario, choices, folder):
    """The run; an interrupted or diverged run's partial result is written (whole) to
    ``folder`` and the error says so."""
    try:
        return simulate(vehicle, scenario, isolator=choices.isolator,
                        user_function=choices.user_function,
                        quiet=args.quiet, label=f"simulate {scenario.duration_s:g} s")
    except RunInterrupted as exc:   # Ctrl-C: keep what was computed, exit 130 (not a failure)
        if exc.partial_result is not None:
            with interrupts_deferred():
                _save_run(exc.partial_result, folder)
                folder.commit()
            raise RunInterrupted(exc.time_s, f"{exc}; partial results in {args.out}") from None
        raise
    except SimulationDivergedError as exc:
        partial = getattr(exc, "partial_result", None)
        if partial is not None:
            with interrupts_deferred():
                _save_run(partial, folder)
                folder.commit()
            raise SimulationDivergedError(f"{exc}; partial results in {args.out}",
                                          exc.time_s) from None
        raise


def _save_run(result, folder) -> None:
    """summary.json, psd.csv, history.npz, and simulation.png (the run at a glance), into the
    staging folder; the summary is written last, once the picture is there."""
    save_figure(result.plot(), folder.path("simulation.png"))
    result.save(folder.staging)


def run_simulate(args) -> int:
    vehicle, scenario, choices = _prepare(args)
    with result_folder(args.out, "simulate", "summary.json") as folder:
        result = _run(args, vehicle, scenario, choices, folder)
        # Ctrl-C from here on finishes the writing: the run is kept whole (exit 130)
        with interrupts_deferred(f"interrupted after the run; {args.out} holds it whole"):
            _save_run(result, folder)
            folder.commit()
            summary = json.loads((Path(args.out) / "summary.json").read_text())
            if args.json:   # the document just written, not a second computation
                print_json(summary)
    for warning in summary["warnings"]:   # said also with --quiet: not progress
        if warning != scenario.time_step_warning:   # (said before the run)
            print(f"warning: {warning}", file=sys.stderr)
    if not args.quiet:
        _say_done(args, result)
    return 0


def _say_done(args, result) -> None:
    peak = result.peak_acceleration()
    text = ("peak |a| centre/leading/trailing "
            f"{peak['centre']:.3f}/{peak['leading']:.3f}/{peak['trailing']:.3f} m/s^2")
    # the indices the record is too short for (a short event run) are named, not an error
    ride = result.ride(missing_ok=True)
    missing = result.ride_missing(ride)
    if "sperling" not in missing:
        text += (f"; Sperling centre/leading/trailing {ride['centre'].sperling:.3f}/"
                 f"{ride['leading'].sperling:.3f}/{ride['trailing'].sperling:.3f}")
    if missing:
        text += f"; not computed: {', '.join(missing)} ({next(iter(missing.values()))})"
    wheel_rail = result.wheel_rail()
    if wheel_rail is not None:
        text += (f"; largest wheel-rail force {wheel_rail['wheel_rail_force_max_n'] / 1e3:.1f}"
                 f" kN, contact lost {100 * wheel_rail['contact_loss_fraction']:.2f} % of "
                 "the time")
    print(f"simulated {result.simulated_time_s:g} s in {result.integration_wall_time_s:.2f} s "
          f"({result.real_time_factor:.0f} simulated s per s), {result.isolator} isolators; "
          f"{text}; wrote {args.out}", file=sys.stderr)


def run_compare(args) -> int:
    vehicle, scenario, choices = _prepare(args)
    check_pem_reference(scenario)
    with result_folder(args.out, "compare", "comparison.json") as folder:
        result = _run(args, vehicle, scenario, choices, folder)
        comparison = compare_with_pem(vehicle, result=result)
        document = comparison.to_json()
        if result.profile is not None:
            document["profile"] = result.profile
        with interrupts_deferred(f"interrupted after the run; {args.out} holds it whole"):
            save_figure(comparison.plot(), folder.path("comparison.png"))
            save_comparison_psds(comparison, folder.staging)   # load_comparison(DIR) reads them
            write_json(folder.path("comparison.json"), document)
            folder.commit()
    if args.json:
        print_json(document)
    if not args.quiet:
        r = comparison.ratios
        text = ", ".join(f"{o} {r[o]['0.3-3 Hz']:.3f}" for o in ("bounce", "centre", "leading",
                                                                 "trailing"))
        print(f"Welch/PEM band RMS 0.3-3 Hz: {text}; wrote {args.out}", file=sys.stderr)
    return 0
