"""Benchmark: what a lumped track under the wheelsets costs (docs/theory.md §11).

The wheelset run (bodies on Hertzian contacts, 0.25 ms, german-high at 300 km/h) on the rigid
track against the same run on the lumped p2-reference track (a track mass on a spring and
damper under each wheelset: 4 more coordinates and 4 more spring-dampers), interleaved so that
a change of machine load hits both alike; best of REPEATS. Prints the integration CPU time per
simulated second, simulated s per wall s, Newton iterations per step and the ratio lumped /
rigid (target: at most 1.3). Usage: python scripts/benchmark_track_structure.py [DURATION_S]
(default 20); writes its section of docs/performance.md.
"""
import sys

from perfdoc import best_of_interleaved, performance_section

from rail_mbs.mbs.simulation import simulate
from rail_mbs.scenario import Scenario

REPEATS = 3
duration = float(sys.argv[1]) if len(sys.argv) > 1 else 20.0
variants = {track: Scenario(speed_kmh=300.0, duration_s=duration, seed=0, wheelsets=True,
                            track_structure=track) for track in ("rigid", "p2-reference")}

with performance_section(__file__, "Lumped track under the wheelsets: cost against the rigid "
                         "track", notes="target: lumped / rigid CPU time at most 1.3"):
    best = best_of_interleaved({name: (lambda sc=sc: simulate(scenario=sc, isolator="linear"))
                                for name, sc in variants.items()}, REPEATS)
    print(f"{duration:g} s at 300 km/h, german-high, wheelsets, dt 0.25 ms, linear isolators; "
          f"best of {REPEATS}")
    print("| track | CPU s per simulated s | simulated s per wall s | Newton it. per step |")
    print("|---|---|---|---|")
    for name, (result, cpu) in best.items():
        print(f"| {name} | {cpu / result.simulated_time_s:.3f} | {result.real_time_factor:.2f} | "
              f"{result.newton_iterations / max(result.steps, 1):.2f} |")
    ratio = best["p2-reference"][1] / best["rigid"][1]
    print(f"\nlumped / rigid CPU time: {ratio:.2f} (target <= 1.3)")
