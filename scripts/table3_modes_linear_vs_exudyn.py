"""Table 3: modal frequencies and damping ratios, linear model vs Exudyn model (linearised at
its static equilibrium), without absorber, with linear isolators and with HSLDS mounts.

Usage: python scripts/table3_modes_linear_vs_exudyn.py [OUT_DIR]   (default out/figures)
"""
import sys

from rail_mbs.mbs.analysis import compare_modes, format_mode_comparison
from rail_mbs.io import write_json, write_text
from rail_mbs.vehicle.definition import Vehicle

out = sys.argv[1] if len(sys.argv) > 1 else "out/figures"
vehicle = Vehicle.load()
cases = {"no absorber": (vehicle.without_absorber(), "linear"),
         "absorber, linear isolators": (vehicle, "linear"),
         "absorber, HSLDS mounts": (vehicle, "hslds")}
tables = {name: compare_modes(v, iso) for name, (v, iso) in cases.items()}
text = "\n\n".join(format_mode_comparison(rows, name) for name, rows in tables.items())
write_json(f"{out}/table3_modes_linear_vs_exudyn.json", tables)
write_text(f"{out}/table3_modes_linear_vs_exudyn.txt", text + "\n")
print(text)
