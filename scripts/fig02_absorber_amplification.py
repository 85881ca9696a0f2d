"""Fig. 2: absorber acceleration amplification for ζ = 0, ∞ and the optimum (μ = 0.1).

Usage: python scripts/fig02_absorber_amplification.py [OUT_DIR]   (default out/figures)
"""

import sys
from pathlib import Path

from rail_mbs.absorber.plots import plot_fig2
from rail_mbs.io import save_figure

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/figures")
    print(save_figure(plot_fig2(mass_ratio=0.1), out / "fig02_absorber_amplification.png"))
