"""Benchmark of the track module: synthesis, vectorised and scalar wheel-input evaluation.

Usage: python scripts/benchmark_track.py [--repeat N] (writes its section of docs/performance.md)

Prints a table: synthesis of a 50 km german-high profile at dx = 0.05 m (1e6 points, z and the
exact slope), WheelInputs.evaluate for 1e6 time points (4 wheelsets, z and zdot), and the cost
of one WheelInputs.evaluate_scalar call (the per-step call of the Exudyn model).
"""
import argparse
import platform
import time

import numpy as np
from perfdoc import performance_section

from rail_mbs.track.spectra import load_spectrum
from rail_mbs.track.profile import WheelInputs, synthesize_profile

WHEELS_M = [8.9 + 1.25, 8.9 - 1.25, -8.9 + 1.25, -8.9 - 1.25]   # docs/theory.md §1, front to back


def best_of(repeat, func):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="repetitions (best time is shown)")
    args = parser.parse_args()
    if args.repeat < 1:
        parser.error(f"--repeat must be >= 1, got {args.repeat}")

    spectrum = load_spectrum("german-high")
    synthesize_profile(spectrum, 1000.0, dx_m=0.05)                      # warm-up (FFT plans)
    t_synth = best_of(args.repeat, lambda: synthesize_profile(spectrum, 50_000.0, dx_m=0.05, seed=1))
    profile = synthesize_profile(spectrum, 50_000.0, dx_m=0.05, seed=1)

    inputs = WheelInputs(profile, WHEELS_M, speed_m_s=350 / 3.6)
    t = np.linspace(0.0, inputs.duration_s, 1_000_000)
    t_vector = best_of(args.repeat, lambda: inputs.evaluate(t))

    times = (t[:200_000] + 1e-7).tolist()          # distinct times: no cache hits

    def scalar_loop():
        for ti in times:
            inputs.evaluate_scalar(ti)

    t_scalar = best_of(args.repeat, scalar_loop) / len(times)

    def cached_loop():
        for ti in times[:1000]:
            for _ in range(4):
                inputs.evaluate_scalar(ti)

    t_cached = best_of(args.repeat, cached_loop) / 4000

    print(f"rail_mbs track benchmark (Python {platform.python_version()}, NumPy {np.__version__}, "
          f"{platform.machine()}), best of {args.repeat}")
    print(f"{'task':<58} {'time':>12}")
    print(f"{'synthesise 50 km at dx 0.05 m (%d points, z + slope)' % profile.n_points:<58} "
          f"{t_synth * 1e3:>9.1f} ms")
    print(f"{'WheelInputs.evaluate, 1e6 times x 4 wheelsets (z, zdot)':<58} "
          f"{t_vector * 1e3:>9.1f} ms")
    print(f"{'WheelInputs.evaluate_scalar, one call (4 wheelsets)':<58} {t_scalar * 1e6:>9.2f} us")
    print(f"{'WheelInputs.evaluate_scalar, repeated time (cache hit)':<58} {t_cached * 1e6:>9.2f} us")


if __name__ == "__main__":
    with performance_section(__file__, "Track: synthesis and wheel inputs"):
        main()
