"""The nonlinear Exudyn multibody model: modes, runs and the studies built on it (SPEC §7, §8).

This module is the public face of the Exudyn side (SIMPACK's role in the source paper):

* :func:`simulate`, :class:`Scenario`, :class:`SimulationResult` — time-domain runs
  (:mod:`rail_mbs.mbs.simulation`), built by :func:`build_exudyn_vehicle`
  (:mod:`rail_mbs.mbs.build`);
* :func:`exudyn_modes`, :func:`exudyn_linearization`, :func:`compare_modes` — modal analysis
  at the static equilibrium and Table 3 (linear model vs Exudyn model);
* :func:`compare_with_pem` — Fig. 15, Welch PSD of a run over the PEM PSD, band-RMS ratios;
* :func:`equipment_stiffness_case` / :func:`equipment_stiffness_study` — Fig. 16;
* :func:`amplitude_case` / :func:`amplitude_study` — the HSLDS vehicle at irregularity ×0.5 …
  ×4 against the linear-isolator vehicle (beyond the paper);
* :func:`evaluate_case` and :data:`METRICS` — the ``exudyn`` engine of :mod:`rail_mbs.sweep.run`.

Every study function is plain ``f(parameters) -> result`` with picklable arguments: workers
rebuild the vehicle and the Exudyn model from them; nothing Exudyn crosses a process boundary.
Plots live in :mod:`rail_mbs.mbs.plots`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, IsolatorDesignError
from ..checks import check_choice
from .build import build_exudyn_vehicle, design_hslds_mounts
from ..linear.model import OUTPUTS, LinearModel
from ..linear.modal import Mode, modal_analysis
from ..linear.pem import pem_psd
from ..ride.psd import PSDResult, band_rms
from .simulation import (BANDS_HZ, POINTS, Scenario, SimulationResult, load_scenario,
                         scenario_from_dict, simulate)
from ..vehicle.definition import Vehicle

__all__ = [
    "simulate", "Scenario", "SimulationResult", "load_scenario", "scenario_from_dict",
    "build_exudyn_vehicle",
    "ExudynLinearization", "exudyn_linearization", "exudyn_modes", "compare_modes",
    "format_mode_comparison",
    "PemComparison", "compare_with_pem", "band_ratios", "pooled_comparison",
    "equipment_stiffness_case", "equipment_stiffness_study", "EquipmentStiffnessStudy",
    "amplitude_case", "amplitude_study", "AmplitudeStudy",
    "evaluate_case", "METRICS", "BANDS_HZ",
]


def _band_key(lo: float, hi: float) -> str:
    return f"{lo:g}-{hi:g} Hz"


def _vehicle(model=None, absorber: bool = True) -> Vehicle:
    vehicle = model if isinstance(model, Vehicle) else Vehicle.load(model)
    return vehicle if absorber else vehicle.without_absorber()


# ------------------------------------------------------------------------------ modes
@dataclass
class ExudynLinearization:
    """The Exudyn model linearised at its static equilibrium, in the project's DOFs.

    Attributes
    ----------
    M, C, K : ndarray
        Mass (kg, kg m²), damping (N s/m ...) and stiffness (N/m ...) matrices, DOF order
        ``[z_b, θ_b, z_t1, θ_t1, z_t2, θ_t2(, z_e, θ_e)]``, θ nose-down (θ = −φ).
    dofs : list of str
    eigenvalues : ndarray of complex
        Exudyn's complex eigenvalues of the constrained damped system
        (``ComputeODE2Eigenvalues``), those with Im > 0, sorted by Im, 1/s.
    isolator : str
    supports : list of dict
        Absorber supports at the equilibrium (deflections, tangent stiffness).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    dofs: list
    eigenvalues: np.ndarray
    isolator: str
    supports: list = field(default_factory=list)


def exudyn_linearization(vehicle: Vehicle | None = None, isolator: str = "linear",
                         user_function: str = "symbolic") -> ExudynLinearization:
    """Build the Exudyn model, solve the static equilibrium and linearise it there.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Default the paper's vehicle.
    isolator : {"linear", "hslds"}
        Absorber isolators; HSLDS mounts are linearised by Exudyn at their operating point
        (numerical tangent of the user function).
    user_function : {"symbolic", "python"}

    Returns
    -------
    ExudynLinearization
    """
    from ..vehicle.elements import dof_names

    vehicle = Vehicle.load() if vehicle is None else vehicle
    with build_exudyn_vehicle(vehicle, isolator, user_function=user_function,
                              with_sensors=False) as model:
        model.solve_static()
        M, C, K = model.linearized_matrices()
        values = model.complex_eigenvalues()
        supports = [s.to_json() for s in model.supports]
        kind = model.isolator
    values = values[values.imag > 1e-9 * max(np.abs(values).max(), 1.0)]
    return ExudynLinearization(M, C, K, dof_names(vehicle), values, kind, supports)


