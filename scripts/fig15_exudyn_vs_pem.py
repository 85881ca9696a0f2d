"""Fig. 15: car body acceleration PSD, Exudyn nonlinear model (HSLDS mounts, Welch) vs the
linear model (PEM), 350 km/h, german-high; band-RMS ratios in comparison JSON.

Usage: python scripts/fig15_exudyn_vs_pem.py [OUT_DIR]   (default out/figures; 300 s simulated)
"""
import sys

from rail_mbs.mbs.analysis import compare_with_pem
from rail_mbs.scenario import Scenario
from rail_mbs.io import save_figure, write_json
from rail_mbs.vehicle.definition import Vehicle

out = sys.argv[1] if len(sys.argv) > 1 else "out/figures"
comparison = compare_with_pem(Vehicle.load(), Scenario(speed_kmh=350.0, duration_s=300.0),
                              isolator="hslds", quiet=False)
write_json(f"{out}/fig15_exudyn_vs_pem.json", comparison.to_json())
print(save_figure(comparison.plot(), f"{out}/fig15_exudyn_vs_pem.png"))
