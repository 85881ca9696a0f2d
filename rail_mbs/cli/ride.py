"""``rail-mbs ride``: Sperling index and EN 12299 measures vs speed (linear model, PSD route)."""

from __future__ import annotations

import math
import sys

from ..io import interrupts_deferred, save_figure, write_text
from ..plotting import new_figure
from ..studies.linear import ride_report
from ..track.spectra import load_spectrum
from ..vehicle.outputs import POINT_TITLES
from ._common import (
    add_model_args, add_points_arg, add_spectrum_arg, bounded_float, print_json, result_folder,
    speed_list, vehicle_variants,
)

#: Window of the frequency-line Sperling methods, s: lines at most 1 Hz apart, at most 600 s
#: (24 000 lines up to 40 Hz; the standard window is 5 s).
WINDOW_RANGE_S = (1.0, 600.0)


def register(sub) -> None:
    p = sub.add_parser("ride", help="Sperling index vs speed (linear model)",
                       description="Sperling index W_z at the car body centre and above the "
                                   "bogies, by the spectral RMS route (default), the "
                                   "frequency-line (cubic) method with the Garg-Dukkipati "
                                   "weighting, GB/T 5599-2019 Annex E (lines 0.5-40 Hz) and the "
                                   "covariance route; W_b-weighted RMS (m/s^2) and the "
                                   "stationary N_MV,z estimate.")
    p.add_argument("--speeds", type=speed_list, default="200,250,300,350,400", metavar="KMH,...",
                   help="comma-separated speeds in km/h (default 200,250,300,350,400)")
    add_model_args(p, multiple=True)
    add_spectrum_arg(p)
    add_points_arg(p)
    p.add_argument("--window", type=bounded_float(*WINDOW_RANGE_S, "s"), default=5.0,
                   metavar="S", help="window length in s of the frequency-line Sperling "
                                     "methods, lines 1/S Hz apart, "
                                     f"{WINDOW_RANGE_S[0]:g}-{WINDOW_RANGE_S[1]:g} s (default "
                                     "5, as GB/T 5599-2019)")
    p.add_argument("--json", action="store_true",
                   help="print JSON (several vehicles: the first one's document, plus "
                        "'variants': one document per vehicle with its 'label')")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="also write DIR/ride.png (Sperling W_z vs speed per point, one line per "
                        "vehicle) and DIR/ride.csv")
    p.set_defaults(func=run)


def run(args) -> int:

    spectrum = load_spectrum(args.spectrum)
    variants = vehicle_variants(args)
    docs = [(label, ride_report(vehicle, spectrum, args.speeds, window_s=args.window,
                                floor_points=args.points))
            for label, vehicle in variants]
    if args.out is not None:
        _write_outputs(args, docs)
    if args.json:
        doc = dict(docs[0][1])
        if len(docs) > 1:
            doc["variants"] = [{"label": label, **d} for label, d in docs]
        print_json(doc)
        return 0
    if len(docs) == 1:
        _print_one(args, docs[0][1])
    else:
        _print_side_by_side(args, docs)
    return 0


def _print_one(args, doc) -> None:
    print(f"{doc['vehicle']}, {args.spectrum}; Sperling W_z (RMS route / lines {args.window:g} s "
          f"Garg-Dukkipati / lines GB/T 5599-2019 Annex E / covariance)")
    points = list(doc["sperling"])
    print(f"{'km/h':>6}  " + "  ".join(f"{p:>32}" for p in points))
    for i, v in enumerate(doc["speeds_kmh"]):
        cells = []
        for p in points:
            cov = doc.get("sperling_covariance", {}).get(p)
            cov_text = f"{cov[i]:.3f}" if cov else "  -  "
            cells.append(f"{doc['sperling'][p][i]:.3f} / {doc['sperling_cubic'][p][i]:.3f} / "
                         f"{doc['sperling_gbt5599'][p][i]:.3f} / {cov_text}")
        print(f"{v:6.0f}  " + "  ".join(f"{c:>32}" for c in cells))
    if doc.get("equipment"):
        print("equipment (linear model, RMS over the PSD grid): unit acceleration m/s^2, "
              "largest support travel mm, force into the car body N")
        print(f"{'km/h':>6}  " + "  ".join(f"{name:>32}" for name in doc["equipment"]))
        for i, v in enumerate(doc["speeds_kmh"]):
            cells = []
            for r in doc["equipment"].values():
                travel = max(r["travel_rms_m"][side][i] for side in r["travel_rms_m"])
                cells.append(f"{r['acceleration_rms_m_s2'][i]:.4f} / {1e3 * travel:.3f} / "
                             f"{r['body_force_rms_n'][i]:.0f}")
            print(f"{v:6.0f}  " + "  ".join(f"{c:>32}" for c in cells))


