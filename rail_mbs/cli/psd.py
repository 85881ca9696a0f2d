"""``rail-mbs psd``: car-body acceleration PSDs by the pseudo excitation method."""

from __future__ import annotations

from pathlib import Path

from ._common import add_model_args, add_points_arg, add_spectrum_arg, positive_float


def register(sub) -> None:
    p = sub.add_parser("psd", help="acceleration PSDs by the pseudo excitation method",
                       description="One-sided car-body acceleration PSDs ((m/s^2)^2/Hz; pitch "
                                   "(rad/s^2)^2/Hz) on the default grid 0.1-40 Hz. Writes "
                                   "DIR/psd.csv and DIR/psd.png.")
    p.add_argument("--speed", type=positive_float, required=True, metavar="KMH",
                   help="vehicle speed in km/h")
    add_model_args(p)
    add_spectrum_arg(p)
    add_points_arg(p)
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..io import save_figure
    from ..linear.model import LinearModel
    from ..linear.pem import pem_psd
    from ..track.spectra import load_spectrum
    from ..vehicle.definition import Vehicle

    vehicle = Vehicle.load(args.model)
    if args.no_absorber:
        vehicle = vehicle.without_absorber()
    model = LinearModel.from_vehicle(vehicle, points=args.points)
    result = pem_psd(model, load_spectrum(args.spectrum), args.speed)
    out = Path(args.out)
    result.to_csv(out / "psd.csv")
    fig = result.plot(model.outputs)
    fig.suptitle(f"{vehicle.name}, {args.speed:g} km/h, {args.spectrum}")
    save_figure(fig, out / "psd.png")
    print(f"wrote {out / 'psd.csv'} and {out / 'psd.png'}")
    return 0
