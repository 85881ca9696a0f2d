"""The layout of a car with several equipment units: every unit as a passive mass on stiff
mounts, as a tuned absorber, and as a tuned absorber on HSLDS mounts; the Sperling index at
the three car-body points over speed and each unit's static sag (linear engine, one sweep).

* vehicle file: the units as the file gives them (the reference);
* passive: each unit on stiff rubber mounts, an 8 Hz bounce on a fixed body with 10 % of
  critical damping (carried, not tuned);
* tuned: each unit tuned by the fixed points against the car-body mode it targets
  (:func:`rail_mbs.absorber.tuning.tune_unit`, the mass ratio against the mode's effective
  mass at the unit's supports), one unit after another against the file's other units;
* HSLDS: the tuned stiffness realised by each unit's HSLDS mounts designed from its own load
  (:func:`rail_mbs.isolator.design.design_isolator`); the linear engine takes each mount by
  its tangent at the design point, so the ride is the tuned layout's to the design's
  tolerance, while the static sag is the mount's own, a fraction of a linear mount's. A unit
  no disc stack carries keeps its linear tuned mounts (said in ``notes``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..absorber.tuning import tune_unit
from ..errors import InputError, IsolatorDesignError
from ..isolator.design import design_isolator
from ..plotting import new_figure
from ..sweep.definition import sweep_from_dict
from ..sweep.run import SweepResult
from ..tables import markdown_table
from ..vehicle.definition import GRAVITY, Vehicle
from ..vehicle.outputs import POINTS
from .common import SPERLING_METRICS, run_study_sweep

__all__ = ["LAYOUT_MODEL", "LAYOUTS", "PASSIVE_FREQUENCY_HZ", "PASSIVE_DAMPING_RATIO",
           "layout_overrides", "layout_sweep", "LayoutStudy", "layout_study"]

LAYOUT_MODEL = "crh-trailer-3-equipment"
LAYOUTS = ("vehicle file", "passive", "tuned", "hslds")
#: Stiff mounts of the passive layout: bounce frequency (Hz) and damping ratio.
PASSIVE_FREQUENCY_HZ, PASSIVE_DAMPING_RATIO = 8.0, 0.1


def layout_overrides(vehicle: Vehicle) -> tuple[dict, dict, list]:
    """(layout -> overrides, layout -> unit -> static sag m, notes) for every unit."""
    overrides = {name: {} for name in LAYOUTS}
    sag = {name: {} for name in LAYOUTS}
    notes = []
    omega = 2 * math.pi * PASSIVE_FREQUENCY_HZ
    for unit in vehicle.equipment:
        key = f"equipment.{unit.name}"
        sag["vehicle file"][unit.name] = unit.mass * GRAVITY / (2 * unit.stiffness_per_support)
        k = unit.mass * omega ** 2 / 2
        overrides["passive"].update({f"{key}.stiffness_per_support": k,
                                     f"{key}.damping_per_support":
                                         PASSIVE_DAMPING_RATIO * unit.mass * omega})
        sag["passive"][unit.name] = unit.mass * GRAVITY / (2 * k)
        tuned = tune_unit(vehicle, unit.name)
        k_tuned = tuned.stiffness_per_support_n_per_m
        tuned_keys = {f"{key}.stiffness_per_support": k_tuned,
                      f"{key}.damping_per_support": tuned.damping_per_support_n_s_per_m}
        overrides["tuned"].update(tuned_keys)
        sag["tuned"][unit.name] = unit.mass * GRAVITY / (2 * k_tuned)
        per_support = unit.mounts // 2
        try:
            design = design_isolator(unit.mass, unit.mounts,
                                     target_stiffness_n_per_m=k_tuned / per_support,
                                     working_range_m=unit.working_range)
        except IsolatorDesignError as exc:
            notes.append(f"{unit.name}: no HSLDS mount for the tuned {k_tuned:.4g} N/m per "
                         f"support ({' '.join(str(exc).split())[:160]}); linear tuned mounts")
            overrides["hslds"].update(tuned_keys)
            sag["hslds"][unit.name] = sag["tuned"][unit.name]
            continue
        overrides["hslds"].update({f"{key}.stiffness_per_support":
                                   design.tangent_stiffness_n_per_m * per_support,
                                   f"{key}.damping_per_support":
                                   tuned.damping_per_support_n_s_per_m})
        sag["hslds"][unit.name] = float(design.static_deflection_m)
    return overrides, sag, notes


def layout_sweep(model: str, speeds_kmh, spectrum: str = "german-high"):
    """The study as a sweep: one case per layout (its overrides) times the speeds."""
    vehicle = Vehicle.load(model)
    if vehicle.is_short_form or not vehicle.equipment:
        raise InputError(f"layout study: '{model}' has no [[equipment]] list")
    overrides, _, _ = layout_overrides(vehicle)
    return sweep_from_dict({
        "engine": "linear", "model": model, "metrics": list(SPERLING_METRICS),
        "base": {"spectrum": spectrum},
        "grid": {"speed_kmh": [float(v) for v in speeds_kmh]},
        "cases": [overrides[name] for name in LAYOUTS],
    }, origin="layout.toml")


@dataclass
class LayoutStudy:
    """W_z per layout, point and speed; each unit's static sag per layout."""

    model: str
    speeds_kmh: list
    sperling: dict            # layout -> point -> [W_z per speed]
    sag_m: dict               # layout -> unit -> m
    notes: list
    result: SweepResult = field(repr=False, default=None)

    def worst(self, layout: str) -> list:
        return [max(self.sperling[layout][p][i] for p in POINTS)
                for i in range(len(self.speeds_kmh))]

    def to_json(self) -> dict:
        return {"model": self.model, "speeds_kmh": self.speeds_kmh, "sperling": self.sperling,
                "worst": {name: self.worst(name) for name in self.sperling},
                "static_sag_m": self.sag_m, "notes": self.notes,
                "status": self.result.status() if self.result is not None else []}

    def table_markdown(self) -> str:
        units = list(next(iter(self.sag_m.values())))
        header = ["layout"] + [f"worst W_z {v:g} km/h" for v in self.speeds_kmh] + [
            f"sag {u} (mm)" for u in units]
        rows = [[name] + [f"{w:.3f}" for w in self.worst(name)]
                + [f"{1e3 * self.sag_m[name][u]:.1f}" for u in units] for name in self.sperling]
        return markdown_table(header, rows)

    def plot(self):

        fig, axes = new_figure(1, len(POINTS), width=13, height=4.0)
        for ax, p in zip(axes.ravel(), POINTS):
            for name in self.sperling:
                ax.plot(self.speeds_kmh, self.sperling[name][p], "o-", ms=3, label=name)
            ax.set_xlabel("speed (km/h)")
            ax.set_ylabel("Sperling W_z")
            ax.set_title(p, fontsize=9)
        axes.ravel()[0].legend(fontsize=8)
        fig.suptitle(f"Layout of the equipment units, {self.model}", fontsize=10)
        fig.tight_layout()
        return fig


def layout_study(model: str = LAYOUT_MODEL, speeds_kmh=(200.0, 250.0, 300.0, 350.0, 400.0),
                 spectrum: str = "german-high", *, out_dir=None, executor=None,
                 progress: bool = True, workers=None, fresh: bool = False) -> LayoutStudy:
    """W_z of the three layouts over speed and the units' static sag; see the module text."""
    sweep = layout_sweep(model, speeds_kmh, spectrum)
    result = run_study_sweep(sweep, out_dir, executor, progress, workers, fresh)
    _, sag, notes = layout_overrides(Vehicle.load(model))
    n = len(speeds_kmh)
    sperling = {name: {p: [float(x) for x in result.values(f"sperling.{p}")[k * n:(k + 1) * n]]
                       for p in POINTS} for k, name in enumerate(LAYOUTS)}
    return LayoutStudy(model, [float(v) for v in speeds_kmh], sperling, sag, notes, result)
