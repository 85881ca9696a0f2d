"""Beyond the paper: the HSLDS vehicle with the irregularity scaled x0.5, x1, x2, x4 against the
same vehicle with linear isolators - isolator deflection vs working range, PSD change.

Usage: python scripts/amplitude_study.py [OUT_DIR]   (default out/figures; 8 runs of 200 s)
"""
import sys

from rail_mbs.studies.amplitude import amplitude_study
from rail_mbs.io import save_figure, write_json

out = sys.argv[1] if len(sys.argv) > 1 else "out/figures"
study = amplitude_study(scales=(0.5, 1.0, 2.0, 4.0), speed_kmh=350.0, duration_s=200.0)
doc = study.to_json()
write_json(f"{out}/amplitude_study.json", doc)
print(f"{'scale':>6} {'|u-u_eq| max (mm)':>18} {'of working range':>17} "
      f"{'centre RMS HSLDS/linear 0.3-3 Hz':>33}")
for s, a, used, r in zip(doc["scales"], doc["isolator_amplitude_m"], doc["working_range_used"],
                         doc["ratio_hslds_over_linear"]["centre"]["0.3-3 Hz"]):
    print(f"{s:6g} {1e3 * a:18.2f} {used:17.2f} {r:33.4f}")
print(save_figure(study.plot(), f"{out}/amplitude_study.png"))
