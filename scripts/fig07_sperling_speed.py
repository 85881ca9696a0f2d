"""Fig. 7: Sperling index at centre / above the bogies vs speed, with / without absorber."""
import sys

from rail_mbs.io import save_figure
from rail_mbs.studies.linear import plot_fig7, ride_vs_speed
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import Vehicle

out = sys.argv[1] if len(sys.argv) > 1 else "out/figures"
vehicle, spectrum = Vehicle.load(), load_spectrum("german-high")
with_, without = ride_vs_speed(vehicle, spectrum), ride_vs_speed(vehicle.without_absorber(), spectrum)
print(save_figure(plot_fig7(with_, without), f"{out}/fig07_sperling_speed.png"))
