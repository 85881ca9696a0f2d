"""Validation of the Exudyn model against the linear PEM on long records (docs/theory.md §7).

For each speed and isolator kind, several seeds of 300 s each (1200 s in all): the Welch PSD
of every run and of their mean against PEM, band-RMS ratios in 0.3-3 Hz and 3-20 Hz. Passes
when every pooled 0.3-3 Hz ratio of bounce, centre, leading and trailing is within ±10 %.
Runs on a process pool of 2. Usage: python scripts/validate_exudyn.py [OUT_DIR] (default
out/figures); exit status 1 when a ratio is outside the band.
"""
import concurrent.futures as cf
import multiprocessing
import sys
import time

SPEEDS_KMH = (250.0, 350.0)
ISOLATORS = ("linear", "hslds")
SEEDS = (0, 1, 2, 3)
DURATION_S = 300.0
CHECKED = ("bounce", "centre", "leading", "trailing")


def run(speed, isolator, seed):
    from rail_mbs.mbs.analysis import compare_with_pem
    from rail_mbs.scenario import Scenario

    return compare_with_pem(scenario=Scenario(speed_kmh=speed, seed=seed, duration_s=DURATION_S),
                            isolator=isolator)


def main():
    from rail_mbs.mbs.analysis import pooled_comparison
    from rail_mbs.io import save_figure, write_json

    out = sys.argv[1] if len(sys.argv) > 1 else "out/figures"
    cases = [(v, iso, s) for v in SPEEDS_KMH for iso in ISOLATORS for s in SEEDS]
    started = time.perf_counter()
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        results = dict(zip(cases, pool.map(run, *zip(*cases))))
    wall = time.perf_counter() - started
    report, ok = {}, True
    print(f"{len(cases)} runs of {DURATION_S:g} s in {wall:.0f} s wall; Welch/PEM band-RMS ratio, "
          f"pooled over seeds {SEEDS} (per-seed min-max)")
    print(f"{'speed':>6} {'isolator':>8} {'output':>9} {'0.3-3 Hz pooled':>16} {'per seed':>13} "
          f"{'3-20 Hz pooled':>15}")
    for v in SPEEDS_KMH:
        for iso in ISOLATORS:
            runs = [results[(v, iso, s)] for s in SEEDS]
            pooled = pooled_comparison(runs)
            key = f"{v:g} km/h {iso}"
            report[key] = {"pooled": pooled.ratios, "per_seed": [r.ratios for r in runs]}
            for o in ("bounce", "pitch", "centre", "leading", "trailing"):
                low = pooled.ratios[o]["0.3-3 Hz"]
                per = [r.ratios[o]["0.3-3 Hz"] for r in runs]
                flag = ""
                if o in CHECKED and not 0.9 <= low <= 1.1:
                    ok, flag = False, "  <-- outside ±10 %"
                print(f"{v:6g} {iso:>8} {o:>9} {low:16.4f} {min(per):6.3f}-{max(per):.3f} "
                      f"{pooled.ratios[o]['3-20 Hz']:15.4f}{flag}")
            if v == 350.0 and iso == "hslds":
                save_figure(pooled.plot(), f"{out}/validate_exudyn_350kmh_hslds.png")
    report["passed"] = ok
    report["duration_s"], report["seeds"], report["wall_time_s"] = DURATION_S, SEEDS, wall
    write_json(f"{out}/validate_exudyn.json", report)
    print("PASS: all pooled 0.3-3 Hz ratios within ±10 %" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
