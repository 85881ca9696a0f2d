"""Beyond the paper: the equipment suspension frequency 0.5–15 Hz on the rigid and on the
flexible body: the paper's soft (HSLDS) suspension for the rigid modes against a stiff one tuned
to the bending mode, each body's best frequency (linear engine).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..absorber.tuning import zeta_own
from ..plotting import new_figure
from ..sweep.definition import sweep_from_dict
from ..tables import markdown_table
from ..track.spectra import load_spectrum
from ..vehicle.definition import Vehicle
from ..vehicle.outputs import POINT_TITLES, POINTS
from .common import SPERLING_METRICS, parabolic_minimum, run_study_sweep
from .linear import ride_vs_speed

__all__ = ["EQUIPMENT_FREQUENCIES_HZ", "RIGID_LIMIT", "equipment_frequency_sweeps", "EquipmentFrequencyStudy",
           "equipment_frequency_study"]

EQUIPMENT_FREQUENCIES_HZ = tuple(float(f) for f in np.geomspace(0.5, 15.0, 31))


def _equipment_cases(vehicle: Vehicle, frequencies_hz) -> list:
    """Absorber stiffness and damping per support for each suspension frequency (Hz) at the
    vehicle's own absorber damping ratio: two supports, k = m_e ω²/2, c = ζ m_e ω."""
    ab = vehicle.absorber
    zeta = zeta_own(ab)
    cases = []
    for f in frequencies_hz:
        omega = 2 * math.pi * float(f)
        cases.append({"absorber.stiffness_per_side": ab.mass * omega ** 2 / 2.0,
                      "absorber.damping_per_side": zeta * ab.mass * omega})
    return cases


#: The overrides that make a flexible body its own rigid limit (EI -> infinity).
RIGID_LIMIT = {"car_body.bending_modes": 0}


def _body(model, flexible_model) -> Vehicle:
    """The vehicle of one body: ``model``, or (None) the flexible model's own rigid limit."""
    if model is None:
        return Vehicle.load(flexible_model).with_overrides(RIGID_LIMIT)
    return Vehicle.load(model)


def equipment_frequency_sweeps(rigid_model: str = "crh-trailer",
                               flexible_model: str = "crh-trailer-flexible",
                               spectrum: str = "german-high", speed_kmh: float = 350.0,
                               frequencies_hz=EQUIPMENT_FREQUENCIES_HZ):
    """The equipment-suspension-frequency study as two sweeps (rigid, flexible body; linear
    engine): one case per frequency f (Hz), the absorber's bounce frequency √(2 k_e/m_e)
    = 2π f with its damping ratio kept at the vehicle file's (see :func:`_equipment_cases`).
    ``rigid_model = None``: the flexible model's own body with ``car_body.bending_modes = 0``."""
    out = []
    for label, model in (("rigid", rigid_model), ("flexible", flexible_model)):
        vehicle = _body(model, flexible_model)
        base = {"spectrum": spectrum, "speed_kmh": float(speed_kmh), "absorber": True}
        out.append(sweep_from_dict({
            "engine": "linear", "model": model or flexible_model,
            "metrics": list(SPERLING_METRICS),
            "base": base if model else base | RIGID_LIMIT,
            "cases": _equipment_cases(vehicle, frequencies_hz),
        }, origin=f"equipment_frequency_{label}.toml"))
    return out


