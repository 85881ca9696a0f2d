"""What a reproduction run is: the paper's items in order, and the record lengths and case
counts of the full and the quick run (SI: s, km/h).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..studies.equipment_stiffness import FIG16_STIFFNESS_PER_MOUNT
from ..studies.p2_force import P2_SPEEDS_KMH


__all__ = ["PAPER_ITEMS", "Settings", "FULL", "QUICK", "REPORT_DPI"]


#: The docs/theory.md §8 items, in the paper's order; the report names each.
PAPER_ITEMS = ("Fig. 2", "Table 2/3 (linear)", "Fig. 4", "Fig. 5", "Fig. 6", "Fig. 7", "Fig. 8",
              "Fig. 9", "Fig. 12", "Fig. 13", "Fig. 15", "Table 3", "Fig. 16")


@dataclass(frozen=True)
class Settings:
    """Record lengths and case counts of a run (SI: s, km/h)."""

    name: str
    fig15_duration_s: float
    fig15_seed: int
    fig16_check_duration_s: float
    amplitude_duration_s: float
    amplitude_scales: tuple
    sweep16_per_mount: tuple
    sweep16_duration_s: float
    monte_carlo_seeds: tuple
    monte_carlo_duration_s: float
    optimise_speeds_kmh: tuple
    optimise_evaluations: int
    speed_step_kmh: float
    hslds_tolerance_duration_s: float
    wheel_rail_duration_s: float
    p2_speeds_kmh: tuple
    #: The user's speed range (``--speeds``, km/h) for the items that sweep the ride over
    #: speed (Fig. 7, the absorber optimisation, the layout, the joint mount tuning); None:
    #: each item's own.
    speeds_kmh: tuple | None = None

    def speeds(self, own) -> tuple:
        """The speeds of an item that sweeps the ride over speed: the user's, else ``own``."""
        return tuple(float(v) for v in (own if self.speeds_kmh is None else self.speeds_kmh))

FULL = Settings("full", fig15_duration_s=600.0, fig15_seed=1, fig16_check_duration_s=120.0,
                amplitude_duration_s=120.0, amplitude_scales=(0.5, 1.0, 2.0, 4.0),
                sweep16_per_mount=FIG16_STIFFNESS_PER_MOUNT,
                sweep16_duration_s=120.0, monte_carlo_seeds=tuple(range(1, 33)),
                monte_carlo_duration_s=120.0,
                optimise_speeds_kmh=tuple(float(v) for v in range(200, 401, 25)),
                optimise_evaluations=300, speed_step_kmh=10.0, hslds_tolerance_duration_s=60.0,
                wheel_rail_duration_s=3.0, p2_speeds_kmh=P2_SPEEDS_KMH)

QUICK = Settings("quick", fig15_duration_s=60.0, fig15_seed=1, fig16_check_duration_s=40.0,
                 amplitude_duration_s=40.0, amplitude_scales=(0.5, 1.0, 2.0, 4.0),
                 sweep16_per_mount=(12e3, 18e3, 23.5e3, 32e3, 45e3), sweep16_duration_s=40.0,
                 monte_carlo_seeds=(1, 2, 3, 4), monte_carlo_duration_s=40.0,
                 optimise_speeds_kmh=(200.0, 300.0, 400.0), optimise_evaluations=150,
                 speed_step_kmh=25.0, hslds_tolerance_duration_s=20.0,
                 wheel_rail_duration_s=2.0, p2_speeds_kmh=(200.0,))

#: Resolution of the report's figures (PNG, dots per inch).
REPORT_DPI = 100
