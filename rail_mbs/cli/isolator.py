"""``rail-mbs isolator design``: design an HSLDS absorber isolator (SPEC §6)."""

from __future__ import annotations

from ._common import integer, number, print_json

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
    design.add_argument("--mass", type=number, required=True, metavar="KG",
                        help="absorber (equipment) mass in kg, > 0")
    design.add_argument("--mounts", type=integer, required=True, metavar="N",
                        help="number of isolators sharing the absorber, >= 1")
    target = design.add_mutually_exclusive_group(required=True)
    target.add_argument("--frequency", type=number, metavar="HZ",
                        help="suspension (bounce) frequency in Hz, > 0")
    target.add_argument("--stiffness", type=number, metavar="N_PER_M",
                        help="target tangent stiffness per mount in N/m (instead of --frequency)")
    design.add_argument("--working-range", type=number, default=0.015, metavar="M",
                        help="required amplitude about equilibrium in m over which the tangent "
                             "stays within +-20 %% of the target (default 0.015)")
    design.add_argument("--json", action="store_true",
                        help="print the design as JSON (SI units) instead of a table")
    design.set_defaults(func=_design)


def _design(args) -> int:
    from ..isolator.design import design_isolator

    result = design_isolator(args.mass, args.mounts, frequency_hz=args.frequency,
                             target_stiffness_n_per_m=args.stiffness,
                             working_range_m=args.working_range)
    if args.json:
        print_json(result.to_json())
    else:
        print(result.format_table())
    return 0
