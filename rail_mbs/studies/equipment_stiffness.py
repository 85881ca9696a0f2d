"""Fig. 16: car-body bounce vs the equipment suspension stiffness per mount (4 mounts), with the
optimum (linear or Exudyn engine) and an optional Exudyn check of HSLDS mounts at the optimum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar

from ..absorber.tuning import retune_absorber
from ..checks import check_choice
from ..errors import InputError, IsolatorDesignError
from ..isolator.design import design_hslds_mounts
from ..linear.model import LinearModel
from ..linear.pem import default_frequency_grid, pem_psd
from ..mbs.analysis import compare_with_pem
from ..plotting import new_figure, pyplot
from ..ride.indices import sperling_from_psd
from ..scenario import Scenario
from ..sweep.definition import sweep_from_dict
from ..sweep.engines import flatten_metrics
from ..sweep.linear_engine import evaluate_case
from ..sweep.run import SweepResult
from ..tables import markdown_table
from ..track.spectra import load_spectrum
from ..vehicle.definition import Vehicle
from ..vehicle.outputs import RIGID_BAND_HZ, band_label
from .common import BOUNCE_BAND, PITCH_BAND, parabolic_minimum, run_study_sweep, sweep_model_file

__all__ = ["FIG16_STIFFNESS_PER_MOUNT", "equipment_stiffness_sweep", "STIFFNESS_CRITERIA",
           "EquipmentStiffnessStudy", "equipment_stiffness_study"]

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
        table = markdown_table(["k per mount (kN/m)", "bounce RMS 0.3–3 Hz (m/s²)",
                                "W_z centre", "status"], rows)
        summary = markdown_table(["design", "k per mount (kN/m)",
                                  f"criterion: {STIFFNESS_CRITERIA[self.criterion_name]}"], [
            ["optimum", f"{self.optimum_per_mount / 1e3:.2f}", f"{self.optimum_criterion:.4g}"],
            ["grid minimum", f"{self.grid_optimum_per_mount / 1e3:.2f}", ""],
            ["vehicle file", f"{self.design_per_mount / 1e3:.2f}",
             f"{self.file_criterion:.4g}" if math.isfinite(self.file_criterion) else "–"],
            ["fixed-point tuning (docs/theory.md §5)", f"{self.fixed_point_per_mount / 1e3:.2f}",
             ""],
            ["without absorber", "–", f"{self.no_absorber_criterion:.4g}"]])
        return table + "\n\n" + summary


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
    model = sweep_model_file(model)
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
    result = run_study_sweep(sweep, out_dir, executor, progress, workers, fresh)
    metric = _CRITERION_METRIC[criterion]
    values = np.asarray(result.values(metric), dtype=float)
    spec = load_spectrum(spectrum)

    first = sweep.expand()[0].params | {"model": model}

    def linear_case(k):   # the sweep's own case function, at any stiffness
        case = first | {"absorber.stiffness_per_side": k / per_mount}
        return flatten_metrics(evaluate_case(case))[metric]

    grid_opt, k_opt, c_opt = _optimum(engine, ks, values, linear_case)
    if engine == "linear":
        file_case = first | {"absorber.stiffness_per_side": vehicle.absorber.stiffness_per_side,
                             "absorber.mounts": vehicle.absorber.mounts}
        file_value = flatten_metrics(evaluate_case(file_case))[metric]
    else:   # one more Exudyn run is not worth it: the grid brackets the file's value
        file_value = math.nan
    bare_value = _no_absorber_criterion(vehicle, criterion, spec, speed_kmh)
    fixed = retune_absorber(vehicle).absorber.stiffness_per_side * per_mount
    f_hz, curves = (_pem_bounce_curves(vehicle, ks, mounts, spec, speed_kmh)
                    if engine == "linear" else _welch_bounce_curves(result))
    label = ("linear model, PEM" if engine == "linear"
             else f"Exudyn, {isolator} isolators, Welch, {duration_s:g} s")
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


def _optimum(engine, ks, values, linear_case) -> tuple[float, float, float]:
    """(grid optimum, optimum, criterion there), N/m per mount: for the linear engine a bounded
    scalar search in log k around the grid minimum (each evaluation ``linear_case(k)``); for
    the Exudyn engine a parabola in log k through the grid minimum."""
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
        k_opt, _ = parabolic_minimum(ks, values)
        c_opt = float(np.interp(math.log(k_opt), np.log(ks), values)) \
            if math.isfinite(k_opt) else math.nan
    return grid_opt, k_opt, c_opt


def _no_absorber_criterion(vehicle, criterion, spectrum, speed_kmh) -> float:
    """The criterion of the vehicle without the absorber (PEM)."""
    bare = pem_psd(LinearModel.from_vehicle(vehicle.without_absorber()), spectrum, speed_kmh)
    return (bare.band_rms("bounce", 0.3, 3.0) if criterion == "bounce_rms"
            else float(sperling_from_psd(bare.f_hz, bare["centre"])))


def _pem_bounce_curves(vehicle, ks, mounts, spectrum, speed_kmh) -> tuple:
    """(f, [car-body bounce PEM PSD per stiffness per mount ``ks``]) up to 20 Hz."""
    per_mount = 2.0 / mounts
    f_hz = default_frequency_grid(f_max=20.0)
    return f_hz, [pem_psd(LinearModel.from_vehicle(vehicle.with_overrides(
        {"absorber.mounts": int(mounts), "absorber.stiffness_per_side": k / per_mount})),
        spectrum, speed_kmh, f_hz)["bounce"] for k in ks]


def _welch_bounce_curves(result) -> tuple:
    """(f, [car-body bounce Welch PSD per case, None for a failed one]) of an exudyn-pem
    sweep's records."""
    f_hz, curves = None, []
    for record in result.records:
        metrics = record["metrics"] if record and record["status"] == "ok" else {}
        if "welch.bounce" in metrics:
            f_hz = np.asarray(metrics["welch.f_hz"])
            curves.append(np.asarray(metrics["welch.bounce"]))
        else:
            curves.append(None)
    return f_hz, curves


def _exudyn_check(vehicle, k_opt, mounts, speed_kmh, spectrum, duration_s, seed) -> dict:
    """HSLDS mounts designed for ``k_opt`` per mount, run in the Exudyn model against PEM."""
    tuned = vehicle.with_overrides({"absorber.mounts": int(mounts),
                                    "absorber.stiffness_per_side": k_opt * mounts / 2.0})
    tuned, isolator = tuned.hslds_case()
    tuned = tuned.with_isolator(isolator) if isolator else tuned
    try:
        design = design_hslds_mounts(tuned)
    except IsolatorDesignError as exc:
        return {"mount_stiffness_n_per_m": k_opt, "error": str(exc)}
    scenario = Scenario(speed_kmh=speed_kmh, spectrum=spectrum, seed=seed, duration_s=duration_s)
    comparison = compare_with_pem(tuned, scenario, isolator=isolator)
    summary = comparison.summary
    rigid = band_label(*RIGID_BAND_HZ)
    return {"mount_stiffness_n_per_m": k_opt, "isolator": "hslds",
            "simulated_time_s": summary["simulated_time_s"], "seed": seed,
            "bounce_ratio_0.3_3": comparison.ratios["bounce"][rigid],
            "centre_ratio_0.3_3": comparison.ratios["centre"][rigid],
            "sperling": summary.get("sperling"),
            "hslds_static_deflection_m": design.static_deflection_m,
            "linear_static_deflection_m": design.linear_static_deflection_m}
