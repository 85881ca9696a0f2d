"""Several equipment units' mounts tuned together: stiffness, damping (and positions) against
the worst ride point, within limits on static sag and on support travel.

Objective: the largest Sperling index W_z (RMS route, the units' own harmonic lines included)
over the car-body points centre / leading / trailing and the given speeds, linear model (PEM).
Variables per chosen unit: log k (per support), the damping ratio zeta of the unit's bounce on
a fixed base (c per support = zeta sqrt(2 k m)) and, optionally, its position x. Limits:

* static sag m g / (2 k) at most ``max_sag_m`` (a lower bound on k, so a bound of the search);
* predicted support travel: 3 sigma of each support's elongation (the track's random part by
  PEM plus the harmonic lines' variance), over the speeds, at most the unit's working range.

The objective is a maximum (not smooth), so the search is derivative-free and bounded
(Nelder-Mead with bounds, in coordinates scaled to [0, 1]); travel beyond the range is a
penalty during the search and a hard check at the end: a design breaking a limit is never
returned (:class:`OptimisationFailed`, exit 1), nor one the search did not converge to.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, RunError
from ..lazy import scipy_optimize
from ..linear.model import LinearModel
from ..linear.pem import (
    default_frequency_grid, harmonic_lines, output_receptance, wheel_time_lags,
)
from ..plotting import new_figure
from ..ride.indices import line_weighted_variance, sperling_from_sigma, weighted_variance_from_psd
from ..tables import markdown_table
from ..units import kmh
from ..vehicle.definition import GRAVITY, Vehicle
from ..vehicle.equipment import support_extent_m
from ..vehicle.outputs import POINTS

__all__ = ["MountLimits", "MountDesign", "MountOptimum", "OptimisationFailed",
           "worst_point_sperling", "support_travel_3sigma", "evaluate_design",
           "optimise_mounts", "apply_design", "write_vehicle_file", "PENALTY_PER_RANGE"]

#: Added to W_z per working range of 3-sigma travel beyond the range, during the search.
PENALTY_PER_RANGE = 5.0


class OptimisationFailed(RunError):
    """The search did not converge, or found no design within the limits (exit 1); ``result``
    is the finished :class:`MountOptimum` (status says which)."""

    def __init__(self, message: str, result=None):
        super().__init__(message)
        self.result = result


@dataclass(frozen=True)
class MountLimits:
    """The stated limits and the search box: static sag at most ``max_sag_m`` (m); 3 sigma
    support travel at most each unit's working range; k within ``stiffness_factor`` of the
    file's value either way, zeta in ``damping_ratio_range``; with positions, each unit within
    ``position_range_m`` of its file position and with both supports on the car body."""

    max_sag_m: float = 0.05
    stiffness_factor: float = 4.0
    damping_ratio_range: tuple = (0.02, 0.5)
    position_range_m: float = 1.0
    travel_sigmas: float = 3.0


@dataclass
class MountDesign:
    """One design's numbers: per unit k, c (per support), zeta, position, static sag, 3 sigma
    travel and working range (SI); the worst W_z and W_z per point and speed."""

    units: dict
    worst_sperling: float
    sperling: dict

    def within_limits(self, limits: MountLimits) -> list[str]:
        """The limits this design breaks, in words (empty: none)."""
        broken = []
        for name, u in self.units.items():
            if u["static_sag_m"] > limits.max_sag_m * (1 + 1e-9):
                broken.append(f"{name}: static sag {u['static_sag_m']:.4g} m > "
                              f"{limits.max_sag_m:g} m")
            if u["travel_3sigma_m"] > u["working_range_m"] * (1 + 1e-9):
                broken.append(f"{name}: 3 sigma support travel {u['travel_3sigma_m']:.4g} m "
                              f"> working range {u['working_range_m']:g} m")
        return broken


@dataclass
class MountOptimum:
    """Before and after, the search's history and how it ended."""

    before: MountDesign
    after: MountDesign
    vehicle: Vehicle
    speeds_kmh: list
    units: list
    bounds: dict
    history: list = field(default_factory=list)    # objective per evaluation
    nfev: int = 0
    message: str = ""
    status: str = "ok"

    def to_json(self) -> dict:
        return {"status": self.status, "message": self.message, "nfev": self.nfev,
                "speeds_kmh": self.speeds_kmh, "units": self.units, "bounds": self.bounds,
                "before": {"worst_sperling": self.before.worst_sperling,
                           "units": self.before.units, "sperling": self.before.sperling},
                "after": {"worst_sperling": self.after.worst_sperling,
                          "units": self.after.units, "sperling": self.after.sperling}}

    def table_markdown(self) -> str:
        rows = []
        for label, d in (("before", self.before), ("after", self.after)):
            for name, u in d.units.items():
                rows.append([label, name, f"{u['stiffness_per_support'] / 1e3:.4g}",
                             f"{u['damping_per_support'] / 1e3:.4g}", f"{u['damping_ratio']:.3f}",
                             f"{u['position']:+.3f}", f"{u['static_sag_m'] * 1e3:.3g}",
                             f"{u['travel_3sigma_m'] * 1e3:.3g} / {u['working_range_m'] * 1e3:.3g}",
                             f"{d.worst_sperling:.4f}"])
        return markdown_table(["design", "unit", "k per support (kN/m)",
                               "c per support (kN s/m)", "zeta", "x (m)", "static sag (mm)",
                               "3σ travel / range (mm)", "worst W_z"], rows)

    def plot_convergence(self):
        fig, axes = new_figure(1, 1, width=7.0, height=4.2)
        ax = np.atleast_1d(axes).ravel()[0]
        h = np.asarray(self.history, dtype=float)
        ax.plot(np.arange(1, h.size + 1), h, ".", ms=3, color="0.6", label="evaluation")
        ax.plot(np.arange(1, h.size + 1), np.minimum.accumulate(h), "-", color="tab:red",
                label="best so far")
        ax.axhline(self.before.worst_sperling, color="tab:blue", ls="--", lw=0.8,
                   label=f"before ({self.before.worst_sperling:.4f})")
        ax.set_xlabel("objective evaluation")
        ax.set_ylabel("worst W_z (+ travel penalty)")
        ax.set_title(f"{', '.join(self.units)}: {self.status}", fontsize=10)
        ax.legend(fontsize=8)
        fig.tight_layout()
        return fig


