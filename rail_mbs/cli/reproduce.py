"""``rail-mbs reproduce``: every study of docs/theory.md §8 (and beyond) into one report."""

from __future__ import annotations

import shlex
import sys

from ..report.build import reproduce
from ._common import speed_list
from .sweep import add_executor_args, check_workers


def register(sub) -> None:
    p = sub.add_parser(
        "reproduce", help="run every study of the paper (and beyond) into one report",
        description="Reproduce the study: every docs/theory.md §8 item (Fig. 2, Table 2/3, Fig. 4-9, 12, "
                    "13, 15, Table 3, Fig. 16) and the beyond-the-paper studies (amplitude, "
                    "Fig. 16 on the nonlinear model, absorber optimisation, Monte Carlo over "
                    "track seeds). Writes DIR/*.png, DIR/report.md, a self-contained "
                    "DIR/report.html and DIR/results.json. Exit status 1 if an item failed.")
    p.add_argument("--model", default=None, metavar="NAME|PATH",
                   help="vehicle definition (name in models/ or path to a .toml; default "
                        "crh-trailer, the paper's): every item runs on it, the HSLDS mounts "
                        "designed for it, the sweeps around its own values; the paper's "
                        "published numbers stand beside ours only for a vehicle with the "
                        "paper's content")
    p.add_argument("--out", default="out/report", metavar="DIR",
                   help="output folder (default out/report)")
    p.add_argument("--quick", action="store_true",
                   help="short records and fewer cases (about a minute on 2 cores)")
    add_executor_args(p, "the sweep-based items")
    p.add_argument("--resume", action="store_true",
                   help="reuse the finished sweep cases of an earlier run in DIR/sweeps")
    p.add_argument("--speeds", type=speed_list, default=None, metavar="KMH,...",
                   help="comma-separated speeds in km/h for the items that sweep the ride over "
                        "speed (Fig. 7, absorber optimisation, layout, joint mount tuning); "
                        "default each item's own (Fig. 7: 200-400 km/h)")
    p.add_argument("--only", default=None, metavar="ITEM[,ITEM...]",
                   help="run only these items (keys: fig02, table2, fig04, ..., monte_carlo)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=run)


def _command(args) -> str:
    """The command line of this run (for the report's provenance), rebuilt from ``args``."""
    words = ["rail-mbs", "reproduce", "--out", str(args.out)]
    words += ["--quick"] * args.quick + ["--resume"] * args.resume
    for option, value in (("--model", args.model), ("--workers", args.workers),
                          ("--dask", args.dask), ("--only", args.only),
                          ("--speeds", ",".join(f"{v:g}" for v in args.speeds or ()) or None)):
        if value is not None:
            words += [option, str(value)]
    return shlex.join(words)


def run(args) -> int:

    check_workers(args)
    try:
        report = reproduce(args.out, quick=args.quick, workers=args.workers,
                           dask_address=args.dask, resume=args.resume, only=args.only,
                           progress=not args.quiet, command=_command(args), model=args.model,
                           speeds_kmh=args.speeds)
    except KeyboardInterrupt:
        print(f"rail-mbs reproduce: interrupted; {args.out}/report.md holds what finished. Run "
              f"the same command with --resume to reuse the finished sweep cases.",
              file=sys.stderr)
        return 130
    bad = [o for o in report.outcomes if o.status not in ("ok", "skipped")]
    if not args.quiet:
        skipped = sum(o.status == "skipped" for o in report.outcomes)
        aside = f", {skipped} skipped (not for this vehicle)" if skipped else ""
        print(f"reproduce: {len(report.outcomes) - len(bad) - skipped} of "
              f"{len(report.outcomes)} items ok{aside} in {report.wall_time_s:.1f} s -> "
              f"{args.out}/report.html, report.md, results.json", file=sys.stderr)
        for o in report.outcomes:
            if o.status != "ok":
                print(f"reproduce: {o.key}: {o.status}: {o.error}", file=sys.stderr)
    return report.status
