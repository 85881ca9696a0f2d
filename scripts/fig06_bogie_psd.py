"""Fig. 6: acceleration PSD above the leading and trailing bogie at 350 km/h."""
import sys

from rail_mbs.io import save_figure
from rail_mbs.studies.linear import plot_fig6

out = sys.argv[1] if len(sys.argv) > 1 else "out/figures"
print(save_figure(plot_fig6(speed_kmh=350.0), f"{out}/fig06_bogie_psd.png"))
