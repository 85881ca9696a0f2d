"""Fig. 4: the track spectrum (german-high), spatial and temporal at 350 km/h."""
import sys

from rail_mbs.io import save_figure
from rail_mbs.track.check import plot_fig4

out = sys.argv[1] if len(sys.argv) > 1 else "out/figures"
print(save_figure(plot_fig4("german-high", speed_kmh=350.0), f"{out}/fig04_track_spectrum.png"))