def exudyn_modes(vehicle: Vehicle | None = None, isolator: str = "linear",
                 user_function: str = "symbolic") -> list[Mode]:
    """Damped modes of the Exudyn model at its static equilibrium, named like the linear ones.

    Shapes and names come from :func:`rail_mbs.linear.modal.modal_analysis` of the Exudyn
    linearised matrices (:func:`exudyn_linearization`); each mode's eigenvalue is then
    replaced by the nearest of Exudyn's own complex eigenvalues, from which we compute
    ``f_d = Im λ/2π``, ``f_n = |λ|/2π`` and ``ζ = −Re λ/|λ|``.

    Parameters
    ----------
    vehicle : Vehicle, optional
    isolator : {"linear", "hslds"}
    user_function : {"symbolic", "python"}

    Returns
    -------
    list of Mode
        Sorted by damped frequency; same fields and JSON as the linear engine's.
    """
    lin = exudyn_linearization(vehicle, isolator, user_function)
    modes = modal_analysis(lin.M, lin.C, lin.K, lin.dofs)
    available = list(lin.eigenvalues)
    for mode in modes:
        if not available:
            break
        j = int(np.argmin([abs(lam - mode.eigenvalue) for lam in available]))
        lam = complex(available.pop(j))
        mode.eigenvalue = lam
        mode.frequency_hz = lam.imag / (2 * math.pi)
        mode.natural_frequency_hz = abs(lam) / (2 * math.pi)
        mode.damping_ratio = -lam.real / abs(lam)
    modes.sort(key=lambda m: m.frequency_hz)
    return modes


def compare_modes(vehicle: Vehicle | None = None, isolator: str = "linear") -> list[dict]:
    """Table 3: modal frequencies and damping, linear model vs Exudyn model, side by side.

    Returns
    -------
    list of dict
        One row per mode (linear-model order): ``name``, ``linear_frequency_hz``,
        ``exudyn_frequency_hz``, ``frequency_difference_percent``, ``linear_damping_ratio``,
        ``exudyn_damping_ratio``, ``damping_difference_percent``. Modes are paired by name
        (in frequency order among equal names).
    """
    vehicle = Vehicle.load() if vehicle is None else vehicle
    model = LinearModel.from_vehicle(vehicle)
    linear = modal_analysis(model.M, model.C, model.K, model.dofs)
    exudyn = exudyn_modes(vehicle, isolator)
    pool = list(exudyn)
    rows = []
    for mode in linear:
        same = [m for m in pool if m.name == mode.name]
        other = same[0] if same else min(pool, key=lambda m: abs(m.frequency_hz
                                                                  - mode.frequency_hz))
        pool.remove(other)
        rows.append({
            "name": mode.name,
            "exudyn_name": other.name,
            "linear_frequency_hz": mode.frequency_hz,
            "exudyn_frequency_hz": other.frequency_hz,
            "frequency_difference_percent":
                100.0 * (other.frequency_hz - mode.frequency_hz) / mode.frequency_hz,
            "linear_damping_ratio": mode.damping_ratio,
            "exudyn_damping_ratio": other.damping_ratio,
            "damping_difference_percent":
                100.0 * (other.damping_ratio - mode.damping_ratio) / mode.damping_ratio
                if mode.damping_ratio else math.nan,
        })
    return rows


def format_mode_comparison(rows, title: str = "") -> str:
    """Plain-text Table 3 (frequencies in Hz, damping ratio in %, differences in %)."""
    lines = [title] if title else []
    lines.append(f"{'mode':<27} {'f_d linear':>10} {'f_d Exudyn':>10} {'diff %':>9} "
                 f"{'zeta lin %':>10} {'zeta Exu %':>10} {'diff %':>9}")
    for r in rows:
        lines.append(f"{r['name']:<27} {r['linear_frequency_hz']:10.4f} "
                     f"{r['exudyn_frequency_hz']:10.4f} {r['frequency_difference_percent']:+9.1e} "
                     f"{100 * r['linear_damping_ratio']:10.3f} "
                     f"{100 * r['exudyn_damping_ratio']:10.3f} "
                     f"{r['damping_difference_percent']:+9.1e}")
    return "\n".join(lines)


