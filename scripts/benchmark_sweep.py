"""Benchmark of the sweep machinery: 16 Exudyn cases on 1 and on 2 workers, and the Dask path.

Runs the same sweep (16 track seeds of the nonlinear model, 60 s records by default) with

* 1 worker (in-process),
* a local process pool of 2 workers (cold: the pool's start-up is counted; warm: a pool
  already running),
* a Dask ``LocalCluster`` of 2 worker processes on loopback (if ``distributed`` is installed),

checks that every run gives the same results.csv, and prints the speed-up and the per-case
overhead of the Dask path against the local pool — from the Exudyn sweep and from 200 tiny
linear cases (where the run time is nearly all dispatch).

Usage: python scripts/benchmark_sweep.py [--cases 16] [--duration 60] [--no-dask] [--json OUT]
(writes its section of docs/performance.md)
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from perfdoc import performance_section
from rail_mbs.sweep.run import open_executor, run_sweep, sweep_from_dict


def exudyn_sweep(n_cases: int, duration_s: float):
    return sweep_from_dict({
        "engine": "exudyn", "model": "crh-trailer",
        "metrics": ["sperling.centre", "sperling.leading", "sperling.trailing",
                    "band_rms.centre_0.3_3"],
        "base": {"speed_kmh": 350.0, "isolator": "hslds", "duration": float(duration_s)},
        "grid": {"seed": list(range(1, n_cases + 1))}}, origin="benchmark_exudyn.toml")


def tiny_sweep(n_cases: int):
    return sweep_from_dict({
        "engine": "linear", "model": "crh-trailer", "metrics": ["sperling.centre"],
        "grid": {"speed_kmh": [200.0 + i * 200.0 / n_cases for i in range(n_cases)]}},
        origin="benchmark_linear.toml")


def timed(sweep, out, **kw) -> tuple[float, bytes]:
    start = time.perf_counter()
    result = run_sweep(sweep, out, progress=False, plot=False, fresh=True, **kw)
    elapsed = time.perf_counter() - start
    if result.n_failed:  # timing failures would say nothing about the sweep machinery
        first = next(s for s in result.status() if s != "ok")
        raise SystemExit(f"benchmark: {result.n_failed} of {len(result.cases)} cases failed "
                         f"({first})")
    return elapsed, (Path(out) / "results.csv").read_bytes()


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=int, default=16)
    p.add_argument("--duration", type=float, default=60.0, help="simulated s per case")
    p.add_argument("--tiny", type=int, default=200, help="tiny linear cases for the overhead")
    p.add_argument("--no-dask", action="store_true")
    p.add_argument("--json", default=None, help="also write the numbers to this file")
    args = p.parse_args(argv)
    print(f"{os.cpu_count()} CPUs; {args.cases} Exudyn cases (HSLDS, 350 km/h, "
          f"{args.duration:g} s records, 1 ms step)", flush=True)
    sweep, tiny = exudyn_sweep(args.cases, args.duration), tiny_sweep(args.tiny)
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        t1, csv1 = timed(sweep, f"{tmp}/w1", workers=1)
        print(f"1 worker (in-process):        {t1:7.2f} s  ({t1 / args.cases:.2f} s/case)",
              flush=True)
        t2, csv2 = timed(sweep, f"{tmp}/w2", workers=2)
        print(f"2 workers, local pool (cold): {t2:7.2f} s  speed-up {t1 / t2:.2f}x", flush=True)
        with open_executor(workers=2) as pool:
            timed(tiny, f"{tmp}/warmup", executor=pool)   # start the workers
            t2w, csv2w = timed(sweep, f"{tmp}/w2w", executor=pool)
            tp_tiny, _ = timed(tiny, f"{tmp}/tiny_pool", executor=pool)
        print(f"2 workers, local pool (warm): {t2w:7.2f} s  speed-up {t1 / t2w:.2f}x",
              flush=True)
        t_serial_tiny, _ = timed(tiny, f"{tmp}/tiny_serial", workers=1)
        out.update(cases=args.cases, duration_s=args.duration, cpus=os.cpu_count(),
                   serial_s=t1, pool_cold_s=t2, pool_warm_s=t2w,
                   speedup_cold=t1 / t2, speedup_warm=t1 / t2w,
                   tiny_cases=args.tiny, tiny_serial_s=t_serial_tiny, tiny_pool_s=tp_tiny)
        assert csv1 == csv2 == csv2w, "results differ between 1 and 2 workers"
        if not args.no_dask:
            try:
                import distributed
            except ImportError:
                print("Dask: distributed not installed (pip install \"rail-mbs[cluster]\")")
            else:
                with distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                              processes=True, host="127.0.0.1",
                                              dashboard_address=":0") as cluster:
                    address = cluster.scheduler_address
                    with open_executor(dask_address=address) as dask:
                        timed(tiny, f"{tmp}/dwarm", executor=dask)   # workers import
                        td, csvd = timed(sweep, f"{tmp}/dask", executor=dask)
                        td_tiny, _ = timed(tiny, f"{tmp}/tiny_dask", executor=dask)
                    tdc, _ = timed(sweep, f"{tmp}/dask_cold", dask_address=address)
                assert csvd == csv1, "results differ between the local pool and Dask"
                per_case = (td - t2w) / args.cases
                per_tiny = (td_tiny - tp_tiny) / args.tiny
                print(f"2 workers, Dask LocalCluster: {td:7.2f} s  speed-up {t1 / td:.2f}x "
                      f"(connect + run: {tdc:.2f} s)")
                print(f"Dask overhead vs local pool:  {1e3 * per_case:+.1f} ms per Exudyn case; "
                      f"tiny cases: pool {1e3 * tp_tiny / args.tiny:.1f} ms/case, Dask "
                      f"{1e3 * td_tiny / args.tiny:.1f} ms/case ({1e3 * per_tiny:+.1f} ms)")
                out.update(dask_s=td, dask_connect_and_run_s=tdc, speedup_dask=t1 / td,
                           dask_overhead_per_case_ms=1e3 * per_case,
                           tiny_dask_s=td_tiny, dask_overhead_per_tiny_case_ms=1e3 * per_tiny)
        print(f"tiny linear cases ({args.tiny}): in-process {1e3 * t_serial_tiny / args.tiny:.1f}"
              f" ms/case, local pool {1e3 * tp_tiny / args.tiny:.1f} ms/case")
        print("results.csv identical on every path: yes")
    target = 1.7
    print(f"speed-up on 2 workers: {out['speedup_cold']:.2f}x cold, {out['speedup_warm']:.2f}x "
          f"warm (target >= {target}x)")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    with performance_section(__file__, "Sweeps: 1 and 2 workers, local pool and Dask"):
        status = main()
    sys.exit(status)