def worst_point_sperling(model: LinearModel, spectrum, speeds_kmh, f_hz=None,
                         receptance=None) -> tuple[float, dict]:
    """The largest W_z (RMS route, harmonic lines included) over :data:`POINTS` and the speeds,
    and W_z per point per speed. One receptance serves every speed."""
    f_hz = default_frequency_grid() if f_hz is None else f_hz
    Ha = output_receptance(model, f_hz) if receptance is None else receptance
    from_lines = _line_amplitudes(model)
    omega = 2 * np.pi * f_hz
    table = {p: [] for p in POINTS}
    index = {name: i for i, name in enumerate(model.outputs)}
    for v in speeds_kmh:
        phasors = np.exp(-1j * omega[:, None] * wheel_time_lags(model, kmh(v))[None, :])
        s_z = spectrum.temporal_psd(f_hz, kmh(v))
        for p in POINTS:
            psd = np.abs(np.einsum("fw,fw->f", Ha[:, index[p]], phasors)) ** 2 * s_z
            variance = weighted_variance_from_psd(f_hz, psd, "sperling")
            variance += line_weighted_variance(from_lines[p], "sperling")
            table[p].append(float(sperling_from_sigma(math.sqrt(variance))))
    return max(max(v) for v in table.values()), table


def _line_amplitudes(model: LinearModel) -> dict:
    """Output -> (f, acceleration amplitude) pairs of the units' own forces."""
    lines = harmonic_lines(model)
    return {p: [(line.frequency_hz, line.amplitude[p]) for line in lines] for p in model.outputs}


def support_travel_3sigma(model: LinearModel, spectrum, speeds_kmh, unit: str, f_hz=None,
                          sigmas: float = 3.0) -> float:
    """The largest ``sigmas`` x RMS elongation (m) of the unit's two supports over the speeds:
    the track's random part by PEM on ``f_hz`` plus each harmonic line's ``|e|^2 F^2/2``."""
    f_hz = default_frequency_grid() if f_hz is None else f_hz
    omega = 2 * np.pi * f_hz
    vectors = np.array([v for _, v in model.support_vectors(unit)])          # (2, n)
    H = model.receptance(f_hz, method="modal", rows=vectors)                  # (f, 2, 4)
    lines = np.zeros(len(vectors))
    for source in model.sources:
        e = model.force_receptance([source.frequency_hz], source.unit, vectors)[0]
        lines += 0.5 * np.abs(e) ** 2 * source.amplitude_n ** 2
    worst = 0.0
    for v in speeds_kmh:
        phasors = np.exp(-1j * omega[:, None] * wheel_time_lags(model, kmh(v))[None, :])
        s_z = spectrum.temporal_psd(f_hz, kmh(v))
        psd = np.abs(np.einsum("fsw,fw->fs", H, phasors)) ** 2 * s_z[:, None]
        variance = np.trapezoid(psd, f_hz, axis=0) + lines
        worst = max(worst, float(sigmas * np.sqrt(variance.max())))
    return worst


