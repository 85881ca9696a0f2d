"""Benchmark: one 350 km/h run of the vehicle, side by side (docs/theory.md §7).

1. HSLDS vehicle in Exudyn, symbolic (compiled) user functions;
2. the same with Python user functions;
3. the linear-isolator vehicle, built-in elements only;
4. scipy.integrate.solve_ivp (RK45) on the same nonlinear equations;
then the flexible car body (crh-trailer-flexible, 3 bending modes) against the rigid one, both
isolator kinds, same scenario, with the CPU-time ratio flexible / rigid (runs interleaved).
Wall time of the integration per simulated second (best of REPEATS for Exudyn; the machine may
be shared, so CPU time is shown too), ratios, and the difference of the Welch PSDs (car body
centre) against variant 1: band RMS in 0.3-3 and 3-20 Hz, and the largest deviation of the
third-octave band RMS over 0.5-20 Hz.

Then the full-travel mount (stops) side by side, interleaved so that a change of machine load
hits every variant alike: the loaded-branch law alone (the mount without stops) and the
full-travel law at x0.25 (no stop contact), and the full-travel law at x4 (stops struck), each
with integration CPU time per simulated second, simulated s per wall s, Newton iterations per
step and Jacobian updates. Last, the wheelsets: the run with each wheelset following the rail
(1 ms and 0.25 ms) against wheelset bodies on Hertzian contacts (0.25 ms), target >= 15 simulated
s per wall s. Usage: python scripts/benchmark_exudyn.py [DURATION_S] (default 60); writes its
section of docs/performance.md.
"""
import os
import sys
import time

import numpy as np
from perfdoc import best_of_interleaved, performance_section

from rail_mbs.isolator.design import design_hslds_mounts
from rail_mbs.mbs.ode_reference import solve_ivp_reference
from rail_mbs.mbs.simulation import simulate
from rail_mbs.scenario import Scenario
from rail_mbs.vehicle.definition import Vehicle

record = performance_section(__file__, "Exudyn model: one run side by side, flexible body, "
                             "stops, wheelsets")
duration = float(sys.argv[1]) if len(sys.argv) > 1 else 60.0
REPEATS = 3
scenario = Scenario(speed_kmh=350.0, duration_s=duration, seed=0)
SEGMENT_S = min(20.0, 0.8 * duration)   # Welch segment: 20 s, or what a short run leaves


def timed(function):
    best = None
    for _ in range(REPEATS):
        cpu = time.process_time()
        result = function()
        cpu = time.process_time() - cpu
        if best is None or result.integration_wall_time_s < best[0].integration_wall_time_s:
            best = (result, cpu)
    return best


variants = {
    "HSLDS, symbolic user functions": lambda: simulate(scenario=scenario, isolator="hslds"),
    "HSLDS, Python user functions": lambda: simulate(scenario=scenario, isolator="hslds",
                                                     user_function="python"),
    "linear isolators, built-in elements": lambda: simulate(scenario=scenario, isolator="linear"),
}
print(f"load average before: {os.getloadavg()[0]:.2f} (2 cores); {duration:g} s simulated at "
      f"1 ms, 350 km/h, german-high")
results = {name: timed(f) for name, f in variants.items()}
cpu = time.process_time()
ivp = solve_ivp_reference(scenario=scenario, isolator="hslds")
results["solve_ivp RK45, same HSLDS equations"] = (ivp, time.process_time() - cpu)

reference = results["HSLDS, symbolic user functions"][0]
ref_psd = reference.welch(segment_s=SEGMENT_S)
speed_ref = reference.real_time_factor
print(f"\n{'variant':<38} {'sim s / wall s':>14} {'wall s / sim s':>14} {'CPU s / sim s':>13} "
      f"{'vs HSLDS sym':>12} {'PSD diff 0.3-3':>14} {'3-20 Hz':>9} {'max 1/3 oct':>11}")
