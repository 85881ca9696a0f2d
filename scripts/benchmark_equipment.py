"""Benchmark: the linear engine on the three-unit car against the one-unit car, side by side.

The ride workload of one vehicle: PEM PSDs of the car body outputs at 5 speeds on the default
grid (one batched receptance) and the Sperling index at three points; rigid and flexible car
bodies. The runs alternate (one-unit, three-unit, ...) and each keeps its best time, so both
see the same machine load; the ratio is what is compared (target: three units within 1.5x of
one). Then the per-unit outputs (support travel and forces, unit_psd_speeds: one receptance for
all speeds, as the ride command computes them).
Usage: python scripts/benchmark_equipment.py (writes its section of docs/performance.md)
"""

import time

from perfdoc import performance_section

from rail_mbs.linear.equipment import unit_psd_speeds
from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import pem_psd_speeds
from rail_mbs.ride.indices import sperling_from_psd
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import Vehicle
from rail_mbs.vehicle.outputs import POINTS

SPEEDS = (200.0, 250.0, 300.0, 350.0, 400.0)
PAIRS = (("rigid", "crh-trailer", "crh-trailer-3-equipment"),
         ("flexible", "crh-trailer-flexible", "crh-trailer-flexible-3-equipment"))
REPEAT = 15


def ride(vehicle, spectrum):
    """Model, PSDs at every speed, Sperling at the three points: what `ride` does per vehicle."""
    model = LinearModel.from_vehicle(vehicle)
    return [[sperling_from_psd(r.f_hz, r[p]) for p in POINTS]
            for r in pem_psd_speeds(model, spectrum, SPEEDS)]


def units(vehicle, spectrum):
    return unit_psd_speeds(LinearModel.from_vehicle(vehicle), spectrum, SPEEDS)


def side_by_side(fn, a, b, spectrum):
    """Best wall time of fn on a and on b, the runs alternating."""
    best = [float("inf"), float("inf")]
    for _ in range(REPEAT):
        for i, vehicle in enumerate((a, b)):
            t = time.perf_counter()
            fn(vehicle, spectrum)
            best[i] = min(best[i], time.perf_counter() - t)
    return best


def main():
    spectrum = load_spectrum("german-high")
    print(f"PEM at {len(SPEEDS)} speeds on the default grid + Sperling at 3 points, best of "
          f"{REPEAT}, alternating")
    print("| car body | one unit (s) | three units (s) | three / one | target <= 1.5x |\n"
          "|---|---|---|---|---|")
    for body, one, three in PAIRS:
        t1, t3 = side_by_side(ride, Vehicle.load(one), Vehicle.load(three), spectrum)
        print(f"| {body} | {t1:.4f} | {t3:.4f} | {t3 / t1:.2f}x | "
              f"{'met' if t3 <= 1.5 * t1 else 'NOT met'} |")
    print("\nper-unit outputs (unit_psd_speeds: accelerations, support travel and forces) at "
          "the same speeds (7 quantities per unit: three units compute three times the outputs)")
    print("| car body | one unit (s) | three units (s) | three / one |\n|---|---|---|---|")
    for body, one, three in PAIRS:
        t1, t3 = side_by_side(units, Vehicle.load(one), Vehicle.load(three), spectrum)
        print(f"| {body} | {t1:.4f} | {t3:.4f} | {t3 / t1:.2f}x |")


if __name__ == "__main__":
    with performance_section(__file__, "Equipment: three units against one (linear engine)"):
        main()
