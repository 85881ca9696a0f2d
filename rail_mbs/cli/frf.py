"""``rail-mbs frf``: frequency responses of the linear model (accelerance, transmissibility).

Each car-body point's accelerance to each equipment unit's own force, each unit's total force
transmissibility into the car body, the single-wheel transmissibility and, at ``--speed``, the
track transmissibility with the wheelbase lags (what the PEM uses). DIR/frf.csv and
DIR/frf.png (log axes, SI).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import save_figure, write_csv
from ..linear.model import LinearModel
from ..plotting import new_figure
from ..vehicle.definition import Vehicle
from ._common import add_model_args, add_points_arg, print_json, speed_kmh

#: The grid of the responses, Hz: log-spaced over the analysed range.
F_MIN_HZ, F_MAX_HZ, N_FREQUENCIES = 0.1, 40.0, 800


def register(sub) -> None:
    p = sub.add_parser("frf", help="accelerance and transmissibility of the linear model",
                       description="Frequency responses of the linear model on a log grid "
                                   f"{F_MIN_HZ:g}-{F_MAX_HZ:g} Hz: the accelerance of each "
                                   "car-body point to each equipment unit's own force "
                                   "((m/s^2)/N), each unit's total force transmissibility "
                                   "into the car body (|F_into_body/F|, both supports), the "
                                   "single-wheel transmissibility (point displacement per "
                                   "displacement of one wheel, the others still) and, with "
                                   "--speed, the track transmissibility with the wheelbase "
                                   "lags (its square times S_z is the PEM PSD). Writes "
                                   "DIR/frf.csv (moduli) and DIR/frf.png (log axes).")
    add_model_args(p)
    add_points_arg(p)
    p.add_argument("--speed", type=speed_kmh, default=None, metavar="KMH",
                   help="also the track transmissibility at this speed in km/h")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--json", action="store_true",
                   help="print a JSON summary (per unit: mount frequency, transmissibility "
                        "at its excitation, the isolation range) and the files written")
    p.set_defaults(func=run)


def frequency_grid(vehicle) -> np.ndarray:
    """The log grid, with each unit's excitation frequency on it (its value is exact)."""
    extra = [u.excitation_frequency for u in vehicle.equipment if u.is_source]
    return np.unique(np.concatenate([np.geomspace(F_MIN_HZ, F_MAX_HZ, N_FREQUENCIES), extra]))


def frf_columns(frf, wheels: int = 4) -> dict:
    """Column name -> modulus array of an :class:`rail_mbs.linear.model.FRF`, as in frf.csv."""
    cols = {"frequency_hz": frf.f_hz}
    for unit, values in frf.accelerance.items():
        for i, point in enumerate(frf.points):
            cols[f"accelerance_{unit}_{point}_m_s2_per_n"] = np.abs(values[:, i])
    for unit, values in frf.force_transmissibility.items():
        cols[f"force_transmissibility_{unit}"] = np.abs(values)
    for i, point in enumerate(frf.points):
        for w in range(wheels):
            cols[f"wheel_transmissibility_{point}_w{w + 1}"] = np.abs(
                frf.wheel_transmissibility[:, i, w])
    if frf.track_transmissibility is not None:
        for i, point in enumerate(frf.points):
            cols[f"track_transmissibility_{point}"] = np.abs(frf.track_transmissibility[:, i])
    return cols


