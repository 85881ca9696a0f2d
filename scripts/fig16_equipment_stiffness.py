"""Fig. 16: car body bounce PSD over the equipment mount stiffness (4 mounts), and the optimum.

The sweep uses the linear model (PEM); the criterion minimised is the car body bounce
acceleration RMS in 0.3-3 Hz; an Exudyn run with HSLDS mounts designed for the optimum checks
it (Welch/PEM ratio in the JSON).
Usage: python scripts/fig16_equipment_stiffness.py [OUT_DIR]   (default out/figures)
"""
import sys

from rail_mbs.studies import equipment_stiffness_study
from rail_mbs.io import save_figure, write_json

out = sys.argv[1] if len(sys.argv) > 1 else "out/figures"
study = equipment_stiffness_study("linear", mounts=4, criterion="bounce_rms", exudyn_check=True)
write_json(f"{out}/fig16_equipment_stiffness.json", study.to_json())
print(f"optimum mount stiffness {study.optimum_stiffness_n_per_m:.6g} N/m "
      f"(vehicle file {study.file_stiffness_n_per_m:.6g} N/m); criterion "
      f"{study.optimum_criterion:.5g} vs {study.file_criterion:.5g} (no absorber "
      f"{study.no_absorber_criterion:.5g})")
print(save_figure(study.plot(), f"{out}/fig16_equipment_stiffness.png"))