@dataclass
class EquipmentFrequencyStudy:
    """W_z at the three points against the equipment suspension frequency, rigid and flexible
    body; per body the best frequency (smallest worst-point W_z) and the vehicle file's."""

    frequencies_hz: list
    speed_kmh: float
    zeta_own: float            # the equipment's damping ratio against its own frequency
    sperling: dict            # "rigid"/"flexible" -> point -> [W_z]
    best: dict                # body -> {"frequency_hz", "grid_frequency_hz", "sperling"}
    design: dict              # body -> {"frequency_hz", "sperling"}
    results: list = field(repr=False, default_factory=list)

    def plot(self):

        fig, axes = new_figure(1, 2, width=12, height=5.2)
        for ax, body in zip(np.atleast_1d(axes).ravel(), ("rigid", "flexible")):
            for p in POINTS:
                ax.plot(self.frequencies_hz, self.sperling[body][p], "o-", ms=3,
                        label=POINT_TITLES[p])
            ax.axvline(self.best[body]["frequency_hz"], color="tab:red",
                       label=f"best {self.best[body]['frequency_hz']:.2f} Hz")
            ax.axvline(self.design[body]["frequency_hz"], color="grey", ls="--",
                       label=f"vehicle file (HSLDS design) "
                             f"{self.design[body]['frequency_hz']:.2f} Hz")
            ax.set_xscale("log")
            ax.set_xlabel("equipment suspension frequency √(2k_e/m_e)/2π (Hz)")
            ax.set_ylabel("Sperling W_z")
            ax.set_title(f"{body} car body", fontsize=9)
            # below the axes: the curves fill the panel's corners
            ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
        fig.suptitle(f"Equipment suspension frequency, {self.speed_kmh:g} km/h, damping ratio "
                     f"{self.zeta_own:.3f}", fontsize=10)
        fig.tight_layout()
        return fig

    def to_json(self) -> dict:
        return {"speed_kmh": self.speed_kmh, "frequencies_hz": self.frequencies_hz,
                "zeta_own": self.zeta_own, "damping_ratio": self.zeta_own,
                "sperling": self.sperling,
                "best": self.best, "design": self.design,
                "status": {body: r.status() for body, r in zip(("rigid", "flexible"),
                                                               self.results)}}

    def table_markdown(self) -> str:
        rows = []
        for body in ("rigid", "flexible"):
            for what, entry in (("best", self.best[body]),
                                ("vehicle file (HSLDS design)", self.design[body])):
                rows.append([body, what, f"{entry['frequency_hz']:.2f}"]
                            + [f"{entry['sperling'][p]:.3f}" for p in POINTS])
        return markdown_table(["car body", "equipment suspension", "f (Hz)"]
                              + [f"W_z {POINT_TITLES[p]}" for p in POINTS], rows)


def equipment_frequency_study(rigid_model: str = "crh-trailer",
                              flexible_model: str = "crh-trailer-flexible",
                              spectrum: str = "german-high", speed_kmh: float = 350.0,
                              frequencies_hz=EQUIPMENT_FREQUENCIES_HZ, *, out_dir=None,
                              executor=None, progress: bool = True, workers=None,
                              fresh: bool = False) -> EquipmentFrequencyStudy:
    """Equipment suspension frequency 0.5–15 Hz on the rigid and the flexible body; see
    :func:`equipment_frequency_sweeps`. The best frequency minimises the largest W_z of the
    three points: a parabola in log f through the grid minimum, its W_z evaluated there (the
    grid minimum when that is no better)."""
    freqs = [float(f) for f in frequencies_hz]
    sperling, best, design, results = {}, {}, {}, []
    for body, sweep, model in zip(("rigid", "flexible"),
                                  equipment_frequency_sweeps(rigid_model, flexible_model,
                                                             spectrum, speed_kmh, freqs),
                                  (rigid_model, flexible_model)):
        # one case per frequency (k_e and c_e together): no sweep figure, the study plots
        result = run_study_sweep(sweep, out_dir, executor, progress, workers, fresh, plot=False)
        results.append(result)
        sperling[body] = {p: [float(x) for x in result.values(f"sperling.{p}")] for p in POINTS}
        worst = np.max([sperling[body][p] for p in POINTS], axis=0)
        f_best, f_grid = parabolic_minimum(freqs, worst)
        vehicle = _body(model, flexible_model)
        tuned = vehicle.with_overrides(_equipment_cases(vehicle, [f_best])[0])
        table = ride_vs_speed(tuned, load_spectrum(spectrum), [float(speed_kmh)])
        at_best = {p: float(table.sperling[p][0]) for p in POINTS}
        i_grid = freqs.index(f_grid)
        if max(at_best.values()) > worst[i_grid]:   # the parabola missed: keep the grid point
            f_best = f_grid
            at_best = {p: sperling[body][p][i_grid] for p in POINTS}
        best[body] = {"frequency_hz": f_best, "grid_frequency_hz": f_grid, "sperling": at_best}
        ab = vehicle.absorber
        own = ride_vs_speed(vehicle, load_spectrum(spectrum), [float(speed_kmh)])
        design[body] = {"frequency_hz": math.sqrt(2 * ab.stiffness_per_side / ab.mass)
                        / (2 * math.pi),
                        "sperling": {p: float(own.sperling[p][0]) for p in POINTS}}
    ab = _body(rigid_model, flexible_model).absorber
    zeta = zeta_own(ab)
    return EquipmentFrequencyStudy(freqs, float(speed_kmh), zeta, sperling, best, design,
                                   results)
