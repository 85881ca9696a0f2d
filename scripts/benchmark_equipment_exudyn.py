"""Benchmark of the Exudyn model with several equipment units: three HSLDS units against one.

Usage: python scripts/benchmark_equipment_exudyn.py [--duration S] [--repeat N]
(writes its section of docs/performance.md)

Side by side in one run, alternating, the same track (german-high, 300 km/h, seed 1, 1 ms
steps): the crh-trailer car with its one absorber on HSLDS mounts, and the three-unit car
(models/crh-trailer-3-equipment.toml) with every unit on HSLDS mounts. The converters' mounts
are set to 5 Hz with a 5 mm working range for this run (the shipped 8 Hz rubber mounts with a
3 mm range have no HSLDS design). Prints the integration wall time per simulated second of
each (best of N) and their ratio; the target is at most 1.5.
"""
import argparse
import math

from perfdoc import performance_section

from rail_mbs.mbs.simulation import simulate
from rail_mbs.scenario import Scenario
from rail_mbs.vehicle.definition import Vehicle

TARGET_RATIO = 1.5


def three_hslds_units() -> Vehicle:
    """The three-unit car with converter mounts an HSLDS design exists for (5 Hz, 5 mm)."""
    overrides = {}
    for unit in ("converter_front", "converter_rear"):
        overrides[f"equipment.{unit}.stiffness_per_support"] = 2400.0 * (2 * math.pi * 5) ** 2 / 2
        overrides[f"equipment.{unit}.working_range"] = 0.005
    return Vehicle.load("crh-trailer-3-equipment").with_overrides(overrides)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="simulated s per run")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each (best is shown)")
    args = parser.parse_args()
    if args.repeat < 1 or args.duration <= 0:
        parser.error("--repeat must be >= 1 and --duration > 0")
    vehicles = {"one HSLDS unit (crh-trailer)": Vehicle.load("crh-trailer"),
                "three HSLDS units (crh-trailer-3-equipment)": three_hslds_units()}
    scenario = Scenario(speed_kmh=300.0, duration_s=args.duration, seed=1)
    best = {name: math.inf for name in vehicles}
    steps = {}
    for _ in range(args.repeat):   # alternating: both see the same machine load
        for name, vehicle in vehicles.items():
            result = simulate(vehicle, scenario, isolator="hslds")
            best[name] = min(best[name], result.integration_wall_time_s / result.simulated_time_s)
            steps[name] = (result.steps, len(result.supports), len(result.signals))
    print(f"Exudyn, HSLDS mounts on every unit, {args.duration:g} s at 300 km/h, 1 ms steps, "
          f"best of {args.repeat}")
    print(f"{'vehicle':<46} {'supports':>8} {'channels':>8} {'wall s per simulated s':>23}")
    for name in vehicles:
        print(f"{name:<46} {steps[name][1]:>8d} {steps[name][2]:>8d} {best[name]:>23.4f}")
    one, three = best.values()
    print(f"ratio three units / one unit: {three / one:.2f} (target <= {TARGET_RATIO:g})")


if __name__ == "__main__":
    with performance_section(__file__, "Exudyn: three HSLDS equipment units against one",
                             "The ratio is the cost of two more units (two bodies, four "
                             "supports with their compiled force laws, their sensors) on the "
                             "same run; the target is at most 1.5."):
        main()
