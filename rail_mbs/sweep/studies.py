"""Studies on the sweep machinery, and two that go beyond the paper.

Each study is a function ``f(params) -> result`` whose result has ``.plot()``, ``.to_json()``
and ``.table_markdown()``; the sweep-based ones build a :class:`rail_mbs.sweep.run.Sweep` (the same
definitions as ``scripts/sweeps/*.toml``) and run it through :func:`rail_mbs.sweep.run.run_sweep`,
so they run on a local pool or a Dask cluster, and resume from ``out_dir`` when given.

* :func:`speed_study` — the paper's Fig. 7: Sperling index at the car-body centre and above the
  bogies vs speed, with and without absorber (linear engine).
* :func:`ratio_study` — Fig. 8 in numbers: car-body bounce / pitch acceleration RMS in
  0.3–3 Hz vs the mass ratio μ_m and the inertia ratio μ_J, every absorber re-tuned by
  :func:`rail_mbs.studies.linear.retune_absorber`.
* :func:`equipment_stiffness_study` — Fig. 16: car-body bounce vs the equipment suspension
  stiffness per mount (4 mounts), with the optimum (linear or Exudyn engine).
* :func:`monte_carlo_study` — beyond the paper: the Exudyn run repeated over track seeds;
  mean and spread of the Welch PSD against the PEM PSD, and the band-RMS ratios.
* :func:`optimise_absorber` — beyond the paper: k_e, c_e and the pitch support half-span l_e
  minimising the worst Sperling index over 200–400 km/h (``scipy.optimize``, linear model),
  beside the paper's design and the fixed-point re-tune.
* :func:`bending_frequency_study` — beyond the paper: Sperling index at the centre and above
  the bogies against the car body's first bending frequency (flexible body, EI varied), with
  and without the equipment absorber, the rigid body as the limit (linear engine).
* :func:`equipment_frequency_study` — beyond the paper: the equipment suspension frequency
  0.5–15 Hz on the rigid and on the flexible body: the paper's soft (HSLDS) suspension for the
  rigid modes against a stiff one tuned to the bending mode, each body's best frequency.
* :func:`hslds_tolerance_study` — beyond the paper: the HSLDS mount as built under
  manufacturing and load tolerances (disc force, equipment mass, rubber stiffness), with and
  without the seat re-set on installation; static numbers of the mount and the Exudyn run's
  W_z, peak travel and stop contact (engine ``exudyn``).
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar

from ..checks import check_choice
from ..errors import InputError, IsolatorDesignError
from ..isolator.design import design_hslds_mounts
from ..linear.model import LinearModel
from ..linear.pem import default_frequency_grid, pem_psd, pem_psd_speeds
from ..mbs.analysis import compare_with_pem
from ..plotting import new_figure, pyplot
from ..ride.indices import sperling_from_psd
from ..scenario import Scenario
from ..studies.linear import RideTable, evaluate_case, plot_fig7, retune_absorber, ride_vs_speed
from ..track.spectra import load_spectrum
from ..vehicle.definition import Vehicle
from ..vehicle.elements import bodies
from ..vehicle.outputs import POINT_TITLES, POINTS, RIGID_BAND_HZ, band_label
from .definition import sweep_from_dict
from .engines import _flatten_metrics
from .run import SweepResult, run_sweep

__all__ = [
    "POINTS",
    "FIG7_SPEEDS_KMH",
    "speed_sweep",
    "speed_study",
    "SpeedStudy",
    "ratio_sweeps",
    "ratio_study",
    "RatioStudy",
    "equipment_stiffness_sweep",
    "equipment_stiffness_study",
    "EquipmentStiffnessStudy",
    "monte_carlo_sweep",
    "monte_carlo_study",
    "MonteCarloStudy",
    "optimise_absorber",
    "AbsorberOptimum",
    "worst_sperling",
    "BENDING_FREQUENCIES_HZ",
    "EQUIPMENT_FREQUENCIES_HZ",
    "bending_frequency_sweep",
    "bending_frequency_study",
    "BendingFrequencyStudy",
    "equipment_frequency_sweeps",
    "equipment_frequency_study",
    "EquipmentFrequencyStudy",
    "HSLDS_TOLERANCES",
    "hslds_tolerance_sweep",
    "hslds_tolerance_study",
    "HSLDSToleranceStudy",
    "WHEEL_RAIL_JOINT_DEPTHS_M",
    "wheel_rail_sweep",
    "wheel_rail_study",
    "WheelRailStudy",
]

FIG7_SPEEDS_KMH = tuple(float(v) for v in range(200, 401, 10))
BOUNCE_BAND = "band_rms.bounce_0.3_3"
PITCH_BAND = "band_rms.pitch_0.3_3"


def _run(sweep, out_dir, executor, progress, workers=None, fresh=False,
         plot: bool = True) -> SweepResult:
    """Run ``sweep`` into ``out_dir/<name>``, the name of its sweep file without ``.toml``."""
    name = sweep.origin.removesuffix(".toml")
    target = None if out_dir is None else f"{out_dir}/{name}"
    return run_sweep(sweep, target, executor=executor, workers=workers, progress=progress,
                     fresh=fresh, label=name, plot=plot)


def _md_table(header, rows) -> str:
    """A Markdown table (cells converted with ``str``, a ``|`` in a cell escaped so that it
    does not split the cell, as in ``|A/θ_st|``); also the report's."""
    def cell(value) -> str:
        return str(value).replace("|", "\\|")

    lines = ["| " + " | ".join(map(cell, header)) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(map(cell, row)) + " |" for row in rows]
    return "\n".join(lines)


# ------------------------------------------------------------------------------ Fig. 7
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
        return _md_table(header, rows)


def speed_study(model: str = "crh-trailer", spectrum: str = "german-high",
                speeds_kmh=FIG7_SPEEDS_KMH, *, out_dir=None, executor=None,
                progress: bool = True, workers=None, fresh: bool = False) -> SpeedStudy:
    """Fig. 7 on the sweep machinery; see :func:`speed_sweep`."""

    sweep = speed_sweep(model, spectrum, speeds_kmh)
    result = _run(sweep, out_dir, executor, progress, workers, fresh)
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


# ------------------------------------------------------------------------------ Fig. 8
FIG8_MASS_RATIOS = (0.025, 0.05, 0.075, 0.1, 0.125, 0.154, 0.175, 0.2, 0.25, 0.3)
FIG8_INERTIA_RATIOS = (0.005, 0.01, 0.015, 0.02, 0.027, 0.035, 0.05, 0.075, 0.1)


def ratio_sweeps(model: str = "crh-trailer", spectrum: str = "german-high",
                 speed_kmh: float = 350.0, mass_ratios=FIG8_MASS_RATIOS,
                 inertia_ratios=FIG8_INERTIA_RATIOS):
    """Fig. 8 as two sweeps (mass ratio, inertia ratio); the absorber is re-tuned per case."""
    metrics = [BOUNCE_BAND, PITCH_BAND] + [f"sperling.{p}" for p in POINTS]
    base = {"spectrum": spectrum, "speed_kmh": float(speed_kmh), "absorber": True}

    def one(key, ratios):
        return sweep_from_dict({"engine": "linear", "model": model, "metrics": metrics,
                                "base": base, "grid": {key: [float(r) for r in ratios]}},
                               origin=f"fig08_{key}.toml")

    return one("mass_ratio", mass_ratios), one("inertia_ratio", inertia_ratios)


@dataclass
class RatioStudy:
    mass_ratios: list
    inertia_ratios: list
    bounce_rms: list          # m/s², 0.3–3 Hz, per mass ratio
    pitch_rms: list           # rad/s², 0.3–3 Hz, per inertia ratio
    baseline: dict            # without absorber: metric -> value
    own: dict                 # the vehicle's own ratios and its as-designed values
    speed_kmh: float
    results: tuple = field(repr=False, default=())

    def reduction_percent(self, kind: str) -> list:
        values, ref = ((self.bounce_rms, self.baseline[BOUNCE_BAND]) if kind == "bounce"
                       else (self.pitch_rms, self.baseline[PITCH_BAND]))
        return [100.0 * (1 - v / ref) for v in values]

    def plot(self):

        fig, axes = new_figure(1, 2, width=11, height=4.0)
        ax_b, ax_p = axes.ravel()
        ax_b.plot(self.mass_ratios, self.bounce_rms, "o-", label="absorber re-tuned per μ_m")
        ax_b.axhline(self.baseline[BOUNCE_BAND], color="k", ls="--", label="without absorber")
        ax_b.axvline(self.own["mass_ratio"], color="grey", lw=0.8, ls=":")
        ax_b.set_xlabel("mass ratio μ_m = m_e/m_b")
        ax_b.set_ylabel("car body bounce acc. RMS 0.3–3 Hz (m/s²)")
        ax_p.plot(self.inertia_ratios, self.pitch_rms, "o-", color="tab:green",
                  label="pitch support re-tuned per μ_J")
        ax_p.axhline(self.baseline[PITCH_BAND], color="k", ls="--", label="without absorber")
        ax_p.axvline(self.own["inertia_ratio"], color="grey", lw=0.8, ls=":")
        ax_p.set_xlabel("inertia ratio μ_J = J_e/J_b")
        ax_p.set_ylabel("car body pitch acc. RMS 0.3–3 Hz (rad/s²)")
        for ax in (ax_b, ax_p):
            ax.legend(fontsize=8)
        fig.suptitle(f"Mass and inertia ratio (sweeps), {self.speed_kmh:g} km/h; dotted: the "
                     f"vehicle's own ratios", fontsize=10)
        fig.tight_layout()
        return fig

    def to_json(self) -> dict:
        return {"speed_kmh": self.speed_kmh, "mass_ratios": self.mass_ratios,
                "bounce_rms_0.3_3_m_s2": self.bounce_rms,
                "bounce_reduction_percent": self.reduction_percent("bounce"),
                "inertia_ratios": self.inertia_ratios, "pitch_rms_0.3_3_rad_s2": self.pitch_rms,
                "pitch_reduction_percent": self.reduction_percent("pitch"),
                "without_absorber": self.baseline, "own_ratios": self.own}

    def table_markdown(self) -> str:
        rb = self.reduction_percent("bounce")
        rp = self.reduction_percent("pitch")
        a = _md_table(["μ_m", "bounce RMS 0.3–3 Hz (m/s²)", "reduction vs no absorber"],
                      [[f"{m:g}", f"{v:.4g}", f"{r:.1f} %"]
                       for m, v, r in zip(self.mass_ratios, self.bounce_rms, rb)])
        b = _md_table(["μ_J", "pitch RMS 0.3–3 Hz (rad/s²)", "reduction vs no absorber"],
                      [[f"{m:g}", f"{v:.4g}", f"{r:.1f} %"]
                       for m, v, r in zip(self.inertia_ratios, self.pitch_rms, rp)])
        return a + "\n\n" + b