def evaluate_design(vehicle: Vehicle, spectrum, speeds_kmh, units, f_hz=None,
                    sigmas: float = 3.0) -> MountDesign:
    """The numbers of one design (see :class:`MountDesign`)."""
    model = LinearModel.from_vehicle(vehicle)
    worst, table = worst_point_sperling(model, spectrum, speeds_kmh, f_hz)
    out = {}
    for name in units:
        u = vehicle.unit(name)
        critical = math.sqrt(2 * u.stiffness_per_support * u.mass)
        out[name] = {"stiffness_per_support": u.stiffness_per_support,
                     "damping_per_support": u.damping_per_support,
                     "damping_ratio": u.damping_per_support / critical if critical else 0.0,
                     "position": u.position,
                     "static_sag_m": u.mass * GRAVITY / (2 * u.stiffness_per_support)
                     if u.stiffness_per_support > 0 else math.inf,
                     "travel_3sigma_m": support_travel_3sigma(model, spectrum, speeds_kmh, name,
                                                              f_hz, sigmas),
                     "working_range_m": u.working_range}
    return MountDesign(out, worst, table)


def apply_design(vehicle: Vehicle, values: dict) -> Vehicle:
    """The vehicle with ``{unit: {"stiffness_per_support", "damping_per_support",
    "position"}}`` set (any subset of the keys per unit)."""
    overrides = {}
    for name, keys in values.items():
        prefix = "absorber" if vehicle.is_short_form else f"equipment.{name}"
        for key, value in keys.items():
            if vehicle.is_short_form and key == "position":
                raise InputError("--positions: the [absorber] short form sits at the car body "
                                 "centre; give the unit as [[equipment]] to move it")
            overrides[f"{prefix}.{key}"] = float(value)
    return vehicle.with_overrides(overrides)


def _search_box(vehicle: Vehicle, units, limits: MountLimits, positions: bool):
    """Per variable (name, low, high) in the search coordinates: log k, zeta, x."""
    extent, _ = support_extent_m(vehicle.to_dict()["car_body"])
    box = []
    for name in units:
        u = vehicle.unit(name)
        if u.stiffness_per_support <= 0:
            raise InputError(f"{name}: stiffness_per_support = 0 has no scale to search from")
        k_sag = u.mass * GRAVITY / (2 * limits.max_sag_m)
        k_lo = max(u.stiffness_per_support / limits.stiffness_factor, k_sag)
        k_hi = u.stiffness_per_support * limits.stiffness_factor
        if k_lo >= k_hi:
            raise InputError(f"{name}: static sag <= {limits.max_sag_m:g} m needs k >= "
                             f"{k_sag:.4g} N/m per support, beyond the search box (file value "
                             f"{u.stiffness_per_support:.4g} x {limits.stiffness_factor:g})")
        box.append((f"{name}.log_stiffness", math.log(k_lo), math.log(k_hi)))
        box.append((f"{name}.damping_ratio", *limits.damping_ratio_range))
        if positions:
            lo = max(u.position - limits.position_range_m, -extent + u.half_support_span)
            hi = min(u.position + limits.position_range_m, extent - u.half_support_span)
            box.append((f"{name}.position", lo, hi))
    return box


def _values(vehicle, units, box, x_unit) -> dict:
    """Search coordinates in [0, 1] -> per unit k, c (and position)."""
    x = {name: lo + min(max(t, 0.0), 1.0) * (hi - lo) for (name, lo, hi), t in zip(box, x_unit)}
    out = {}
    for name in units:
        k = math.exp(x[f"{name}.log_stiffness"])
        m = vehicle.unit(name).mass
        keys = {"stiffness_per_support": k,
                "damping_per_support": x[f"{name}.damping_ratio"] * math.sqrt(2 * k * m)}
        if f"{name}.position" in x:
            keys["position"] = x[f"{name}.position"]
        out[name] = keys
    return out


