"""``rail-mbs modes``: natural frequencies and damping of the vehicle's modes."""

from __future__ import annotations

from ._common import add_model_args, print_json


def register(sub) -> None:
    p = sub.add_parser("modes", help="modal analysis (damped frequency in Hz, damping ratio)",
                       description="Modes of the vertical vehicle model: damped and natural "
                                   "frequency (Hz) and damping ratio (fraction of critical).")
    add_model_args(p)
    p.add_argument("--engine", choices=("linear", "exudyn"), default="linear",
                   help="linear model (default) or the Exudyn multibody model linearised at its "
                        "static equilibrium")
    p.add_argument("--isolator", choices=("linear", "hslds"), default=None,
                   help="absorber isolators of the Exudyn model (default: the vehicle file's)")
    p.add_argument("--json", action="store_true", help="print the modes as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..linear.modal import format_mode_table, modes_to_json
    from ..vehicle.definition import Vehicle

    vehicle = Vehicle.load(args.model)
    if args.no_absorber:
        vehicle = vehicle.without_absorber()
    if args.engine == "exudyn":
        from ..mbs.analysis import exudyn_modes

        modes = exudyn_modes(vehicle, isolator=args.isolator or (
            vehicle.absorber.isolator if vehicle.absorber else "linear"))
    else:
        from ..studies.linear import linear_modes

        modes = linear_modes(vehicle)
    if args.json:
        print_json(modes_to_json(modes))
    else:
        print(format_mode_table(modes, f"{vehicle.name} ({args.engine} model"
                                       f"{', no absorber' if args.no_absorber else ''})"))
    return 0