def unit_summary(vehicle, frf) -> dict:
    """Per unit: the mount's bounce frequency on a fixed body, where it starts to isolate
    (sqrt 2 times that), the peak and, for a source, the values at its excitation."""
    out = {}
    for unit in vehicle.equipment:
        t = np.abs(frf.force_transmissibility[unit.name])
        f_mount = np.sqrt(2 * unit.stiffness_per_support / unit.mass) / (2 * np.pi)
        i = int(np.argmax(t))
        entry = {"mount_bounce_frequency_hz": float(f_mount),
                 "isolation_from_hz": float(np.sqrt(2) * f_mount),
                 "peak_force_transmissibility": float(t[i]), "peak_frequency_hz":
                 float(frf.f_hz[i])}
        if unit.is_source:
            j = int(np.argmin(np.abs(frf.f_hz - unit.excitation_frequency)))
            entry["excitation"] = {"amplitude_n": unit.excitation_amplitude,
                                   "frequency_hz": unit.excitation_frequency}
            entry["force_transmissibility_at_excitation"] = float(t[j])
            entry["transmitted_force_amplitude_n"] = float(t[j] * unit.excitation_amplitude)
            entry["acceleration_amplitude_m_s2"] = {
                p: float(abs(frf.accelerance[unit.name][j, k]) * unit.excitation_amplitude)
                for k, p in enumerate(frf.points)}
        out[unit.name] = entry
    return out


def plot_frf(vehicle, frf):
    """2 x 2 log-log panels: accelerance at the centre, force transmissibility, single-wheel
    (wheel 1) and track transmissibility at each point."""
    fig, axes = new_figure(2, 2, width=11.5, height=8.0)
    ax = axes.ravel()
    f = frf.f_hz
    for unit, values in frf.accelerance.items():
        ax[0].loglog(f, np.abs(values[:, 0]), label=unit)
        ax[1].loglog(f, np.abs(frf.force_transmissibility[unit]), label=unit)
    ax[1].axhline(1.0, color="grey", lw=0.6, ls="--")
    for i, point in enumerate(frf.points):
        ax[2].loglog(f, np.abs(frf.wheel_transmissibility[:, i, 0]), label=point)
        if frf.track_transmissibility is not None:
            ax[3].loglog(f, np.abs(frf.track_transmissibility[:, i]), label=point)
    titles = (f"accelerance at the {frf.points[0]} per N of each unit's force",
              "force into the car body / unit's force", "single wheel (w1) transmissibility",
              "track transmissibility" + (f", {frf.speed_kmh:g} km/h" if frf.speed_kmh
                                          else " (give --speed)"))
    ylabels = ("(m/s$^2$)/N", "|F_body / F|", "|z_point / z_w1|", "|z_point / z_track|")
    for a, title, label in zip(ax, titles, ylabels):
        a.set_title(title, fontsize=10)
        a.set_xlabel("frequency (Hz)")
        a.set_ylabel(label)
        if a.get_lines():
            a.legend(fontsize=8)
    fig.suptitle(vehicle.name)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    return fig


def run(args) -> int:
    vehicle = Vehicle.load(args.model)
    if args.no_absorber:
        vehicle = vehicle.without_absorber()
    model = LinearModel.from_vehicle(vehicle, points=args.points)
    frf = model.frf(frequency_grid(vehicle), args.speed)
    out = Path(args.out)
    cols = frf_columns(frf)
    write_csv(out / "frf.csv", tuple(cols), list(cols.values()))
    save_figure(plot_frf(vehicle, frf), out / "frf.png")
    summary = unit_summary(vehicle, frf)
    if args.json:
        print_json({"vehicle": vehicle.name, "speed_kmh": args.speed,
                    "points": list(frf.points), "frequency_range_hz": [F_MIN_HZ, F_MAX_HZ],
                    "units": summary, "files": [str(out / "frf.csv"), str(out / "frf.png")]})
        return 0
    for name, entry in summary.items():
        text = (f"{name}: mount {entry['mount_bounce_frequency_hz']:.3g} Hz, isolates above "
                f"{entry['isolation_from_hz']:.3g} Hz, peak transmissibility "
                f"{entry['peak_force_transmissibility']:.3g} at {entry['peak_frequency_hz']:.3g} Hz")
        if "excitation" in entry:
            text += (f"; at its {entry['excitation']['frequency_hz']:g} Hz excitation "
                     f"{entry['force_transmissibility_at_excitation']:.3g} "
                     f"({entry['transmitted_force_amplitude_n']:.4g} N into the body)")
        print(text)
    print(f"wrote {out / 'frf.csv'} and {out / 'frf.png'}")
    return 0
