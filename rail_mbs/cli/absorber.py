"""``rail-mbs absorber tune``: optimal 2-DOF absorber tuning for a mass ratio (SPEC §5)."""

from __future__ import annotations

import argparse

from ._common import positive_float, print_json

__all__ = ["register"]

_DESCRIPTION = """\
Optimal tuning of a dynamic vibration absorber on an undamped main system (SPEC §5):
frequency ratio beta = omega_absorber/omega_main = 1/sqrt(1+mu) (fixed points P and Q equally
high) and the damping ratio zeta = c/(2 m_a omega_main) that minimises the peak of the main
mass's acceleration amplification |A/theta_st| (numerical minimax). All quantities are
dimensionless. For pitch use the inertia ratio J_e/J_b as the mass ratio."""


def register(subparsers) -> None:
    """Add the ``absorber`` command and its ``tune`` sub-command."""
    parser = subparsers.add_parser(
        "absorber", help="dynamic vibration absorber theory (tuning)",
        description="Dynamic vibration absorber theory (SPEC §5). Dimensionless ratios.")
    sub = parser.add_subparsers(dest="absorber_command", metavar="SUBCOMMAND")
    sub.required = True
    tune = sub.add_parser("tune", help="optimal frequency and damping ratio for a mass ratio",
                          description=_DESCRIPTION,
                          formatter_class=argparse.RawDescriptionHelpFormatter)
    tune.add_argument("--mass-ratio", type=positive_float, required=True, metavar="MU",
                      help="absorber mass over main mass, m_e/m_b (or inertia ratio J_e/J_b), "
                           "a positive number, e.g. 0.1")
    tune.add_argument("--json", action="store_true",
                      help='print {"mass_ratio", "frequency_ratio", "damping_ratio", '
                           '"peak_amplification"} as JSON')
    tune.set_defaults(func=_tune)


def _tune(args) -> int:
    from ..absorber import theory as absorber

    tuning = absorber.tune(args.mass_ratio)
    if args.json:
        print_json(tuning.to_json())
        return 0
    mu = tuning.mass_ratio
    rows = [
        ("mass ratio mu", f"{mu:.6g}", "m_a/m_main"),
        ("frequency ratio beta", f"{tuning.frequency_ratio:.6f}", "1/sqrt(1+mu)"),
        ("damping ratio zeta", f"{tuning.damping_ratio:.6f}",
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
