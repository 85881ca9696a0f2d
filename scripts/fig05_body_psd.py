"""Fig. 5: car body bounce and pitch acceleration PSD at 350 km/h, with / without absorber."""
import sys

from rail_mbs.io import save_figure
from rail_mbs.studies.linear import plot_fig5

out = sys.argv[1] if len(sys.argv) > 1 else "out/figures"
print(save_figure(plot_fig5(speed_kmh=350.0), f"{out}/fig05_body_psd.png"))
