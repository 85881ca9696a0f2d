"""Fig. 8: bounce PSD for several mass ratios, pitch PSD for several inertia ratios (re-tuned)."""
import sys

from rail_mbs.io import save_figure
from rail_mbs.studies.linear import plot_fig8

out = sys.argv[1] if len(sys.argv) > 1 else "out/figures"
print(save_figure(plot_fig8(speed_kmh=350.0), f"{out}/fig08_mass_ratio.png"))
