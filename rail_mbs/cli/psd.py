"""``rail-mbs psd``: car-body acceleration PSDs by the pseudo excitation method."""

from __future__ import annotations

from pathlib import Path

from ..io import interrupts_deferred, save_figure, write_text
from ..linear.equipment import unit_psd, unit_summary
from ..linear.model import LinearModel
from ..linear.pem import pem_psd
from ..track.spectra import load_spectrum
from ..vehicle.outputs import BANDS_HZ
from ._common import (
    MAX_SPEED_KMH, add_model_args, add_points_arg, add_spectrum_arg, result_folder, speed_kmh,
    vehicle_variants,
)

#: Bands of the side-by-side table of several vehicles, Hz.
COMPARISON_BANDS_HZ = BANDS_HZ


def register(sub) -> None:
    p = sub.add_parser("psd", help="acceleration PSDs by the pseudo excitation method",
                       description="One-sided car-body acceleration PSDs ((m/s^2)^2/Hz; pitch "
                                   "(rad/s^2)^2/Hz) on the default grid 0.1-40 Hz. Writes "
                                   "DIR/psd.csv and DIR/psd.png. With several --model (or "
                                   "--variant no-absorber) the curves are overlaid in psd.png, "
                                   "psd.csv (with psd.json) holds the first vehicle, psd_variant_N.csv each further one "
                                   "(N = 2, 3, ...), "
                                   "and psd_comparison.csv their band RMS side by side. A "
                                   "unit's own harmonic force is a line beside the PSD: "
                                   "DIR/psd_lines.csv (amplitude per output) and a marker "
                                   "at A^2/2 in psd.png; the band RMS includes it. "
                                   "A vehicle with equipment units also gets DIR/psd_units.csv "
                                   "(psd_units_variant_N.csv): per unit its bounce and pitch "
                                   "accelerations, each support's relative travel (m^2/Hz) and "
                                   "force (N^2/Hz) and the force into the car body, with their "
                                   "RMS printed.")
    p.add_argument("--speed", type=speed_kmh, required=True, metavar="KMH",
                   help=f"vehicle speed in km/h (0 < v <= {MAX_SPEED_KMH:g})")
    add_model_args(p, multiple=True)
    add_spectrum_arg(p)
    add_points_arg(p)
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.set_defaults(func=run)


def run(args) -> int:

    variants = vehicle_variants(args)
    spectrum = load_spectrum(args.spectrum)
    results = []
    for label, vehicle in variants:
        model = LinearModel.from_vehicle(vehicle, points=args.points)
        results.append((label, vehicle, pem_psd(model, spectrum, args.speed)))
    out = Path(args.out)
    several = len(results) > 1
    with result_folder(out, "psd", "psd.csv") as folder, \
            interrupts_deferred(f"interrupted; {out} holds the PSDs whole"):
        _write(args, variants, spectrum, results, folder)
    if not several:
        print(f"wrote {out / 'psd.csv'} and {out / 'psd.png'}")
        return 0
    width = max(len(label) for label, _, _ in results)
    print(f"band RMS (m/s^2; pitch rad/s^2), {args.speed:g} km/h, {args.spectrum}")
    print(f"{'vehicle':<{width}}  " + "  ".join(f"{o + ' ' + f'{lo:g}-{hi:g}':>15}"
                                                 for o in ("bounce", "centre") for lo, hi
                                                 in COMPARISON_BANDS_HZ))
    for label, _, result in results:
        print(f"{label:<{width}}  " + "  ".join(f"{result.band_rms(o, lo, hi):>15.5g}"
                                                 for o in ("bounce", "centre")
                                                 for lo, hi in COMPARISON_BANDS_HZ))
    print(f"wrote psd.png, psd.csv (the first vehicle), psd_variant_2..{len(results)}.csv and "
          f"psd_comparison.csv (which file holds which vehicle) in {out}")
    return 0