def _print_side_by_side(args, docs) -> None:
    print(f"Sperling W_z (RMS route), {args.spectrum}; vehicles side by side")
    for n, (label, _) in enumerate(docs, start=1):
        print(f"  [{n}] {label}")
    for p in docs[0][1]["sperling"]:   # with the extra floor points
        print(f"{p}:")
        print(f"{'km/h':>6}  " + "  ".join(f"{f'[{n}]':>7}" for n in range(1, len(docs) + 1)))
        for i, v in enumerate(docs[0][1]["speeds_kmh"]):
            print(f"{v:6.0f}  " + "  ".join(f"{d['sperling'][p][i]:7.3f}" for _, d in docs))


def coinciding_variants(docs, points) -> dict:
    """``{n: m}``: variant n's W_z equal (1e-12 relative) to the earlier variant m's at every
    point and speed."""
    same = {}
    for n, (_, doc) in enumerate(docs):
        for m in range(n):
            if m not in same and doc["speeds_kmh"] == docs[m][1]["speeds_kmh"] and all(
                    math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0)
                    for p in points for a, b in zip(doc["sperling"][p],
                                                   docs[m][1]["sperling"][p])):
                same[n] = m
                break
    return same


def _write_outputs(args, docs) -> None:
    with result_folder(args.out, "ride", "ride.csv") as folder, \
            interrupts_deferred(f"interrupted; {args.out} holds the ride table whole"):
        _write_files(args, docs, folder)


def _write_files(args, docs, folder) -> None:
    points = list(docs[0][1]["sperling"])   # the three points, then the extra floor points
    fig, axes = new_figure(1, len(points), width=5.0 * len(points), height=4.6)
    axes = list(axes.ravel()) if hasattr(axes, "ravel") else [axes]
    same = coinciding_variants(docs, points)
    for n, (label, doc) in enumerate(docs):
        # a variant the linear model cannot tell from an earlier one (e.g. HSLDS mounts, which
        # act in the multibody model only) would hide under it: drawn dashed and named
        twin = same.get(n)
        style = "s--" if twin is not None else "o-"
        shown = label if twin is None else f"{label} (= {docs[twin][0]} here)"
        for ax, p in zip(axes, points):
            ax.plot(doc["speeds_kmh"], doc["sperling"][p], style, label=shown,
                    ms=7 if twin is not None else 5, mfc="none" if twin is not None else None)
    for n, twin in same.items():
        print(f"ride: {docs[n][0]} gives the same Sperling indices as {docs[twin][0]} in the "
              f"linear model (ride.png draws it dashed over it)", file=sys.stderr)
    for ax, p in zip(axes, points):
        ax.set_xlabel("speed (km/h)")
        ax.set_ylabel("Sperling W_z (RMS route)")
        ax.set_title(POINT_TITLES.get(p, f"floor point {p.removeprefix('floor_')} m"))
    # below the panels: inside one it would cover that panel's curves
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, fontsize=8, loc="lower center", ncol=min(len(names), 4))
    fig.suptitle(f"ride index vs speed, {args.spectrum}")
    rows = -(-len(names) // 4)
    fig.tight_layout(rect=(0, 0.04 + 0.05 * rows, 1, 0.94))
    save_figure(fig, folder.path("ride.png"))
    lines = ["variant,speed_kmh,point,sperling,sperling_cubic,wb_rms_m_s2,nmv_z_stationary"]
    for label, doc in docs:
        for i, v in enumerate(doc["speeds_kmh"]):
            for p in points:
                lines.append(",".join(['"' + label.replace('"', '""') + '"', f"{v:g}", p] + [
                    f"{doc[key][p][i]:.10g}" for key in ("sperling", "sperling_cubic",
                                                         "wb_rms_m_s2", "nmv_z_stationary")]))
    write_text(folder.path("ride.csv"), "\n".join(lines) + "\n")
    folder.commit()
