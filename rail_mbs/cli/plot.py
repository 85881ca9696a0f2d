"""``rail-mbs plot``: saved runs of ``rail-mbs simulate`` drawn over each other.

Each DIR is a run folder (``history.npz`` read by :func:`rail_mbs.mbs.simulation.load_simulation`).
Writes ``OUT/psd.png`` (Welch PSDs of the five car-body outputs), ``OUT/time_history.png``
(car-body centre acceleration and isolator travel after the run-in), ``OUT/ride.png`` (Sperling
W_z and N_MV,z per point) and ``OUT/ride.csv`` (the same indices, one row per run and point);
each run is labelled by its vehicle and scenario.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import InputError
from ..io import interrupts_deferred, save_figure, write_text
from ..mbs.plots import distinct_labels, plot_channels, plot_runs
from ..mbs.simulation import load_simulation
from ..vehicle.outputs import POINTS
from ._common import positive_float, print_json, result_folder

def name_list(text: str) -> list[str]:
    """Comma-separated channel names, at least one."""
    names = [part.strip() for part in text.split(",") if part.strip()]
    if not names:
        raise argparse.ArgumentTypeError(f"'{text}' holds no channel name")
    return names


RIDE_CSV_HEADER = ("run", "point", "sperling", "sperling_cubic", "wb_rms_m_s2", "nmv_z")


def register(sub) -> None:
    p = sub.add_parser("plot", help="overlay saved simulate runs (PSDs, time histories, ride)",
                       description="Draw one or several run folders written by `rail-mbs "
                                   "simulate` over each other: OUT/psd.png, "
                                   "OUT/time_history.png, OUT/ride.png and OUT/ride.csv "
                                   "(ride indices per run and point). Curves are labelled by "
                                   "vehicle and scenario.")
    p.add_argument("runs", nargs="+", metavar="DIR", help="run folders of rail-mbs simulate")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--label", action="append", default=None, metavar="TEXT",
                   help="legend entry of a run, once per DIR in order (default: vehicle and "
                        "scenario)")
    p.add_argument("--t-max", type=positive_float, default=10.0, metavar="S",
                   help="seconds of time history drawn after the run-in (default 10)")
    p.add_argument("--channels", type=name_list, default=None, metavar="NAME[,NAME...]",
                   help="recorded channels to overlay in OUT/time_history.png, one panel each "
                        "(names as in the run's history.npz, e.g. car_body_acc_centre,"
                        "absorber_acc_z; default: car body centre acceleration and front "
                        "isolator travel)")
    p.add_argument("--json", action="store_true", help="print the ride table as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from pathlib import Path


    if args.label is not None and len(args.label) != len(args.runs):
        raise InputError(f"--label given {len(args.label)} times for {len(args.runs)} run "
                         "folders: give one per DIR, in order")
    inside = [d for d in args.runs if Path(d).resolve() == Path(args.out).resolve()]
    if inside:   # the figures would replace the run they are drawn from
        raise InputError(f"--out {args.out} is the run folder {inside[0]}: a folder holds one "
                         "command's result; give plot another output folder")
    results = [load_simulation(d) for d in args.runs]
    labels = args.label or distinct_labels(results)
    out = Path(args.out)
    rows = []
    for run_dir, result, label in zip(args.runs, results, labels):
        try:   # an index the record is too short for: NaN here, named below
            ride = result.ride(missing_ok=True)
        except InputError as exc:
            raise InputError(f"{run_dir}: {exc}") from None
        missing = result.ride_missing(ride)
        if missing:
            print(f"{run_dir}: not computed: {', '.join(missing)} "
                  f"({next(iter(missing.values()))})", file=sys.stderr)
        for point in POINTS:
            r = ride[point]
            rows.append({"run": label, "folder": str(run_dir), "point": point,
                         "sperling": r.sperling, "sperling_cubic": r.sperling_lines,
                         "wb_rms_m_s2": r.wb_rms, "nmv_z": r.nmv_z})
    figures = plot_runs(results, labels, t_max=args.t_max)
    if args.channels:
        figures["time_history"] = plot_channels(results, labels, args.channels,
                                                t_max=args.t_max)
    lines = [",".join(RIDE_CSV_HEADER)]
    for row in rows:
        run_name = '"' + row["run"].replace('"', '""') + '"'
        lines.append(",".join([run_name, row["point"]] + [f"{row[k]:.10g}"
                                                          for k in RIDE_CSV_HEADER[2:]]))
    with result_folder(out, "plot", "ride.csv") as folder, \
            interrupts_deferred(f"interrupted; {out} holds the figures whole"):
        for name, fig in figures.items():
            save_figure(fig, folder.path(f"{name}.png"))
        write_text(folder.path("ride.csv"), "\n".join(lines) + "\n")
        folder.commit()
    if args.json:
        print_json({"runs": [{"label": label, "folder": str(d)}
                             for d, label in zip(args.runs, labels)], "ride": rows})
        return 0
    width = max(len(label) for label in labels)
    print(f"{'run':<{width}}  {'point':<8}  {'W_z':>6}  {'W_z cubic':>9}  {'N_MV,z':>7}")
    for row in rows:
        print(f"{row['run']:<{width}}  {row['point']:<8}  {row['sperling']:6.3f}  "
              f"{row['sperling_cubic']:9.3f}  {row['nmv_z']:7.3f}")
    print(f"wrote {', '.join(f'{n}.png' for n in figures)} and ride.csv in {out}")
    return 0