def ratio_study(model: str = "crh-trailer", spectrum: str = "german-high",
                speed_kmh: float = 350.0, mass_ratios=FIG8_MASS_RATIOS,
                inertia_ratios=FIG8_INERTIA_RATIOS, *, out_dir=None, executor=None,
                progress: bool = True, workers=None, fresh: bool = False) -> RatioStudy:
    """Fig. 8 on the sweep machinery; see :func:`ratio_sweeps`."""

    mass, inertia = ratio_sweeps(model, spectrum, speed_kmh, mass_ratios, inertia_ratios)
    r_mass = _run(mass, out_dir, executor, progress, workers, fresh)
    r_inertia = _run(inertia, out_dir, executor, progress, workers, fresh)
    base = _flatten_metrics(evaluate_case({"model": model, "spectrum": spectrum,
                                           "speed_kmh": float(speed_kmh), "absorber": False}))
    vehicle = Vehicle.load(model)
    own = {"mass_ratio": vehicle.absorber.mass / vehicle.car_body.mass,
           "inertia_ratio": vehicle.absorber.pitch_inertia / vehicle.car_body.pitch_inertia}
    return RatioStudy(list(map(float, mass_ratios)), list(map(float, inertia_ratios)),
                      r_mass.values(BOUNCE_BAND), r_inertia.values(PITCH_BAND),
                      {k: base[k] for k in (BOUNCE_BAND, PITCH_BAND)} |
                      {f"sperling.{p}": base[f"sperling.{p}"] for p in POINTS},
                      own, float(speed_kmh), (r_mass, r_inertia))


# ------------------------------------------------------------------------------ Fig. 16
FIG16_STIFFNESS_PER_MOUNT = tuple(float(k) for k in
                                  (8e3, 12e3, 16e3, 20e3, 23.5e3, 27e3, 32e3, 40e3, 50e3, 65e3))


def equipment_stiffness_sweep(engine: str = "linear", model: str = "crh-trailer",
                              stiffness_per_mount=FIG16_STIFFNESS_PER_MOUNT, mounts: int = 4,
                              speed_kmh: float = 350.0, spectrum: str = "german-high",
                              isolator: str = "linear", duration_s: float = 120.0,
                              seed: int = 1):
    """Fig. 16 as a sweep over the equipment suspension stiffness per mount (N/m).

    With ``mounts`` isolators, half at each support, the support stiffness is
    ``absorber.stiffness_per_side = mounts/2 × stiffness per mount``; the grid runs over that
    vehicle key. The damping per support is kept.
    """
    per_side = [float(k) * mounts / 2 for k in stiffness_per_mount]
    base = {"spectrum": spectrum, "speed_kmh": float(speed_kmh), "absorber": True,
            "absorber.mounts": int(mounts)}
    if engine != "linear":
        base |= {"isolator": isolator, "duration": float(duration_s), "seed": int(seed)}
    return sweep_from_dict({"engine": engine, "model": model,
                            "metrics": [BOUNCE_BAND, "sperling.centre", PITCH_BAND],
                            "base": base, "grid": {"absorber.stiffness_per_side": per_side}},
                           origin=f"fig16_equipment_stiffness_{engine}.toml")


#: Criteria the equipment-stiffness optimum can minimise, and the sweep metric of each.
STIFFNESS_CRITERIA = {
    "bounce_rms": "car body bounce acceleration RMS in 0.3-3 Hz, m/s^2",
    "sperling_centre": "Sperling index W_z at the car body centre (RMS route)",
}
_CRITERION_METRIC = {"bounce_rms": BOUNCE_BAND, "sperling_centre": "sperling.centre"}


