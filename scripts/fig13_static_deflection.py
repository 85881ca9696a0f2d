"""Fig. 13 — static deflection, HSLDS vs linear isolator, 0.4–2 Hz (6 t absorber, 4 mounts).

Usage: python scripts/fig13_static_deflection.py [OUT_DIR]   (default out/figures)
"""

import sys
from pathlib import Path

from rail_mbs.io import save_figure
from rail_mbs.isolator.plots import plot_fig13

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/figures")
    print(save_figure(plot_fig13(), out / "fig13_static_deflection.png"))
