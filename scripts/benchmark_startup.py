"""Benchmark: start-up of a frequency-domain command as a whole process, side by side.

Usage: python scripts/benchmark_startup.py [--repeat N] (writes its section of docs/performance.md)

Runs, interleaved N times each, (a) ``python -c "import numpy, scipy.linalg"`` — the floor any
command of this package pays — and (b) ``rail-mbs ride --speeds 200,250,300,350,400 --json``
(the linear model, PEM, Sperling by three routes at three points, five speeds), and prints the
best and median wall times and their ratio. Target: (b) within 2x of (a).
"""
import argparse
import statistics
import subprocess
import sys
import time

from perfdoc import performance_section

BASELINE = [sys.executable, "-c", "import numpy, scipy.linalg"]
RIDE = [sys.executable, "-m", "rail_mbs", "ride", "--speeds", "200,250,300,350,400", "--json"]


def wall(cmd) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15)
    args = parser.parse_args()
    wall(BASELINE), wall(RIDE)            # warm the file cache
    base, ride = [], []
    for _ in range(args.repeat):          # interleaved: both see the same machine load
        base.append(wall(BASELINE))
        ride.append(wall(RIDE))
    print(f"{'process':48s} {'best':>8s} {'median':>8s}")
    floor = 'python -c "import numpy, scipy.linalg"'
    print(f"{floor:48s} {min(base):7.3f}s "
          f"{statistics.median(base):7.3f}s")
    print(f"{'rail-mbs ride --speeds 200,...,400 --json':48s} {min(ride):7.3f}s "
          f"{statistics.median(ride):7.3f}s")
    print(f"ratio (best) {min(ride) / min(base):.2f}x, (median) "
          f"{statistics.median(ride) / statistics.median(base):.2f}x   (target: within 2x)")


if __name__ == "__main__":
    with performance_section(__file__, "Start-up of a command"):
        main()