# ------------------------------------------------------------------------------ Fig. 15
def band_ratios(welch: PSDResult, pem: PSDResult, bands=BANDS_HZ) -> dict:
    """Welch/PEM band-RMS ratios per output.

    Returns
    -------
    dict
        ``{output: {"0.3-3 Hz": ratio, ...}}`` for the five outputs; a band where the PEM
        RMS is zero gives NaN.
    """
    out = {}
    for o in OUTPUTS:
        out[o] = {}
        for lo, hi in bands:
            ref = pem.band_rms(o, lo, hi)
            out[o][_band_key(lo, hi)] = welch.band_rms(o, lo, hi) / ref if ref > 0 else math.nan
    return out


@dataclass
class PemComparison:
    """Fig. 15: the Welch PSD of an Exudyn run against the PEM PSD of the linear model.

    Attributes
    ----------
    welch, pem : PSDResult
        Same outputs and units ((m/s²)²/Hz, pitch (rad/s²)²/Hz).
    ratios : dict
        ``{output: {band: Welch RMS / PEM RMS}}`` (:func:`band_ratios`).
    summary : dict
        The run's :meth:`SimulationResult.summary` (or a pooled description).
    bands : tuple
        The bands, Hz.
    """

    welch: PSDResult
    pem: PSDResult
    ratios: dict
    summary: dict = field(default_factory=dict)
    bands: tuple = BANDS_HZ

    def rms(self) -> dict:
        """Band RMS of both estimates: ``{output: {band: {"welch": .., "pem": ..}}}``."""
        return {o: {_band_key(lo, hi): {"welch": self.welch.band_rms(o, lo, hi),
                                        "pem": self.pem.band_rms(o, lo, hi)}
                    for lo, hi in self.bands} for o in OUTPUTS}

    def to_json(self) -> dict:
        """The ``comparison.json`` document."""
        keys = ("speed_kmh", "spectrum", "seed", "scale", "isolator", "vehicle",
                "simulated_time_s", "time_step_s", "discard_s", "wall_time_s", "seeds")
        return {"bands_hz": [list(b) for b in self.bands], "ratios": self.ratios,
                "band_rms": self.rms(),
                "welch_segment_s": self.welch.meta.get("segment_s"),
                **{k: self.summary[k] for k in keys if k in self.summary}}

    def plot(self):
        """Fig. 15 (a matplotlib Figure); see :func:`rail_mbs.mbs.plots.plot_pem_comparison`."""
        from .plots import plot_pem_comparison

        return plot_pem_comparison(self)


def compare_with_pem(vehicle: Vehicle | None = None, scenario: Scenario | None = None, *,
                     isolator: str | None = None, user_function: str = "symbolic",
                     result: SimulationResult | None = None, discard_s: float | None = None,
                     segment_s: float = 20.0, quiet: bool = True) -> PemComparison:
    """Run the Exudyn model (or take ``result``) and compare its Welch PSD with PEM.

    Parameters
    ----------
    vehicle : Vehicle, optional
        The vehicle (also used for the linear model; an HSLDS vehicle linearises to the file's
        absorber stiffness by design).
    scenario : Scenario, optional
        Speed, spectrum (same wavelength band in synthesis and PEM), seed, duration, step.
    isolator, user_function, quiet
        Passed to :func:`simulate`.
    result : SimulationResult, optional
        An existing run to compare instead of simulating.
    discard_s, segment_s : float
        Run-in and Welch segment, s.

    Returns
    -------
    PemComparison
    """
    from ..track.spectra import load_spectrum

    vehicle = Vehicle.load() if vehicle is None else vehicle
    if result is None:
        result = simulate(vehicle, scenario, isolator=isolator, user_function=user_function,
                          quiet=quiet)
    scenario = result.scenario
    welch = result.welch(discard_s, segment_s)
    spectrum = load_spectrum(scenario.spectrum)
    pem = pem_psd(LinearModel.from_vehicle(vehicle), spectrum, scenario.speed_kmh)
    if scenario.scale != 1.0:
        pem = PSDResult(pem.f_hz, {o: p * scenario.scale ** 2 for o, p in pem.psd.items()},
                        pem.speed_kmh, pem.spectrum, pem.label + f" x{scenario.scale:g}")
    return PemComparison(welch, pem, band_ratios(welch, pem), result.summary(discard_s,
                                                                              segment_s))


