"""Where to hang it: the Sperling index at the car body centre and above both bogies, and their
worst, against the position of one equipment unit along the car body, on the flexible body and
on the rigid one (linear engine, one sweep; the first bending mode's nodes marked).

The unit keeps its mass, mounts and span; only ``equipment.<unit>.position`` moves, over every
place where both its supports stay on the car body. On the flexible body a unit near a
bending node hardly couples to that mode; near the centre or the ends it does most.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..lazy import scipy_optimize
from ..plotting import new_figure
from ..sweep.definition import sweep_from_dict
from ..sweep.run import SweepResult
from ..tables import markdown_table
from ..vehicle.definition import Vehicle
from ..vehicle.elements import bodies
from ..vehicle.equipment import support_extent_m
from ..vehicle.outputs import POINT_TITLES, POINTS
from .common import SPERLING_METRICS, run_study_sweep

__all__ = ["PLACEMENT_MODEL", "PLACEMENT_UNIT", "placement_positions", "bending_nodes_m",
           "placement_sweep", "PlacementStudy", "placement_study"]

#: The vehicle and unit of the report's study when the report's vehicle has no list of units.
PLACEMENT_MODEL = "crh-trailer-flexible-3-equipment"
PLACEMENT_UNIT = "converter_front"


def placement_positions(vehicle: Vehicle, unit: str, step_m: float = 0.5) -> list:
    """Positions (m) every ``step_m`` over which both supports of ``unit`` stay on the body."""
    extent, _ = support_extent_m(vehicle.car_body.to_dict())
    reach = extent - vehicle.unit(unit).half_support_span
    n = int(np.floor(reach / step_m + 1e-9))
    return [float(step_m * i) for i in range(-n, n + 1)]


def bending_nodes_m(vehicle: Vehicle) -> list:
    """Body-local x (m) of the first bending mode's two nodes (±0.276 L), [] for a rigid body."""
    beam = bodies(vehicle)[0].bending
    if beam is None:
        return []
    half = 0.5 * beam.length_m
    root = scipy_optimize().brentq(lambda x: beam.shapes(x)[0, 0], 0.05 * half, 0.95 * half,
                                   xtol=1e-12)
    return [-float(root), float(root)]


def placement_sweep(model: str, unit: str, spectrum: str = "german-high",
                    speed_kmh: float = 350.0, step_m: float = 0.5):
    """The study as a sweep: ``equipment.<unit>.position`` over :func:`placement_positions`;
    cases: the vehicle as it is and, for a flexible body, the same with ``bending_modes = 0``."""
    vehicle = Vehicle.load(model)
    if vehicle.is_short_form or unit not in [u.name for u in vehicle.equipment]:
        names = [u.name for u in vehicle.equipment if not u.short_form]
        raise InputError(f"placement study: '{model}' has no [[equipment]] unit '{unit}' "
                         f"(units: {', '.join(names) or 'none'}; the [absorber] short form "
                         "has no position key)")
    cases = [{}]
    if vehicle.car_body.is_flexible:
        cases.append({"car_body.bending_modes": 0})
    return sweep_from_dict({
        "engine": "linear", "model": model, "metrics": list(SPERLING_METRICS),
        "base": {"spectrum": spectrum, "speed_kmh": float(speed_kmh)},
        "grid": {f"equipment.{unit}.position": placement_positions(vehicle, unit, step_m)},
        "cases": cases,
    }, origin="placement.toml")


