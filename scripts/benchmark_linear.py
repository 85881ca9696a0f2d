"""Benchmark: batched PEM vs a per-frequency Python loop, same grid, same answer.

4 000 frequencies x 5 speeds x both variants (with / without absorber): PSDs of the five outputs
and the Sperling index at three points. Prints both timings and the ratio. Then the same
batched PEM on the flexible car body (3 bending modes) against the rigid one, interleaved.
Usage: python scripts/benchmark_linear.py (writes its section of docs/performance.md)
"""

import time

import numpy as np
from perfdoc import performance_section

from rail_mbs.linear.model import LinearModel
from rail_mbs.vehicle.outputs import POINTS
from rail_mbs.linear.pem import pem_psd_speeds
from rail_mbs.ride.indices import sperling_from_psd
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import Vehicle

SPEEDS = (200.0, 250.0, 300.0, 350.0, 400.0)
F = np.linspace(0.1, 40.0, 4000)


def batched(models, spectrum):
    out = []
    for model in models:
        for r in pem_psd_speeds(model, spectrum, SPEEDS, F):
            out.append([sperling_from_psd(F, r[p]) for p in POINTS])
    return np.array(out)


def loop(models, spectrum):
    out = []
    for model in models:
        rows = model.output_rows()
        lags = np.asarray(model.vehicle.wheel_lags_m)
        for v_kmh in SPEEDS:
            V = v_kmh / 3.6
            psd = np.zeros((len(F), 5))
            for i, f in enumerate(F):
                w = 2 * np.pi * f
                H = np.linalg.solve(model.K - w * w * model.M + 1j * w * model.C,
                                    model.K_w + 1j * w * model.C_w)
                z = H @ np.exp(-1j * w * lags / V)
                psd[i] = np.abs(-w * w * rows @ z) ** 2 * spectrum.temporal_psd(f, V)
            out.append([sperling_from_psd(F, psd[:, 2 + j]) for j in range(3)])
    return np.array(out)


def best_of(fn, *args, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        result = fn(*args)
        times.append(time.perf_counter() - t)
    return min(times), result


def main():
    vehicle = Vehicle.load()
    models = [LinearModel.from_vehicle(vehicle), LinearModel.from_vehicle(vehicle.without_absorber())]
    spectrum = load_spectrum("german-high")
    t_batch, a = best_of(batched, models, spectrum)
    t_loop, b = best_of(loop, models, spectrum, repeat=1)
    assert np.allclose(a, b, rtol=1e-9), "batched and loop answers differ"
    print(f"{len(F)} frequencies x {len(SPEEDS)} speeds x 2 variants, PSDs + Sperling at 3 points")
    print(f"| route | wall time (s) |\n|---|---|\n| batched PEM | {t_batch:.4f} |\n"
          f"| per-frequency loop | {t_loop:.4f} |")
    print(f"speed-up: {t_loop / t_batch:.1f}x (target >= 20x; batched target < 0.2 s: "
          f"{'met' if t_batch < 0.2 else 'NOT met'})")
    flexible = Vehicle.load("crh-trailer-flexible")
    flex_models = [LinearModel.from_vehicle(flexible),
                   LinearModel.from_vehicle(flexible.without_absorber())]
    rigid, flex = [], []
    for _ in range(9):     # interleaved: a change of machine load hits both alike
        rigid.append(best_of(batched, models, spectrum, repeat=1)[0])
        flex.append(best_of(batched, flex_models, spectrum, repeat=1)[0])
    t_rigid, t_flex = min(rigid), min(flex)
    print(f"| batched PEM, rigid car body | {t_rigid:.4f} |\n"
          f"| batched PEM, flexible car body (3 bending modes) | {t_flex:.4f} |")
    print(f"flexible / rigid: {t_flex / t_rigid:.2f}x (target <= 2x: "
          f"{'met' if t_flex <= 2 * t_rigid else 'NOT met'})")


if __name__ == "__main__":
    with performance_section(__file__, "Linear model: batched PEM against a per-frequency "
                                       "loop"):
        main()
