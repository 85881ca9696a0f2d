"""``rail-mbs model check``: a vehicle checked before a run.

Masses and inertias, the static load and deflection of each suspension level, the absorber
mounts (preload, sag, tangent, working range), the Exudyn static equilibrium against the
linear model, the lowest modes and warnings in plain words. Exit 0 (also with warnings), 2
when an error makes the model unusable.
"""

from __future__ import annotations

import sys

from ..linear.equipment import DEFAULT_CHECK_SPEED_KMH
from ..studies.model_check import check_model
from ..track.spectra import load_spectrum
from ..vehicle.definition import Vehicle
from ._common import add_spectrum_arg, print_json, speed_kmh


def register(sub) -> None:
    parser = sub.add_parser("model", help="check a vehicle definition before a run",
                            description="Vehicle definitions: `model check` reports what an "
                                        "engineer checks before a run.")
    commands = parser.add_subparsers(dest="model_command", metavar="SUBCOMMAND")
    commands.required = True
    p = commands.add_parser(
        "check", help="masses, static deflections, mounts, Exudyn statics, modes, warnings",
        description="Check a vehicle: masses and inertias; static load and deflection per "
                    "suspension level (axle box, side, absorber support) from the element list "
                    "beside the hand count m g/k; absorber mounts (HSLDS: preload, sag, "
                    "tangent, working interval against the request); the Exudyn static "
                    "equilibrium against the linear model; the lowest modes; per equipment unit "
                    "its sag, support loads, mount and each support's predicted travel (3 "
                    "sigma of the linear model's RMS at --speed on --spectrum) against its "
                    "working range and stops; warnings in plain words. Exit status 0 with "
                    "warnings, 2 on an error.")
    p.add_argument("--model", default="crh-trailer", metavar="NAME|PATH",
                   help="vehicle definition: a name in models/ or a TOML path "
                        "(default: crh-trailer)")
    p.add_argument("--isolator", choices=("linear", "hslds"), default=None,
                   help="absorber isolators to check (default: the vehicle file's)")
    p.add_argument("--speed", type=speed_kmh, default=DEFAULT_CHECK_SPEED_KMH, metavar="KMH",
                   help="speed at which each equipment support's travel is predicted (3 sigma, "
                        "linear model) against its working range and stops (default 350)")
    add_spectrum_arg(p)
    p.add_argument("--no-exudyn", action="store_true",
                   help="skip the Exudyn static equilibrium (linear checks only)")
    p.add_argument("--json", action="store_true", help="print the check as JSON")
    p.set_defaults(func=run_check)


def run_check(args) -> int:

    vehicle = Vehicle.load(args.model)
    if args.isolator is not None:
        vehicle = vehicle.with_isolator(args.isolator)
    check = check_model(vehicle, exudyn=not args.no_exudyn, speed_kmh=args.speed,
                        spectrum=load_spectrum(args.spectrum))
    if args.json:
        print_json(check.to_json())
    else:
        print(check.format_text())
    if check.errors:
        print(f"rail-mbs model check: error: {check.errors[0]}"
              + (f" (and {len(check.errors) - 1} more)" if len(check.errors) > 1 else ""),
              file=sys.stderr)
        return 2
    return 0
