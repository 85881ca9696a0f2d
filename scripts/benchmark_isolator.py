"""Benchmark: the HSLDS isolator design, from a frequency and from a stiffness, side by side.

Usage: python scripts/benchmark_isolator.py [--repeat N] (writes its section of
docs/performance.md)

Times ``design_isolator`` for the paper's absorber (6 t on 4 mounts) asked for a suspension
frequency (0.63 Hz and 1 Hz) and for a stiffness per mount (23.5 kN/m, with a 30 mm working
range), interleaved, best and median of N. Target: each design under 1 s.
"""
import argparse
import statistics
import time

from perfdoc import performance_section
from rail_mbs.isolator.design import design_isolator

REQUESTS = {
    "frequency 0.63 Hz": dict(frequency_hz=0.63),
    "frequency 1.0 Hz": dict(frequency_hz=1.0),
    "stiffness 23500 N/m, working range 30 mm": dict(target_stiffness_n_per_m=23500.0,
                                                     working_range_m=0.03),
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    times = {name: [] for name in REQUESTS}
    for _ in range(args.repeat):        # interleaved: every request sees the same load
        for name, request in REQUESTS.items():
            start = time.perf_counter()
            design_isolator(6000.0, 4, **request)
            times[name].append(time.perf_counter() - start)
    print(f"design_isolator(6000 kg, 4 mounts, ...), {args.repeat} times each, interleaved")
    print(f"{'request':<42} {'best':>8} {'median':>8}")
    for name, t in times.items():
        print(f"{name:<42} {min(t):7.3f}s {statistics.median(t):7.3f}s")
    worst = max(statistics.median(t) for t in times.values())
    print(f"{'PASS' if worst < 1.0 else 'MISS'}  every design under 1 s (slowest median "
          f"{worst:.3f} s)")


if __name__ == "__main__":
    with performance_section(__file__, "Isolator design"):
        main()
