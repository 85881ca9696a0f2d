"""``rail-mbs sweep SWEEP.toml --out DIR``: run a parameter sweep on a process pool or Dask."""

from __future__ import annotations

import sys
from ..errors import InputError
from ..io import save_figure
from ..sweep.engines import ignored_keys
from ..sweep.run import (SweepInterrupted, available_cpus, check_x_key, load_sweep,
                         plot_sweep, run_sweep)


def register(sub) -> None:
    p = sub.add_parser(
        "sweep", help="run a parameter sweep (grid or case list) on local cores or a Dask cluster",
        description="Run every case of a sweep file (engine, model, metrics, [base], [grid] "
                    "and/or [[cases]]) and write DIR/results.csv (one row per case, a column per "
                    "varied key and per metric, and the status), DIR/cases/<key>.json per case "
                    "(re-running skips finished cases) and DIR/sweep.png for 1-D and 2-D sweeps. "
                    "Exit status: 0 all cases ok, 1 some failed (recorded in results.csv), 2 a "
                    "bad sweep file, 130 interrupted (finished cases kept). See rail_mbs.sweep.run "
                    "and docs/scaling-out.md.")
    p.add_argument("sweep_file", metavar="SWEEP.toml", help="the sweep definition")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    add_executor_args(p, "the cases")
    p.add_argument("--keep-failed", action="store_true",
                   help="do not re-run cases recorded as failed (default: retry them)")
    p.add_argument("--fresh", action="store_true",
                   help="ignore finished cases in DIR/cases and run every case again (after a "
                        "code change; the case key holds the parameters, the model file and the "
                        "rail_mbs version, not the code)")
    p.add_argument("--no-plot", action="store_true", help="do not write sweep.png")
    p.add_argument("--x", default=None, metavar="KEY",
                   help="x axis of sweep.png: a numeric grid key (default: the first numeric "
                        "grid key)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.set_defaults(func=run)


def add_executor_args(p, what: str) -> None:
    """``--workers N`` or ``--dask ADDRESS``: where ``what`` run (also ``rail-mbs reproduce``)."""
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, metavar="N",
                       help=f"local worker processes for {what} (default: the number of CPUs; "
                            f"1 runs in this process)")
    where.add_argument("--dask", default=None, metavar="ADDRESS",
                       help=f"run {what} on the Dask scheduler at ADDRESS (e.g. "
                            f"tcp://10.0.0.5:8786); needs pip install \"rail-mbs[cluster]\"")


def check_workers(args) -> None:
    """``--workers`` below 1 or an empty ``--out``: an input error before anything runs; more
    workers than CPUs: a note (they are capped at the CPUs, see ``open_executor``)."""

    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers {args.workers}: must be at least 1")
    if not str(args.out).strip():
        raise InputError("--out '': give the name of the output folder")
    cpus = available_cpus()
    if args.workers is not None and args.workers > cpus and not args.quiet:
        print(f"rail-mbs {args.command}: note: --workers {args.workers}: this machine has {cpus} "
              f"CPUs; running {cpus} worker{'s' if cpus > 1 else ''}", file=sys.stderr)


def run(args) -> int:

    check_workers(args)
    sweep = load_sweep(args.sweep_file)
    if args.x is not None:
        check_x_key(sweep, args.x)   # before any case runs
    n_cases = len(sweep.expand())
    say = (lambda text: None) if args.quiet else (lambda text: print(text, file=sys.stderr))
    ignored = _ignored_keys(sweep)
    if ignored:
        say(f"sweep: note: {', '.join(ignored)} {'has' if len(ignored) == 1 else 'have'} no "
            f"effect on the {sweep.engine} engine (kept in the case keys and columns)")
    try:
        result = run_sweep(sweep, args.out, workers=args.workers, dask_address=args.dask,
                           retry_failed=not args.keep_failed, fresh=args.fresh,
                           progress=not args.quiet, plot=not args.no_plot and args.x is None)
        if args.x is not None and not args.no_plot and result.n_finished \
                and len(sweep.shape()) in (1, 2):
            from pathlib import Path


            save_figure(plot_sweep(result, x_key=args.x), Path(args.out) / "sweep.png")
    except SweepInterrupted as stop:
        r = stop.result
        print(f"rail-mbs sweep: {stop.how}: {r.n_finished} of {n_cases} cases finished and "
              f"kept in {args.out}/cases; results.csv holds them. Run the same command again "
              f"to finish the rest.", file=sys.stderr)
        return 130
    say(f"sweep: {n_cases} cases ({result.n_cached} already done, {result.n_run} run"
        f"{' on ' + result.executor if result.n_run else ''}), {result.n_failed} failed, "
        f"{result.wall_time_s:.1f} s -> {args.out}/results.csv")
    return 1 if result.n_failed else 0


def _ignored_keys(sweep):

    keys = set(sweep.base) | set(sweep.grid) | {k for c in sweep.cases for k in c}
    return [k for k in ignored_keys(sweep.engine) if k in keys]