def _write(args, variants, spectrum, results, folder) -> None:
    """psd.png, psd.csv (the first vehicle), its lines and units and, for several,
    psd_variant_N.csv (N >= 2) and psd_comparison.csv, into the staging folder; then swapped in whole."""
    outputs = tuple(LinearModel.from_vehicle(variants[0][1], points=args.points).outputs)
    first = results[0][2]
    first.save(folder.path("psd.csv").parent)   # psd.csv, psd.json (what it is), psd_lines.csv
    if first.lines:   # deterministic lines beside the PSD, never spread into a bin
        for line in first.lines:
            print(f"harmonic line of {line.source} at {line.frequency_hz:g} Hz beside the PSD: "
                  "amplitude " + ", ".join(f"{o} {line.amplitude[o]:.4g}" for o in outputs
                                           if o != "pitch") + " m/s^2 (in psd_lines.csv)")
    several = len(results) > 1
    _write_unit_outputs(args, variants, spectrum, folder, several)
    # on rigid bodies bounce is the centre's motion: drawn once, as the centre
    rigid = not any(vehicle.car_body.is_flexible for _, vehicle, _ in results)
    drawn = tuple(o for o in outputs if not (rigid and o == "bounce"))
    fig = None
    for label, _, result in results:
        fig = result.plot(drawn, axes=None if fig is None else fig.axes[:len(drawn)],
                          label=label if several else "", lw=1.2)
    if several and len(fig.axes) > len(drawn):   # one legend in the free cell
        for ax in fig.axes[:len(drawn)]:
            ax.get_legend().remove()
        handles, names = fig.axes[0].get_legend_handles_labels()
        fig.axes[len(drawn)].legend(handles, names, loc="center", fontsize=9, title="vehicle")
    if several:
        title = f"{args.speed:g} km/h, {args.spectrum}"
    else:
        title = f"{results[0][1].name}, {args.speed:g} km/h, {args.spectrum}"
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    save_figure(fig, folder.path("psd.png"))
    if several:
        header = ["variant", "file"] + [f"{o}_rms_{lo:g}_{hi:g}" for o in outputs  # with points
                                        for lo, hi in COMPARISON_BANDS_HZ]
        lines = [",".join(header)]
        for n, (label, _, result) in enumerate(results, start=1):
            # the first vehicle is psd.csv already: no second copy of it
            name = "psd.csv" if n == 1 else f"psd_variant_{n}.csv"
            if n > 1:
                result.to_csv(folder.path(name))
            cells = [f"{result.band_rms(o, lo, hi):.10g}" for o in outputs
                     for lo, hi in COMPARISON_BANDS_HZ]
            lines.append(",".join(['"' + label.replace('"', '""') + '"', name] + cells))
        write_text(folder.path("psd_comparison.csv"), "\n".join(lines) + "\n")
    folder.commit()


def _write_unit_outputs(args, variants, spectrum, folder, several: bool) -> None:
    """psd_units.csv (and per variant) for vehicles with equipment; the RMS per unit."""
    for n, (label, vehicle) in enumerate(variants, start=1):
        if not vehicle.equipment:
            continue
        result = unit_psd(LinearModel.from_vehicle(vehicle), spectrum, args.speed)
        name = f"psd_units_variant_{n}.csv" if several else "psd_units.csv"
        result.to_csv(folder.path(name))
        print(f"{label}: equipment at {args.speed:g} km/h ({name}): RMS over 0.1-40 Hz")
        print(f"  {'unit':<20} {'acc (m/s^2)':>11} {'travel front/rear (mm)':>23} "
              f"{'force front/rear (N)':>21} {'into body (N)':>13}")
        for unit, r in unit_summary(vehicle, result).items():
            travel = "/".join(f"{1e3 * r['travel_rms_m'][s]:.3f}" for s in ("front", "rear"))
            force = "/".join(f"{r['support_force_rms_n'][s]:.0f}" for s in ("front", "rear"))
            print(f"  {unit:<20} {r['acceleration_rms_m_s2']:>11.4f} {travel:>23} "
                  f"{force:>21} {r['body_force_rms_n']:>13.0f}")
