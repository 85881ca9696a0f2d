"""Absorber optimisation: k_e, c_e and the pitch support half-span l_e minimising the worst
Sperling index over 200-400 km/h (linear model, scipy.optimize), beside the paper's design and
the fixed-point re-tune.

Usage: python scripts/optimise_absorber.py [OUT_DIR]   (default out/figures)
"""

import sys
from pathlib import Path

from rail_mbs.io import save_figure, write_json
from rail_mbs.studies import optimise_absorber


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0]) if argv else Path("out/figures")
    result = optimise_absorber()
    print(result.table_markdown())
    print(f"{result.nfev} evaluations, {result.wall_time_s:.1f} s: {result.message}")
    write_json(out / "absorber_optimisation.json", result.to_json())
    print(save_figure(result.plot(), out / "absorber_optimisation.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
