"""``rail-mbs absorber tune``: optimal 2-DOF absorber tuning for a mass ratio, or for a
vehicle's absorber in physical units (k_e, c_e, l_e)."""

from __future__ import annotations

import argparse

from ..absorber import theory as absorber
from ..absorber.tuning import tune_unit, tune_vehicle_absorber
from ..errors import InputError
from ..vehicle.definition import Vehicle
from ._common import positive_float, print_json

__all__ = ["register"]

_DESCRIPTION = """\
Optimal tuning of a dynamic vibration absorber on an undamped main system (docs/theory.md §5):
frequency ratio beta = omega_absorber/omega_main = 1/sqrt(1+mu) (fixed points P and Q equally
high) and the damping ratio zeta = c/(2 m_a omega_main) that minimises the peak of the main
mass's acceleration amplification |A/theta_st| (numerical minimax). All quantities are
dimensionless. For pitch use the inertia ratio J_e/J_b as the mass ratio."""


def register(subparsers) -> None:
    """Add the ``absorber`` command and its ``tune`` sub-command."""
    parser = subparsers.add_parser(
        "absorber", help="dynamic vibration absorber theory (tuning)",
        description="Dynamic vibration absorber theory (docs/theory.md §5). Dimensionless ratios.")
    sub = parser.add_subparsers(dest="absorber_command", metavar="SUBCOMMAND")
    sub.required = True
    tune = sub.add_parser("tune", help="optimal frequency and damping ratio for a mass ratio",
                          description=_DESCRIPTION,
                          formatter_class=argparse.RawDescriptionHelpFormatter)
    given = tune.add_mutually_exclusive_group(required=True)
    given.add_argument("--mass-ratio", type=positive_float, metavar="MU",
                       help="absorber mass over main mass, m_e/m_b (or inertia ratio J_e/J_b), "
                            "a positive number, e.g. 0.1")
    given.add_argument("--model", metavar="NAME|PATH",
                       help="a vehicle (name in models/ or TOML path): tune its absorber for its "
                            "own mass and inertia ratios and answer k_e, c_e per support (N/m, "
                            "N s/m) and the support half-span l_e (m) for pitch")
    tune.add_argument("--unit", metavar="NAME",
                      help="with --model: tune this equipment unit's bounce against the car-body "
                           "mode it targets (the one nearest its own frequency, or --mode), the "
                           "mass ratio taken against that mode's effective mass at the unit's "
                           "supports; answers k and c per support")
    tune.add_argument("--mode", metavar="NAME",
                      help="with --unit: the car-body mode to target, e.g. 'car body pitch' or "
                           "'car body first bending'")
    tune.add_argument("--json", action="store_true",
                      help='print {"mass_ratio", "frequency_ratio", "damping_ratio", '
                           '"peak_amplification"} as JSON')
    tune.set_defaults(func=_tune)


def _tune(args) -> int:

    if args.unit is not None or args.mode is not None:
        return _tune_unit(args)
    if args.model is not None:
        return _tune_vehicle(args)
    tuning = absorber.tune(args.mass_ratio)
    if args.json:
        print_json(tuning.to_json())
        return 0
    mu = tuning.mass_ratio
    rows = [
        ("mass ratio mu", f"{mu:.6g}", "m_a/m_main"),
        ("frequency ratio beta", f"{tuning.frequency_ratio:.6f}", "1/sqrt(1+mu)"),
        ("damping ratio zeta", f"{tuning.zeta_main:.6f}",
         "c/(2 m_a omega_main), numerical minimax"),
        ("  closed form", f"{absorber.optimal_damping_ratio_closed_form(mu):.6f}",
         "sqrt(3 mu/(4 (1+mu)(2+mu)))"),
        ("peak |A/theta_st|", f"{tuning.peak_amplification:.6f}", "at the optimum"),
        ("  P, Q height", f"{absorber.fixed_point_height(mu):.6f}", "sqrt(2/(mu (1+mu)))"),
    ]
    width = max(len(r[0]) for r in rows)
    for name, value, note in rows:
        print(f"{name:<{width}}  {value:>10}  {note}")
    return 0


