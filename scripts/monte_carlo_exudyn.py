"""Monte Carlo over track seeds: the Exudyn model (HSLDS isolators, 350 km/h) on 16 synthesised
tracks; mean and spread of the Welch PSD against the PEM PSD, and the band-RMS ratios.

Usage: python scripts/monte_carlo_exudyn.py [OUT_DIR] [--seeds N] [--duration S] [--workers N]
       [--dask ADDRESS]        (default out/figures; cases kept in OUT_DIR/sweeps, resumable)
"""

import argparse
import sys
from pathlib import Path

from rail_mbs.io import save_figure, write_json
from rail_mbs.studies import monte_carlo_study
from rail_mbs.sweep.run import open_executor


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out", nargs="?", default="out/figures")
    p.add_argument("--seeds", type=int, default=16)
    p.add_argument("--duration", type=float, default=120.0, help="simulated s per run")
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--dask", default=None, metavar="ADDRESS")
    args = p.parse_args(argv)
    out = Path(args.out)
    with open_executor(args.workers, args.dask) as executor:
        study = monte_carlo_study(seeds=range(1, args.seeds + 1), duration_s=args.duration,
                                  out_dir=out / "sweeps", executor=executor)
    print(study.table_markdown())
    write_json(out / "monte_carlo_exudyn.json", study.to_json())
    print(save_figure(study.plot(), out / "monte_carlo_exudyn.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