@dataclass
class EquipmentStiffnessStudy:
    """Fig. 16: the car body's response over the equipment suspension stiffness per mount.

    Attributes
    ----------
    engine : str
        Sweep engine that evaluated the grid: "linear" (PEM) or "exudyn-pem" (Exudyn runs,
        Welch).
    stiffness_per_mount : list
        Swept stiffness of one mount, N/m (``mounts/2`` mounts per support).
    mounts : int
    bounce_rms : list
        Car-body bounce acceleration RMS in 0.3–3 Hz per grid point, m/s².
    sperling_centre : list
        W_z at the car body centre per grid point.
    criterion_name : str
        Key of :data:`STIFFNESS_CRITERIA` minimised; ``criterion`` its values on the grid.
    optimum_per_mount, optimum_criterion : float
        The optimum, N/m, and the criterion there: for the linear engine a bounded scalar
        search in log k around the grid minimum (each evaluation one linear sweep case); for
        the Exudyn engine a parabola in log k through the grid minimum.
    grid_optimum_per_mount : float
        The grid point with the smallest criterion, N/m.
    design_per_mount, file_criterion : float
        The vehicle file's mount stiffness (N/m) and the criterion there (linear engine; NaN
        for the Exudyn engine).
    fixed_point_per_mount : float
        The fixed-point tuning of the absorber theory (docs/theory.md §5), N/m.
    no_absorber_criterion : float
        The criterion of the vehicle without the absorber (PEM).
    exudyn_check : dict or None
        An Exudyn run with HSLDS mounts designed for the optimum: Welch/PEM band-RMS ratios and
        its ride indices (None if not asked for; ``{"error": ...}`` if no mount exists).
    psd_f_hz, psd_bounce, psd_label
        Car-body bounce PSD per grid point ((m/s²)²/Hz; PEM or Welch).
    speed_kmh, spectrum : float, str
    result : SweepResult
    """

    engine: str
    stiffness_per_mount: list
    mounts: int
    bounce_rms: list
    sperling_centre: list
    criterion_name: str
    criterion: list
    optimum_per_mount: float
    optimum_criterion: float
    grid_optimum_per_mount: float
    design_per_mount: float
    file_criterion: float
    fixed_point_per_mount: float
    no_absorber_criterion: float
    exudyn_check: dict | None = None
    psd_f_hz: np.ndarray = field(repr=False, default=None)
    psd_bounce: list = field(repr=False, default_factory=list)
    psd_label: str = ""
    speed_kmh: float = 350.0
    spectrum: str = "german-high"
    result: SweepResult = field(repr=False, default=None)

    # names of the earlier linear-only study, kept for scripts written against it
    @property
    def optimum_stiffness_n_per_m(self) -> float:
        return self.optimum_per_mount

    @property
    def file_stiffness_n_per_m(self) -> float:
        return self.design_per_mount

    def plot(self, n_curves: int = 7):
        """Left: bounce PSD for up to ``n_curves`` grid points; right: the criterion over the
        stiffness with the optimum, the vehicle file's, the fixed-point tuning and the vehicle
        without absorber."""
        fig, axes = new_figure(1, 2, width=13.0, height=4.8)
        ax_psd, ax_k = axes.ravel()
        cmap = pyplot().colormaps["viridis"]
        ks = np.asarray(self.stiffness_per_mount, dtype=float)
        drawn = [i for i, p in enumerate(self.psd_bounce) if p is not None]
        picks = [drawn[j] for j in np.unique(np.linspace(0, len(drawn) - 1, min(
            n_curves, len(drawn))).round().astype(int))] if drawn else []
        for n, i in enumerate(picks):
            keep = (self.psd_f_hz >= 0.2) & (self.psd_f_hz <= 20.0)
            ax_psd.loglog(self.psd_f_hz[keep], np.asarray(self.psd_bounce[i])[keep],
                          color=cmap(n / max(len(picks) - 1, 1)), lw=1.0,
                          label=f"{ks[i] / 1e3:.3g} kN/m")
        ax_psd.set_xlabel("frequency (Hz)")
        ax_psd.set_ylabel("car body bounce PSD ((m/s$^2$)$^2$/Hz)")
        ax_psd.set_title(f"bounce PSD per mount stiffness ({self.psd_label})", fontsize=9)
        ax_psd.legend(fontsize=7, title="per mount", title_fontsize=7)
        ax_k.semilogx(ks / 1e3, self.criterion, "o-", ms=3,
                      label=STIFFNESS_CRITERIA[self.criterion_name].split(",")[0])
        if math.isfinite(self.optimum_per_mount):
            ax_k.axvline(self.optimum_per_mount / 1e3, color="tab:red", ls="--",
                         label=f"optimum {self.optimum_per_mount / 1e3:.3g} kN/m")
        ax_k.axvline(self.design_per_mount / 1e3, color="0.4", ls=":",
                     label=f"vehicle file {self.design_per_mount / 1e3:.3g} kN/m")
        ax_k.axvline(self.fixed_point_per_mount / 1e3, color="tab:green", ls="-.",
                     label=f"fixed-point tuning {self.fixed_point_per_mount / 1e3:.3g} kN/m")
        ax_k.axhline(self.no_absorber_criterion, color="k", lw=0.8, label="no absorber")
        ax_k.set_xlabel(f"equipment stiffness per mount (kN/m), {self.mounts} mounts")
        ax_k.set_ylabel("bounce RMS 0.3-3 Hz (m/s$^2$)" if self.criterion_name == "bounce_rms"
                        else "Sperling W_z at centre")
        check = self.exudyn_check or {}
        ax_k.set_title(f"{self.engine} engine, {self.speed_kmh:g} km/h" + (
            f"; Exudyn HSLDS at the optimum: Welch/PEM {check['bounce_ratio_0.3_3']:.3f}"
            if "bounce_ratio_0.3_3" in check else ""), fontsize=9)
        ax_k.legend(fontsize=7)
        fig.tight_layout()
        return fig

    def to_json(self) -> dict:
        return {
            "engine": self.engine, "mounts": self.mounts, "speed_kmh": self.speed_kmh,
            "spectrum": self.spectrum, "criterion": self.criterion_name,
            "criterion_meaning": STIFFNESS_CRITERIA[self.criterion_name],
            "stiffness_per_mount_n_per_m": list(self.stiffness_per_mount),
            "mount_stiffness_n_per_m": list(self.stiffness_per_mount),
            "bounce_rms_0.3_3_m_s2": list(self.bounce_rms),
            "sperling_centre": list(self.sperling_centre),
            "criterion_values": list(self.criterion),
            "optimum_stiffness_per_mount_n_per_m": self.optimum_per_mount,
            "optimum_stiffness_n_per_m": self.optimum_per_mount,
            "optimum_criterion": self.optimum_criterion,
            "grid_optimum_stiffness_per_mount_n_per_m": self.grid_optimum_per_mount,
            "design_stiffness_per_mount_n_per_m": self.design_per_mount,
            "file_stiffness_n_per_m": self.design_per_mount,
            "file_criterion": self.file_criterion,
            "fixed_point_stiffness_per_mount_n_per_m": self.fixed_point_per_mount,
            "no_absorber_criterion": self.no_absorber_criterion,
            "exudyn_check": self.exudyn_check,
            "status": self.result.status() if self.result is not None else [],
        }

    def table_markdown(self) -> str:
        status = self.result.status() if self.result is not None else ["ok"] * len(self.bounce_rms)
        rows = [[f"{k / 1e3:g}", f"{b:.4g}", f"{w:.3f}", s]
                for k, b, w, s in zip(self.stiffness_per_mount, self.bounce_rms,
                                      self.sperling_centre, status)]
        table = _md_table(["k per mount (kN/m)", "bounce RMS 0.3–3 Hz (m/s²)",
                           "W_z centre", "status"], rows)
        summary = _md_table(["design", "k per mount (kN/m)",
                             f"criterion: {STIFFNESS_CRITERIA[self.criterion_name]}"], [
            ["optimum", f"{self.optimum_per_mount / 1e3:.2f}", f"{self.optimum_criterion:.4g}"],
            ["grid minimum", f"{self.grid_optimum_per_mount / 1e3:.2f}", ""],
            ["vehicle file (paper design)", f"{self.design_per_mount / 1e3:.2f}",
             f"{self.file_criterion:.4g}" if math.isfinite(self.file_criterion) else "–"],
            ["fixed-point tuning (docs/theory.md §5)", f"{self.fixed_point_per_mount / 1e3:.2f}",
             ""],
            ["without absorber", "–", f"{self.no_absorber_criterion:.4g}"]])
        return table + "\n\n" + summary


