"""``rail-mbs ride``: Sperling index and EN 12299 measures vs speed (linear model, PSD route)."""

from __future__ import annotations

from ._common import (add_model_args, add_points_arg, add_spectrum_arg, positive_float,
                      print_json, speed_list)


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
    add_model_args(p)
    add_spectrum_arg(p)
    add_points_arg(p)
    p.add_argument("--window", type=positive_float, default=5.0, metavar="S",
                   help="window length in s of the frequency-line Sperling methods, lines "
                        "1/S Hz apart (default 5, as GB/T 5599-2019)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..studies.linear import ride_report
    from ..track.spectra import load_spectrum
    from ..vehicle.definition import Vehicle

    vehicle = Vehicle.load(args.model)
    if args.no_absorber:
        vehicle = vehicle.without_absorber()
    doc = ride_report(vehicle, load_spectrum(args.spectrum), args.speeds, window_s=args.window,
                      floor_points=args.points)
    if args.json:
        print_json(doc)
        return 0
    print(f"{vehicle.name}, {args.spectrum}; Sperling W_z (RMS route / lines {args.window:g} s "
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
    return 0