def pooled_comparison(comparisons) -> PemComparison:
    """Average the Welch PSDs of several runs (e.g. seeds) and compare the mean with PEM.

    The runs must share vehicle, speed, spectrum and Welch grid. The pooled ratio is the band
    RMS of the mean PSD over the PEM band RMS — the long-record estimate.
    """
    comparisons = list(comparisons)
    if not comparisons:
        raise InputError("pooled_comparison: no comparisons given")
    first = comparisons[0]
    f = first.welch.f_hz
    mean = {o: np.mean([c.welch.psd[o] for c in comparisons], axis=0) for o in OUTPUTS}
    welch = PSDResult(f, mean, first.welch.speed_kmh, first.welch.spectrum,
                      f"Exudyn, mean of {len(comparisons)} runs", dict(first.welch.meta))
    summary = dict(first.summary)
    summary["seeds"] = [c.summary.get("seed") for c in comparisons]
    summary["simulated_time_s"] = float(sum(c.summary.get("simulated_time_s", 0.0)
                                            for c in comparisons))
    return PemComparison(welch, first.pem, band_ratios(welch, first.pem), summary, first.bands)


# ------------------------------------------------------------------------------ Fig. 16
#: Criteria the equipment-stiffness optimum can minimise.
STIFFNESS_CRITERIA = {
    "bounce_rms": "car body bounce acceleration RMS in 0.3-3 Hz (PEM), m/s^2",
    "sperling_centre": "Sperling index W_z at the car body centre (PEM, RMS route)",
}