for name, (result, cpu_s) in results.items():
    psd = result.welch(segment_s=SEGMENT_S)
    diffs = []
    for lo, hi in ((0.3, 3.0), (3.0, 20.0)):
        diffs.append(psd.band_rms("centre", lo, hi) / ref_psd.band_rms("centre", lo, hi) - 1.0)
    centres = 0.5 * 2.0 ** (np.arange(0, 17) / 3.0)          # third octaves 0.5 ... 20 Hz
    worst = max(abs(psd.band_rms("centre", fc * 2 ** -(1 / 6), fc * 2 ** (1 / 6))
                    / ref_psd.band_rms("centre", fc * 2 ** -(1 / 6), fc * 2 ** (1 / 6)) - 1.0)
                for fc in centres)
    print(f"{name:<38} {result.real_time_factor:14.1f} {1 / result.real_time_factor:14.4f} "
          f"{cpu_s / result.simulated_time_s:13.4f} {result.real_time_factor / speed_ref:12.2f} "
          f"{100 * diffs[0]:13.3f}% {100 * diffs[1]:8.3f}% {100 * worst:10.3f}%")

linear = results["linear isolators, built-in elements"][0].real_time_factor
targets = [("HSLDS at 1 ms >= 50 simulated s per wall s", speed_ref >= 50.0),
           ("HSLDS within 2x of built-in linear", linear / speed_ref <= 2.0),
           ("HSLDS >= 5x faster than solve_ivp", speed_ref / ivp.real_time_factor >= 5.0)]
print(f"\nHSLDS/linear time ratio {linear / speed_ref:.2f}, HSLDS speed-up over solve_ivp "
      f"{speed_ref / ivp.real_time_factor:.1f}x, Python/symbolic time ratio "
      f"{speed_ref / results['HSLDS, Python user functions'][0].real_time_factor:.2f}")
for text, ok in targets:
    print(f"{'PASS' if ok else 'MISS'}  {text}")
print(f"load average after: {os.getloadavg()[0]:.2f}")

flexible = Vehicle.load("crh-trailer-flexible")
print(f"\nflexible car body (3 bending modes) vs rigid, {duration:g} s at 1 ms, best of {REPEATS} "
      "(runs alternate, so both see the same load)")
print(f"{'isolators':<10} {'rigid CPU s/sim s':>17} {'flexible CPU s/sim s':>20} "
      f"{'CPU ratio':>9} {'rigid sim s/wall s':>18} {'flexible sim s/wall s':>21}")
flex_ok = True
for kind in ("linear", "hslds"):
    runs = {"rigid": [], "flexible": []}
    for _ in range(REPEATS):   # interleaved: rigid, flexible, rigid, ...
        for name, vehicle in (("rigid", None), ("flexible", flexible)):
            cpu = time.process_time()
            result = simulate(vehicle, scenario, isolator=kind)
            runs[name].append((time.process_time() - cpu, result))
    (cpu_r, run_r), (cpu_f, run_f) = (min(runs[n], key=lambda r: r[0]) for n in runs)
    ratio = cpu_f / cpu_r
    flex_ok &= ratio <= 2.5
    print(f"{kind:<10} {cpu_r / duration:17.4f} {cpu_f / duration:20.4f} {ratio:9.2f} "
          f"{run_r.real_time_factor:18.1f} {run_f.real_time_factor:21.1f}")
print(f"{'PASS' if flex_ok else 'MISS'}  flexible within 2.5x of the rigid CPU time per "
      "simulated second (whole run: track, build, static solve, integration)")

# -- full-travel mount: stops -------------------------------------------------------------------
mount = design_hslds_mounts(Vehicle.load()).isolator
low, high = (Scenario(speed_kmh=350.0, duration_s=duration, seed=0, scale=s) for s in (0.25, 4.0))
stop_variants = {
    "loaded-branch law (no stops), x0.25": lambda: simulate(scenario=low,
                                                            isolator_model=mount.with_stops(None)),
    "full-travel law, x0.25 (no stop contact)": lambda: simulate(scenario=low,
                                                                 isolator_model=mount),
    "full-travel law, x4 (stops struck)": lambda: simulate(scenario=high, isolator_model=mount),
}
best = best_of_interleaved(stop_variants, REPEATS)
print(f"\n{'full-travel mount':<42} {'CPU s / sim s':>13} {'sim s / wall s':>14} "
      f"{'Newton it/step':>14} {'Jacobians':>9} {'stop contact':>12} {'past stop':>9}")