def _tune_vehicle(args) -> int:

    tuning = tune_vehicle_absorber(Vehicle.load(args.model))
    if args.json:
        print_json(tuning.to_json())
        return 0
    b, p, f = tuning.bounce, tuning.pitch, tuning.file
    print(f"{tuning.vehicle}: absorber tuned for its own mass and inertia ratios")
    print(f"bounce: mu = m_e/m_b = {b.mass_ratio:.5g}, car body {tuning.main_bounce_hz:.4f} Hz, "
          f"beta {b.frequency_ratio:.5f} -> absorber {b.frequency_ratio * tuning.main_bounce_hz:.4f}"
          f" Hz, zeta {b.zeta_main:.5f}")
    print(f"pitch:  mu = J_e/J_b = {p.mass_ratio:.5g}, car body {tuning.main_pitch_hz:.4f} Hz, "
          f"beta {p.frequency_ratio:.5f} -> absorber {p.frequency_ratio * tuning.main_pitch_hz:.4f}"
          f" Hz (zeta {p.zeta_main:.4f} optimal, {tuning.pitch_damping_ratio:.4f} from c_e)")
    rows = [("k_e per support", tuning.stiffness_per_side_n_per_m,
             f["stiffness_per_side_n_per_m"], "N/m"),
            (f"  per mount ({tuning.mounts} mounts)", tuning.stiffness_per_mount_n_per_m,
             f["stiffness_per_side_n_per_m"] / (tuning.mounts // 2), "N/m"),
            ("c_e per support", tuning.damping_per_side_n_s_per_m,
             f["damping_per_side_n_s_per_m"], "N s/m"),
            ("l_e half support span", tuning.half_support_span_m, f["half_support_span_m"], "m")]
    print(f"{'':<26} {'tuned':>12} {'vehicle file':>13}")
    for name, tuned, now, unit in rows:
        print(f"{name:<26} {tuned:>12.6g} {now:>13.6g}  {unit}")
    return 0


def _tune_unit(args) -> int:

    if args.model is None or args.unit is None:
        raise InputError("--unit needs --model (the vehicle) and --mode needs --unit")
    t = tune_unit(Vehicle.load(args.model), args.unit, args.mode)
    if args.json:
        print_json(t.to_json())
        return 0
    b = t.tuning
    print(f"{t.vehicle}: unit '{t.unit}' tuned against the {t.target_mode} "
          f"({t.target_frequency_hz:.4f} Hz without the unit)")
    print(f"mu = m / M_eff = {b.mass_ratio:.5g} (effective mass of the mode at the unit's "
          f"supports {t.effective_mass_kg:.6g} kg), beta {b.frequency_ratio:.5f} -> unit "
          f"{t.tuned_frequency_hz:.4f} Hz (now {t.unit_frequency_hz:.4f} Hz), zeta "
          f"{b.damping_ratio:.5f}")
    f = t.file
    print(f"{'':<26} {'tuned':>12} {'vehicle file':>13}")
    for name, tuned, now, unit in (
            ("k per support", t.stiffness_per_support_n_per_m,
             f["stiffness_per_support_n_per_m"], "N/m"),
            (f"  per mount ({t.mounts} mounts)", t.stiffness_per_support_n_per_m / (t.mounts // 2),
             f["stiffness_per_support_n_per_m"] / (t.mounts // 2), "N/m"),
            ("c per support", t.damping_per_support_n_s_per_m,
             f["damping_per_support_n_s_per_m"], "N s/m")):
        print(f"{name:<26} {tuned:>12.6g} {now:>13.6g}  {unit}")
    print("overrides: " + ", ".join(f"{k} = {v:.6g}" for k, v in t.overrides.items()))
    return 0
