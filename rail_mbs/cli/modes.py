"""``rail-mbs modes``: natural frequencies and damping of the vehicle's modes."""

from __future__ import annotations

from ..errors import InputError
from ..io import save_figure
from ..linear.modal import format_mode_table, linear_modes, linear_relaxations, modes_to_json
from ..linear.mode_shapes import plot_mode_shapes, shape_to_json
from ..mbs.analysis import exudyn_modes
from ..track.structure import RIGID, load_track_structure
from ..vehicle.definition import Vehicle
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
    p.add_argument("--wheelsets", action="store_true",
                   help="Exudyn engine: wheelsets as bodies on their Hertz contacts (linearised "
                        "at the static compression); their modes are listed too")
    p.add_argument("--track-structure", default="rigid", metavar="NAME|PATH",
                   help="Exudyn engine with --wheelsets: the track under the wheelsets, 'rigid' "
                        "(default), a name in models/tracks/ or a TOML path; a lumped track adds "
                        "the P2 mode (wheelset on the track) and the P1 mode")
    p.add_argument("--shapes", action="store_true",
                   help="add the mode shapes: per DOF, normalised by the DOF with the largest "
                        "kinetic-energy share, which reads 1 (a lighter body may move more); "
                        "table or JSON key 'shape', and DIR/modes.png (the deformed vehicle per "
                        "mode)")
    p.add_argument("--out", default=".", metavar="DIR",
                   help="where --shapes writes modes.png (default: the current directory)")
    p.add_argument("--json", action="store_true", help="print the modes as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    import sys
    from pathlib import Path


    vehicle = Vehicle.load(args.model)
    if args.no_absorber:
        vehicle = vehicle.without_absorber()
    if args.track_structure != RIGID and not args.wheelsets:
        raise InputError(f"--track-structure {args.track_structure}: a track structure carries "
                         "wheelset bodies; add --wheelsets")
    if args.wheelsets and args.engine != "exudyn":
        raise InputError("--wheelsets: wheelset bodies are in the Exudyn model only; add "
                         "--engine exudyn")
    if args.engine == "exudyn":
        track = load_track_structure(args.track_structure)
        modes = exudyn_modes(vehicle, isolator=args.isolator or (
            vehicle.absorber.isolator if vehicle.absorber else "linear"),
            wheelsets=args.wheelsets, track_structure=track)
    relaxation_list = []
    if args.engine != "exudyn":
        modes = linear_modes(vehicle)
        relaxation_list = linear_relaxations(vehicle)
    title = (f"{vehicle.name} ({args.engine} model"
             f"{', no absorber' if args.no_absorber else ''}"
             f"{', wheelsets' if args.wheelsets else ''}"
             f"{f', track {args.track_structure}' if args.track_structure != RIGID else ''})")
    if args.json:
        doc = modes_to_json(modes, relaxation_list)
        if args.shapes:
            ordered = sorted(modes, key=lambda m: m.frequency_hz)   # the document's order
            for entry, mode in zip(doc["modes"], ordered):
                entry["shape"] = shape_to_json(mode)
        print_json(doc)
    else:
        print(format_mode_table(modes, title, relaxation_list))
        if args.shapes:
            print("\nmode shapes (real part; m and rad per unit of the DOF with the largest "
                  "kinetic-energy share, which reads 1: a lighter body may move more)")
            dofs = list(modes[0].energy_shares) if modes else []
            print(f"{'mode':<40} " + " ".join(f"{d:>9}" for d in dofs))
            for mode in modes:
                shape = shape_to_json(mode)["shape_real"]
                print(f"{mode.name:<40} " + " ".join(f"{shape[d]:>9.4f}" for d in dofs))
    if args.shapes:
        path = Path(args.out) / "modes.png"
        save_figure(plot_mode_shapes(vehicle, modes, title), path)
        print(f"wrote {path}", file=sys.stderr)
    return 0