for name, (result, cpu_s) in best.items():
    motion = result.isolator_motion()
    contact = max(m["stop_contact_fraction"] for m in motion)
    past = max(max(0.0, m["max_deflection_m"] - mount.stops.bump_deflection_m,
                   mount.stops.rebound_deflection_m - m["min_deflection_m"]) for m in motion)
    print(f"{name:<42} {cpu_s / result.simulated_time_s:13.4f} {result.real_time_factor:14.1f} "
          f"{result.newton_iterations / result.steps:14.3f} {result.jacobian_updates:9d} "
          f"{100 * contact:11.2f}% {1e3 * past:7.2f} mm")
(plain, cpu_plain), (free, cpu_free), (struck, cpu_struck) = best.values()
no_contact = cpu_free / cpu_plain
contact = cpu_struck / cpu_free
print(f"\nfull-travel / loaded-branch law without contact: {no_contact:.3f}x time; "
      f"x4 with stops struck / x0.25: {contact:.3f}x time")
for text, ok in (("full-travel law without contact within 1.15x of the loaded-branch law",
                  no_contact <= 1.15),
                 ("stops struck (x4) within 1.6x of the same run at x0.25", contact <= 1.6)):
    print(f"{'PASS' if ok else 'MISS'}  {text}")
print(f"load average at the end: {os.getloadavg()[0]:.2f}")

# -- wheelsets on Hertzian contacts ----------------------------------------------------------------
# The same 350 km/h run with the wheelsets following the rail (1 ms, today's default) and as
# bodies on their contacts (0.25 ms, the step their ~180 Hz mode needs), and the first again at
# 0.25 ms to show what the step alone costs; interleaved, best of REPEATS by CPU time.
wheelset_variants = {
    "wheels follow the rail, 1 ms": Scenario(speed_kmh=350.0, duration_s=duration, seed=0),
    "wheels follow the rail, 0.25 ms": Scenario(speed_kmh=350.0, duration_s=duration, seed=0,
                                                dt_s=2.5e-4),
    "wheelset bodies, Hertz contacts, 0.25 ms": Scenario(speed_kmh=350.0, duration_s=duration,
                                                         seed=0, wheelsets=True),
}
best = best_of_interleaved({name: (lambda sc=sc: simulate(scenario=sc, isolator="hslds"))
                            for name, sc in wheelset_variants.items()}, REPEATS)
print(f"\n{'wheelsets (HSLDS mounts)':<42} {'CPU s / sim s':>13} {'sim s / wall s':>14} "
      f"{'Newton it/step':>14} {'centre 0.3-3 Hz':>15} {'max Q (kN)':>10}")
base_psd = best["wheels follow the rail, 1 ms"][0].welch(segment_s=SEGMENT_S)
for name, (result, cpu_s) in best.items():
    ratio = result.welch(segment_s=SEGMENT_S).band_rms("centre", 0.3, 3.0) / \
        base_psd.band_rms("centre", 0.3, 3.0)
    wheel_rail = result.wheel_rail()
    peak = f"{wheel_rail['wheel_rail_force_max_n'] / 1e3:10.1f}" if wheel_rail else f"{'-':>10}"
    print(f"{name:<42} {cpu_s / result.simulated_time_s:13.4f} {result.real_time_factor:14.1f} "
          f"{result.newton_iterations / result.steps:14.3f} {ratio:15.4f} {peak}")
wheelset_run, wheelset_cpu = best["wheelset bodies, Hertz contacts, 0.25 ms"]
print(f"wheelset bodies / wheels on the rail at the same 0.25 ms step: "
      f"{wheelset_cpu / best['wheels follow the rail, 0.25 ms'][1]:.2f}x CPU time; "
      f"CPU-bound speed {wheelset_run.simulated_time_s / wheelset_cpu:.1f} simulated s per CPU s")
print(f"{'PASS' if wheelset_run.real_time_factor >= 15.0 else 'MISS'}  wheelsets on (0.25 ms) >= 15 "
      f"simulated s per wall s ({wheelset_run.real_time_factor:.1f})")
print(f"load average at the end: {os.getloadavg()[0]:.2f}")
record.finish()