def optimise_mounts(vehicle: Vehicle, spectrum, units, speeds_kmh, *, positions: bool = False,
                    limits: MountLimits = MountLimits(), max_evaluations: int = 400,
                    f_hz=None, progress=None) -> MountOptimum:
    """Tune the mounts (and positions) of ``units`` together; see the module docstring.

    Raises :class:`OptimisationFailed` (with the finished :class:`MountOptimum` as its
    ``result``) when the search does not converge or ends outside a limit.
    """
    units = list(units)
    for name in units:
        vehicle.unit(name)          # names the units when one is unknown
    if len(set(units)) != len(units):
        raise InputError(f"--units {','.join(units)}: a unit is named twice")
    speeds = [float(v) for v in speeds_kmh]
    f_hz = default_frequency_grid() if f_hz is None else np.asarray(f_hz, dtype=float)
    box = _search_box(vehicle, units, limits, positions)
    before = evaluate_design(vehicle, spectrum, speeds, units, f_hz, limits.travel_sigmas)
    history = []

    def objective(x_unit):
        candidate = apply_design(vehicle, _values(vehicle, units, box, x_unit))
        model = LinearModel.from_vehicle(candidate)
        worst, _ = worst_point_sperling(model, spectrum, speeds, f_hz)
        penalty = 0.0
        for name in units:
            travel = support_travel_3sigma(model, spectrum, speeds, name, f_hz,
                                           limits.travel_sigmas)
            excess = travel / candidate.unit(name).working_range - 1.0
            penalty += PENALTY_PER_RANGE * max(excess, 0.0)
        history.append(worst + penalty)
        if progress is not None:
            progress(len(history))
        return worst + penalty

    x0 = []
    for (name, lo, hi) in box:
        unit = vehicle.unit(name.split(".")[0])
        start = {"log_stiffness": math.log(unit.stiffness_per_support),
                 "damping_ratio": before.units[unit.name]["damping_ratio"],
                 "position": unit.position}[name.split(".")[1]]
        x0.append(min(max((start - lo) / (hi - lo), 0.0), 1.0))
    simplex = [x0] + [[min(max(v + (0.25 if j == i and v <= 0.75 else -0.25 if j == i else 0),
                                 0.0), 1.0) for j, v in enumerate(x0)] for i in range(len(x0))]
    res = scipy_optimize().minimize(objective, np.array(x0), method="Nelder-Mead",
                                    bounds=[(0.0, 1.0)] * len(x0),
                                    options={"maxfev": int(max_evaluations), "xatol": 2e-3,
                                             "fatol": 1e-5, "initial_simplex": simplex})
    designed = apply_design(vehicle, _values(vehicle, units, box, res.x))
    after = evaluate_design(designed, spectrum, speeds, units, f_hz, limits.travel_sigmas)
    bounds = {name: [lo, hi] for name, lo, hi in box}
    result = MountOptimum(before, after, designed, speeds, units, bounds, history,
                          int(res.nfev), str(res.message))
    broken = after.within_limits(limits)
    if not res.success:
        result.status = "not converged"
        raise OptimisationFailed(f"the search did not converge after {res.nfev} evaluations "
                                 f"({res.message}); raise --max-evaluations", result)
    if broken:
        result.status = "outside the limits"
        raise OptimisationFailed("no design within the limits found: " + "; ".join(broken),
                                 result)
    return result


def write_vehicle_file(source_text: str, vehicle: Vehicle, units, note: str) -> str:
    """The vehicle file's text with the optimised units' stiffness, damping and position
    replaced in place (comments kept), headed by ``note``."""
    lines = source_text.splitlines()
    for name in units:
        unit = vehicle.unit(name)
        start, end = _unit_block(lines, name, vehicle.is_short_form)
        keys = {"stiffness_per_support": unit.stiffness_per_support,
                "damping_per_support": unit.damping_per_support, "position": unit.position}
        if vehicle.is_short_form:
            keys = {"stiffness_per_side": unit.stiffness_per_support,
                    "damping_per_side": unit.damping_per_support,
                    "stiffness_per_support": unit.stiffness_per_support,
                    "damping_per_support": unit.damping_per_support}
        for i in range(start, end):
            match = re.match(r"\s*([A-Za-z_]+)\s*=", lines[i])
            if match and match.group(1) in keys:
                lines[i] = (f"{match.group(1)} = {keys[match.group(1)]!r}"
                            "   # optimised (rail-mbs equipment optimise)")
    header = [f"# {line}" for line in note.splitlines()]
    return "\n".join(header + lines) + "\n"


def _unit_block(lines, name: str, short_form: bool) -> tuple[int, int]:
    """Line range of the unit's table: ``[absorber]``, or the ``[[equipment]]`` entry whose
    name is ``name``."""
    starts = [i for i, line in enumerate(lines) if line.strip().startswith("[")]
    for j, i in enumerate(starts):
        end = starts[j + 1] if j + 1 < len(starts) else len(lines)
        head = lines[i].split("#")[0].strip()
        if short_form and head == "[absorber]":
            return i, end
        if head == "[[equipment]]" and any(
                re.match(rf'\s*name\s*=\s*["\']{re.escape(name)}["\']', line)
                for line in lines[i:end]):
            return i, end
    raise InputError(f"unit '{name}': not found as a table of the vehicle file")