def _mount_vehicle(vehicle: Vehicle, mount_stiffness: float, mounts: int) -> Vehicle:
    return vehicle.with_overrides({"absorber.mounts": int(mounts),
                                   "absorber.stiffness_per_side":
                                       float(mount_stiffness) * (int(mounts) // 2)})


def equipment_stiffness_case(mount_stiffness_n_per_m: float, *, model=None,
                             speed_kmh: float = 350.0, spectrum: str = "german-high",
                             mounts: int = 4, f_hz=None) -> dict:
    """One point of the Fig. 16 sweep (linear model, PEM): mounts of the given stiffness.

    Parameters
    ----------
    mount_stiffness_n_per_m : float
        Stiffness of one mount, N/m; a support carries ``mounts/2`` of them.
    model : str or Vehicle, optional
        Vehicle name/path (default the paper's vehicle); absorber damping and geometry kept.
    speed_kmh : float
    spectrum : str
    mounts : int
        Mounts in all (default 4).
    f_hz : array_like, optional
        PEM frequency grid (default :func:`rail_mbs.linear.pem.default_frequency_grid`).

    Returns
    -------
    dict
        ``mount_stiffness_n_per_m``, ``support_stiffness_n_per_m``,
        ``absorber_bounce_frequency_hz`` (√(n k/m_e)/2π), ``bounce_rms_0.3_3`` (m/s²),
        ``sperling`` {centre, leading, trailing}, ``f_hz`` and ``bounce_psd`` (arrays).
    """
    from ..ride.indices import sperling_from_psd
    from ..track.spectra import load_spectrum

    base = _vehicle(model)
    if base.absorber is None:
        raise InputError("equipment stiffness study: the vehicle has no absorber")
    k = float(mount_stiffness_n_per_m)
    if not (k > 0 and math.isfinite(k)):
        raise InputError(f"mount_stiffness_n_per_m = {mount_stiffness_n_per_m!r}: must be positive")
    vehicle = _mount_vehicle(base, k, mounts)
    psd = pem_psd(LinearModel.from_vehicle(vehicle), load_spectrum(spectrum), speed_kmh, f_hz)
    return {
        "mount_stiffness_n_per_m": k,
        "support_stiffness_n_per_m": vehicle.absorber.stiffness_per_side,
        "absorber_bounce_frequency_hz":
            math.sqrt(mounts * k / vehicle.absorber.mass) / (2 * math.pi),
        "bounce_rms_0.3_3": psd.band_rms("bounce", 0.3, 3.0),
        "sperling": {p: float(sperling_from_psd(psd.f_hz, psd[p])) for p in POINTS},
        "f_hz": psd.f_hz,
        "bounce_psd": psd["bounce"],
    }


def _criterion(case: dict, criterion: str) -> float:
    return case["bounce_rms_0.3_3"] if criterion == "bounce_rms" else case["sperling"]["centre"]


@dataclass
class EquipmentStiffnessStudy:
    """Fig. 16: car body bounce PSD over the mount stiffness (linear PEM), and the optimum.

    Attributes
    ----------
    mount_stiffness_n_per_m : ndarray
        Swept stiffness of one mount, N/m.
    f_hz : ndarray
    bounce_psd : ndarray, shape (len(stiffness), len(f))
        Car body bounce acceleration PSD, (m/s²)²/Hz.
    criterion_name : str
        Key of :data:`STIFFNESS_CRITERIA` minimised.
    criterion : ndarray
        Its value at each swept stiffness.
    sperling_centre : ndarray
    optimum_stiffness_n_per_m, optimum_criterion : float
        The minimum (bounded scalar search on log k around the best grid point).
    file_stiffness_n_per_m : float
        The vehicle file's mount stiffness (k_e/(mounts/2)), N/m.
    file_criterion, no_absorber_criterion : float
    exudyn_check : dict or None
        An Exudyn HSLDS run at the optimum: Welch/PEM bounce band-RMS ratio and the run's
        ride indices (None if not requested; ``{"error": ...}`` if no mount could be
        designed).
    speed_kmh, spectrum, mounts
    """

    mount_stiffness_n_per_m: np.ndarray
    f_hz: np.ndarray
    bounce_psd: np.ndarray
    criterion_name: str
    criterion: np.ndarray
    sperling_centre: np.ndarray
    optimum_stiffness_n_per_m: float
    optimum_criterion: float
    file_stiffness_n_per_m: float
    file_criterion: float
    no_absorber_criterion: float
    exudyn_check: dict | None
    speed_kmh: float
    spectrum: str
    mounts: int

    def to_json(self) -> dict:
        return {
            "criterion": self.criterion_name,
            "criterion_meaning": STIFFNESS_CRITERIA[self.criterion_name],
            "speed_kmh": self.speed_kmh, "spectrum": self.spectrum, "mounts": self.mounts,
            "mount_stiffness_n_per_m": self.mount_stiffness_n_per_m.tolist(),
            "criterion_values": self.criterion.tolist(),
            "sperling_centre": self.sperling_centre.tolist(),
            "optimum_stiffness_n_per_m": self.optimum_stiffness_n_per_m,
            "optimum_criterion": self.optimum_criterion,
            "file_stiffness_n_per_m": self.file_stiffness_n_per_m,
            "file_criterion": self.file_criterion,
            "no_absorber_criterion": self.no_absorber_criterion,
            "exudyn_check": self.exudyn_check,
        }

    def plot(self):
        from .plots import plot_equipment_stiffness

        return plot_equipment_stiffness(self)


def equipment_stiffness_study(stiffnesses_n_per_m=None, *, model=None, speed_kmh: float = 350.0,
                              spectrum: str = "german-high", mounts: int = 4,
                              criterion: str = "bounce_rms", exudyn_check: bool = True,
                              check_duration_s: float = 120.0, seed: int = 0,
                              quiet: bool = True) -> EquipmentStiffnessStudy:
    """Fig. 16: sweep the mount stiffness with the linear PEM, find the optimum, check it.

    The sweep uses the linear model (PEM; the HSLDS mount linearises to the same stiffness,
    so at small amplitude the two agree); the optimum is refined by a bounded scalar search
    on log10 k; ``exudyn_check`` then designs HSLDS mounts for the optimum, runs the Exudyn
    model over a synthesised track and reports its Welch/PEM ratio for the bounce band.

    Parameters
    ----------
    stiffnesses_n_per_m : array_like, optional
        Mount stiffnesses, N/m; default 25 values log-spaced over 0.2 … 5 × the file's.
    model : str or Vehicle, optional
    speed_kmh, spectrum, mounts
    criterion : {"bounce_rms", "sperling_centre"}
        What is minimised (:data:`STIFFNESS_CRITERIA`); default the car body bounce
        acceleration RMS in 0.3–3 Hz, the band of the car-body bounce mode the absorber acts
        on.
    exudyn_check : bool
    check_duration_s : float
        Simulated time of the Exudyn check, s.
    seed : int
        Track seed of the check.

    Returns
    -------
    EquipmentStiffnessStudy
    """
    from scipy.optimize import minimize_scalar

    from ..track.spectra import load_spectrum

    check_choice("criterion", criterion, STIFFNESS_CRITERIA)
    base = _vehicle(model)
    if base.absorber is None:
        raise InputError("equipment stiffness study: the vehicle has no absorber")
    k_file = base.absorber.stiffness_per_side / (base.absorber.mounts // 2)
    if stiffnesses_n_per_m is None:
        stiffnesses_n_per_m = k_file * np.logspace(math.log10(0.2), math.log10(5.0), 25)
    ks = np.asarray(stiffnesses_n_per_m, dtype=float)
    cases = [equipment_stiffness_case(k, model=base, speed_kmh=speed_kmh, spectrum=spectrum,
                                      mounts=mounts) for k in ks]
    values = np.array([_criterion(c, criterion) for c in cases])
    i = int(np.argmin(values))
    lo = math.log10(ks[max(i - 1, 0)])
    hi = math.log10(ks[min(i + 1, ks.size - 1)])
    if hi > lo:
        search = minimize_scalar(
            lambda x: _criterion(equipment_stiffness_case(10 ** x, model=base,
                                                          speed_kmh=speed_kmh,
                                                          spectrum=spectrum, mounts=mounts),
                                 criterion),
            bounds=(lo, hi), method="bounded", options={"xatol": 1e-4})
        k_opt, c_opt = float(10 ** search.x), float(search.fun)
        if c_opt > values[i]:
            k_opt, c_opt = float(ks[i]), float(values[i])
    else:
        k_opt, c_opt = float(ks[i]), float(values[i])
    file_case = equipment_stiffness_case(k_file, model=base, speed_kmh=speed_kmh,
                                         spectrum=spectrum, mounts=mounts)
    bare = pem_psd(LinearModel.from_vehicle(base.without_absorber()), load_spectrum(spectrum),
                   speed_kmh)
    if criterion == "bounce_rms":
        bare_value = bare.band_rms("bounce", 0.3, 3.0)
    else:
        from ..ride.indices import sperling_from_psd

        bare_value = float(sperling_from_psd(bare.f_hz, bare["centre"]))
    check = None
    if exudyn_check:
        check = _exudyn_check(base, k_opt, mounts, speed_kmh, spectrum, check_duration_s, seed,
                              quiet)
    return EquipmentStiffnessStudy(
        mount_stiffness_n_per_m=ks, f_hz=cases[0]["f_hz"],
        bounce_psd=np.array([c["bounce_psd"] for c in cases]), criterion_name=criterion,
        criterion=values, sperling_centre=np.array([c["sperling"]["centre"] for c in cases]),
        optimum_stiffness_n_per_m=k_opt, optimum_criterion=c_opt,
        file_stiffness_n_per_m=float(k_file), file_criterion=_criterion(file_case, criterion),
        no_absorber_criterion=float(bare_value), exudyn_check=check,
        speed_kmh=float(speed_kmh), spectrum=spectrum, mounts=int(mounts))


def _exudyn_check(base, k_opt, mounts, speed_kmh, spectrum, duration_s, seed, quiet) -> dict:
    vehicle = _mount_vehicle(base, k_opt, mounts).with_isolator("hslds")
    scenario = Scenario(speed_kmh=speed_kmh, spectrum=spectrum, seed=seed, duration_s=duration_s)
    try:
        design = design_hslds_mounts(vehicle)
    except IsolatorDesignError as exc:
        return {"mount_stiffness_n_per_m": k_opt, "error": str(exc)}
    comparison = compare_with_pem(vehicle, scenario, isolator="hslds", quiet=quiet)
    summary = comparison.summary
    return {"mount_stiffness_n_per_m": k_opt, "isolator": "hslds",
            "simulated_time_s": summary["simulated_time_s"], "seed": seed,
            "bounce_ratio_0.3_3": comparison.ratios["bounce"][_band_key(0.3, 3.0)],
            "centre_ratio_0.3_3": comparison.ratios["centre"][_band_key(0.3, 3.0)],
            "sperling": summary.get("sperling"),
            "hslds_static_deflection_m": design.static_deflection_m,
            "linear_static_deflection_m": design.linear_static_deflection_m}


# ------------------------------------------------------------------------------ amplitude
def amplitude_case(scale: float, *, isolator: str = "hslds", model=None,
                   speed_kmh: float = 350.0, spectrum: str = "german-high", seed: int = 0,
                   duration_s: float = 120.0, dt_s: float = 1e-3, segment_s: float = 20.0,
                   quiet: bool = True) -> dict:
    """One run of the amplitude study: irregularity × ``scale``, HSLDS or linear isolators.

    Returns
    -------
    dict
        ``scale``, ``isolator``, ``band_rms`` {output: {band: value}}, ``rms`` (outputs),
        ``sperling`` {centre, leading, trailing}, ``isolators`` (deflection amplitude against
        the working range, :meth:`SimulationResult.isolator_motion`), ``f_hz`` and ``psd``
        {output: array} (Welch), ``wall_time_s``.
    """
    vehicle = _vehicle(model)
    scenario = Scenario(speed_kmh=speed_kmh, spectrum=spectrum, seed=seed,
                        duration_s=duration_s, dt_s=dt_s, scale=scale)
    result = simulate(vehicle, scenario, isolator=isolator, quiet=quiet)
    welch = result.welch(segment_s=segment_s)
    summary = result.summary(segment_s=segment_s)
    return {"scale": float(scale), "isolator": result.isolator,
            "band_rms": {o: {_band_key(lo, hi): welch.band_rms(o, lo, hi)
                             for lo, hi in BANDS_HZ} for o in OUTPUTS},
            "rms": summary["rms_outputs"], "sperling": summary.get("sperling"),
            "isolators": summary["isolators"], "f_hz": welch.f_hz,
            "psd": dict(welch.psd), "wall_time_s": result.wall_time_s}


@dataclass
class AmplitudeStudy:
    """The HSLDS vehicle at several irregularity scales against the linear-isolator vehicle.

    Attributes
    ----------
    scales : list of float
    hslds, linear : list of dict
        :func:`amplitude_case` results, one per scale.
    """

    scales: list
    hslds: list
    linear: list
    speed_kmh: float = 350.0
    spectrum: str = "german-high"
    seed: int = 0
    duration_s: float = 120.0

    def ratio(self, output: str = "centre", band=(0.3, 3.0)) -> np.ndarray:
        """HSLDS/linear band-RMS ratio per scale (1 where the nonlinearity does not act)."""
        key = _band_key(*band)
        return np.array([h["band_rms"][output][key] / l["band_rms"][output][key]
                         for h, l in zip(self.hslds, self.linear)])

    def psd_ratio(self, output: str = "centre") -> tuple[np.ndarray, list]:
        """(f, [HSLDS PSD / linear PSD per scale])."""
        f = self.hslds[0]["f_hz"]
        return f, [h["psd"][output] / np.where(l["psd"][output] > 0, l["psd"][output], np.nan)
                   for h, l in zip(self.hslds, self.linear)]

    def isolator_amplitude(self) -> np.ndarray:
        """Largest |u − u_eq| over both HSLDS supports per scale, m."""
        return np.array([max(s["amplitude_m"] for s in h["isolators"]) for h in self.hslds])

    def working_range_used(self) -> np.ndarray:
        """Largest amplitude over the working half-width per scale (> 1: beyond ±20 %)."""
        return np.array([max(s.get("working_range_used", math.nan) for s in h["isolators"])
                         for h in self.hslds])

    def left_loaded_branch(self) -> list:
        """Per scale: did a mount without stops pass below its installed state (u < 0), where
        its loaded-branch law is extrapolated? False throughout for mounts with stops (the
        designed ones), whose law holds over the whole travel: see :meth:`stop_contact_fraction`.
        """
        return [any(s.get("left_loaded_branch", False) for s in h["isolators"])
                for h in self.hslds]

    def stop_contact_fraction(self) -> np.ndarray:
        """Largest share of time any HSLDS support spends beyond a stop's clearance, per scale."""
        return np.array([max(s.get("stop_contact_fraction", math.nan) for s in h["isolators"])
                         for h in self.hslds])

    def stop_force_max_n(self) -> np.ndarray:
        """Largest stop force of any HSLDS support (N, all its mounts), per scale."""
        return np.array([max(s.get("stop_force_max_n", math.nan) for s in h["isolators"])
                         for h in self.hslds])

    def to_json(self) -> dict:
        out = {"speed_kmh": self.speed_kmh, "spectrum": self.spectrum, "seed": self.seed,
               "duration_s": self.duration_s, "scales": list(map(float, self.scales)),
               "isolator_amplitude_m": self.isolator_amplitude().tolist(),
               "left_loaded_branch": self.left_loaded_branch(),
               "stop_contact_fraction": self.stop_contact_fraction().tolist(),
               "stop_force_max_n": self.stop_force_max_n().tolist(),
               "working_range_used": self.working_range_used().tolist(),
               "working_range_m": [min(s.get("working_range_m", math.nan)
                                       for s in h["isolators"]) for h in self.hslds],
               "ratio_hslds_over_linear": {}}
        for o in OUTPUTS:
            out["ratio_hslds_over_linear"][o] = {
                _band_key(lo, hi): self.ratio(o, (lo, hi)).tolist() for lo, hi in BANDS_HZ}
        out["sperling_hslds"] = [h["sperling"] for h in self.hslds]
        out["sperling_linear"] = [lin["sperling"] for lin in self.linear]
        return out

    def plot(self):
        from .plots import plot_amplitude_study

        return plot_amplitude_study(self)


def amplitude_study(scales=(0.5, 1.0, 2.0, 4.0), *, model=None, speed_kmh: float = 350.0,
                    spectrum: str = "german-high", seed: int = 0, duration_s: float = 120.0,
                    dt_s: float = 1e-3, quiet: bool = True) -> AmplitudeStudy:
    """Where the HSLDS nonlinearity starts to matter (beyond the paper).

    The same vehicle with HSLDS and with linear isolators of the same (tangent) stiffness,
    the same seed, the irregularity scaled by each factor. A linear model scales its PSD
    by scale² exactly; the HSLDS/linear ratio leaves 1 where the isolators leave their
    working range (tangent within ±20 %) and where they reach their stops (the mounts' law
    holds over the whole travel, stops included, so every scale is inside it).

    Returns
    -------
    AmplitudeStudy
    """
    hslds, linear = [], []
    for s in scales:
        kwargs = dict(model=model, speed_kmh=speed_kmh, spectrum=spectrum, seed=seed,
                      duration_s=duration_s, dt_s=dt_s, quiet=quiet)
        hslds.append(amplitude_case(s, isolator="hslds", **kwargs))
        linear.append(amplitude_case(s, isolator="linear", **kwargs))
    return AmplitudeStudy(list(scales), hslds, linear, float(speed_kmh), spectrum, int(seed),
                          float(duration_s))


# ------------------------------------------------------------------------------ sweep engine
METRICS = tuple(f"{kind}.{point}" for kind in ("sperling", "sperling_cubic", "sperling_gbt5599",
                                               "wb_rms", "nmv_z", "rms_acceleration")
                for point in POINTS) + tuple(
    f"band_rms.{o}_{band}" for o in OUTPUTS for band in ("0.3_3", "3_20")) + (
    "isolator.amplitude_m", "isolator.working_range_used")
CASE_KEYS = {"model", "absorber", "spectrum", "speed_kmh", "seed", "isolator", "duration", "dt",
              "scale", "window_s", "mass_ratio", "inertia_ratio", "user_function"}


def evaluate_case(params: dict) -> dict:
    """One Exudyn case for :mod:`rail_mbs.sweep.run` (engine ``"exudyn"``).

    ``params``: ``model`` (name or path), ``absorber`` (bool, default True), ``isolator``
    (default the file's), ``spectrum`` (default german-high), ``speed_kmh`` (required),
    ``seed``, ``duration`` (s), ``dt`` (s), ``scale``, ``window_s`` (frequency-line Sperling),
    ``mass_ratio``/``inertia_ratio`` (re-tuned absorber), ``user_function``, and any vehicle
    parameter by dotted key, applied last. Returns nested metrics (:data:`METRICS` once
    flattened); no timings, so results are identical whatever runs them.
    """
    from ..studies.linear import case_vehicle

    vehicle = case_vehicle(params, CASE_KEYS, "exudyn")
    defaults = Scenario()
    scenario = Scenario(speed_kmh=float(params["speed_kmh"]),
                        spectrum=params.get("spectrum", defaults.spectrum),
                        seed=int(params.get("seed", defaults.seed)),
                        duration_s=float(params.get("duration", defaults.duration_s)),
                        dt_s=float(params.get("dt", defaults.dt_s)),
                        scale=float(params.get("scale", defaults.scale)))
    result = simulate(vehicle, scenario, isolator=params.get("isolator"),
                      user_function=params.get("user_function", "symbolic"))
    window = float(params.get("window_s", 5.0))
    ride = result.ride(window_s=window)
    psd = result.welch()
    rms = result.rms()
    out = {
        "sperling": {p: float(ride[p].sperling) for p in POINTS},
        "sperling_cubic": {p: float(ride[p].sperling_cubic) for p in POINTS},
        "sperling_gbt5599": {p: float(ride[p].sperling_gbt5599) for p in POINTS},
        "wb_rms": {p: float(ride[p].wb_rms) for p in POINTS},
        "nmv_z": {p: float(ride[p].nmv_z) for p in POINTS},
        "rms_acceleration": {p: rms[p] for p in POINTS},
        "band_rms": {f"{o}_{lo:g}_{hi:g}": band_rms(psd.f_hz, psd[o], lo, hi)
                     for o in OUTPUTS for lo, hi in BANDS_HZ},
    }
    motion = result.isolator_motion()
    out["isolator"] = {
        "amplitude_m": max((m["amplitude_m"] for m in motion), default=math.nan),
        "working_range_used": max((m.get("working_range_used", math.nan) for m in motion),
                                  default=math.nan),
    }
    return out
