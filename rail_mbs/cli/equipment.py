"""``rail-mbs equipment optimise``: several units' mounts tuned together (linear model)."""

from __future__ import annotations

import sys
from pathlib import Path

from ..io import save_figure, write_text
from ..progress import Progress
from ..studies.mount_optimisation import MountLimits, OptimisationFailed, optimise_mounts, \
    write_vehicle_file
from ..track.spectra import load_spectrum
from ..vehicle.definition import Vehicle
from ._common import (
    add_spectrum_arg, bounded_float, non_negative_int, positive_float, print_json, speed_list,
)


def register(sub) -> None:
    parser = sub.add_parser("equipment", help="under-frame equipment units: tune mounts together",
                            description="Under-frame equipment units of the equipment list.")
    commands = parser.add_subparsers(dest="equipment_command", metavar="SUBCOMMAND")
    commands.required = True
    p = commands.add_parser(
        "optimise", help="stiffness, damping (and positions) of several units against the "
                         "worst point's W_z",
        description="Tune the mounts of the chosen units together: stiffness and damping per "
                    "support (and with --positions each unit's position) minimising the "
                    "largest Sperling index W_z (RMS route, units' harmonic lines included) "
                    "over the car-body centre, leading and trailing points and the speeds, "
                    "linear model. Limits: static sag m g/(2k) <= --max-sag; 3 sigma support "
                    "travel (PEM plus the lines) <= each unit's working_range. Derivative-free "
                    "bounded search (Nelder-Mead with bounds). Writes DIR/<vehicle>-optimised."
                    "toml, DIR/optimise.md (before/after) and DIR/optimise_convergence.png. "
                    "Exit 1 when the search does not converge or ends outside a limit (no "
                    "vehicle file then).")
    p.add_argument("--model", default="crh-trailer-3-equipment", metavar="NAME|PATH",
                   help="vehicle definition (default crh-trailer-3-equipment)")
    p.add_argument("--units", required=True, metavar="A,B,...",
                   help="comma-separated names of the units to tune")
    p.add_argument("--speeds", type=speed_list, default="250,300,350", metavar="KMH,...",
                   help="speeds in km/h of the worst-case objective (default 250,300,350)")
    p.add_argument("--positions", action="store_true",
                   help="also move each unit within --position-range of its position (both "
                        "supports on the car body)")
    p.add_argument("--position-range", type=positive_float, default=1.0, metavar="M",
                   help="how far a unit may move either way with --positions, m (default 1)")
    p.add_argument("--max-sag", type=positive_float, default=0.05, metavar="M",
                   help="largest static sag m g/(2 k) of a unit on its mounts, m (default 0.05)")
    p.add_argument("--stiffness-factor", type=bounded_float(1.01, 100.0, ""), default=4.0,
                   metavar="F", help="search k within the file's value / F ... x F (default 4)")
    p.add_argument("--max-evaluations", type=non_negative_int, default=400, metavar="N",
                   help="objective evaluations at most (default 400)")
    add_spectrum_arg(p)
    p.add_argument("--out", default=".", metavar="DIR", help="output directory (default .)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run_optimise)


def run_optimise(args) -> int:
    vehicle = Vehicle.load(args.model)
    units = [u.strip() for u in args.units.split(",") if u.strip()]
    limits = MountLimits(max_sag_m=args.max_sag, stiffness_factor=args.stiffness_factor,
                         position_range_m=args.position_range)
    out = Path(args.out)
    spectrum = load_spectrum(args.spectrum)
    with Progress(args.max_evaluations, "equipment optimise") as bar:
        try:
            result = optimise_mounts(vehicle, spectrum, units, args.speeds,
                                     positions=args.positions, limits=limits,
                                     max_evaluations=args.max_evaluations,
                                     progress=bar.update)
            failure = None
        except OptimisationFailed as exc:
            result, failure = exc.result, exc
    files = [out / "optimise.md", out / "optimise_convergence.png"]
    if result is not None:
        write_text(files[0], f"# {vehicle.name}: {', '.join(units)} ({result.status})\n\n"
                             + result.table_markdown() + "\n")
        save_figure(result.plot_convergence(), files[1])
    if failure is None:
        path = out / f"{Path(str(vehicle.path or vehicle.name)).stem}-optimised.toml"
        note = (f"{vehicle.name} with the mounts of {', '.join(units)} optimised by rail-mbs "
                f"equipment optimise: worst W_z {result.before.worst_sperling:.4f} -> "
                f"{result.after.worst_sperling:.4f} over {args.speeds} km/h, {args.spectrum}")
        write_text(path, write_vehicle_file(Path(vehicle.path).read_text(), result.vehicle,
                                            units, note))
        Vehicle.load(path)         # the file written reads back (its rules hold)
        files.insert(0, path)
    if args.json:
        doc = result.to_json() if result is not None else {"status": "failed"}
        doc["files"] = [str(f) for f in files]
        if failure is not None:
            doc["error"] = str(failure)
        print_json(doc)
    elif result is not None:
        print(result.table_markdown())
        print(f"{result.status}: {result.nfev} evaluations ({result.message}); wrote "
              + ", ".join(str(f) for f in files))
    if failure is not None:
        print(f"rail-mbs equipment optimise: error: {failure}", file=sys.stderr)
        return 1
    return 0
