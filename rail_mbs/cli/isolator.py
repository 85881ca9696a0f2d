"""``rail-mbs isolator design``: design an HSLDS absorber isolator (docs/theory.md §6)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ..data import load_toml
from ..errors import InputError
from ..io import save_figure, write_text
from ..isolator.design import design_hslds_mounts, design_isolator
from ..linear.equipment import DEFAULT_CHECK_SPEED_KMH, predicted_travel
from ..track.spectra import load_spectrum
from ..vehicle.definition import Vehicle
from ._common import add_model_args, add_spectrum_arg, integer, number, print_json, speed_kmh

__all__ = ["register"]


# Plain number types: range checks belong to the library, which names the requirement that
# failed (e.g. "number of mounts must be an integer >= 1").
def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "isolator", help="HSLDS isolator (disc springs + rubber) for the absorber",
        description="High-static-low-dynamic-stiffness isolators: rubber in parallel with a "
                    "pre-compressed disc-spring stack. SI units (kg, m, N, Hz).")
    sub = parser.add_subparsers(dest="isolator_command", metavar="SUBCOMMAND",
                                parser_class=type(parser))
    sub.required = True
    design = sub.add_parser(
        "design", help="design one mount for a given absorber mass, mount count and frequency",
        description="Search a DIN 2093-like catalogue of disc springs (D 40-250 mm), series / "
                    "parallel stacks and the rubber stiffness so that each mount carries "
                    "m*g/n with tangent stiffness (2*pi*f)^2*m/n at equilibrium, keeps the "
                    "tangent within +-20 % of it over the working range, does not snap "
                    "through and keeps disc stresses within spring-steel limits. "
                    "Prints a table, or JSON (SI units) with --json.")
    design.add_argument("--mass", type=number, metavar="KG",
                        help="absorber (equipment) mass in kg, > 0 (default with --unit: the "
                             "unit's)")
    design.add_argument("--mounts", type=integer, metavar="N",
                        help="number of isolators sharing the absorber, >= 1 (default with "
                             "--unit: the unit's)")
    design.add_argument("--model", default="crh-trailer", metavar="NAME|PATH",
                        help="with --unit: the vehicle the unit belongs to (default "
                             "crh-trailer)")
    design.add_argument("--unit", metavar="NAME",
                        help="design for this equipment unit of --model: its mass, mounts and "
                             "stiffness per mount (k per support / (mounts/2)) unless given; "
                             "--toml then writes its [hslds_mounts.NAME] table ([hslds_mount] "
                             "for the [absorber] short form)")
    design.add_argument("--speed", type=speed_kmh, default=DEFAULT_CHECK_SPEED_KMH,
                        metavar="KMH", help="with --working-range auto: the speed of the travel "
                                            "prediction (default 350 km/h)")
    add_spectrum_arg(design)
    target = design.add_mutually_exclusive_group()
    target.add_argument("--frequency", type=number, metavar="HZ",
                        help="suspension (bounce) frequency in Hz, > 0")
    target.add_argument("--stiffness", type=number, metavar="N_PER_M",
                        help="target tangent stiffness per mount in N/m (instead of --frequency)")
    design.add_argument("--working-range", type=_working_range, default=None, metavar="M|auto",
                        help="required amplitude about equilibrium in m over which the tangent "
                             "stays within +-20 %% of the target (default 0.015, with --unit "
                             "the unit's working_range); auto (with --unit): 3 sigma of the "
                             "unit's larger support travel predicted by the linear model at "
                             "--speed on --spectrum")
    output = design.add_mutually_exclusive_group()
    output.add_argument("--json", action="store_true",
                        help="print the design as JSON (SI units) instead of a table")
    output.add_argument("--toml", nargs="?", const="-", default=None, metavar="FILE",
                        help="write the mount as a vehicle file's [hslds_mount] section (SI) "
                             "to a new FILE (an existing one is refused), or print it "
                             "without FILE; --append adds it to a vehicle file")
    output.add_argument("--append", default=None, metavar="VEHICLE.toml",
                        help="add the mount's section to an existing vehicle file that has "
                             "none yet, to freeze, edit and simulate the design")
    design.set_defaults(func=_design)
    curve = sub.add_parser(
        "curve", help="force and tangent stiffness of the vehicle's HSLDS mount over its travel",
        description="The vehicle's HSLDS mount (designed for its absorber, or as the vehicle "
                    "file gives it), whatever absorber.isolator selects: force (rubber, disc "
                    "stack and stops) and tangent stiffness of one mount against its "
                    "compression from the installed state, from 10 mm beyond the rebound stop "
                    "to 10 mm beyond the bump stop. SI units with --json.")
    add_model_args(curve)
    curve.add_argument("--json", action="store_true",
                       help="print the curve as JSON (deflection_m, force_n, "
                            "tangent_stiffness_n_per_m, static_deflection_m, stops)")
    curve.add_argument("--png", default=None, metavar="FILE.png",
                       help="also write the figure to this file")
    curve.set_defaults(func=_curve)


def _working_range(text: str):
    """argparse type: a working range in m, or ``auto`` (from the predicted travel)."""
    return "auto" if text.strip() == "auto" else number(text)


def _design_request(args) -> dict:
    """The design request: from the options, the unit of --model filling what is not given."""
    request = {"mass_kg": args.mass, "mounts": args.mounts, "frequency_hz": args.frequency,
               "target_stiffness_n_per_m": args.stiffness, "working_range_m": args.working_range}
    if args.unit is None:
        if args.working_range == "auto":
            raise InputError("--working-range auto needs --unit (the unit whose travel is "
                             "predicted)")
        missing = [o for o, v in (("--mass", args.mass), ("--mounts", args.mounts)) if v is None]
        if args.frequency is None and args.stiffness is None:
            missing.append("--frequency or --stiffness")
        if missing:
            raise InputError(f"give {', '.join(missing)} (or --unit NAME with --model)")
        if args.working_range is None:
            request["working_range_m"] = 0.015
        return request
    vehicle = Vehicle.load(args.model)
    unit = vehicle.unit(args.unit)
    request["mass_kg"] = unit.mass if args.mass is None else args.mass
    request["mounts"] = unit.mounts if args.mounts is None else args.mounts
    if args.frequency is None and args.stiffness is None:
        request["target_stiffness_n_per_m"] = unit.stiffness_per_support / (unit.mounts // 2)
    if args.working_range == "auto":
        travel = predicted_travel(vehicle, load_spectrum(args.spectrum), args.speed)[unit.name]
        request["working_range_m"] = travel["predicted_m"]
        print(f"working range from the predicted travel of '{unit.name}': 3 x "
              f"{1e3 * max(travel['rms_m'].values()):.4g} mm RMS = "
              f"{1e3 * travel['predicted_m']:.4g} mm ({args.speed:g} km/h, {args.spectrum})",
              file=sys.stderr)
    elif args.working_range is None:
        request["working_range_m"] = unit.working_range
    request["section_unit"] = None if unit.short_form else unit.name
    return request


def _check_target(args, unit) -> None:
    """--toml makes a new file; --append adds to a vehicle file without the section."""
    if args.toml not in (None, "-") and Path(args.toml).exists():
        raise InputError(f"--toml {args.toml}: the file exists (--toml writes a new file); "
                         f"give --append {args.toml} to add the section to a vehicle file")
    if args.append is None:
        return
    path = Path(args.append)
    if not path.is_file():
        raise InputError(f"--append {args.append}: no such vehicle file (--toml FILE writes a "
                         "new file)")
    data = load_toml(path, InputError)
    has = "hslds_mount" in data if unit is None else unit in data.get("hslds_mounts", {})
    if has:
        section = "hslds_mount" if unit is None else f"hslds_mounts.{unit}"
        raise InputError(f"--append {args.append}: the file already has an [{section}] "
                         "section; edit it there or remove it first")


def _design(args) -> int:

    request = _design_request(args)
    unit = request.pop("section_unit", None)
    _check_target(args, unit)
    result = design_isolator(request.pop("mass_kg"), request.pop("mounts"), **request)
    if args.json:
        print_json(result.to_json())
    elif args.toml == "-":
        print(result.to_toml(unit), end="")
    elif args.toml or args.append:
        text = result.to_toml(unit)
        if args.append:
            before = Path(args.append).read_text()
            text = before + ("\n" if before.endswith("\n") else "\n\n") + text
        path = write_text(args.toml or args.append, text)
        section = "hslds_mount" if unit is None else f"hslds_mounts.{unit}"
        print(f"{'added to' if args.append else 'wrote'} {path}: [{section}] section "
              f"({result.stack.number_of_discs} discs, "
              f"u_eq = {result.static_deflection_m * 1e3:.4g} mm)")
    else:
        print(result.format_table())
    return 0


def _curve(args) -> int:

    vehicle = Vehicle.load(args.model)
    if args.no_absorber:
        vehicle = vehicle.without_absorber()
    if vehicle.absorber is not None and not vehicle.absorber.stiffness_per_support > 0:
        raise InputError(f"{vehicle.path or vehicle.name}: absorber.stiffness_per_support = "
                         f"{vehicle.absorber.stiffness_per_support:g}: an HSLDS mount is "
                         "designed for a positive stiffness (its tangent at equilibrium)")
    design = design_hslds_mounts(vehicle)
    curve = design.isolator.curve(design.static_load_n)
    if args.png:
        save_figure(curve.plot(), args.png)
    if args.json:
        print_json(curve.to_json())
        return 0
    doc = curve.to_json()
    k_eq = doc["tangent_stiffness_at_equilibrium_n_per_m"]
    print(f"HSLDS mount of {vehicle.name}: load {curve.static_load_n:.6g} N, static deflection "
          f"{curve.static_deflection_m * 1e3:.4g} mm, tangent {k_eq / 1e3:.5g} kN/m at "
          "equilibrium")
    stops = doc["stops"]
    for name in ("rebound", "bump"):
        stop = stops[name]
        print(f"{name} stop: u = {stop['deflection_m'] * 1e3:.4g} mm ({stop['clearance_m'] * 1e3:.4g}"
              f" mm from equilibrium), {stop['stiffness_n_per_m'] / 1e6:.4g} MN/m")
    print(f"construction travel {curve.travel_m * 1e3:.4g} mm")
    print(f"{'u (mm)':>9} {'force (N)':>12} {'tangent (kN/m)':>15}")
    for i in np.linspace(0, curve.deflection_m.size - 1, 21).astype(int):
        print(f"{curve.deflection_m[i] * 1e3:9.3f} {curve.force_n[i]:12.6g} "
              f"{curve.tangent_stiffness_n_per_m[i] / 1e3:15.6g}")
    if args.png:
        print(f"wrote {args.png}")
    return 0
