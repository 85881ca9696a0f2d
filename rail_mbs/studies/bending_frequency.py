"""Beyond the paper: Sperling index at the centre and above the bogies against the car body's
first bending frequency (flexible body, EI varied), with and without the equipment absorber,
the rigid body as the limit (linear engine).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..plotting import new_figure
from ..sweep.definition import sweep_from_dict
from ..sweep.run import SweepResult
from ..tables import markdown_table
from ..vehicle.definition import Vehicle
from ..vehicle.elements import bodies
from ..vehicle.outputs import POINT_TITLES, POINTS
from .common import SPERLING_METRICS, run_study_sweep

__all__ = ["BENDING_FREQUENCIES_HZ", "first_bending_hz", "bending_frequency_sweep",
           "BendingFrequencyStudy", "bending_frequency_study"]

BENDING_FREQUENCIES_HZ = tuple(float(f) for f in np.arange(6.0, 14.01, 0.5))


def first_bending_hz(vehicle: Vehicle) -> float:
    """Free-free first bending frequency (Hz) of a flexible vehicle's car body."""
    return float(bodies(vehicle)[0].bending.natural_frequencies_hz()[0])


def bending_frequency_sweep(model: str = "crh-trailer-flexible", spectrum: str = "german-high",
                            speed_kmh: float = 350.0, frequencies_hz=BENDING_FREQUENCIES_HZ):
    """The first-bending-frequency study as a sweep (linear engine).

    Grid: ``car_body.bending_stiffness`` EI = EI_0 (f/f_0)² for each free-free first bending
    frequency f (Hz; f_0, EI_0 the model's own), since f ∝ √EI. Cases: with / without
    absorber on the flexible body, then the same with ``car_body.bending_modes = 0`` (the
    rigid limit, the same for every EI).
    """
    vehicle = Vehicle.load(model)
    if not vehicle.car_body.is_flexible:
        raise InputError(f"bending frequency study: model '{model}' has a rigid car body "
                         "(car_body.bending_modes = 0); use a flexible one such as "
                         "crh-trailer-flexible")
    f0, ei0 = first_bending_hz(vehicle), vehicle.car_body.bending_stiffness
    return sweep_from_dict({
        "engine": "linear", "model": model, "metrics": list(SPERLING_METRICS),
        "base": {"spectrum": spectrum, "speed_kmh": float(speed_kmh)},
        "grid": {"car_body.bending_stiffness": [ei0 * (float(f) / f0) ** 2
                                                for f in frequencies_hz]},
        "cases": [{"absorber": True}, {"absorber": False},
                  {"absorber": True, "car_body.bending_modes": 0},
                  {"absorber": False, "car_body.bending_modes": 0}],
    }, origin="bending_frequency.toml")


@dataclass
class BendingFrequencyStudy:
    """W_z at the three car-body points against the free-free first bending frequency."""

    frequencies_hz: list
    speed_kmh: float
    flexible: dict            # "with_absorber"/"without_absorber" -> point -> [W_z]
    rigid: dict               # "with_absorber"/"without_absorber" -> point -> W_z
    model_frequency_hz: float
    result: SweepResult = field(repr=False, default=None)

    def plot(self):

        fig, axes = new_figure(1, 3, width=13, height=4.0)
        for ax, p in zip(np.atleast_1d(axes).ravel(), POINTS):
            for variant, colour in (("with_absorber", "tab:blue"),
                                    ("without_absorber", "tab:orange")):
                label = variant.replace("_", " ")
                ax.plot(self.frequencies_hz, self.flexible[variant][p], "o-", color=colour,
                        ms=3, label=f"flexible, {label}")
                ax.axhline(self.rigid[variant][p], color=colour, ls="--",
                           label=f"rigid body, {label}")
            ax.axvline(self.model_frequency_hz, color="grey", ls=":", lw=1,
                       label=f"vehicle file {self.model_frequency_hz:.1f} Hz")
            ax.set_xlabel("car body first bending frequency, free-free (Hz)")
            ax.set_ylabel("Sperling W_z")
            ax.set_title(POINT_TITLES[p], fontsize=9)
        np.atleast_1d(axes).ravel()[0].legend(fontsize=7)
        fig.suptitle(f"Sperling index vs car body bending frequency, {self.speed_kmh:g} km/h",
                     fontsize=10)
        fig.tight_layout()
        return fig

    def to_json(self) -> dict:
        return {"speed_kmh": self.speed_kmh, "first_bending_frequency_hz": self.frequencies_hz,
                "model_first_bending_frequency_hz": self.model_frequency_hz,
                "sperling_flexible": self.flexible, "sperling_rigid": self.rigid,
                "status": self.result.status() if self.result is not None else []}

    def table_markdown(self, every: int = 2) -> str:
        rows = []
        for i in range(0, len(self.frequencies_hz), every):
            row = [f"{self.frequencies_hz[i]:g}"]
            for p in POINTS:
                row += [f"{self.flexible['without_absorber'][p][i]:.3f}",
                        f"{self.flexible['with_absorber'][p][i]:.3f}"]
            rows.append(row)
        rows.append(["rigid"] + [f"{self.rigid[v][p]:.3f}" for p in POINTS
                                 for v in ("without_absorber", "with_absorber")])
        header = ["f_1 (Hz)"] + [f"{POINT_TITLES[p]}: {c}" for p in POINTS
                                 for c in ("without", "with")]
        return markdown_table(header, rows)


def bending_frequency_study(model: str = "crh-trailer-flexible", spectrum: str = "german-high",
                            speed_kmh: float = 350.0, frequencies_hz=BENDING_FREQUENCIES_HZ, *,
                            out_dir=None, executor=None, progress: bool = True, workers=None,
                            fresh: bool = False) -> BendingFrequencyStudy:
    """W_z at the centre and above the bogies against the first bending frequency; see
    :func:`bending_frequency_sweep`."""
    sweep = bending_frequency_sweep(model, spectrum, speed_kmh, frequencies_hz)
    result = run_study_sweep(sweep, out_dir, executor, progress, workers, fresh)
    n = len(frequencies_hz)
    flexible, rigid = {}, {}
    for block, variant in enumerate(("with_absorber", "without_absorber")):
        flexible[variant] = {p: [float(x) for x in result.values(f"sperling.{p}")
                                 [block * n:(block + 1) * n]] for p in POINTS}
        rigid[variant] = {p: float(result.values(f"sperling.{p}")[(block + 2) * n])
                          for p in POINTS}
    return BendingFrequencyStudy([float(f) for f in frequencies_hz], float(speed_kmh), flexible,
                                 rigid, first_bending_hz(Vehicle.load(model)), result)