def _parabolic_minimum(x, y) -> tuple[float, float]:
    """(refined, grid) minimum of y over x, the refined one by a parabola in log x through the
    grid minimum and its neighbours (the grid value at an end of the grid)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(y)
    if not ok.any():
        return math.nan, math.nan
    i = int(np.nanargmin(np.where(ok, y, np.nan)))
    grid = float(x[i])
    if i == 0 or i == len(x) - 1 or not (ok[i - 1] and ok[i + 1]):
        return grid, grid
    u = np.log(x[i - 1:i + 2])
    a, b, _ = np.polyfit(u, y[i - 1:i + 2], 2)
    if a <= 0:
        return grid, grid
    return float(np.exp(np.clip(-b / (2 * a), u[0], u[2]))), grid


def equipment_stiffness_study(engine: str = "linear", model: str = "crh-trailer",
                              stiffness_per_mount=None, mounts: int = 4,
                              speed_kmh: float = 350.0, spectrum: str = "german-high",
                              isolator: str = "linear", duration_s: float = 120.0,
                              seed: int = 1, *, criterion: str = "bounce_rms",
                              exudyn_check: bool = False, check_duration_s: float = 120.0,
                              out_dir=None, executor=None, progress: bool = True, workers=None,
                              fresh: bool = False) -> EquipmentStiffnessStudy:
    """Fig. 16 on the sweep machinery, with the engine as an option.

    Parameters
    ----------
    engine : {"linear", "exudyn-pem"}
        "linear": each grid point a linear-model case (PEM); the optimum refined by a bounded
        scalar search in log k, each evaluation one more linear case. "exudyn-pem": each grid
        point an Exudyn run (``isolator``, ``duration_s``, ``seed``), Welch band RMS; the
        optimum by a parabola in log k through the grid minimum.
    model : str
        Vehicle name or path.
    stiffness_per_mount : sequence of float, optional
        Grid, N/m. Default: 25 values log-spaced over 0.2–5 × the file's for the linear engine,
        :data:`FIG16_STIFFNESS_PER_MOUNT` for the Exudyn one.
    mounts : int
        Mounts in all, half at each support.
    criterion : {"bounce_rms", "sperling_centre"}
        What is minimised (:data:`STIFFNESS_CRITERIA`).
    exudyn_check : bool
        Design HSLDS mounts for the optimum and run the Exudyn model (``check_duration_s``,
        ``seed``) against the PEM.
    out_dir, executor, progress, workers, fresh
        As :func:`rail_mbs.sweep.run.run_sweep`.
    """
    check_choice("engine", engine, ("linear", "exudyn-pem"))
    check_choice("criterion", criterion, STIFFNESS_CRITERIA)
    model = _model_file(model)
    vehicle = Vehicle.load(model)
    if vehicle.absorber is None:
        raise InputError("equipment stiffness study: the vehicle has no absorber")
    per_mount = 2.0 / mounts          # mounts per support = mounts/2
    file_per_mount = vehicle.absorber.stiffness_per_side * 2.0 / vehicle.absorber.mounts
    if stiffness_per_mount is None:
        stiffness_per_mount = (file_per_mount * np.geomspace(0.2, 5.0, 25) if engine == "linear"
                               else FIG16_STIFFNESS_PER_MOUNT)
    ks = [float(k) for k in stiffness_per_mount]
    sweep = equipment_stiffness_sweep(engine, model, ks, mounts, speed_kmh, spectrum, isolator,
                                      duration_s, seed)
    result = _run(sweep, out_dir, executor, progress, workers, fresh)
    metric = _CRITERION_METRIC[criterion]
    values = np.asarray(result.values(metric), dtype=float)
    spec = load_spectrum(spectrum)

    first = sweep.expand()[0].params | {"model": model}

    def linear_case(k):   # the sweep's own case function, at any stiffness
        case = first | {"absorber.stiffness_per_side": k / per_mount}
        return _flatten_metrics(evaluate_case(case))[metric]

    finite = np.isfinite(values)
    grid_opt = float(ks[int(np.nanargmin(np.where(finite, values, np.nan)))]) \
        if finite.any() else math.nan
    if engine == "linear" and finite.any():
        i = int(np.nanargmin(values))
        lo, hi = math.log10(ks[max(i - 1, 0)]), math.log10(ks[min(i + 1, len(ks) - 1)])
        k_opt, c_opt = ks[i], float(values[i])
        if hi > lo:
            search = minimize_scalar(lambda x: linear_case(10 ** x), bounds=(lo, hi),
                                     method="bounded", options={"xatol": 1e-4})
            if float(search.fun) <= c_opt:
                k_opt, c_opt = float(10 ** search.x), float(search.fun)
    else:
        k_opt, _ = _parabolic_minimum(ks, values)
        c_opt = float(np.interp(math.log(k_opt), np.log(ks), values)) \
            if math.isfinite(k_opt) else math.nan
    if engine == "linear":
        file_case = first | {"absorber.stiffness_per_side": vehicle.absorber.stiffness_per_side,
                             "absorber.mounts": vehicle.absorber.mounts}
        file_value = _flatten_metrics(evaluate_case(file_case))[metric]
    else:   # one more Exudyn run is not worth it: the grid brackets the file's value
        file_value = math.nan
    bare = pem_psd(LinearModel.from_vehicle(vehicle.without_absorber()), spec, speed_kmh)
    bare_value = (bare.band_rms("bounce", 0.3, 3.0) if criterion == "bounce_rms"
                  else float(sperling_from_psd(bare.f_hz, bare["centre"])))
    fixed = retune_absorber(vehicle).absorber.stiffness_per_side * per_mount
    if engine == "linear":
        f_hz = default_frequency_grid(f_max=20.0)
        curves = [pem_psd(LinearModel.from_vehicle(vehicle.with_overrides(
            {"absorber.mounts": int(mounts), "absorber.stiffness_per_side": k / per_mount})),
            spec, speed_kmh, f_hz)["bounce"] for k in ks]
        label = "linear model, PEM"
    else:
        f_hz, curves = None, []
        for record in result.records:
            metrics = record["metrics"] if record and record["status"] == "ok" else {}
            if "welch.bounce" in metrics:
                f_hz = np.asarray(metrics["welch.f_hz"])
                curves.append(np.asarray(metrics["welch.bounce"]))
            else:
                curves.append(None)
        label = f"Exudyn, {isolator} isolators, Welch, {duration_s:g} s"
    check = None
    if exudyn_check and math.isfinite(k_opt):
        check = _exudyn_check(vehicle, k_opt, mounts, speed_kmh, spectrum, check_duration_s,
                              seed)
    return EquipmentStiffnessStudy(
        engine=engine, stiffness_per_mount=ks, mounts=int(mounts),
        bounce_rms=result.values(BOUNCE_BAND), sperling_centre=result.values("sperling.centre"),
        criterion_name=criterion, criterion=values.tolist(), optimum_per_mount=float(k_opt),
        optimum_criterion=float(c_opt), grid_optimum_per_mount=grid_opt,
        design_per_mount=float(file_per_mount), file_criterion=float(file_value),
        fixed_point_per_mount=float(fixed), no_absorber_criterion=float(bare_value),
        exudyn_check=check, psd_f_hz=f_hz, psd_bounce=curves, psd_label=label,
        speed_kmh=float(speed_kmh), spectrum=spectrum, result=result)


def _model_file(model) -> str:
    """A vehicle name or path for the sweep cases; a :class:`Vehicle` must be its own file's
    (sweep cases load the vehicle in the worker, by name or path)."""
    if not isinstance(model, Vehicle):
        return model
    path = Path(model.path) if model.path else None
    if path is None or not path.is_file() or Vehicle.load(path).digest != model.digest:
        raise InputError(f"vehicle '{model.name}': a sweep needs a vehicle file; this one was "
                         "changed after loading (write it to a TOML file first)")
    return str(path)


def _exudyn_check(vehicle, k_opt, mounts, speed_kmh, spectrum, duration_s, seed) -> dict:
    """HSLDS mounts designed for ``k_opt`` per mount, run in the Exudyn model against PEM."""
    tuned = vehicle.with_overrides({"absorber.mounts": int(mounts),
                                    "absorber.stiffness_per_side": k_opt * mounts / 2.0})
    tuned = tuned.with_isolator("hslds")
    try:
        design = design_hslds_mounts(tuned)
    except IsolatorDesignError as exc:
        return {"mount_stiffness_n_per_m": k_opt, "error": str(exc)}
    scenario = Scenario(speed_kmh=speed_kmh, spectrum=spectrum, seed=seed, duration_s=duration_s)
    comparison = compare_with_pem(tuned, scenario, isolator="hslds")
    summary = comparison.summary
    rigid = band_label(*RIGID_BAND_HZ)
    return {"mount_stiffness_n_per_m": k_opt, "isolator": "hslds",
            "simulated_time_s": summary["simulated_time_s"], "seed": seed,
            "bounce_ratio_0.3_3": comparison.ratios["bounce"][rigid],
            "centre_ratio_0.3_3": comparison.ratios["centre"][rigid],
            "sperling": summary.get("sperling"),
            "hslds_static_deflection_m": design.static_deflection_m,
            "linear_static_deflection_m": design.linear_static_deflection_m}


# ------------------------------------------------------------------------------ Monte Carlo
MONTE_CARLO_OUTPUTS = ("bounce", "pitch", "centre", "leading", "trailing")


def monte_carlo_sweep(seeds=tuple(range(1, 17)), model: str = "crh-trailer",
                      speed_kmh: float = 350.0, spectrum: str = "german-high",
                      isolator: str = "hslds", duration_s: float = 120.0):
    """The Exudyn run repeated over track seeds (one ``exudyn-pem`` case per seed)."""
    return sweep_from_dict({
        "engine": "exudyn-pem", "model": model,
        "metrics": [f"ratio.{o}_0.3_3" for o in MONTE_CARLO_OUTPUTS]
        + [f"sperling.{p}" for p in POINTS],
        "base": {"spectrum": spectrum, "speed_kmh": float(speed_kmh), "absorber": True,
                 "isolator": isolator, "duration": float(duration_s)},
        "grid": {"seed": [int(s) for s in seeds]}}, origin="monte_carlo_exudyn.toml")


@dataclass
class MonteCarloStudy:
    seeds: list
    f_hz: np.ndarray = field(repr=False)
    welch: dict = field(repr=False)          # output -> (n_ok, n_f) array
    pem_f_hz: np.ndarray = field(repr=False)
    pem: dict = field(repr=False)            # output -> PEM PSD on pem_f_hz
    band_ratio: dict = field(default_factory=dict)     # output -> per-seed Welch/PEM RMS ratio
    sperling: dict = field(default_factory=dict)       # point -> per-seed W_z
    sperling_pem: dict = field(default_factory=dict)   # point -> W_z of the PEM PSD
    isolator: str = ""
    duration_s: float = 0.0
    speed_kmh: float = 350.0
    result: SweepResult = field(repr=False, default=None)

    def summary(self) -> dict:
        out = {}
        for o, values in self.band_ratio.items():
            v = np.asarray([x for x in values if math.isfinite(x)])
            out[o] = {"mean": float(v.mean()) if v.size else math.nan,
                      "std": float(v.std(ddof=1)) if v.size > 1 else math.nan,
                      "min": float(v.min()) if v.size else math.nan,
                      "max": float(v.max()) if v.size else math.nan, "n": int(v.size)}
        return out

    def plot(self, outputs=("bounce", "pitch", "centre", "trailing")):

        fig, axes = new_figure(2, 2, width=11.5, height=7.5)
        for ax, o in zip(np.asarray(axes).ravel(), outputs):
            w = self.welch[o]
            if w.size:
                mean, std = w.mean(axis=0), w.std(axis=0, ddof=1) if len(w) > 1 else 0 * w[0]
                keep = self.f_hz > 0
                ax.fill_between(self.f_hz[keep], w.min(axis=0)[keep], w.max(axis=0)[keep],
                                color="tab:blue", alpha=0.15, lw=0, label="Welch min–max")
                ax.fill_between(self.f_hz[keep], np.maximum(mean - std, 1e-30)[keep],
                                (mean + std)[keep], color="tab:blue", alpha=0.3, lw=0,
                                label="Welch mean ± σ")
                ax.loglog(self.f_hz[keep], mean[keep], color="tab:blue", lw=1.0,
                          label=f"Welch mean ({len(w)} seeds)")
            ax.loglog(self.pem_f_hz, self.pem[o], color="k", lw=1.0, label="PEM (linear)")
            ax.set_xlim(0.2, 30)
            top = float(np.max(self.pem[o][(self.pem_f_hz >= 0.2) & (self.pem_f_hz <= 30)]))
            ax.set_ylim(top * 1e-5, top * 10)
            ax.set_title(o, fontsize=9)
            ax.set_xlabel("frequency (Hz)")
            ax.set_ylabel("PSD ((rad/s²)²/Hz)" if o == "pitch" else "PSD ((m/s²)²/Hz)")
            s = self.summary().get(o)
            if s and s["n"]:
                ax.text(0.02, 0.03, f"band RMS ratio 0.3–3 Hz: {s['mean']:.3f} ± {s['std']:.3f}",
                        transform=ax.transAxes, fontsize=7)
        np.asarray(axes).ravel()[0].legend(fontsize=7)
        fig.suptitle(f"Monte Carlo over track seeds — Exudyn ({self.isolator} isolators, "
                     f"{self.duration_s:g} s records) vs PEM, {self.speed_kmh:g} km/h",
                     fontsize=10)
        fig.tight_layout()
        return fig

    def to_json(self) -> dict:
        return {"seeds": self.seeds, "isolator": self.isolator, "duration_s": self.duration_s,
                "speed_kmh": self.speed_kmh, "band_ratio_0.3_3": self.band_ratio,
                "band_ratio_summary": self.summary(), "sperling": self.sperling,
                "sperling_pem": self.sperling_pem,
                "status": self.result.status() if self.result is not None else []}

    def table_markdown(self) -> str:
        rows = [[o, f"{s['mean']:.3f}", f"{s['std']:.3f}", f"{s['min']:.3f}", f"{s['max']:.3f}",
                 s["n"]] for o, s in self.summary().items()]
        table = _md_table(["output", "Welch/PEM band RMS 0.3–3 Hz: mean", "std", "min", "max",
                           "seeds"], rows)
        rows = []
        for p in POINTS:
            v = np.asarray([x for x in self.sperling.get(p, []) if math.isfinite(x)])
            spread = v.std(ddof=1) if v.size > 1 else 0.0
            rows.append([POINT_TITLES[p], f"{v.mean():.3f} ± {spread:.3f}" if v.size else "–",
                         f"{self.sperling_pem.get(p, math.nan):.3f}"])
        return table + "\n\n" + _md_table(["point", "W_z Exudyn (mean ± σ over seeds)",
                                           "W_z PEM"], rows)


def monte_carlo_study(seeds=tuple(range(1, 17)), model: str = "crh-trailer",
                      speed_kmh: float = 350.0, spectrum: str = "german-high",
                      isolator: str = "hslds", duration_s: float = 120.0, *, out_dir=None,
                      executor=None, progress: bool = True, workers=None,
                      fresh: bool = False) -> MonteCarloStudy:
    """Mean and spread over track seeds of the Exudyn Welch PSD against the PEM PSD."""

    sweep = monte_carlo_sweep(seeds, model, speed_kmh, spectrum, isolator, duration_s)
    result = _run(sweep, out_dir, executor, progress, workers, fresh)
    f_hz, welch = None, {o: [] for o in MONTE_CARLO_OUTPUTS}
    for record in result.records:
        if record and record["status"] == "ok" and "welch.f_hz" in record["metrics"]:
            f_hz = np.asarray(record["metrics"]["welch.f_hz"])
            for o in MONTE_CARLO_OUTPUTS:
                welch[o].append(record["metrics"][f"welch.{o}"])
    welch = {o: np.asarray(v, dtype=float) for o, v in welch.items()}
    pem = pem_psd(LinearModel.from_vehicle(Vehicle.load(model)), load_spectrum(spectrum),
                  speed_kmh)
    return MonteCarloStudy(
        [int(s) for s in seeds], f_hz if f_hz is not None else np.zeros(0), welch, pem.f_hz,
        {o: pem[o] for o in MONTE_CARLO_OUTPUTS},
        {o: result.values(f"ratio.{o}_0.3_3") for o in MONTE_CARLO_OUTPUTS},
        {p: result.values(f"sperling.{p}") for p in POINTS},
        {p: float(sperling_from_psd(pem.f_hz, pem[p])) for p in POINTS},
        isolator, float(duration_s), float(speed_kmh), result)


# ------------------------------------------------------------------------------ optimisation
OPTIMISATION_SPEEDS_KMH = tuple(float(v) for v in range(200, 401, 25))


def worst_sperling(vehicle, spectrum, speeds_kmh=OPTIMISATION_SPEEDS_KMH, points=POINTS,
                   f_hz=None) -> tuple[float, dict]:
    """The largest Sperling index (RMS route) over ``points`` and ``speeds_kmh``, and the
    index per point and speed. One receptance solve serves every speed."""

    model = LinearModel.from_vehicle(vehicle)
    table = {p: [] for p in points}
    for r in pem_psd_speeds(model, spectrum, speeds_kmh, f_hz):
        for p in points:
            table[p].append(float(sperling_from_psd(r.f_hz, r[p])))
    return max(max(v) for v in table.values()), table


@dataclass
class AbsorberOptimum:
    """The optimised absorber suspension beside the reference designs.

    ``designs``: name -> ``{"stiffness_per_side", "damping_per_side", "half_support_span",
    "pitch_stiffness_n_m_per_rad", "worst_sperling", "sperling": {point: [per speed]}}``
    (SI; pitch stiffness 2 k_e l_e²). Names: "without absorber", "vehicle file (paper)",
    "fixed-point re-tune", "optimised".
    """

    speeds_kmh: list
    designs: dict
    bounds: dict
    nfev: int
    success: bool
    message: str
    wall_time_s: float
    method: str = "Nelder-Mead"

    @property
    def optimum(self) -> dict:
        return self.designs["optimised"]

    def plot(self):

        fig, axes = new_figure(1, 3, width=13, height=4.0, sharey=True)
        styles = {"without absorber": ("k", "--"), "vehicle file (paper)": ("tab:blue", "-"),
                  "fixed-point re-tune": ("tab:green", ":"), "optimised": ("tab:red", "-")}
        for ax, p in zip(np.asarray(axes).ravel(), POINTS):
            for name, d in self.designs.items():
                color, ls = styles.get(name, (None, "-"))
                ax.plot(self.speeds_kmh, d["sperling"][p], ls, color=color, marker="o", ms=3,
                        label=f"{name} (worst {d['worst_sperling']:.3f})")
            ax.set_title(POINT_TITLES[p], fontsize=9)
            ax.set_xlabel("speed (km/h)")
        np.asarray(axes).ravel()[0].set_ylabel("Sperling index W_z")
        np.asarray(axes).ravel()[0].legend(fontsize=7)
        fig.suptitle("Absorber optimised for the worst Sperling index over "
                     f"{self.speeds_kmh[0]:g}–{self.speeds_kmh[-1]:g} km/h (linear model)",
                     fontsize=10)
        fig.tight_layout()
        return fig

    def to_json(self) -> dict:
        return {"speeds_kmh": self.speeds_kmh, "designs": self.designs, "bounds": self.bounds,
                "nfev": self.nfev, "success": self.success, "message": self.message,
                "method": self.method, "wall_time_s": self.wall_time_s}

    def table_markdown(self) -> str:
        rows = []
        for name, d in self.designs.items():
            if d.get("stiffness_per_side") is None:
                rows.append([name, "–", "–", "–", "–", f"{d['worst_sperling']:.3f}"])
                continue
            rows.append([name, f"{d['stiffness_per_side'] / 1e3:.2f}",
                         f"{d['damping_per_side'] / 1e3:.2f}", f"{d['half_support_span']:.3f}",
                         f"{d['pitch_stiffness_n_m_per_rad'] / 1e3:.1f}",
                         f"{d['worst_sperling']:.4f}"])
        table = _md_table(["design", "k_e per support (kN/m)", "c_e per support (kN s/m)",
                           "l_e (m)", "pitch stiffness 2k_e l_e² (kN m/rad)",
                           "worst W_z 200–400 km/h"], rows)
        at_bound = self.optimum.get("at_bound")
        if at_bound:
            b = "; ".join(f"{n} in [{self.bounds[n][0]:.4g}, {self.bounds[n][1]:.4g}]"
                          for n in at_bound)
            table += (f"\n\nThe optimum sits on a bound ({b}): the index would fall further "
                      f"with more room, at the cost of that parameter.")
        return table


def optimise_absorber(model: str = "crh-trailer", spectrum: str = "german-high",
                      speeds_kmh=OPTIMISATION_SPEEDS_KMH, *, max_evaluations: int = 300,
                      span_bounds_m=(0.5, 4.0), stiffness_factor=(0.2, 5.0),
                      damping_factor=(0.05, 20.0), start: str = "both") -> AbsorberOptimum:
    """Minimise the worst Sperling index over ``speeds_kmh`` and the three car-body points by
    the absorber's support stiffness k_e, damping c_e and support half-span l_e (which sets
    the pitch stiffness 2 k_e l_e² with k_e).

    Nelder–Mead (bounded) in log k_e, log c_e, log l_e, from the vehicle file's design
    (``start="vehicle"``), the fixed-point re-tune (``"fixed-point"``) or both, keeping the
    better (``"both"``, default; ``max_evaluations`` per start). Bounds: k_e and c_e
    within ``stiffness_factor``/``damping_factor`` times the vehicle's values, l_e within
    ``span_bounds_m`` (the under-frame space; 4 m is about the equipment's length).
    The objective is a maximum, so not smooth: the result is a good design, not a certified
    global optimum; the report gives the evaluations used.
    """
    from scipy.optimize import minimize


    started = time.perf_counter()
    vehicle = Vehicle.load(model)
    spec = load_spectrum(spectrum)
    speeds = [float(v) for v in speeds_kmh]
    f_hz = default_frequency_grid()
    a = vehicle.absorber
    lo = np.log([a.stiffness_per_side * stiffness_factor[0], a.damping_per_side * damping_factor[0],
                 span_bounds_m[0]])
    hi = np.log([a.stiffness_per_side * stiffness_factor[1], a.damping_per_side * damping_factor[1],
                 span_bounds_m[1]])

    def design(v):
        worst, table = worst_sperling(v, spec, speeds, f_hz=f_hz)
        b = v.absorber
        k, c, span = (None, None, None) if b is None else (
            b.stiffness_per_side, b.damping_per_side, b.half_support_span)
        return {"worst_sperling": worst, "sperling": table, "stiffness_per_side": k,
                "damping_per_side": c, "half_support_span": span,
                "pitch_stiffness_n_m_per_rad": None if b is None else 2 * k * span ** 2}

    def with_x(x):
        k, c, span = np.exp(np.clip(x, lo, hi))
        return vehicle.with_overrides({"absorber.stiffness_per_side": float(k),
                                       "absorber.damping_per_side": float(c),
                                       "absorber.half_support_span": float(span)})

    def objective(x):
        return worst_sperling(with_x(x), spec, speeds, f_hz=f_hz)[0]

    fixed = retune_absorber(vehicle)
    starts = {"vehicle": vehicle, "fixed-point": fixed}
    if start not in (*starts, "both"):

        raise InputError(f"start = {start!r}: must be 'vehicle', 'fixed-point' or 'both'")
    runs = []
    for name in (starts if start == "both" else (start,)):
        b = starts[name].absorber
        x0 = np.clip(np.log([b.stiffness_per_side, b.damping_per_side, b.half_support_span]),
                     lo, hi)
        runs.append(minimize(objective, x0, method="Nelder-Mead", bounds=list(zip(lo, hi)),
                             options={"maxfev": int(max_evaluations), "xatol": 1e-3,
                                      "fatol": 1e-5, "initial_simplex": _simplex(x0, lo, hi)}))
    res = min(runs, key=lambda r: r.fun)
    designs = {"without absorber": design(vehicle.without_absorber()),
               "vehicle file (paper)": design(vehicle),
               "fixed-point re-tune": design(fixed),
               "optimised": design(with_x(res.x))}
    names = ("stiffness_per_side", "damping_per_side", "half_support_span")
    bounds = {n: [float(np.exp(lo[i])), float(np.exp(hi[i]))] for i, n in enumerate(names)}
    x = np.clip(res.x, lo, hi)
    at_bound = [n for i, n in enumerate(names)
                if min(x[i] - lo[i], hi[i] - x[i]) < 1e-3]
    designs["optimised"]["at_bound"] = at_bound
    message = "; ".join(str(r.message) for r in runs)
    return AbsorberOptimum(speeds, designs, bounds, int(sum(r.nfev for r in runs)),
                           bool(res.success), message, time.perf_counter() - started)


def _simplex(x0, lo, hi, step: float = 0.35):
    """Initial simplex: ±35 % in each log parameter (towards the inside of the bounds)."""
    pts = [x0]
    for i in range(len(x0)):
        p = x0.copy()
        p[i] = x0[i] + step if x0[i] + step <= hi[i] else x0[i] - step
        pts.append(p)
    return np.asarray(pts)


# ------------------------------------------------------------------------------ flexible body
BENDING_FREQUENCIES_HZ = tuple(float(f) for f in np.arange(6.0, 14.01, 0.5))
EQUIPMENT_FREQUENCIES_HZ = tuple(float(f) for f in np.geomspace(0.5, 15.0, 31))
_SPERLING_METRICS = [f"sperling.{p}" for p in POINTS]


def _first_bending_hz(vehicle: Vehicle) -> float:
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
    f0, ei0 = _first_bending_hz(vehicle), vehicle.car_body.bending_stiffness
    return sweep_from_dict({
        "engine": "linear", "model": model, "metrics": list(_SPERLING_METRICS),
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
        return _md_table(header, rows)


def bending_frequency_study(model: str = "crh-trailer-flexible", spectrum: str = "german-high",
                            speed_kmh: float = 350.0, frequencies_hz=BENDING_FREQUENCIES_HZ, *,
                            out_dir=None, executor=None, progress: bool = True, workers=None,
                            fresh: bool = False) -> BendingFrequencyStudy:
    """W_z at the centre and above the bogies against the first bending frequency; see
    :func:`bending_frequency_sweep`."""
    sweep = bending_frequency_sweep(model, spectrum, speed_kmh, frequencies_hz)
    result = _run(sweep, out_dir, executor, progress, workers, fresh)
    n = len(frequencies_hz)
    flexible, rigid = {}, {}
    for block, variant in enumerate(("with_absorber", "without_absorber")):
        flexible[variant] = {p: [float(x) for x in result.values(f"sperling.{p}")
                                 [block * n:(block + 1) * n]] for p in POINTS}
        rigid[variant] = {p: float(result.values(f"sperling.{p}")[(block + 2) * n])
                          for p in POINTS}
    return BendingFrequencyStudy([float(f) for f in frequencies_hz], float(speed_kmh), flexible,
                                 rigid, _first_bending_hz(Vehicle.load(model)), result)


def _equipment_cases(vehicle: Vehicle, frequencies_hz) -> list:
    """Absorber stiffness and damping per support for each suspension frequency (Hz) at the
    vehicle's own absorber damping ratio: two supports, k = m_e ω²/2, c = ζ m_e ω."""
    ab = vehicle.absorber
    zeta = ab.damping_per_side / math.sqrt(ab.stiffness_per_side * ab.mass / 2.0) / 2.0
    cases = []
    for f in frequencies_hz:
        omega = 2 * math.pi * float(f)
        cases.append({"absorber.stiffness_per_side": ab.mass * omega ** 2 / 2.0,
                      "absorber.damping_per_side": zeta * ab.mass * omega})
    return cases


def equipment_frequency_sweeps(rigid_model: str = "crh-trailer",
                               flexible_model: str = "crh-trailer-flexible",
                               spectrum: str = "german-high", speed_kmh: float = 350.0,
                               frequencies_hz=EQUIPMENT_FREQUENCIES_HZ):
    """The equipment-suspension-frequency study as two sweeps (rigid, flexible body; linear
    engine): one case per frequency f (Hz), the absorber's bounce frequency √(2 k_e/m_e)
    = 2π f with its damping ratio kept at the vehicle file's (see :func:`_equipment_cases`)."""
    out = []
    for label, model in (("rigid", rigid_model), ("flexible", flexible_model)):
        vehicle = Vehicle.load(model)
        out.append(sweep_from_dict({
            "engine": "linear", "model": model, "metrics": list(_SPERLING_METRICS),
            "base": {"spectrum": spectrum, "speed_kmh": float(speed_kmh), "absorber": True},
            "cases": _equipment_cases(vehicle, frequencies_hz),
        }, origin=f"equipment_frequency_{label}.toml"))
    return out


@dataclass
class EquipmentFrequencyStudy:
    """W_z at the three points against the equipment suspension frequency, rigid and flexible
    body; per body the best frequency (smallest worst-point W_z) and the vehicle file's."""

    frequencies_hz: list
    speed_kmh: float
    damping_ratio: float
    sperling: dict            # "rigid"/"flexible" -> point -> [W_z]
    best: dict                # body -> {"frequency_hz", "grid_frequency_hz", "sperling"}
    design: dict              # body -> {"frequency_hz", "sperling"}
    results: list = field(repr=False, default_factory=list)

    def plot(self):

        fig, axes = new_figure(1, 2, width=12, height=4.3)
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
            ax.legend(fontsize=7)
        fig.suptitle(f"Equipment suspension frequency, {self.speed_kmh:g} km/h, damping ratio "
                     f"{self.damping_ratio:.3f}", fontsize=10)
        fig.tight_layout()
        return fig

    def to_json(self) -> dict:
        return {"speed_kmh": self.speed_kmh, "frequencies_hz": self.frequencies_hz,
                "damping_ratio": self.damping_ratio, "sperling": self.sperling,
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
        return _md_table(["car body", "equipment suspension", "f (Hz)"]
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
        result = _run(sweep, out_dir, executor, progress, workers, fresh, plot=False)
        results.append(result)
        sperling[body] = {p: [float(x) for x in result.values(f"sperling.{p}")] for p in POINTS}
        worst = np.max([sperling[body][p] for p in POINTS], axis=0)
        f_best, f_grid = _parabolic_minimum(freqs, worst)
        vehicle = Vehicle.load(model)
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
    ab = Vehicle.load(rigid_model).absorber
    zeta = ab.damping_per_side / math.sqrt(ab.stiffness_per_side * ab.mass / 2.0) / 2.0
    return EquipmentFrequencyStudy(freqs, float(speed_kmh), zeta, sperling, best, design,
                                   results)


# ------------------------------------------------------------------------------ HSLDS tolerances
#: The tolerance study's cases, one tolerance at a time about the nominal mount: (name, vehicle
#: key, relative change). The disc force of the Almen–László law is proportional to Young's
#: modulus, so ±5 % disc force is ±5 % E. ``scripts/sweeps/hslds_tolerance.toml`` holds the
#: same cases (a test compares them).
HSLDS_TOLERANCES = (
    ("nominal", None, 0.0),
    ("disc force −5 %", "hslds_mount.youngs_modulus", -0.05),
    ("disc force +5 %", "hslds_mount.youngs_modulus", +0.05),
    ("equipment mass −10 %", "absorber.mass", -0.10),
    ("equipment mass +10 %", "absorber.mass", +0.10),
    ("rubber stiffness −15 %", "hslds_mount.rubber_stiffness", -0.15),
    ("rubber stiffness +15 %", "hslds_mount.rubber_stiffness", +0.15),
)
#: The two installations of each tolerance: the hardware as built, and the seat re-set on
#: installation so that the discs sit flat under the actual load (case key ``seat_adjust``).
SEAT_VARIANTS = (("as_built", False), ("seat_reset", True))
_TOLERANCE_METRICS = ("static_deflection_m", "equilibrium_offset_m", "tangent_stiffness_n_per_m",
                      "tangent_error", "working_range_margin_m", "bump_stop_clearance_m",
                      "rebound_stop_clearance_m", "travel_max_m", "stop_contact_fraction")


def _tolerance_values(vehicle: Vehicle, tolerances) -> list:
    """Per tolerance its case: ``{}`` (nominal) or ``{key: value}``, the nominal value of the
    mount (or the absorber mass) changed by the relative amount, to 7 significant digits as a
    sweep file writes it."""
    if vehicle.hslds_mount is None:
        raise InputError(f"vehicle '{vehicle.name}': the tolerance study needs the mount as "
                         "hardware (an [hslds_mount] section, e.g. crh-trailer-hslds; write one "
                         "with `rail-mbs isolator design ... --toml`)")
    design = design_hslds_mounts(vehicle)
    nominal = {"hslds_mount.youngs_modulus": design.disc.youngs_modulus_pa,
               "hslds_mount.rubber_stiffness": design.isolator.rubber_stiffness_n_per_m,
               "absorber.mass": vehicle.absorber.mass}
    cases = []
    for name, key, change in tolerances:
        if key is None:
            cases.append({})
            continue
        check_choice(f"tolerance '{name}'", key, nominal)
        cases.append({key: float(f"{nominal[key] * (1.0 + float(change)):.7g}")})
    return cases


#: How a case whose mount cannot be built is recorded (e.g. no seat setting puts the discs flat
#: under a lighter load): a result of the study, not a failed run.
_NO_MOUNT = "failed: IsolatorDesignError: "


def _tolerance_status(status: str) -> str:
    """A case's status for the table ("not possible: ..." for a mount that cannot be built)."""
    return "not possible: " + status[len(_NO_MOUNT):] if status.startswith(_NO_MOUNT) else status


def hslds_tolerance_sweep(model: str = "crh-trailer-hslds", speed_kmh: float = 350.0,
                          spectrum: str = "german-high", seed: int = 1,
                          duration_s: float = 60.0, tolerances=HSLDS_TOLERANCES):
    """The HSLDS tolerance study as a sweep (engine ``exudyn``): one case per tolerance of
    ``tolerances`` (:data:`HSLDS_TOLERANCES`) × :data:`SEAT_VARIANTS` (the seat inner), HSLDS
    isolators; the vehicle must give its mount as hardware (``[hslds_mount]``)."""
    model = _model_file(model)
    return sweep_from_dict({
        "engine": "exudyn", "model": model,
        "metrics": [f"isolator.{m}" for m in _TOLERANCE_METRICS] + ["sperling.centre"],
        "base": {"speed_kmh": float(speed_kmh), "spectrum": spectrum, "seed": int(seed),
                 "duration": float(duration_s), "isolator": "hslds"},
        "grid": {"seat_adjust": [adjust for _, adjust in SEAT_VARIANTS]},
        "cases": _tolerance_values(Vehicle.load(model), tolerances),
    }, origin="hslds_tolerance.toml")


@dataclass
class HSLDSToleranceStudy:
    """The HSLDS mount under tolerances, as built and with the seat re-set (SI).

    ``as_built`` / ``seat_reset``: metric -> value per tolerance, the metrics
    ``static_deflection_m``, ``equilibrium_offset_m`` (stack compression at equilibrium minus
    the design point with every disc flat), ``tangent_stiffness_n_per_m`` (one mount, at
    equilibrium), ``tangent_error`` (relative to the design target), ``working_range_margin_m``
    (achieved ±20 % working amplitude minus the requested one), ``bump_stop_clearance_m`` and
    ``rebound_stop_clearance_m`` (from equilibrium; about 0 on a stop), ``travel_max_m`` (largest
    |u − u_eq| of any support in the run), ``stop_contact_fraction`` (largest time share on a
    stop) and ``sperling_centre`` (W_z at the car body centre).
    """

    tolerances: list                  # names
    changes: list                     # per tolerance {"key", "relative_change", "value"}
    as_built: dict
    seat_reset: dict
    target_stiffness_n_per_m: float
    requested_working_range_m: float
    bump_stop_clearance_m: float      # nominal mount, from equilibrium
    rubber_load_share: float = math.nan   # nominal mount: k_z u_eq / W
    model: str = ""
    speed_kmh: float = 350.0
    spectrum: str = "german-high"
    seed: int = 1
    duration_s: float = 60.0
    status: dict = field(default_factory=dict)
    result: SweepResult = field(repr=False, default=None)

    def not_possible(self, variant: str) -> list:
        """Indices of the tolerances whose mount cannot be built in ``variant`` ("as_built",
        "seat_reset"): for a seat re-set, where the stack with its discs flat carries more
        than the load."""
        return [i for i, s in enumerate(self.status.get(variant, [])) if s.startswith(_NO_MOUNT)]

    def variants(self):
        """(name, label, metrics) of the two installations."""
        return (("as_built", "as built", self.as_built),
                ("seat_reset", "seat re-set", self.seat_reset))

    def to_json(self) -> dict:
        return {"model": self.model, "speed_kmh": self.speed_kmh, "spectrum": self.spectrum,
                "seed": self.seed, "duration_s": self.duration_s,
                "target_stiffness_n_per_m": self.target_stiffness_n_per_m,
                "requested_working_range_m": self.requested_working_range_m,
                "bump_stop_clearance_m": self.bump_stop_clearance_m,
                "rubber_load_share": self.rubber_load_share,
                "tolerances": [{"name": n} | c for n, c in zip(self.tolerances, self.changes)],
                "as_built": self.as_built, "seat_reset": self.seat_reset,
                "status": self.status}

    def table_markdown(self) -> str:
        """One row per tolerance and installation: offset (mm), tangent (kN/m) and its error,
        working-range margin (mm), W_z at the centre, peak travel (mm), time on a stop (%)."""
        def num(x, fmt, scale=1.0):
            if x is None or not math.isfinite(x):
                return "–"
            text = format(scale * x, fmt)
            return format(0.0, fmt) if float(text) == 0.0 else text   # no "-0.00"

        rows = []
        for i, name in enumerate(self.tolerances):
            for variant, label, m in self.variants():
                rows.append([name, label, num(m["equilibrium_offset_m"][i], "+.2f", 1e3),
                             num(m["tangent_stiffness_n_per_m"][i], ".2f", 1e-3),
                             num(m["tangent_error"][i], "+.1f", 100.0),
                             num(m["working_range_margin_m"][i], "+.2f", 1e3),
                             num(m["sperling_centre"][i], ".3f"),
                             num(m["travel_max_m"][i], ".1f", 1e3),
                             num(m["stop_contact_fraction"][i], ".2f", 100.0),
                             _tolerance_status(self.status.get(variant, ["ok"] * len(
                                 self.tolerances))[i])])
        return _md_table(["tolerance", "seat", "equilibrium offset (mm)", "tangent (kN/m)",
                          f"tangent vs target {self.target_stiffness_n_per_m / 1e3:.4g} kN/m "
                          "(%)", "working-range margin (mm)", "W_z centre", "peak travel (mm)",
                          "time on a stop (%)", "status"], rows)

    def plot(self):
        """Equilibrium offset, tangent stiffness, W_z at the centre and peak travel per
        tolerance, as built against seat re-set."""
        fig, axes = new_figure(2, 2, width=12.0, height=7.0, sharex=True)
        x = np.arange(len(self.tolerances))
        panels = (("equilibrium_offset_m", 1e3, "equilibrium offset from flat discs (mm)"),
                  ("tangent_stiffness_n_per_m", 1e-3, "tangent stiffness per mount (kN/m)"),
                  ("sperling_centre", 1.0, "W_z at the car body centre"),
                  ("travel_max_m", 1e3, "peak travel |u − u_eq| (mm)"))
        for ax, (metric, scale, ylabel) in zip(np.asarray(axes).ravel(), panels):
            for k, (_, label, m) in enumerate(self.variants()):
                ax.plot(x + (k - 0.5) * 0.2, scale * np.asarray(m[metric], dtype=float),
                        "os"[k], ms=6, ls="none", label=label)
            ax.set_ylabel(ylabel)
        ax_off, ax_k, _, ax_t = np.asarray(axes).ravel()
        ax_off.axhline(0.0, color="k", lw=0.8)
        impossible = self.not_possible("seat_reset")
        if impossible:
            ax_off.plot(x[impossible] + 0.1, np.zeros(len(impossible)), "x", color="tab:red",
                        ms=8, ls="none", label="no seat setting puts the discs flat")
        ax_k.set_yscale("log")    # a mount on a stop is ~100x stiffer than the design
        target = self.target_stiffness_n_per_m / 1e3
        ax_k.axhline(target, color="k", lw=0.8, label=f"design target {target:.4g} kN/m")
        ax_k.axhspan(0.8 * target, 1.2 * target, color="0.85", zorder=0, label="±20 %")
        ax_t.axhline(1e3 * self.bump_stop_clearance_m, color="tab:red", ls="--", lw=0.8,
                     label="nominal bump-stop clearance")
        ax_t.axhline(1e3 * self.requested_working_range_m, color="0.4", ls=":", lw=0.8,
                     label="requested working range")
        for ax in np.asarray(axes).ravel():
            ax.legend(fontsize=7)
        for ax in np.asarray(axes)[-1]:
            ax.set_xticks(x)
            ax.set_xticklabels(self.tolerances, rotation=30, ha="right", fontsize=8)
        fig.suptitle(f"HSLDS mount tolerances, {self.speed_kmh:g} km/h, {self.spectrum}, "
                     f"{self.duration_s:g} s Exudyn runs", fontsize=10)
        fig.tight_layout()
        return fig


def hslds_tolerance_study(model: str = "crh-trailer-hslds", speed_kmh: float = 350.0,
                          spectrum: str = "german-high", seed: int = 1,
                          duration_s: float = 60.0, tolerances=HSLDS_TOLERANCES, *,
                          out_dir=None, executor=None, progress: bool = True, workers=None,
                          fresh: bool = False) -> HSLDSToleranceStudy:
    """The HSLDS mount under disc-force, mass and rubber tolerances, as built and with the
    seat re-set, on the Exudyn model; see :func:`hslds_tolerance_sweep`."""
    model = _model_file(model)
    sweep = hslds_tolerance_sweep(model, speed_kmh, spectrum, seed, duration_s, tolerances)
    result = _run(sweep, out_dir, executor, progress, workers, fresh, plot=False)
    n = len(SEAT_VARIANTS)
    metrics = {m: f"isolator.{m}" for m in _TOLERANCE_METRICS} | {"sperling_centre":
                                                                  "sperling.centre"}
    status = result.status()
    per_variant = {}
    for j, (variant, _) in enumerate(SEAT_VARIANTS):
        per_variant[variant] = {m: [float(v) for v in result.values(column)[j::n]]
                                for m, column in metrics.items()}
    changes = [{"key": key, "relative_change": float(change),
                "value": case.get(key) if key else None}
               for (_, key, change), case in zip(tolerances, sweep.cases)]
    design = design_hslds_mounts(Vehicle.load(model))
    return HSLDSToleranceStudy(
        [name for name, _, _ in tolerances], changes, per_variant["as_built"],
        per_variant["seat_reset"], design.target_stiffness_n_per_m,
        design.requested_working_range_m, design.bump_stop_clearance_m,
        float(design.isolator.rubber_force(design.static_deflection_m)) / design.static_load_n,
        str(model), float(speed_kmh), spectrum, int(seed), float(duration_s),
        {variant: status[j::n] for j, (variant, _) in enumerate(SEAT_VARIANTS)}, result)


# ------------------------------------------------------------------------------ wheel-rail forces
#: Dipped-joint depths of the wheel-rail study, m (each side a straight ramp of this depth over
#: the half-length: 0.25-2 mrad at 1 m).
WHEEL_RAIL_JOINT_DEPTHS_M = (0.25e-3, 0.5e-3, 1.0e-3, 1.5e-3, 2.0e-3)
#: Where the joint starts, m of the track's chainage (0: the leading wheelset at t = 0).
WHEEL_RAIL_JOINT_AT_M = 50.0
_WHEEL_RAIL_METRICS = ("wheel_rail_force_max_n", "wheel_rail_force_min_n",
                       "dynamic_load_factor_max", "contact_loss_time_s",
                       "peak_acceleration.centre")


def _joint(depth_m: float, half_length_m: float) -> str:
    return f"dipped-joint:depth={depth_m:g},half_length={half_length_m:g},at={WHEEL_RAIL_JOINT_AT_M:g}"


def wheel_rail_sweep(model: str = "crh-trailer", speed_kmh: float = 300.0,
                     depths_m=WHEEL_RAIL_JOINT_DEPTHS_M, half_length_m: float = 1.0,
                     duration_s: float = 3.0):
    """The wheelsets on their Hertzian contacts over a dipped joint of each depth (m; two
    straight ramps of ``half_length_m``) on level track at ``speed_kmh``; Exudyn engine."""
    return sweep_from_dict({
        "engine": "exudyn", "model": model, "metrics": list(_WHEEL_RAIL_METRICS),
        "base": {"speed_kmh": float(speed_kmh), "spectrum": "none", "wheelsets": True,
                 "duration": float(duration_s), "fade_in": 0.0},
        "grid": {"events": [[_joint(d, half_length_m)] for d in depths_m]},
    }, origin="wheel_rail.toml")


@dataclass
class WheelRailStudy:
    """Wheel-rail forces over a dipped joint against its depth (SI; forces of one wheel).

    Per depth: ``force_max_n`` / ``force_min_n`` (largest and smallest force of any wheel on
    the rail, N; 0: a wheel lifted off), ``load_factor_max`` (largest force over the static
    wheel load), ``contact_loss_time_s`` (how long any wheel was off the rail, s) and
    ``peak_acceleration_centre_m_s2`` (car body centre).
    """

    depths_m: list
    half_length_m: float
    speed_kmh: float
    model: str
    duration_s: float
    force_max_n: list
    force_min_n: list
    load_factor_max: list
    contact_loss_time_s: list
    peak_acceleration_centre_m_s2: list
    result: SweepResult = field(repr=False, default=None)

    @property
    def static_wheel_load_n(self) -> float:
        """One wheel's static load, N (the largest force over its load factor)."""
        return float(self.force_max_n[0] / self.load_factor_max[0])

    @property
    def first_loss_depth_m(self) -> float | None:
        """The smallest depth at which a wheel lifted off, m (None: none did)."""
        return next((d for d, t in zip(self.depths_m, self.contact_loss_time_s) if t > 0), None)

    def to_json(self) -> dict:
        return {"depths_m": self.depths_m, "half_length_m": self.half_length_m,
                "speed_kmh": self.speed_kmh, "model": self.model,
                "duration_s": self.duration_s, "static_wheel_load_n": self.static_wheel_load_n,
                "wheel_rail_force_max_n": self.force_max_n,
                "wheel_rail_force_min_n": self.force_min_n,
                "dynamic_load_factor_max": self.load_factor_max,
                "contact_loss_time_s": self.contact_loss_time_s,
                "peak_acceleration_centre_m_s2": self.peak_acceleration_centre_m_s2,
                "first_contact_loss_depth_m": self.first_loss_depth_m}

    def table_markdown(self) -> str:
        rows = [[f"{1e3 * d:g}", f"{1e3 * d / self.half_length_m:g}", f"{q / 1e3:.1f}",
                 f"{f:.2f}", f"{qmin / 1e3:.1f}", f"{1e3 * t:.1f}", f"{a:.4f}"]
                for d, q, f, qmin, t, a in zip(self.depths_m, self.force_max_n,
                                               self.load_factor_max, self.force_min_n,
                                               self.contact_loss_time_s,
                                               self.peak_acceleration_centre_m_s2)]
        return _md_table(["joint depth (mm)", "ramp angle (mrad)", "largest wheel force (kN)",
                          "over static load", "smallest wheel force (kN)",
                          "wheels off the rail (ms)", "car body centre peak (m/s²)"], rows)

    def plot(self):
        """Largest and smallest wheel force against the joint depth, with the static load,
        and the time off the rail on a second axis."""
        fig, ax = new_figure(1, 1, width=8.0, height=4.5)
        depth_mm = [1e3 * d for d in self.depths_m]
        ax.plot(depth_mm, [q / 1e3 for q in self.force_max_n], "o-", label="largest wheel force")
        ax.plot(depth_mm, [q / 1e3 for q in self.force_min_n], "s-", label="smallest wheel force")
        ax.axhline(self.static_wheel_load_n / 1e3, color="0.3", ls="--", lw=0.8,
                   label="static wheel load")
        ax.set_xlabel("dipped-joint depth (mm)")
        ax.set_ylabel("force of one wheel on the rail (kN)")
        loss = ax.twinx()
        loss.bar(depth_mm, [1e3 * t for t in self.contact_loss_time_s],
                 width=0.12 * (max(depth_mm) - min(depth_mm) or 1.0), color="tab:red",
                 alpha=0.3, label="time with a wheel off the rail")
        loss.set_ylabel("time with a wheel off the rail (ms)")
        ax.set_zorder(loss.get_zorder() + 1)   # the force curves over the bars
        ax.patch.set_visible(False)
        handles = ax.get_legend_handles_labels()[0] + loss.get_legend_handles_labels()[0]
        ax.legend(handles, [h.get_label() for h in handles], fontsize=8, loc="upper left")
        ax.set_title(f"wheelsets on Hertzian contacts: dipped joint (half-length "
                     f"{self.half_length_m:g} m) at {self.speed_kmh:g} km/h, rigid track")
        fig.tight_layout()
        return fig


def wheel_rail_study(model: str = "crh-trailer", speed_kmh: float = 300.0,
                     depths_m=WHEEL_RAIL_JOINT_DEPTHS_M, half_length_m: float = 1.0,
                     duration_s: float = 3.0, *, out_dir=None, executor=None,
                     progress: bool = True, workers=None, fresh: bool = False) -> WheelRailStudy:
    """Wheel-rail forces against dipped-joint depth; see :func:`wheel_rail_sweep`."""
    sweep = wheel_rail_sweep(model, speed_kmh, depths_m, half_length_m, duration_s)
    result = _run(sweep, out_dir, executor, progress, workers, fresh, plot=False)

    def values(metric):
        return [float(v) for v in result.values(metric)]

    return WheelRailStudy(
        [float(d) for d in depths_m], float(half_length_m), float(speed_kmh), str(model),
        float(duration_s), values("wheel_rail_force_max_n"), values("wheel_rail_force_min_n"),
        values("dynamic_load_factor_max"), values("contact_loss_time_s"),
        values("peak_acceleration.centre"), result)