@dataclass
class PlacementStudy:
    """W_z at the three points (and the worst) against one unit's position."""

    model: str
    unit: str
    speed_kmh: float
    positions_m: list
    sperling: dict            # "flexible"/"rigid" -> point -> [W_z]
    file_position_m: float
    nodes_m: list
    result: SweepResult = field(repr=False, default=None)

    def worst(self, body: str) -> list:
        """The largest W_z of the three points at each position."""
        return [max(self.sperling[body][p][i] for p in POINTS)
                for i in range(len(self.positions_m))]

    def best(self, body: str) -> tuple[float, float]:
        """(position m, worst W_z) where the worst point's W_z is smallest."""
        worst = self.worst(body)
        i = int(np.argmin(worst))
        return self.positions_m[i], worst[i]

    def plot(self):

        bodies_here = list(self.sperling)
        fig, axes = new_figure(1, len(bodies_here), width=6.5 * len(bodies_here), height=4.2)
        for ax, body in zip(np.atleast_1d(axes).ravel(), bodies_here):
            for p, colour in zip(POINTS, ("tab:blue", "tab:orange", "tab:green")):
                ax.plot(self.positions_m, self.sperling[body][p], "-", color=colour, lw=1.2,
                        label=POINT_TITLES[p])
            ax.plot(self.positions_m, self.worst(body), "k--", lw=1.0, label="worst point")
            if body == "flexible":
                for n, x in enumerate(self.nodes_m):
                    ax.axvline(x, color="grey", ls=":", lw=1,
                               label="first bending nodes" if n == 0 else None)
            ax.axvline(self.file_position_m, color="tab:red", ls="-.", lw=0.8,
                       label=f"vehicle file ({self.file_position_m:+g} m)")
            ax.set_xlabel(f"position of {self.unit} (m, forward +)")
            ax.set_ylabel("Sperling W_z")
            ax.set_title(f"{body} car body", fontsize=9)
            ax.legend(fontsize=7)
        fig.suptitle(f"Where to hang {self.unit}: {self.model}, {self.speed_kmh:g} km/h",
                     fontsize=10)
        fig.tight_layout()
        return fig

    def to_json(self) -> dict:
        return {"model": self.model, "unit": self.unit, "speed_kmh": self.speed_kmh,
                "positions_m": self.positions_m, "sperling": self.sperling,
                "worst": {b: self.worst(b) for b in self.sperling},
                "best": {b: dict(zip(("position_m", "worst_sperling"), self.best(b)))
                         for b in self.sperling},
                "file_position_m": self.file_position_m, "bending_nodes_m": self.nodes_m,
                "status": self.result.status() if self.result is not None else []}

    def table_markdown(self, every: int = 1) -> str:
        header = ["position (m)"] + [f"{b}: {POINT_TITLES[p]}" for b in self.sperling
                                     for p in POINTS] + [f"{b}: worst" for b in self.sperling]
        rows = []
        for i in range(0, len(self.positions_m), every):
            rows.append([f"{self.positions_m[i]:+g}"]
                        + [f"{self.sperling[b][p][i]:.3f}" for b in self.sperling
                           for p in POINTS]
                        + [f"{self.worst(b)[i]:.3f}" for b in self.sperling])
        return markdown_table(header, rows)


def placement_study(model: str = PLACEMENT_MODEL, unit: str = PLACEMENT_UNIT,
                    spectrum: str = "german-high", speed_kmh: float = 350.0,
                    step_m: float = 0.5, *, out_dir=None, executor=None, progress: bool = True,
                    workers=None, fresh: bool = False) -> PlacementStudy:
    """W_z at the centre and above the bogies against the position of ``unit``; see
    :func:`placement_sweep`."""
    sweep = placement_sweep(model, unit, spectrum, speed_kmh, step_m)
    result = run_study_sweep(sweep, out_dir, executor, progress, workers, fresh)
    vehicle = Vehicle.load(model)
    positions = placement_positions(vehicle, unit, step_m)
    n = len(positions)
    labels = ["flexible", "rigid"] if vehicle.car_body.is_flexible else ["rigid"]
    sperling = {body: {p: [float(x) for x in result.values(f"sperling.{p}")[k * n:(k + 1) * n]]
                       for p in POINTS} for k, body in enumerate(labels)}
    return PlacementStudy(model, unit, float(speed_kmh), positions, sperling,
                          vehicle.unit(unit).position, bending_nodes_m(vehicle), result)
