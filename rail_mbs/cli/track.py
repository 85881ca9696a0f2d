"""``rail-mbs track``: track irregularity spectra, profile synthesis and profile checks.

Sub-commands::

    rail-mbs track spectra [--json]
    rail-mbs track synth --spectrum NAME --length M [--dx M] [--seed N] --out FILE.csv
    rail-mbs track check FILE.csv --spectrum NAME [--columns X,Z|X,ZL,ZR] [--z-unit m|mm]
                                                  [--x-unit m|km]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import InputError, SpectrumError
from ..io import save_figure
from ..scenario import SCENARIO_KEYS
from ..track.check import MIN_RELIABLE_LINES, band_ratios, plot_check, rms_check
from ..track.profile import load_profile_csv, synthesize_profile
from ..track.spectra import available_spectra, load_spectrum
from ._common import (
    add_spectrum_arg, non_negative_float, non_negative_int, positive_float, print_json,
    scenario_option,
)


def add_profile_args(p: argparse.ArgumentParser) -> None:
    """``--columns``, ``--z-unit``, ``--x-unit``: how to read a measured profile CSV (the
    scenario table's ``profile_columns``, ``profile_z_unit``, ``profile_x_unit``)."""
    for key in SCENARIO_KEYS:
        if key.name in ("profile_columns", "profile_z_unit", "profile_x_unit"):
            p.add_argument(key.flag, **scenario_option(key))


def _add_direction_arg(parser) -> None:
    parser.add_argument("--direction", choices=("vertical", "alignment"), default="vertical",
                        help="irregularity direction; 'alignment' uses the A_a constant of the "
                             "German spectra (default vertical profile)")


def register(sub) -> None:
    p = sub.add_parser("track", help="track irregularity: spectra, synthesis, checks",
                       description="Track irregularity spectra (docs/theory.md §2), seeded synthesis "
                                   "of profiles (CSV x_m,z_m,dzdx in m, m, -), and checks of a "
                                   "profile against a spectrum.")
    track_sub = p.add_subparsers(dest="track_command", metavar="SUBCOMMAND",
                                 parser_class=type(p))
    track_sub.required = True

    sp = track_sub.add_parser("spectra", help="list the available spectra with bands and sources",
                              description="List the spectra in irregularity/: kind, wavelength "
                                          "band (m), RMS over the band (mm), source.")
    sp.add_argument("--json", action="store_true",
                    help="print JSON (SI units: band in m, RMS in m, constants in SI)")
    sp.set_defaults(func=run_spectra)

    sy = track_sub.add_parser("synth", help="synthesise a random profile from a spectrum",
                              description="Synthesise a band-limited random vertical profile by "
                                          "harmonic superposition (inverse FFT) with seeded random "
                                          "phases and a cosine fade-in; write CSV x_m,z_m,dzdx "
                                          "(m, m, dimensionless) starting at x = 0.")
    add_spectrum_arg(sy)
    _add_direction_arg(sy)
    sy.add_argument("--length", type=positive_float, required=True, metavar="M",
                    help="profile length in m (several times the longest wavelength for the "
                         "record to show its own spectrum)")
    sy.add_argument("--dx", type=positive_float, default=None, metavar="M",
                    help="grid step in m (default lambda_min/8; at most lambda_min/2)")
    sy.add_argument("--seed", type=non_negative_int, default=0, metavar="N",
                    help="seed of the random phases, a non-negative integer (default 0); the "
                         "same seed gives the same profile")
    sy.add_argument("--fade-in", type=non_negative_float, default=50.0, metavar="M",
                    help="length of the cosine fade-in from level track, m (default 50; 0 for none)")
    sy.add_argument("--out", required=True, metavar="FILE.csv", help="output CSV file")
    sy.set_defaults(func=run_synth)

    ck = track_sub.add_parser("check", help="compare a profile CSV with a spectrum",
                              description="Estimate the spatial PSD of a profile (Welch, Hann, 50 % "
                                          "overlap), print octave-band ratios of estimated to target "
                                          "PSD and the RMS (mm) beside sqrt of the band variance, and "
                                          "write a PNG beside the CSV (FILE.check.png).")
    ck.add_argument("profile", metavar="FILE.csv",
                    help="profile CSV with header x_m,z_m[,dzdx] (m, m, -), or any header with "
                         "--columns; any spacing")
    add_profile_args(ck)
    add_spectrum_arg(ck)
    _add_direction_arg(ck)
    ck.add_argument("--segment", type=positive_float, default=None, metavar="M",
                    help="Welch segment length in m (default 16 lambda_max, within 1/16 to 1/4 "
                         "of the record)")
    ck.add_argument("--skip", type=non_negative_float, default=0.0, metavar="M",
                    help="length in m at the start left out of the analysis, e.g. the 50 m "
                         "fade-in of a synthesised profile (default 0)")
    ck.add_argument("--png", default=None, metavar="FILE.png",
                    help="where to write the figure (default: beside the CSV, FILE.check.png)")
    ck.set_defaults(func=run_check)


def run_spectra(args) -> int:

    entries = []
    for name in available_spectra():
        spectrum = load_spectrum(name)
        entry = spectrum.to_dict()
        entry["directions"] = ["vertical"]
        try:
            entry["alignment_band_rms_m"] = load_spectrum(name, direction="alignment").band_rms()
            entry["directions"].append("alignment")
        except SpectrumError:
            pass
        entries.append(entry)
    if args.json:
        print_json(entries)
        return 0
    print(f"{'name':<18} {'kind':<10} {'band (m)':<14} {'RMS (mm)':>9}  description")
    for e in entries:
        band = f"{e['lambda_min_m']:g}-{e['lambda_max_m']:g}"
        rms = f"{e['band_rms_m'] * 1e3:.2f}"
        print(f"{e['name']:<18} {e['kind']:<10} {band:<14} {rms:>9}  {e['description']}")
        extra = ""
        if "alignment" in e["directions"]:
            extra = (f" [alignment too: --direction alignment, RMS "
                     f"{e['alignment_band_rms_m'] * 1e3:.2f} mm]")
        print(f"{'':<18} source: {e['source']}{extra}")
    print("RMS = sqrt of the integral of S over the band; user spectra: pass a TOML path "
          "(see irregularity/example-tabulated.toml)")
    return 0


def run_synth(args) -> int:

    spectrum = load_spectrum(args.spectrum, direction=args.direction)
    profile = synthesize_profile(spectrum, args.length, dx_m=args.dx, seed=args.seed,
                                 fade_in_m=args.fade_in)
    out = profile.to_csv(args.out)
    print(f"wrote {out}: {profile.n_points} points, dx = {profile.dx_m:g} m, "
          f"length {profile.length_m:g} m, {spectrum.label}, seed {profile.seed}, "
          f"RMS after the fade-in {profile.rms() * 1e3:.3f} mm "
          f"(spectrum over its band {spectrum.band_rms() * 1e3:.3f} mm)")
    return 0


def run_check(args) -> int:

    spectrum = load_spectrum(args.spectrum, direction=args.direction)
    path = Path(args.profile)
    profile = load_profile_csv(path, columns=args.profile_columns,
                               z_unit=args.profile_z_unit or "m",
                               x_unit=args.profile_x_unit or "m")
    ratios = band_ratios(profile, spectrum, segment_m=args.segment, start_m=args.skip)
    rms = rms_check(profile, spectrum, start_m=args.skip)
    if not any(n > 0 for n in ratios.n_lines):   # every band ratio would be NaN
        raise InputError(f"{path}: no Welch line of the {rms.record_m:g} m record falls in any "
                         f"octave band of {spectrum.lambda_min_m:g}-{spectrum.lambda_max_m:g} m "
                         f"(segments {ratios.segment_m:g} m); check a profile several times "
                         f"{spectrum.lambda_max_m:g} m long")
    print(f"profile: {profile.source}")
    print(f"analysed: x = {rms.start_m:g} ... {profile.length_m:g} m ({rms.record_m:g} m), "
          f"Welch segments {ratios.segment_m:g} m")
    print(f"spectrum: {spectrum.label}, band {spectrum.lambda_min_m:g}-{spectrum.lambda_max_m:g} m")
    print(f"{'octave band (rad/m)':<22} {'wavelength (m)':<17} {'lines':>6} {'est/target':>11}")
    for lo, hi, lam_long, lam_short, n, r, ok in zip(
            ratios.omega_low, ratios.omega_high, ratios.lambda_long_m, ratios.lambda_short_m,
            ratios.n_lines, ratios.ratio, ratios.reliable):
        note = "" if ok else f"  (fewer than {MIN_RELIABLE_LINES} lines: unreliable)"
        print(f"{lo:8.4g} - {hi:<11.4g} {lam_long:7.4g} - {lam_short:<7.4g} {n:>6d} {r:>11.3f}{note}")
    print(f"RMS: profile {rms.rms_m * 1e3:.3f} mm (inside the band {rms.band_limited_rms_m * 1e3:.3f}"
          f" mm), spectrum sqrt(band variance) {rms.target_rms_m * 1e3:.3f} mm, "
          f"ratio {rms.ratio:.3f}")
    png = Path(args.png) if args.png else path.with_suffix(".check.png")
    save_figure(plot_check(profile, spectrum, segment_m=args.segment, start_m=args.skip), png)
    print(f"wrote {png}")
    return 0
