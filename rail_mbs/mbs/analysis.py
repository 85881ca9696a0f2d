"""The nonlinear Exudyn multibody model: modes, runs and the studies built on it (docs/theory.md §7, §8).

This module is the public face of the Exudyn side (SIMPACK's role in the source paper):

* :func:`simulate`, :class:`Scenario`, :class:`SimulationResult` — time-domain runs
  (:mod:`rail_mbs.mbs.simulation`), built by :func:`build_exudyn_vehicle`
  (:mod:`rail_mbs.mbs.build`);
* :func:`exudyn_modes`, :func:`exudyn_linearization`, :func:`compare_modes` — modal analysis
  at the static equilibrium and Table 3 (linear model vs Exudyn model);
* :func:`compare_with_pem` — Fig. 15, Welch PSD of a run over the PEM PSD, band-RMS ratios;

The studies built on these (Fig. 16, the amplitude study, ...) live in :mod:`rail_mbs.studies`;
the ``exudyn`` sweep engine in :mod:`rail_mbs.sweep.exudyn_engine`. Every function is plain ``f(parameters) -> result`` with picklable arguments: workers
rebuild the vehicle and the Exudyn model from them; nothing Exudyn crosses a process boundary.
Plots live in :mod:`rail_mbs.mbs.plots`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..linear.modal import Mode, modal_analysis
from ..linear.model import LinearModel
from ..linear.pem import pem_psd
from ..ride.psd import PSDResult
from ..scenario import Scenario
from ..track.spectra import load_spectrum
from ..vehicle.definition import Vehicle
from ..vehicle.elements import dof_names
from ..vehicle.outputs import BANDS_HZ, OUTPUTS, band_label
from .build import build_exudyn_vehicle
from .plots import plot_pem_comparison
from .result import DEFAULT_DISCARD_S, SimulationResult
from .simulation import NO_SPECTRUM, simulate

__all__ = [
    "ExudynLinearization", "exudyn_linearization", "exudyn_modes", "compare_modes",
    "format_mode_comparison",
    "PemComparison", "compare_with_pem", "band_ratios", "pooled_comparison",
    "check_pem_reference", "shortest_comparison_duration_s", "COMPARISON_CYCLES",
    "BANDS_HZ",
]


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
        ``[z_b, θ_b, z_t1, θ_t1, z_t2, θ_t2]``, then ``z_<unit>, θ_<unit>`` per equipment unit
        (``z_e, θ_e`` for the short form), then the bending coordinates; θ nose-down (θ = −φ).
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
                         user_function: str = "symbolic", *, wheelsets: bool = False,
                         track_structure=None) -> ExudynLinearization:
    """Build the Exudyn model, solve the static equilibrium and linearise it there.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Default the paper's vehicle.
    isolator : {"linear", "hslds"} or None
        Isolators of every equipment unit (None: each unit's own); HSLDS mounts are
        linearised by Exudyn at their operating point (numerical tangent of the user
        function).
    user_function : {"symbolic", "python"}
    wheelsets : bool
        Wheelset bodies on their Hertz contacts (linearised at the static compression); their
        heights ``z_w1 …`` join the DOFs.
    track_structure : str, optional
        The track under them (:func:`rail_mbs.track.structure.load_track_structure`); on a
        lumped track the rail heights ``z_r1 …`` join the DOFs too.

    Returns
    -------
    ExudynLinearization
    """

    vehicle = Vehicle.load() if vehicle is None else vehicle
    with build_exudyn_vehicle(vehicle, isolator, user_function=user_function,
                              with_sensors=False, wheelsets=wheelsets,
                              track_structure=track_structure) as model:
        model.solve_static()
        M, C, K = model.linearized_matrices()
        dofs = dof_names(vehicle) + model.wheel_dof_names()
        values = model.complex_eigenvalues()
        supports = [s.to_json() for s in model.supports]
        kind = model.isolator
    values = values[values.imag > 1e-9 * max(np.abs(values).max(), 1.0)]
    return ExudynLinearization(M, C, K, dofs, values, kind, supports)


def exudyn_modes(vehicle: Vehicle | None = None, isolator: str = "linear",
                 user_function: str = "symbolic", *, wheelsets: bool = False,
                 track_structure=None) -> list[Mode]:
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
    wheelsets, track_structure
        As :func:`exudyn_linearization`: with wheelset bodies (and a lumped track) their modes
        are listed too, e.g. the P2 mode of the wheelset on the track.

    Returns
    -------
    list of Mode
        Sorted by damped frequency; same fields and JSON as the linear engine's.
    """
    lin = exudyn_linearization(vehicle, isolator, user_function, wheelsets=wheelsets,
                               track_structure=track_structure)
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
            out[o][band_label(lo, hi)] = welch.band_rms(o, lo, hi) / ref if ref > 0 else math.nan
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
        return {o: {band_label(lo, hi): {"welch": self.welch.band_rms(o, lo, hi),
                                        "pem": self.pem.band_rms(o, lo, hi)}
                    for lo, hi in self.bands} for o in OUTPUTS}

    def to_json(self) -> dict:
        """The ``comparison.json`` document."""
        keys = ("speed_kmh", "spectrum", "seed", "scale", "isolator", "vehicle",
                "simulated_time_s", "time_step_s", "discard_s", "wall_time_s", "seeds",
                "wheelsets_modelled")   # the Exudyn side's wheelsets (the PEM's follow the rail)
        return {"bands_hz": [list(b) for b in self.bands], "ratios": self.ratios,
                "band_rms": self.rms(),
                "welch_segment_s": self.welch.meta.get("segment_s"),
                **{k: self.summary[k] for k in keys if k in self.summary}}

    def plot(self):
        """Fig. 15 (a matplotlib Figure); see :func:`rail_mbs.mbs.plots.plot_pem_comparison`."""

        return plot_pem_comparison(self)


#: Periods of a band's lowest frequency the record after the run-in must hold for a Welch
#: band RMS to mean something (at 1.6 s the 0.3-3 Hz ratio of one run is 0.40, at 8 s 1.42,
#: and near 1 only from ~30 s).
COMPARISON_CYCLES = 10


def shortest_comparison_duration_s(band_low_hz: float = BANDS_HZ[0][0]) -> float:
    """Shortest run whose record after the default run-in (:data:`DEFAULT_DISCARD_S`, at most
    a fifth of the record) holds :data:`COMPARISON_CYCLES` periods of ``band_low_hz``, s."""
    need = COMPARISON_CYCLES / band_low_hz
    short = need / 0.8                 # run-in a fifth of the record
    return short if 0.2 * short <= DEFAULT_DISCARD_S else need + DEFAULT_DISCARD_S


def check_pem_reference(scenario: Scenario, duration_rule: bool = True) -> None:
    """Refuse a scenario the linear PEM has no reference for, before any run.

    A measured profile or level track (``spectrum = "none"``) has no spectrum to compare
    against; with ``duration_rule`` a record too short for the lowest band
    (:func:`shortest_comparison_duration_s`) is refused too.

    Raises
    ------
    InputError
        Naming the option and the rule.
    """
    if scenario.profile is not None:
        raise InputError(f"compare: a run over a measured profile ({scenario.profile}) has no "
                         "spectrum for the linear PEM reference; compare runs on a synthesised "
                         "track (--spectrum NAME, no --profile)")
    if scenario.spectrum == NO_SPECTRUM:
        raise InputError(f"compare needs a spectrum for the linear PEM reference (spectrum "
                         f"'{NO_SPECTRUM}' has none); name the spectrum the track should follow")
    shortest = shortest_comparison_duration_s()
    if duration_rule and scenario.duration_s < shortest:
        low = BANDS_HZ[0][0]
        raise InputError(f"compare: duration = {scenario.duration_s:g} s is too short: the "
                         f"{band_label(*BANDS_HZ[0])} band needs {COMPARISON_CYCLES} periods of "
                         f"{low:g} Hz ({COMPARISON_CYCLES / low:.4g} s) after the run-in; give "
                         f"--duration {math.ceil(shortest)} or more")


def compare_with_pem(vehicle: Vehicle | None = None, scenario: Scenario | None = None, *,
                     isolator: str | None = None, user_function: str = "symbolic",
                     result: SimulationResult | None = None, discard_s: float | None = None,
                     segment_s: float | None = None, quiet: bool = True) -> PemComparison:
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
        An existing run to compare instead of simulating; the PEM side is built from the
        result's own vehicle (a ``vehicle`` passed as well must be the same vehicle).
    discard_s, segment_s : float, optional
        Run-in and Welch segment, s (default: the run's own rules,
        :meth:`SimulationResult.default_discard_s` and :meth:`SimulationResult.default_segment_s`).

    Returns
    -------
    PemComparison
    """

    if result is not None:
        vehicle = _result_vehicle(result, vehicle)
    vehicle = Vehicle.load() if vehicle is None else vehicle
    if result is None:
        check_pem_reference(scenario or Scenario(), duration_rule=False)
        result = simulate(vehicle, scenario, isolator=isolator, user_function=user_function,
                          quiet=quiet)
    scenario = result.scenario
    check_pem_reference(scenario, duration_rule=False)
    welch = result.welch(discard_s, segment_s)
    spectrum = load_spectrum(scenario.spectrum)
    pem = pem_psd(LinearModel.from_vehicle(vehicle), spectrum, scenario.speed_kmh)
    if scenario.scale != 1.0:
        pem = PSDResult(pem.f_hz, {o: p * scenario.scale ** 2 for o, p in pem.psd.items()},
                        pem.speed_kmh, pem.spectrum, pem.label + f" x{scenario.scale:g}",
                        lines=pem.lines)   # the units' own forces do not scale with the track
    return PemComparison(welch, pem, band_ratios(welch, pem), result.summary(discard_s,
                                                                              segment_s))


def _result_vehicle(result: SimulationResult, vehicle: Vehicle | None) -> Vehicle:
    """The vehicle of ``result``, checked against an explicitly passed one."""
    own = result.vehicle
    if own is None:
        if vehicle is None:
            raise InputError(f"compare_with_pem: the result of vehicle '{result.vehicle_name}' "
                             "does not carry its vehicle; pass vehicle= explicitly")
        if vehicle.name != result.vehicle_name:
            raise InputError(f"compare_with_pem: the result is of vehicle "
                             f"'{result.vehicle_name}', not '{vehicle.name}'")
        return vehicle
    # the isolator kinds may differ: an HSLDS mount linearises to the file's stiffness by design
    same = vehicle is None or own.with_isolator("linear").digest == \
        vehicle.with_isolator("linear").digest
    if not same:
        raise InputError(f"compare_with_pem: the result was computed for vehicle '{own.name}' "
                         f"(digest {own.digest[:12]}), not for the vehicle passed "
                         f"('{vehicle.name}', digest {vehicle.digest[:12]}); leave vehicle "
                         "out to compare with the result's own")
    return own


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
