"""Benchmark: the cost of an Exudyn time step, this code against an older checkout, side by side.

Usage: python scripts/benchmark_step.py --old PATH [--repeat N] [--default-s S] [--wheelset-s S]

PATH is a checkout of the code to compare with, with its own ``.venv`` (e.g.
``git worktree add PATH <commit>`` and ``python -m venv PATH/.venv && PATH/.venv/bin/pip
install -e PATH``). Two runs, each in a fresh process of either code, interleaved N times so
that a change of machine load hits both alike:

1. the default run: ``simulate`` with the default scenario (350 km/h, german-high, 1 ms, each
   wheelset following the rail), S simulated seconds;
2. the wheelset run: wheelset bodies on Hertzian contacts at 0.25 ms, stored at 1 kHz (this
   code's default output rate; the older code stores every step).

Per run and code: the integration's CPU time and wall time per simulated second (best of N)
and the ratio old / new. Then, once per run and code with Exudyn's solver timers on, where a
step's time goes (the timers' shares: the residual ``ODE2RHS``, the Python pre-step
``python``, the sensor storage ``writeSolution``, the constraints' ``reactionForces`` ...).
Last, the cost of the other candidate for the wheel input, the table compiled into the user
functions as a balanced ``IfThenElse`` tree: its build time per table point against the
Python time per step it would remove. Writes its section of docs/performance.md.
"""
import argparse
import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

from perfdoc import performance_section

ROOT = Path(__file__).resolve().parents[1]

# Runs in the code under test (old or new): one simulate(), integration timed from inside
# SolveDynamic (CPU and wall), optionally with the solver's own timers.
RUNNER = textwrap.dedent("""
    import json, sys, time
    import exudyn
    spec = json.loads(sys.argv[1])
    if spec["timers"]:
        settings_class = exudyn.SimulationSettings
        def settings_with_timers():
            s = settings_class()
            s.show.computationTime = True
            return s
        exudyn.SimulationSettings = settings_with_timers
    solve = exudyn.MainSystem.SolveDynamic
    seen = {"cpu": 0.0, "wall": 0.0, "timer": None}
    def timed_solve(mbs, *args, **kwargs):
        cpu, wall = time.process_time(), time.perf_counter()
        try:
            return solve(mbs, *args, **kwargs)
        finally:
            seen["cpu"] += time.process_time() - cpu
            seen["wall"] += time.perf_counter() - wall
            timer = mbs.sys["dynamicSolver"].timer
            seen["timer"] = {name: getattr(timer, name) for name in dir(timer)
                             if isinstance(getattr(timer, name), float)}
    exudyn.MainSystem.SolveDynamic = timed_solve
    from rail_mbs.mbs.simulation import simulate
    from rail_mbs.scenario import Scenario
    result = simulate(scenario=Scenario(**spec["scenario"]))
    print(json.dumps({"simulated_s": result.simulated_time_s, "steps": result.steps,
                      "samples": int(result.time_s.size), "cpu_s": seen["cpu"],
                      "wall_s": seen["wall"], "timer": seen["timer"]}))
""")

TIMERS = ("ODE2RHS", "python", "writeSolution", "reactionForces", "AERHS", "newtonIncrement",
          "integrationFormula", "totalJacobian", "postNewton", "overhead")


