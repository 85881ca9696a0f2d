"""Fig. 12 — HSLDS isolator tangent stiffness about equilibrium, k_a,opt and working range.

Usage: python scripts/fig12_isolator_stiffness.py [OUT_DIR]   (default out/figures)
"""

import sys
from pathlib import Path

from rail_mbs.io import save_figure
from rail_mbs.isolator.plots import plot_fig12

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/figures")
    print(save_figure(plot_fig12(), out / "fig12_isolator_stiffness.png"))
