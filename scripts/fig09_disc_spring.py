"""Fig. 9 — disc-spring force and stiffness curves for several h0/t (docs/theory.md §6).

Usage: python scripts/fig09_disc_spring.py [OUT_DIR]   (default out/figures)
"""

import sys
from pathlib import Path

from rail_mbs.io import save_figure
from rail_mbs.isolator.plots import plot_fig9

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/figures")
    print(save_figure(plot_fig9(), out / "fig09_disc_spring.png"))