def run(python: str, cwd: Path, scenario: dict, timers: bool = False) -> dict:
    out = subprocess.run([python, "-c", RUNNER, json.dumps({"scenario": scenario,
                                                            "timers": timers})],
                         cwd=cwd, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def tree_probe(points: int = 20000) -> float:
    """Build time per point (µs) of a balanced IfThenElse tree over a table of ``points``
    values, compiled into a load's symbolic user function (nearest-value leaves)."""
    import exudyn
    import exudyn.utilities as eu
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    esym = exudyn.symbolic
    values = [float(i % 7) for i in range(points)]

    def tree(t, lo, hi):
        if hi - lo == 1:
            return esym.Real(values[lo])
        mid = (lo + hi) // 2
        return esym.IfThenElse(t < (mid - 0.5) * 1e-3, tree(t, lo, mid), tree(t, mid, hi))

    def table_load(mbs, t, load):
        return tree(t, 0, points)

    sc = exudyn.SystemContainer()
    mbs = sc.AddSystem()
    node = mbs.AddNode(eu.Node1D(referenceCoordinates=[0.0]))
    mbs.AddObject(eu.ObjectMass1D(nodeNumber=node, mass=1.0))
    marker = mbs.AddMarker(eu.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
    load = mbs.AddLoad(eu.LoadCoordinate(markerNumber=marker, load=0.0))
    start = time.perf_counter()
    compiled = CreateSymbolicUserFunction(mbs, table_load, "loadUserFunction", load)
    seconds = time.perf_counter() - start
    assert compiled.Evaluate(mbs, 3e-3, 0.0) == values[3]     # it looks the table up
    sc.Reset()
    return seconds / points * 1e6


def shares(timer: dict) -> str:
    total = timer["total"]
    parts = [f"{name} {100 * timer[name] / total:.0f} %" for name in TIMERS
             if timer.get(name, 0.0) > 0.005 * total]
    return ", ".join(parts)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", required=True, type=Path,
                        help="checkout of the code to compare with, with PATH/.venv")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--default-s", type=float, default=30.0)
    parser.add_argument("--wheelset-s", type=float, default=5.0)
    args = parser.parse_args()
    old_python = args.old / ".venv" / "bin" / "python"
    if not old_python.is_file():
        sys.exit(f"benchmark_step: {old_python} missing (make the checkout's venv first)")
    codes = {"old": (str(old_python), args.old), "new": (sys.executable, ROOT)}
    old_commit = subprocess.run(["git", "-C", str(args.old), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True).stdout.strip()
    runs = {"default run (1 ms, no wheelsets)": {"duration_s": args.default_s},
            "wheelset run (0.25 ms, output 1 kHz)": {"duration_s": args.wheelset_s,
                                                     "wheelsets": True}}
    print(f"old = {old_commit} ({args.old}), new = this checkout; best of {args.repeat} "
          f"interleaved runs; load average {os.getloadavg()[0]:.2f} at the start (2 cores "
          "shared: ratios, not absolute times)")
    best = {}
    for _ in range(args.repeat):
        for name, scenario in runs.items():
            for code, (python, cwd) in codes.items():
                r = run(python, cwd, scenario)
                key = (name, code)
                if key not in best or r["cpu_s"] < best[key]["cpu_s"]:
                    best[key] = r
                best[key]["wall_best_s"] = min(best[key].get("wall_best_s", r["wall_s"]),
                                               r["wall_s"])
    print(f"\n{'run':38s} {'code':4s} {'CPU s/sim s':>11s} {'wall s/sim s':>12s} "
          f"{'sim s/wall s':>12s} {'samples':>8s}")
    for name in runs:
        for code in codes:
            r = best[(name, code)]
            print(f"{name:38s} {code:4s} {r['cpu_s'] / r['simulated_s']:11.4f} "
                  f"{r['wall_best_s'] / r['simulated_s']:12.4f} "
                  f"{r['simulated_s'] / r['wall_best_s']:12.1f} {r['samples']:8d}")
        old, new = best[(name, "old")], best[(name, "new")]
        print(f"{'':38s} new/old speed: {old['cpu_s'] / new['cpu_s']:.2f}x by CPU time, "
              f"{old['wall_best_s'] / new['wall_best_s']:.2f}x by wall time")
    print("\nWhere a step's time goes (Exudyn's solver timers on, which slow every step; "
          "shares of the timed total):")
    for name, scenario in runs.items():
        for code, (python, cwd) in codes.items():
            r = run(python, cwd, scenario, timers=True)
            per_step = r["timer"]["total"] / r["steps"] * 1e6
            print(f"  {name}, {code}: {per_step:.1f} us/step; {shares(r['timer'])}")
    per_point = tree_probe()
    print(f"\nIfThenElse tree over a table: {per_point:.1f} us to build per table point "
          "(20000 points), paid once per wheel per step (time table) or per 0.125 m of "
          "track (spatial table)")
    print(f"load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    with performance_section(__file__, "Time step: wheel input, output rate, against the code "
                             "before", notes="Targets: the default run at least 1.2x and the wheelset run at least 1.3x "
                  "the simulated seconds per wall second of the code before (same machine, "
                  "interleaved). The wheel input is one symbolic 4-vector set by one "
                  "SetVector call per step (four symbolic variables before); the wheelset "
                  "run stores its sensors at 1 kHz and records at every step only what the "
                  "force metrics need. A tree lookup compiled into the user functions needs "
                  "no Python per step but costs its build time per table point, far more "
                  "than the Python time per step it saves: not used."):
        main()
