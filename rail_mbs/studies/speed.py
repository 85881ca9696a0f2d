"""Fig. 7 of the source paper on the sweep machinery: the Sperling index at the car-body centre and
above the bogies vs speed, with and without absorber (linear engine).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..sweep.definition import sweep_from_dict
from ..sweep.run import SweepResult
from ..tables import markdown_table
from ..vehicle.outputs import POINT_TITLES, POINTS
from .common import run_study_sweep
from .linear import RideTable, plot_fig7

__all__ = ["FIG7_SPEEDS_KMH", "speed_sweep", "SpeedStudy", "speed_study"]

FIG7_SPEEDS_KMH = tuple(float(v) for v in range(200, 401, 10))


def speed_sweep(model: str = "crh-trailer", spectrum: str = "german-high",
                speeds_kmh=FIG7_SPEEDS_KMH):
    """Fig. 7 as a sweep: cases with / without absorber × speed (km/h); linear engine."""
    return sweep_from_dict({
        "engine": "linear", "model": model,
        "metrics": [f"{kind}.{p}" for kind in ("sperling", "sperling_cubic", "wb_rms")
                    for p in POINTS],
        "base": {"spectrum": spectrum},
        "grid": {"speed_kmh": [float(v) for v in speeds_kmh]},
        "cases": [{"absorber": True}, {"absorber": False}],
    }, origin="fig07_speed.toml")


@dataclass
class SpeedStudy:
    """Ride indices vs speed with and without absorber (``RideTable`` each)."""

    speeds_kmh: list
    with_absorber: object
    without_absorber: object
    result: SweepResult = field(repr=False)

    def plot(self, key: str = "sperling"):
        """Fig. 7 (:func:`rail_mbs.studies.linear.plot_fig7`)."""

        return plot_fig7(self.with_absorber, self.without_absorber, key=key)

    def to_json(self) -> dict:
        return {"speeds_kmh": list(self.speeds_kmh),
                "with_absorber": dict(self.with_absorber.sperling),
                "without_absorber": dict(self.without_absorber.sperling),
                "sperling_lines": {"with_absorber": dict(self.with_absorber.sperling_cubic),
                                   "without_absorber": dict(self.without_absorber.sperling_cubic),
                                   "window_s": 5.0},
                "sperling_cubic": {"with_absorber": dict(self.with_absorber.sperling_cubic),
                                   "without_absorber": dict(self.without_absorber.sperling_cubic),
                                   "window_s": 5.0},
                "wb_rms_m_s2": {"with_absorber": dict(self.with_absorber.wb_rms),
                                "without_absorber": dict(self.without_absorber.wb_rms)}}

    def table_markdown(self, every: int = 5) -> str:
        """Sperling W_z (RMS route) at every ``every``-th speed, with / without absorber."""
        rows = []
        for i in range(0, len(self.speeds_kmh), every):
            row = [f"{self.speeds_kmh[i]:g}"]
            for p in POINTS:
                w1 = self.with_absorber.sperling[p][i]
                w0 = self.without_absorber.sperling[p][i]
                row += [f"{w0:.3f}", f"{w1:.3f}", f"{w1 - w0:+.3f}"]
            rows.append(row)
        header = ["speed (km/h)"] + [f"{POINT_TITLES[p]}: {c}" for p in POINTS
                                     for c in ("without", "with", "Δ")]
        return markdown_table(header, rows)


def speed_study(model: str = "crh-trailer", spectrum: str = "german-high",
                speeds_kmh=FIG7_SPEEDS_KMH, *, out_dir=None, executor=None,
                progress: bool = True, workers=None, fresh: bool = False) -> SpeedStudy:
    """Fig. 7 on the sweep machinery; see :func:`speed_sweep`."""

    sweep = speed_sweep(model, spectrum, speeds_kmh)
    result = run_study_sweep(sweep, out_dir, executor, progress, workers, fresh)
    speeds = [float(v) for v in speeds_kmh]
    n = len(speeds)
    tables = []
    for block, label in ((0, "with absorber"), (1, "without absorber")):
        table = RideTable(speeds, label=label)
        for kind in ("sperling", "sperling_cubic", "wb_rms"):
            getattr(table, kind).update({
                p: [float(x) for x in result.values(f"{kind}.{p}")[block * n:(block + 1) * n]]
                for p in POINTS})
        tables.append(table)
    return SpeedStudy(speeds, tables[0], tables[1], result)
